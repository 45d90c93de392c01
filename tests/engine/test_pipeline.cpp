// Pipeline (synchroniser + tracker + events) and its thread wrapper on a synthetic walk (own renderer).
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "synthetic_room.h"
#include "thermomap/engine/bounded_queue.h"
#include "thermomap/engine/pipeline.h"
#include "thermomap/engine/threaded_pipeline.h"
#include "thermomap/engine/trajectory_eval.h"

using namespace thermomap;
using thermomap::testing::SyntheticRoom;

namespace {

PinholeRadTan smallCamera() { return thermomap::testing::smallTestCamera(); }

SE3 truthPose(double t) {
  return SE3::fromXYZRPY(0.3 * std::sin(0.8 * t), 0.05 * std::sin(2.0 * t), -4.0 + 0.9 * t, 0.02 * std::sin(1.3 * t),
                         0.08 * std::sin(0.6 * t), 0.01 * t);
}

struct Stream {
  std::vector<ThermalFramePtr> frames;
  std::vector<LidarScanPtr> scans;  // one per 100 ms, spanning [t - 50 ms, t + 50 ms]
};

const Stream& stream() {
  static const Stream s = [] {
    Stream st;
    SyntheticRoom room;
    const PinholeRadTan cam = smallCamera();
    for (int i = 0; i < 90; ++i) {
      const double t = i / 30.0;
      const auto ns = std::int64_t(std::llround(t * 1e9));
      st.frames.push_back(std::make_shared<ThermalFrame>(room.render(cam, truthPose(t), ns, std::uint64_t(i), 1.0, i + 1)));
      if (i % 3 == 0) {
        auto scan = std::make_shared<LidarScan>(room.scan(cam, truthPose(t), ns, 3));
        scan->stamp_ns = ns - 50'000'000;
        scan->end_stamp_ns = ns + 50'000'000;
        scan->index = std::uint64_t(i / 3);
        st.scans.push_back(scan);
      }
    }
    return st;
  }();
  return s;
}

RigCalibration calib() {
  RigCalibration c;
  c.camera = smallCamera();
  c.camera_time_constant_s = 0;  // the synthetic renderer has no bolometer lag
  return c;
}

PipelineParams params() {
  PipelineParams p;
  p.tracker.depth.grid_cell_px = 8;
  return p;
}

// Frames and sweeps in arrival order: a sweep arrives when it ends. drop(t): sweeps to withhold.
template <class Push>
void feed(Push&& push, const std::function<bool(double)>& drop = {}) {
  const Stream& s = stream();
  std::size_t k = 0;
  for (const auto& f : s.frames) {
    while (k < s.scans.size() && s.scans[k]->end_stamp_ns <= f->stamp_ns) {
      const double mid = double(s.scans[k]->stamp_ns + s.scans[k]->end_stamp_ns) * 0.5e-9;
      if (!drop || !drop(mid)) push(ThermalFramePtr(), s.scans[k]);
      ++k;
    }
    push(f, LidarScanPtr());
  }
}

double ate(const PipelineSummary& s) {
  PoseTrajectory gt, est;
  const SE3 T0 = truthPose(0);
  for (const auto& p : s.trajectory) {
    const double t = double(p.stamp_ns) * 1e-9;
    gt.push_back({t, T0.inverse() * truthPose(t)});
    est.push_back({t, p.T_world_cam});
  }
  return evaluateTrajectory(gt, est, {}).ape.rmse;
}

class Recorder : public PipelineListener, public KeyframeSink {
 public:
  std::atomic<int> tracked{0}, keyframes{0}, consumed{0}, finished{0}, sink_finished{0};
  std::atomic<bool> saw_pixels{false};
  void onFrameTracked(const FrameTrackedEvent& e) override {
    ++tracked;
    if (!e.result.tracked_pixels.empty()) saw_pixels = true;
  }
  void onKeyframe(const KeyframePtr& kf) override {
    ++keyframes;
    EXPECT_TRUE(kf->raw != nullptr);
    EXPECT_FALSE(kf->points.empty());
  }
  void onFinished(const PipelineSummary&) override { ++finished; }
  void consume(const KeyframePtr&) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // a slow mapper
    ++consumed;
  }
  void finish() override { ++sink_finished; }
};

}  // namespace

