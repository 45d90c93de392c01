// End to end on the simulator's real formats: a short simulated session folder (16-bit PNG frames, VLP-16
// pcap, calibration.yaml, ground truth) read back by SensorSource and tracked by the Pipeline.
#include <gtest/gtest.h>

#include <deque>
#include <filesystem>
#include <functional>

#include "thermomap/engine/pipeline.h"
#include "thermomap/engine/run_source.h"
#include "thermomap/engine/threaded_pipeline.h"
#include "thermomap/engine/sensor_source.h"
#include "thermomap/engine/trajectory_eval.h"
#include "thermomap/sim/session_sim.h"

using namespace thermomap;
namespace fs = std::filesystem;

namespace {

struct RunOutcome {
  PipelineSummary summary;
  EvalResult eval;
};

fs::path simulate(const std::string& name, const std::string& yaml, double duration_s) {
  const fs::path dir = fs::temp_directory_path() / ("tm_engine_sim_" + name);
  fs::remove_all(dir);
  sim::SimOptions so;
  so.scene = "building-corridor";
  so.fast = true;
  so.duration_s = duration_s;
  so.config_yaml = yaml;
  sim::simulateSession(so, dir.string());
  return dir;
}

RunOutcome track(const fs::path& dir, const PipelineParams& params = PipelineParams{},
                 const std::function<bool(const LidarScan&)>& drop_scan = {}) {
  auto src = SensorSource::open(dir.string());
  Pipeline p(src->calibration(), params);
  SensorItem item;
  while (src->next(item)) {
    if (item.frame) p.pushFrame(item.frame);
    else if (!drop_scan || !drop_scan(*item.scan)) p.pushScan(item.scan);
  }
  p.finish();
  RunOutcome out;
  out.summary = p.summary();
  const PoseTrajectory gt = tumTrajectory(src->groundTruth()), est = stampedTrajectory(out.summary.trajectory);
  EvalOptions eo;
  eo.max_dt_s = 0.005;
  out.eval = evaluateTrajectory(gt, est, eo);
  return out;
}

RunOutcome simulateAndTrack(const std::string& name, const std::string& yaml, double duration_s,
                            const std::function<bool(const LidarScan&)>& drop_scan = {}) {
  const fs::path dir = simulate(name, yaml, duration_s);
  RunOutcome out = track(dir, PipelineParams{}, drop_scan);
  fs::remove_all(dir);
  return out;
}

}  // namespace

TEST(SimSession, ShortCorridorTrackedWithinAteBound) {
  const RunOutcome r = simulateAndTrack("plain", "camera: {nuc: false}\n", 5.0);
  EXPECT_GE(r.summary.frames, 140u);
  EXPECT_EQ(r.summary.lost_frames, 0u);
  EXPECT_GT(r.eval.path_length_m, 3.0);
  EXPECT_LT(r.eval.ape_percent(), 1.0) << "ATE " << r.eval.ape.rmse << " m over " << r.eval.path_length_m << " m";
}

TEST(SimSession, NucEventTrackedThrough) {
  const RunOutcome r =
      simulateAndTrack("nuc", "camera: {nuc: true, nuc_first_s: 2.0, nuc_period_s: 100, nuc_freeze_s: 0.5}\n", 5.0);
  EXPECT_GE(r.summary.skipped_frozen_frames, 10u);
  EXPECT_EQ(r.summary.lost_frames, 0u);
  EXPECT_LT(r.eval.ape_percent(), 1.5) << "ATE " << r.eval.ape.rmse << " m over " << r.eval.path_length_m << " m";
}

