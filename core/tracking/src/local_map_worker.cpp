#include "local_map_worker.h"

#include <algorithm>
#include <chrono>

namespace thermomap::tracking_detail {

namespace {
std::shared_ptr<const LocalLidarMap> build(const LocalMapWorker::Sweeps& sweeps, const SE3& T_world_ref, int kf,
                                           const JointParams& P, const LidarIcpParams& icp, const SE3& T_cam_lidar,
                                           bool carried) {
  if (sweeps.empty()) return nullptr;
  auto map = buildLocalLidarMap(sweeps, T_world_ref, P, icp, T_cam_lidar);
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
  if (stop_ahead_) stop_ahead_->store(true);  // the normals not computed yet are left to the queries
  superseded_ = std::make_shared<std::atomic<bool>>(false);
  due_ = due;
  auto slot = std::make_shared<std::promise<std::shared_ptr<const LocalLidarMap>>>();
  pending_ = slot->get_future();
  // The sweeps are shared and immutable, everything else is copied: the job touches no tracker state and may
  // outlive the tracker.
  auto job = [slot, superseded = superseded_, skipped = skipped_, sweeps = std::move(sweeps),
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
  };
  if (runner) runner(std::move(job));
  else job();
}

void LocalMapWorker::ahead(std::vector<Eigen::Vector3f> points, std::uint64_t sweep, const Runner& runner) {
  const std::shared_ptr<const LocalLidarMap>& map = current_;
  if (!runner || !map || !map->nearest || points.empty()) return;
  ahead_map_ = map.get();
  ahead_sweep_ = sweep;
  if (stop_ahead_) stop_ahead_->store(true);  // the last frame's: what it has not reached is the queries' now
  stop_ahead_ = std::make_shared<std::atomic<bool>>(false);
  ahead_started_ = std::make_shared<std::atomic<bool>>(false);
  // The map is shared (it stays valid for the job if the tracker drops it); the job touches no tracker state.
  runner([map, stop = stop_ahead_, started = ahead_started_, points = std::move(points)]() {
    started->store(true);
    if (stop->load()) return;
    try {
      map->nearest->computeNormalsAhead(points, stop.get());
    } catch (...) {  // std::bad_alloc: what is not computed here is computed at its first query
    }
  });
}

void LocalMapWorker::poll(std::uint64_t frame, int max_late_frames) {
  if (!pending_.valid() || frame < due_) return;
  if (current_ && frame < due_ + std::uint64_t(std::max(max_late_frames, 0)) &&
      pending_.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return;
  current_ = pending_.get();
}

}  // namespace thermomap::tracking_detail