TEST(Pipeline, SynchronousRunTracksEveryFrameAndEmitsEvents) {
  Pipeline p(calib(), params());
  Recorder rec;
  p.addListener(&rec);
  p.addKeyframeSink(&rec);
  feed([&](const ThermalFramePtr& f, const LidarScanPtr& s) { f ? p.pushFrame(f) : p.pushScan(s); });
  p.finish();
  p.finish();  // idempotent
  const PipelineSummary& s = p.summary();
  EXPECT_EQ(s.frames, 90u);
  EXPECT_EQ(s.trajectory.size(), 90u);
  EXPECT_EQ(s.lost_frames, 0u);
  EXPECT_EQ(rec.tracked, 90);
  EXPECT_EQ(rec.finished, 1);
  EXPECT_EQ(rec.sink_finished, 1);
  EXPECT_GE(rec.keyframes, 2);
  EXPECT_EQ(rec.consumed, rec.keyframes);
  EXPECT_TRUE(rec.saw_pixels);
  EXPECT_LT(ate(s), 0.01);
}

TEST(Pipeline, ThreadedRunGivesTheSameTrajectoryAndTheSinkNeverBlocksTracking) {
  Pipeline sync(calib(), params());
  feed([&](const ThermalFramePtr& f, const LidarScanPtr& s) { f ? sync.pushFrame(f) : sync.pushScan(s); });
  sync.finish();

  Pipeline p(calib(), params());
  Recorder rec;
  AsyncKeyframeSink async(rec, 64, OverflowPolicy::Block);
  p.addKeyframeSink(&async);
  {
    ThreadedPipeline t(p, 8, OverflowPolicy::Block);
    feed([&](const ThermalFramePtr& f, const LidarScanPtr& s) { f ? t.pushFrame(f) : t.pushScan(s); });
    t.finish();
  }
  EXPECT_EQ(async.dropped(), 0u);
  EXPECT_EQ(rec.sink_finished, 1);
  ASSERT_EQ(p.summary().trajectory.size(), sync.summary().trajectory.size());
  for (std::size_t i = 0; i < p.summary().trajectory.size(); ++i) {
    const SE3 d = p.summary().trajectory[i].T_world_cam.inverse() * sync.summary().trajectory[i].T_world_cam;
    EXPECT_LT(d.translation().norm(), 1e-9) << i;
  }
  EXPECT_EQ(rec.consumed, int(p.summary().keyframes));
}

TEST(Pipeline, LidarOutageOfOneSecondDroppedAtTheInputIsTrackedThrough) {
  Pipeline p(calib(), params());
  feed([&](const ThermalFramePtr& f, const LidarScanPtr& s) { f ? p.pushFrame(f) : p.pushScan(s); },
       [](double t) { return t > 0.9 && t < 1.95; });
  p.finish();
  const PipelineSummary& s = p.summary();
  EXPECT_EQ(s.lost_frames, 0u);
  EXPECT_GE(s.frames_without_lidar, 25u);
  bool lidar_kf_after = false;
  for (const auto& kf : s.keyframes_list)
    if (kf->stamp_ns > 1'950'000'000 && kf->depth_from_lidar) lidar_kf_after = true;
  EXPECT_TRUE(lidar_kf_after);
  EXPECT_LT(ate(s), 0.02);
}

TEST(BoundedQueue, BlockAndDropPolicies) {
  BoundedQueue<int> drop(3, OverflowPolicy::DropOldest);
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(drop.push(i));
  EXPECT_EQ(drop.dropped(), 2u);
  EXPECT_EQ(*drop.pop(), 2);
  drop.close();
  EXPECT_FALSE(drop.push(9));
  EXPECT_EQ(*drop.pop(), 3);
  EXPECT_EQ(*drop.pop(), 4);
  EXPECT_FALSE(drop.pop().has_value());

  BoundedQueue<int> block(2, OverflowPolicy::Block);
  std::atomic<int> pushed{0};
  std::thread producer([&] {
    for (int i = 0; i < 10; ++i) {
      block.push(i);
      ++pushed;
    }
    block.close();
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_LE(pushed.load(), 3);  // held back by the capacity
  int expect = 0;
  while (auto v = block.pop()) EXPECT_EQ(*v, expect++);
  producer.join();
  EXPECT_EQ(expect, 10);
  EXPECT_EQ(block.dropped(), 0u);
}