TEST(SimSession, LidarOutageOfTwoSecondsTrackedOnThenDepthRecovered) {
  // The simulator has no outage switch: the sweeps of [1.5 s, 3.5 s) are withheld at the pipeline input.
  std::int64_t t0 = -1;
  const RunOutcome r = simulateAndTrack("outage", "camera: {nuc: false}\n", 5.0, [&](const LidarScan& s) {
    if (t0 < 0) t0 = s.stamp_ns;
    const double t = double(s.stamp_ns - t0) * 1e-9;
    return t >= 1.5 && t < 3.5;
  });
  EXPECT_EQ(r.summary.lost_frames, 0u);
  EXPECT_GE(r.summary.frames_without_lidar, 50u);
  bool propagated = false, fresh_after = false;
  const std::int64_t first = r.summary.trajectory.front().stamp_ns;
  for (const auto& kf : r.summary.keyframes_list) {
    const double t = double(kf->stamp_ns - first) * 1e-9;
    if (!kf->depth_from_lidar) propagated = true;
    if (kf->depth_from_lidar && t > 3.5) fresh_after = true;
  }
  EXPECT_TRUE(propagated);
  EXPECT_TRUE(fresh_after);
  EXPECT_LT(r.eval.ape_percent(), 2.0) << "ATE " << r.eval.ape.rmse << " m over " << r.eval.path_length_m << " m";
}

// The corridor's first end wall (9-13 s): a plain wall at one temperature fills the view, the only image
// texture is the sensor's fixed pattern, and the left turn is taken there with a NUC freeze in it. The image
// alone sticks to the pattern; the keyframes' textureless test hands those frames to the LiDAR fallback.
TEST(SimSession, CorridorEndWallTrackedByTheLidarFallback) {
  const fs::path dir = simulate("endwall", "", 14.0);
  const RunOutcome with = track(dir);
  PipelineParams image_only;
  image_only.tracker.lidar_textureless_ratio = 0;
  const RunOutcome without = track(dir, image_only);
  fs::remove_all(dir);
  EXPECT_EQ(with.summary.lost_frames, 0u);
  EXPECT_GE(with.summary.skipped_frozen_frames, 10u);  // the NUC freeze in the turn
  EXPECT_GE(with.summary.lidar_only_frames, 50u);
  EXPECT_EQ(without.summary.lidar_only_frames, 0u);
  EXPECT_GT(with.eval.path_length_m, 14.0);
  // Measured: 0.34 % with the fallback, 4.97 % without.
  EXPECT_LT(with.eval.ape_percent(), 0.6) << "ATE " << with.eval.ape.rmse << " m over " << with.eval.path_length_m << " m";
  EXPECT_GT(without.eval.ape_percent(), 3.0 * with.eval.ape_percent());
}

// The joint alignment's local LiDAR map built on the engine's worker thread (ThreadedPipeline) and in the tracking
// thread give the same poses, bit for bit: the frame that first uses a keyframe's map is fixed
// (tracking.joint_map_lag_frames), not the moment the worker finishes. With the floor and ceiling planes on.
TEST(SimSession, LocalMapOffTheTrackingThreadGivesTheSamePoses) {
  const fs::path dir = simulate("worker", "camera: {nuc: false}\n", 3.0);
  PipelineParams params;
  params.tracker.joint.enabled = true;
  params.tracker.joint.ring_planes = true;
  auto run = [&](int lag, bool threaded) {
    PipelineParams p = params;
    p.tracker.joint.map_lag_frames = lag;
    auto src = SensorSource::open(dir.string());
    Pipeline pipeline(src->calibration(), p);
    SensorItem item;
    if (threaded) {
      ThreadedPipeline tp(pipeline, 8);
      while (src->next(item)) item.frame ? tp.pushFrame(item.frame) : tp.pushScan(item.scan);
      tp.finish();
    } else {
      runToEnd(*src, pipeline);
    }
    return pipeline.summary();
  };
  const PipelineSummary inline0 = run(0, false), inline1 = run(1, false), worker1 = run(1, true), worker2 = run(2, true);
  fs::remove_all(dir);
  ASSERT_GE(inline0.trajectory.size(), 80u);
  ASSERT_EQ(worker1.trajectory.size(), inline0.trajectory.size());
  ASSERT_EQ(inline1.trajectory.size(), inline0.trajectory.size());
  ASSERT_EQ(worker2.trajectory.size(), inline0.trajectory.size());
  bool lag2_differs = false;
  for (std::size_t i = 0; i < inline0.trajectory.size(); ++i) {
    const SE3& a = inline0.trajectory[i].T_world_cam;
    EXPECT_EQ(a.translation(), inline1.trajectory[i].T_world_cam.translation()) << "frame " << i;
    EXPECT_EQ(a.translation(), worker1.trajectory[i].T_world_cam.translation()) << "frame " << i;
    EXPECT_EQ(a.so3().log(), worker1.trajectory[i].T_world_cam.so3().log()) << "frame " << i;
    lag2_differs |= a.translation() != worker2.trajectory[i].T_world_cam.translation();
  }
  // A longer lag is a different (still deterministic) run: the frame after a keyframe uses the previous map.
  EXPECT_TRUE(lag2_differs);
  EXPECT_EQ(inline0.lost_frames, 0u);
}

