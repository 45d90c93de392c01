#include "local_map_worker.h"

namespace thermomap::tracking_detail {

namespace {
std::shared_ptr<const LocalLidarMap> build(const LocalMapWorker::Sweeps& sweeps, const SE3& T_world_ref, int kf,
                                           const JointParams& P, const LidarIcpParams& icp, const SE3& T_cam_lidar) {
  if (sweeps.empty()) return nullptr;
  auto map = buildLocalLidarMap(sweeps, T_world_ref, P, icp, T_cam_lidar);
  std::const_pointer_cast<LocalLidarMap>(map)->keyframe = kf;
  return map;
}
}  // namespace

void LocalMapWorker::request(Sweeps sweeps, const SE3& T_world_ref, int kf, std::uint64_t due, const JointParams& P,
                             const LidarIcpParams& icp, const SE3& T_cam_lidar, const Runner& runner) {
  if (pending_.valid()) pending_.get();  // superseded
  due_ = due;
  auto slot = std::make_shared<std::promise<std::shared_ptr<const LocalLidarMap>>>();
  pending_ = slot->get_future();
  // The sweeps are shared and immutable, everything else is copied: the job touches no tracker state and may
  // outlive the tracker.
  auto job = [slot, sweeps = std::move(sweeps), T_world_ref, kf, P, icp, T_cam_lidar]() {
    try {
      slot->set_value(build(sweeps, T_world_ref, kf, P, icp, T_cam_lidar));
    } catch (...) {
      slot->set_exception(std::current_exception());
    }
  };
  if (runner) runner(std::move(job));
  else job();
}

void LocalMapWorker::poll(std::uint64_t frame) {
  if (pending_.valid() && frame >= due_) current_ = pending_.get();
}

}  // namespace thermomap::tracking_detail
