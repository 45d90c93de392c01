// Simulator speed: thermal frames rendered per second (full resolution, 4 samples per pixel, all artefacts),
// one LiDAR sweep (0.1 s of VLP-16 firings), and scene construction. The 60 s campus-loop budget (5 min on
// 2 cores) needs about 6 frames/s plus the sweeps and the PNG/pcap writing.
#include <benchmark/benchmark.h>

#include "thermomap/sim/session_sim.h"

using namespace thermomap;
using namespace thermomap::sim;

namespace {
const SimSetup& campus(bool fast) {
  static SimSetup full = [] {
    SimOptions o;
    o.scene = "campus-loop";
    return loadSimSetup(o);
  }();
  static SimSetup quick = [] {
    SimOptions o;
    o.scene = "campus-loop";
    o.fast = true;
    return loadSimSetup(o);
  }();
  return fast ? quick : full;
}
}  // namespace

static void BM_ThermalFrame(benchmark::State& state) {
  const SimSetup& s = campus(state.range(0) == 1);
  ThermalCameraConfig c = s.camera;
  c.samples_per_pixel = int(state.range(1));
  ThermalCameraSim cam(s.scene, c, 1, int(state.range(2)));
  double t = 1.0;
  for (auto _ : state) {
    ThermalFrame f = cam.render([&](double tt) { return s.T_world_cam(tt); }, t);
    benchmark::DoNotOptimize(f.counts.data());
    t += 1.0 / 30;
  }
  state.counters["frames_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["rays_per_s"] = benchmark::Counter(double(state.iterations()) * c.intrinsics.width *
                                                        c.intrinsics.height * c.samples_per_pixel,
                                                    benchmark::Counter::kIsRate);
}
// args: fast (1) or full (0) resolution, samples per pixel, threads
BENCHMARK(BM_ThermalFrame)->Args({0, 4, 2})->Args({0, 4, 1})->Args({0, 1, 2})->Args({1, 1, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_LidarSweep(benchmark::State& state) {
  const SimSetup& s = campus(true);
  Vlp16Sim lidar(s.scene, s.lidar, 1);
  double t = 1.0;
  std::vector<LidarPacket> packets;
  for (auto _ : state) {
    packets.clear();
    lidar.fire(t, t + 0.1, [&](double tt) { return s.T_world_lidar(tt); }, packets);
    benchmark::DoNotOptimize(packets.data());
    t += 0.1;
  }
  state.counters["sweeps_per_s"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_LidarSweep)->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_BuildCampusScene(benchmark::State& state) {
  for (auto _ : state) {
    SimOptions o;
    o.scene = "campus-loop";
    o.fast = true;
    SimSetup s = loadSimSetup(o);
    benchmark::DoNotOptimize(s.scene.triangleCount());
  }
}
BENCHMARK(BM_BuildCampusScene)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_MAIN();
