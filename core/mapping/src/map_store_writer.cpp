#include "thermomap/mapping/map_store_writer.h"

#include <cmath>
#include <mutex>
#include <sstream>

namespace thermomap {

struct MapStoreWriter::Impl {
  std::mutex mutex;
  MapStore store;
  MapBuilder builder;
  bool finished = false;
  Impl(MapStore&& s, MapBuilder&& b) : store(std::move(s)), builder(std::move(b)) {}
};

MapStoreWriter::MapStoreWriter(const std::string& result_dir, const std::string& session_ref,
                               const RigCalibration& calib, std::map<std::string, std::string> parameters,
                               const MapParams& map_params) {
  if (!parameters.count("mapping.voxel_m")) {
    std::ostringstream v;
    v << map_params.voxel_m;
    parameters["mapping.voxel_m"] = v.str();
  }
  MapStore store = MapStore::create(MapStore::pathIn(result_dir));
  store.setSession(session_ref);
  store.setCalibration(calib);
  store.setParameters(parameters);
  impl_ = std::make_unique<Impl>(std::move(store), MapBuilder(calib, map_params));
}

MapStoreWriter::~MapStoreWriter() = default;

const std::string& MapStoreWriter::path() const { return impl_->store.path(); }

void MapStoreWriter::addKeyframe(KeyframeData&& kf) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->store.writeKeyframe(kf);
  impl_->builder.addKeyframe(std::move(kf));
}

std::size_t MapStoreWriter::keyframeCount() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->builder.keyframeCount();
}

MapStoreWriter::Totals MapStoreWriter::finish(const std::vector<TimedPose>& trajectory,
                                              const std::vector<std::pair<std::int64_t, SE3>>& keyframe_poses,
                                              const std::vector<LoopEdge>& loop_edges, bool with_map_points) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  Impl& d = *impl_;
  Totals t;
  t.keyframes = d.builder.keyframeCount();
  if (d.finished) return t;
  d.finished = true;
  if (!keyframe_poses.empty()) {
    d.store.updateKeyframePoses(keyframe_poses);
    d.builder.updatePoses(keyframe_poses);
  }
  for (const auto& e : loop_edges) d.store.writeLoopEdge(e);
  if (!trajectory.empty()) d.store.writeTrajectory(trajectory);
  if (with_map_points && t.keyframes > 0) {
    for (const auto& ap : d.builder.buildAnchored()) {
      if (ap.xyz_cam.empty()) continue;
      t.map_points += ap.xyz_cam.size();
      for (float k : ap.temp_k) t.map_points_with_temperature += std::isfinite(k) ? 1 : 0;
      d.store.writeMapPoints(ap);
    }
  }
  return t;
}

}  // namespace thermomap
