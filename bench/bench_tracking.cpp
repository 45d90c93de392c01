// Tracking speed at 640x512: pyramid build, keyframe preparation, the alignment kernel (one frame against a
// keyframe, coarse to fine), a whole Tracker::track call with window refinement, and the LiDAR sweep alignment
// the fallback uses (plane map of a keyframe sweep, one sweep aligned to it).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>

#include "thermomap/geometry/image.h"
#include "thermomap/tracking/direct_aligner.h"
#include "thermomap/tracking/joint_alignment.h"
#include "thermomap/tracking/lidar_icp.h"
#include "thermomap/tracking/tracker.h"

using namespace thermomap;

namespace {

PinholeRadTan camera() {
  PinholeRadTan c;
  c.width = 640;
  c.height = 512;
  c.fx = c.fy = 780;
  c.cx = 319.5;
  c.cy = 255.5;
  c.k1 = -0.1;
  c.k2 = 0.03;
  return c;
}

// A slanted textured wall, z = 6 + 0.3 x, seen through `cam` at pose T_world_cam.
double wall(const Vec3& p) {
  return 7000 + 90 * std::sin(3.1 * p.x() + 0.7 * p.y()) * std::cos(2.3 * p.y() - 0.4 * p.x()) +
         50 * std::sin(7.3 * p.y() + 1.9 * p.x());
}
double hitWall(const Vec3& o, const Vec3& d) { return (6.0 + 0.3 * o.x() - o.z()) / (d.z() - 0.3 * d.x()); }

std::shared_ptr<ThermalFrame> render(const SE3& T, std::int64_t ns, std::uint64_t idx, std::uint64_t seed) {
  const PinholeRadTan cam = camera();
  auto f = std::make_shared<ThermalFrame>();
  f->width = cam.width;
  f->height = cam.height;
  f->stamp_ns = ns;
  f->index = idx;
  f->counts.resize(std::size_t(cam.width) * cam.height);
  std::mt19937 rng{std::uint32_t(seed)};
  std::normal_distribution<double> n(0, 1.2);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Vec3 d = T.rotation() * cam.unproject(Eigen::Vector2d(x, y));
      const Vec3 o = T.translation();
      f->counts[std::size_t(y) * cam.width + x] = std::uint16_t(std::lround(wall(o + hitWall(o, d) * d) + n(rng)));
    }
  return f;
}

std::shared_ptr<LidarScan> scan(const SE3& T, std::int64_t ns) {
  const PinholeRadTan cam = camera();
  auto s = std::make_shared<LidarScan>();
  s->stamp_ns = ns - 50'000'000;
  s->end_stamp_ns = ns + 50'000'000;
  // 16 rings across the image, 0.2 deg azimuth steps: what a VLP-16 leaves in a 45 deg camera.
  for (int ring = 0; ring < 16; ++ring)
    for (int k = 0; k < 240; ++k) {
      const Eigen::Vector2d uv(5 + k * 630.0 / 240, 40 + ring * 28.0);
      const Vec3 d = T.rotation() * cam.unproject(uv);
      const Vec3 pw = T.translation() + hitWall(T.translation(), d) * d;
      const Vec3 pc = T.inverse() * pw;
      LidarPoint lp;
      lp.x = float(pc.x());
      lp.y = float(pc.y());
      lp.z = float(pc.z());
      lp.stamp_ns = ns;
      s->points.push_back(lp);
    }
  return s;
}

RigCalibration calibration() {
  RigCalibration c;
  c.camera = camera();
  c.camera_time_constant_s = 0;  // the synthetic renderer has no bolometer lag
  return c;
}

SE3 pose(int i) { return SE3::fromXYZRPY(0.01 * i, 0.002 * i, 0.03 * i, 0.001 * i, -0.002 * i, 0.0015 * i); }

}  // namespace

