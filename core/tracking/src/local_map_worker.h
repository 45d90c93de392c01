#pragma once
// The joint alignment's local LiDAR map, built off the tracking thread (docs/tracking-joint.md, session 7).
//
// A keyframe requests a new map (its five sweeps, ~140 k points on a VLP-16, 700 k on an HDL-64, thinned and
// summarised in two voxel grids, plus the floor and ceiling planes). With a background runner (the engine's
// worker thread, Tracker::setBackgroundRunner) it is built there while the tracking thread goes on; without
// one it is built at once. By default it becomes the current map at a fixed frame (`due`), waiting for it there
// if it is not ready: which frame uses which map never depends on timing, so a run gives the same poses every
// time, with or without the worker. With JointParams::map_max_late_frames ( docs/tracking-speed.md,
// session 12) a map that is not ready at its frame leaves the last one current (the geometric term moves it into
// the keyframe's frame) until it is, for up to that many frames: the tracker waits less but the poses then depend
// on timing. While a frame is tracked, the worker may compute ahead the normals of the current map that the
// frame's queries are about to reach (ahead()). No thread is created here.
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
  // not after the current frame: at once). A request still pending is superseded: it is never made current, and
  // its build is skipped unless it has started (the tracker does not wait for one that has).
  // `carried`: the sweeps are the LiDAR-carried frames' (LocalLidarMap::carried).
  void request(Sweeps sweeps, const SE3& T_world_ref, int kf, std::uint64_t due, const JointParams& P,
               const LidarIcpParams& icp, const SE3& T_cam_lidar, const Runner& runner, bool carried = false);
  // At the start of frame `frame`: a pending map that is due becomes the current one, waiting for it if need be;
  // with `max_late_frames`, only once it is ready until it is that many frames late (or there is no current map).
  void poll(std::uint64_t frame, int max_late_frames = 0);
  const std::shared_ptr<const LocalLidarMap>& current() const { return current_; }
  // The current (nearest-neighbour) map's normals at the nearest map points of `points` (in the map's frame: the
  // frame's query points at its predicted pose), computed on the runner while the tracking thread goes on
  // (NearestPlaneMap::computeNormalsAhead: the same matches whoever computes a normal, so the same poses;
  // docs/tracking-speed.md, session 14). Stopped by the next ahead() or request(). Nothing without a runner.
  // `sweep`: the sweep's index; one ahead() per map and sweep (aheadWanted: not yet for this pair).
  // Not while the last one waits to start: the worker is behind, and the engine's job queue is short and blocks.
  bool aheadWanted(std::uint64_t sweep, const Runner& runner) const {
    return runner && current_ && current_->nearest && !(current_.get() == ahead_map_ && sweep == ahead_sweep_) &&
           !(ahead_started_ && !ahead_started_->load());
  }
  void ahead(std::vector<Eigen::Vector3f> points, std::uint64_t sweep, const Runner& runner);
  // Builds skipped because their request was superseded before they started (for the tests).
  std::uint64_t skipped() const { return skipped_->load(); }

 private:
  std::shared_ptr<const LocalLidarMap> current_;
  std::future<std::shared_ptr<const LocalLidarMap>> pending_;
  std::uint64_t due_ = 0;
  std::shared_ptr<std::atomic<bool>> superseded_;  // of the pending request: its build is skipped if not started
  std::shared_ptr<std::atomic<bool>> stop_ahead_, ahead_started_;  // of the last ahead() job
  const LocalLidarMap* ahead_map_ = nullptr;         // its map and sweep (the map compared by address only)
  std::uint64_t ahead_sweep_ = 0;
  std::shared_ptr<std::atomic<std::uint64_t>> skipped_ = std::make_shared<std::atomic<std::uint64_t>>(0);
};

}  // namespace thermomap::tracking_detail