// With tracking.joint_map_max_late_frames a map that is not ready at its frame leaves the last one current until it
// is (for up to that many frames). Built at once (no worker), every map is ready in time: the waiting run's poses,
// bit for bit. Built by a worker that runs each build a few frames late, the frames after a keyframe are tracked
// against the last keyframe's map (moved into the new keyframe's frame): a different run, which still tracks every
// frame.
TEST(SimSession, LocalMapNotWaitedForTracksAgainstTheLastMap) {
  const fs::path dir = simulate("nowait", "camera: {nuc: false}\n", 3.0);
  PipelineParams params;
  params.tracker.joint.enabled = true;
  auto run = [&](int max_late_frames, int late_frames) {
    PipelineParams p = params;
    p.tracker.joint.map_max_late_frames = max_late_frames;
    auto src = SensorSource::open(dir.string());
    Pipeline pipeline(src->calibration(), p);
    std::deque<std::pair<std::size_t, std::function<void()>>> jobs;  // (frames pushed when requested, build)
    std::size_t frames = 0, builds = 0;
    // The first map is built at once: with no map yet the tracker waits for it whatever the parameter says.
    if (late_frames > 0)
      pipeline.tracker().setBackgroundRunner([&](std::function<void()> job) {
        if (builds++ == 0) job();
        else jobs.emplace_back(frames, std::move(job));
      });
    SensorItem item;
    while (src->next(item)) {
      if (!item.frame) {
        pipeline.pushScan(item.scan);
        continue;
      }
      while (!jobs.empty() && frames >= jobs.front().first + std::size_t(late_frames)) {
        jobs.front().second();
        jobs.pop_front();
      }
      pipeline.pushFrame(item.frame);
      ++frames;
    }
    pipeline.finish();
    pipeline.tracker().setBackgroundRunner({});
    RunOutcome out;
    out.summary = pipeline.summary();
    EvalOptions eo;
    eo.max_dt_s = 0.005;
    out.eval = evaluateTrajectory(tumTrajectory(src->groundTruth()), stampedTrajectory(out.summary.trajectory), eo);
    return out;
  };
  const RunOutcome waited = run(0, 0), at_once = run(100000, 0), late = run(100000, 3);
  fs::remove_all(dir);
  ASSERT_GE(waited.summary.trajectory.size(), 80u);
  ASSERT_EQ(at_once.summary.trajectory.size(), waited.summary.trajectory.size());
  ASSERT_EQ(late.summary.trajectory.size(), waited.summary.trajectory.size());
  bool late_differs = false;
  for (std::size_t i = 0; i < waited.summary.trajectory.size(); ++i) {
    const SE3& a = waited.summary.trajectory[i].T_world_cam;
    EXPECT_EQ(a.translation(), at_once.summary.trajectory[i].T_world_cam.translation()) << "frame " << i;
    EXPECT_EQ(a.so3().log(), at_once.summary.trajectory[i].T_world_cam.so3().log()) << "frame " << i;
    late_differs |= a.translation() != late.summary.trajectory[i].T_world_cam.translation();
  }
  EXPECT_TRUE(late_differs);
  EXPECT_EQ(late.summary.lost_frames, 0u);
  EXPECT_LT(late.eval.ape_percent(), 2.0 * waited.eval.ape_percent() + 0.1)
      << "late maps " << late.eval.ape_percent() << " %, waited " << waited.eval.ape_percent() << " %";
}