static void BM_PyramidBuild4(benchmark::State& state) {
  auto f = render(SE3(), 0, 0, 1);
  for (auto _ : state) {
    TrackingFrame tf = TrackingFrame::build(f, 4);
    benchmark::DoNotOptimize(tf.pyramid.levels.back().data.data());
  }
}
BENCHMARK(BM_PyramidBuild4)->Unit(benchmark::kMicrosecond);

static void BM_PyramidRebuild4WithGradients(benchmark::State& state) {
  auto f = render(SE3(), 0, 0, 1);
  const ImageF base = ImageF::fromCounts(f->counts.data(), f->width, f->height);
  Pyramid p;
  for (auto _ : state) {
    p.rebuild(base, 4, true);
    benchmark::DoNotOptimize(p.gx.back().data.data());
  }
}
BENCHMARK(BM_PyramidRebuild4WithGradients)->Unit(benchmark::kMicrosecond);

static void BM_KeyframePreparation(benchmark::State& state) {
  auto f = render(SE3(), 0, 0, 1);
  auto s = scan(SE3(), 0);
  TrackingFrame tf = TrackingFrame::build(f, 4);
  tf.ensureGradients();
  const PinholeRadTan cam = camera();
  std::size_t n = 0;
  for (auto _ : state) {
    const CameraPoints pts = selectDepthPoints(lidarToCamera(*s, SE3(), Vec6::Zero(), 0, 0, {}), cam,
                                               tf.pyramid.gx[0], tf.pyramid.gy[0], {});
    AlignmentReference ref(tf.pyramid, cam, pts);
    n = pts.size();
    benchmark::DoNotOptimize(ref.level(0).n);
  }
  state.counters["points"] = double(n);
}
BENCHMARK(BM_KeyframePreparation)->Unit(benchmark::kMicrosecond);

static void alignmentKernel(benchmark::State& state, int points, int motion_frames, bool warp, double gnc_nu) {
  auto f0 = render(SE3(), 0, 0, 1);
  auto f1 = render(pose(motion_frames), 100'000'000, 1, 2);
  TrackingFrame t0 = TrackingFrame::build(f0, 4);
  t0.ensureGradients();
  TrackingFrame t1 = TrackingFrame::build(f1, 4);
  const PinholeRadTan cam = camera();
  DepthSamplingParams dp;
  dp.max_points = points;
  dp.grid_cell_px = 8;
  const CameraPoints pts = selectDepthPoints(lidarToCamera(*scan(SE3(), 0), SE3(), Vec6::Zero(), 0, 0, dp), cam,
                                             t0.pyramid.gx[0], t0.pyramid.gy[0], dp);
  AlignmentReference ref(t0.pyramid, cam, pts);
  DirectAligner aligner;
  AlignmentParams ap;
  ap.warp_pattern = warp;
  ap.finest_gnc_nu = gnc_nu;
  int iterations = 0;
  for (auto _ : state) {
    const AlignmentResult r = aligner.align(ref, t1.pyramid, SE3(), Affine{}, ap);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.T_cam_world.translation().data());
  }
  state.counters["points"] = double(ref.level(0).n);
  state.counters["iterations"] = iterations;
}
static void BM_AlignmentKernel(benchmark::State& state) { alignmentKernel(state, int(state.range(0)), 3, true, 100); }
BENCHMARK(BM_AlignmentKernel)->Arg(300)->Arg(600)->Arg(1200)->Unit(benchmark::kMicrosecond);

// The cost of the two additions to DSO's alignment, 1200 points, 3 or 10 frames of motion from the keyframe
// (10: the pattern is warped): args = motion frames, warp_pattern, finest_gnc_nu > 0.
static void BM_AlignmentKernelVariants(benchmark::State& state) {
  alignmentKernel(state, 1200, int(state.range(0)), state.range(1) != 0, state.range(2) != 0 ? 100.0 : 0.0);
}
BENCHMARK(BM_AlignmentKernelVariants)
    ->Args({3, 0, 0})
    ->Args({3, 1, 0})
    ->Args({3, 1, 1})
    ->Args({10, 0, 0})
    ->Args({10, 1, 0})
    ->Args({10, 1, 1})
    ->Unit(benchmark::kMicrosecond);

