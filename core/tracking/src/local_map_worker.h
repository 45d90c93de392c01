#pragma once
// The joint alignment's local LiDAR map, built off the tracking thread (docs/tracking-joint.md, session 7).
//
// A keyframe requests a new map (its five sweeps, ~140 k points on a VLP-16, 700 k on an HDL-64, thinned and
// summarised in two voxel grids, plus the floor and ceiling planes). With a background runner (the engine's
// worker thread, Tracker::setBackgroundRunner) it is built there while the tracking thread goes on; without
// one it is built at once. Either way it becomes the current map at a fixed frame (`due`), waiting for it there
// if it is not ready: which frame uses which map never depends on timing, so a run gives the same poses every
// time, with or without the worker. No thread is created here.
#include <atomic>
#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <utility>
#include <vector>

#include "thermomap/tracking/joint_alignment.h"

namespace thermomap::tracking_detail {

class LocalMapWorker {
 public:
  using Sweeps = std::vector<std::pair<SE3, std::shared_ptr<const CameraPoints>>>;
  using Runner = std::function<void(std::function<void()>)>;

  // A map of `sweeps` in the frame of T_world_ref (for keyframe `kf`), current from frame `due` on (`due` 0 or
  // not after the current frame: at once). A request still pending is finished and dropped.
  // `carried`: the sweeps are the LiDAR-carried frames' (LocalLidarMap::carried).
  void request(Sweeps sweeps, const SE3& T_world_ref, int kf, std::uint64_t due, const JointParams& P,
               const LidarIcpParams& icp, const SE3& T_cam_lidar, const Runner& runner, bool carried = false);
  // At the start of frame `frame`: a pending map that is due becomes the current one.
  void poll(std::uint64_t frame);
  const std::shared_ptr<const LocalLidarMap>& current() const { return current_; }

 private:
  std::shared_ptr<const LocalLidarMap> current_;
  std::future<std::shared_ptr<const LocalLidarMap>> pending_;
  std::uint64_t due_ = 0;
  std::shared_ptr<std::atomic<bool>> stop_eager_;  // of the last request's eager normals
};

}  // namespace thermomap::tracking_detail
