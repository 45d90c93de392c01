#include "local_map_worker.h"

#include <algorithm>
#include <chrono>

namespace thermomap::tracking_detail {

namespace {
// Whether the map is handed over before its eager normals (computed on the worker while the tracker matches).
// Measured (docs/tracking-speed.md, session 11): the tracker then computes some of them itself, and its median per
// frame rose by 0.1-1 ms on the campus rows while the realtime factor stayed within the noise: off. (Since session 13
// the build computes no normal ahead of its queries, joint_alignment.cpp kEagerNewestNormals: nothing to defer.)
constexpr bool kDeferEagerNormals = false;

std::shared_ptr<const LocalLidarMap> build(const LocalMapWorker::Sweeps& sweeps, const SE3& T_world_ref, int kf,
                                           const JointParams& P, const LidarIcpParams& icp, const SE3& T_cam_lidar,
                                           bool carried) {
  if (sweeps.empty()) return nullptr;
  auto map = buildLocalLidarMap(sweeps, T_world_ref, P, icp, T_cam_lidar, kDeferEagerNormals);
  std::const_pointer_cast<LocalLidarMap>(map)->keyframe = kf;
  std::const_pointer_cast<LocalLidarMap>(map)->carried = carried;
  return map;
}
}  // namespace

void LocalMapWorker::request(Sweeps sweeps, const SE3& T_world_ref, int kf, std::uint64_t due, const JointParams& P,
                             const LidarIcpParams& icp, const SE3& T_cam_lidar, const Runner& runner, bool carried) {
  // A superseded request is never made current, so nothing waits for it; a build that has not started is skipped
  // (a single worker runs the builds in order: a burst of requests on a busy machine costs one build, not each).
  if (superseded_) superseded_->store(true);
  if (stop_eager_) stop_eager_->store(true);  // the last map's normals are left to its queries
  stop_eager_ = std::make_shared<std::atomic<bool>>(false);
  superseded_ = std::make_shared<std::atomic<bool>>(false);
  due_ = due;
  auto slot = std::make_shared<std::promise<std::shared_ptr<const LocalLidarMap>>>();
  pending_ = slot->get_future();
  // The sweeps are shared and immutable, everything else is copied: the job touches no tracker state and may
  // outlive the tracker.
  // With kDeferEagerNormals the map is handed over as soon as it can be searched and its eager normals (the
  // newest sweep's voxels, about a third of the build) follow on this thread while the tracker already uses it
  // (the same matches either way, NearestPlaneMap::computeEagerNormals).
  auto job = [slot, stop = stop_eager_, superseded = superseded_, skipped = skipped_, sweeps = std::move(sweeps),
              T_world_ref, kf, P, icp, T_cam_lidar, carried]() {
    if (superseded->load()) {
      ++*skipped;
      slot->set_value(nullptr);
      return;
    }
    std::shared_ptr<const LocalLidarMap> map;
    try {
      map = build(sweeps, T_world_ref, kf, P, icp, T_cam_lidar, carried);
    } catch (...) {
      slot->set_exception(std::current_exception());
      return;
    }
    slot->set_value(map);
    if (kDeferEagerNormals && map && map->nearest) map->nearest->computeEagerNormals(stop.get());
  };
  if (runner) runner(std::move(job));
  else job();
}

void LocalMapWorker::poll(std::uint64_t frame, int max_late_frames) {
  if (!pending_.valid() || frame < due_) return;
  if (current_ && frame < due_ + std::uint64_t(std::max(max_late_frames, 0)) &&
      pending_.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return;
  current_ = pending_.get();
}

}  // namespace thermomap::tracking_detail