static void BM_TrackerTrack(benchmark::State& state) {
  std::vector<ThermalFramePtr> frames;
  std::vector<LidarScanPtr> scans;
  for (int i = 0; i < 30; ++i) {
    frames.push_back(render(pose(i), std::int64_t(i) * 33'333'333, std::uint64_t(i), std::uint64_t(i + 1)));
    scans.push_back(i % 3 == 0 ? scan(pose(i), std::int64_t(i) * 33'333'333) : nullptr);
  }
  TrackerParams tp;
  tp.window_size = int(state.range(0));
  std::unique_ptr<Tracker> tracker;
  int i = 0;
  for (auto _ : state) {
    if (i % 30 == 0) {
      state.PauseTiming();
      tracker = std::make_unique<Tracker>(calibration(), tp);
      tracker->track(frames[0], scans[0]);
      i = 1;
      state.ResumeTiming();
    }
    const TrackResult r = tracker->track(frames[std::size_t(i)], scans[std::size_t(i)]);
    benchmark::DoNotOptimize(r.T_world_cam.translation().data());
    ++i;
  }
}
BENCHMARK(BM_TrackerTrack)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();

namespace {
// A VLP-16-like sweep (16 rings, 1800 azimuths, 2 cm range noise) inside a 2.2 m wide, 2.7 m high corridor
// with an end wall 12 m ahead, from a sensor 1.5 m above the floor, in the sensor frame (x forward, z up).
CameraPoints corridorSweep(double x0, double yaw, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 0.02);
  CameraPoints out;
  for (int ring = 0; ring < 16; ++ring) {
    const double el = (-15.0 + 2.0 * ring) * M_PI / 180.0;
    for (int k = 0; k < 1800; ++k) {
      const double az = k * 2 * M_PI / 1800 + yaw;
      const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double t = 1e9;
      if (d.y() > 1e-9) t = std::min(t, 1.1 / d.y());
      if (d.y() < -1e-9) t = std::min(t, -1.1 / d.y());
      if (d.z() > 1e-9) t = std::min(t, 1.2 / d.z());
      if (d.z() < -1e-9) t = std::min(t, -1.5 / d.z());
      if (d.x() > 1e-9) t = std::min(t, (12.0 - x0) / d.x());
      if (d.x() < -1e-9) t = std::min(t, (-20.0 - x0) / d.x());
      if (t > 100) continue;
      const Vec3 p = (t + n(rng)) * d;
      const double c = std::cos(-yaw), sn = std::sin(-yaw);
      out.push_back(Eigen::Vector3f(float(c * p.x() - sn * p.y()), float(sn * p.x() + c * p.y()), float(p.z())));
    }
  }
  return out;
}
}  // namespace

static void BM_LidarPlaneMapBuild(benchmark::State& state) {
  const CameraPoints sweep = corridorSweep(0, 0, 1);
  const LidarIcpParams P;
  for (auto _ : state) {
    LidarPlaneMap map(sweep, P);
    benchmark::DoNotOptimize(map.planes());
  }
  state.counters["points"] = double(sweep.size());
}
BENCHMARK(BM_LidarPlaneMapBuild)->Unit(benchmark::kMillisecond);

static void BM_LidarAlignToPlanes(benchmark::State& state) {
  const LidarIcpParams P;
  const LidarPlaneMap map(corridorSweep(0, 0, 1), P);
  const CameraPoints sweep = corridorSweep(0.12, 0.01, 2);
  int matched = 0;
  for (auto _ : state) {
    const LidarIcpResult r = alignToPlanes(map, sweep, SE3(), P);
    matched = r.matched;
    benchmark::DoNotOptimize(r.T_target_source);
  }
  state.counters["matched"] = matched;
}
BENCHMARK(BM_LidarAlignToPlanes)->Unit(benchmark::kMillisecond);

