#pragma once
// The map store written by a run as it goes (what `thermomap-cli run` uses): the store is created with the
// session, calibration and parameters up front; every keyframe is written in its own transaction when it
// arrives, so a run killed half way leaves a store that opens with the keyframes done so far; finish() then
// applies the final (loop-corrected) keyframe poses, stores loop edges and the per-frame trajectory, and fuses
// and stores the map points. Thread-safe (addKeyframe from a mapping thread, finish from the caller).
// See map_store_sink.h for the engine hook.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "thermomap/io/calibration.h"
#include "thermomap/mapping/map_builder.h"
#include "thermomap/mapping/map_store.h"

namespace thermomap {

class MapStoreWriter {
 public:
  // Creates (truncates) RESULT_DIR/map.tmdb. `parameters` are stored as given; "mapping.voxel_m" is added from
  // map_params when absent. Throws InputError.
  MapStoreWriter(const std::string& result_dir, const std::string& session_ref, const RigCalibration& calib,
                 std::map<std::string, std::string> parameters = {}, const MapParams& map_params = {});
  ~MapStoreWriter();
  MapStoreWriter(const MapStoreWriter&) = delete;
  MapStoreWriter& operator=(const MapStoreWriter&) = delete;

  const std::string& path() const;
  // One transaction; returns once the keyframe is durable in the store.
  void addKeyframe(KeyframeData&& kf);
  std::size_t keyframeCount() const;

  struct Totals {
    std::size_t keyframes = 0, map_points = 0, map_points_with_temperature = 0;
  };
  // keyframe_poses: final T_world_cam per keyframe id (e.g. loop-corrected; unknown ids ignored, empty = as
  // added). with_map_points false skips the fusion (export fuses from the keyframes anyway). Call once.
  Totals finish(const std::vector<TimedPose>& trajectory,
                const std::vector<std::pair<std::int64_t, SE3>>& keyframe_poses = {},
                const std::vector<LoopEdge>& loop_edges = {}, bool with_map_points = true);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap
