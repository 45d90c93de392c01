// The joint alignment at work: the tracker on a simulated KITTI drive (campus-loop, 1226x370 8-bit camera,
// HDL-64-like sweeps of ~135 k points without per-point time, so every keyframe's sweep joins the local map).
// BM_TrackerTrackKitti/0: a KITTI folder's defaults (joint, LiDAR-led: photometric weight 0, 2000 points);
// /1: joint with the image's share (weight 1, 1000 points); /2: the image alone (joint off).
// Time per frame, including keyframes (local map rebuilds); 20 frames per tracker.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <vector>

#include "thermomap/io/kitti.h"
#include "thermomap/sim/kitti_sim.h"
#include "thermomap/tracking/tracker.h"

using namespace thermomap;

namespace {

struct Drive {
  RigCalibration calib;
  std::vector<ThermalFramePtr> frames;
  std::vector<LidarScanPtr> scans;
};

const Drive& drive() {
  static const Drive d = [] {
    sim::SimOptions o;
    o.scene = "campus-loop";
    o.duration_s = 2.0;
    o.seed = 1;
    o.format = "kitti";
    sim::KittiSim s(o);
    Drive out;
    out.calib = s.calibration();
    for (std::size_t k = 0; k < s.frameCount(); ++k) {
      sim::KittiSimFrame f = s.frame(k);
      const std::int64_t stamp = std::llround(f.time_s * 1e9);
      f.image.stamp_ns = stamp;
      out.frames.push_back(std::make_shared<ThermalFrame>(std::move(f.image)));
      out.scans.push_back(std::make_shared<LidarScan>(kittiScan(f.cloud, stamp, k)));
    }
    return out;
  }();
  return d;
}

}  // namespace

static void BM_TrackerTrackKitti(benchmark::State& state) {
  const Drive& d = drive();
  TrackerParams tp;
  tp.joint.enabled = state.range(0) != 2;
  tp.joint.photometric_weight = state.range(0) == 0 ? 0.0 : 1.0;
  tp.joint.max_query_points = state.range(0) == 0 ? 2000 : 1000;
  std::unique_ptr<Tracker> tracker;
  std::size_t i = 0;
  const std::size_t n = d.frames.size();
  for (auto _ : state) {
    if (i % n == 0) {
      state.PauseTiming();
      tracker = std::make_unique<Tracker>(d.calib, tp);
      tracker->track(d.frames[0], d.scans[0]);
      i = 1;
      state.ResumeTiming();
    }
    const TrackResult r = tracker->track(d.frames[i], d.scans[i]);
    benchmark::DoNotOptimize(r.T_world_cam.translation().data());
    ++i;
  }
  state.counters["points_per_sweep"] = double(d.scans[1]->points.size());
}
BENCHMARK(BM_TrackerTrackKitti)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