namespace {
std::vector<std::pair<SE3, std::shared_ptr<const CameraPoints>>> corridorMapSweeps() {
  std::vector<std::pair<SE3, std::shared_ptr<const CameraPoints>>> sweeps;
  for (int k = 0; k < 10; ++k)
    sweeps.push_back({SE3(SO3(), Vec3(0.3 * k, 0, 0)),
                      std::make_shared<const CameraPoints>(corridorSweep(0.3 * k, 0, std::uint32_t(k)))});
  return sweeps;
}
}  // namespace

// The joint alignment's local LiDAR map (nearest-neighbour map of 10 keyframe sweeps, 0.3 m apart, no normal
// computed before its first query), as the worker builds it at each keyframe (docs/tracking-speed.md, session 10).
static void BM_LocalLidarMapBuild(benchmark::State& state) {
  const auto sweeps = corridorMapSweeps();
  const JointParams P;
  std::size_t matched = 0;
  for (auto _ : state) {
    auto map = buildLocalLidarMap(sweeps, sweeps.back().first, P, LidarIcpParams{}, SE3());
    benchmark::DoNotOptimize(map.get());
    matched = map->nearest ? 1 : 0;
  }
  state.counters["nearest_map"] = double(matched);
}
BENCHMARK(BM_LocalLidarMapBuild)->Unit(benchmark::kMillisecond);

// One association's worth of matches (1000 sweep points) against that map, normals already computed.
static void BM_LocalLidarMapMatch(benchmark::State& state) {
  const auto sweeps = corridorMapSweeps();
  const JointParams P;
  auto map = buildLocalLidarMap(sweeps, sweeps.back().first, P, LidarIcpParams{}, SE3());
  const CameraPoints cur = corridorSweep(3.05, 0.01, 99);
  std::vector<Eigen::Vector3d> q;
  for (std::size_t i = 0; i < cur.size() && q.size() < 1000; i += cur.size() / 1000 + 1) q.push_back(cur[i].cast<double>());
  map->matcher().planes();  // every normal, so that only the lookups are timed
  int matched = 0;
  for (auto _ : state) {
    matched = 0;
    Eigen::Vector3d c, n;
    for (const auto& p : q) matched += map->matcher().match(p, Eigen::Vector3d::Zero(), 0.9, c, n);
    benchmark::DoNotOptimize(matched);
  }
  state.counters["matched"] = matched;
}
BENCHMARK(BM_LocalLidarMapMatch)->Unit(benchmark::kMicrosecond);

// The first association on a new map: the same 1000 matches, each point's normal computed at its first query
// (a frame's queries reach ~1000 new normals on the campus; docs/tracking-speed.md, session 14). The map's build
// is not timed.
static void BM_LocalLidarMapFirstMatch(benchmark::State& state) {
  const auto sweeps = corridorMapSweeps();
  const JointParams P;
  const CameraPoints cur = corridorSweep(3.05, 0.01, 99);
  std::vector<Eigen::Vector3d> q;
  for (std::size_t i = 0; i < cur.size() && q.size() < 1000; i += cur.size() / 1000 + 1) q.push_back(cur[i].cast<double>());
  int matched = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto map = buildLocalLidarMap(sweeps, sweeps.back().first, P, LidarIcpParams{}, SE3());
    state.ResumeTiming();
    matched = 0;
    Eigen::Vector3d c, n;
    for (const auto& p : q) matched += map->matcher().match(p, Eigen::Vector3d::Zero(), 0.9, c, n);
    benchmark::DoNotOptimize(matched);
    state.PauseTiming();
    map.reset();
    state.ResumeTiming();
  }
  state.counters["matched"] = matched;
}
BENCHMARK(BM_LocalLidarMapFirstMatch)->Unit(benchmark::kMicrosecond);
