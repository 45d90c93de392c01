// Mapping benchmarks: colormap over a frame, and exporting the map of a simulated campus-loop run of
// 15/30/60 s (ground-truth poses; the tracker is not in the loop). The export runs in a forked child, as
// `thermomap-cli export` would: open map.tmdb, read the keyframes, fuse temperatures, write the PLY cloud
// and/or the GLB mesh;
// its peak RSS is reported as a counter (peak_rss_mib), with the map size and the temperature errors.
#include <benchmark/benchmark.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <random>

#include "../tests/mapping/sim_map_fixture.h"
#include "thermomap/mapping/colormap.h"
#include "thermomap/mapping/map_store.h"
#include "thermomap/mapping/mesher.h"
#include "thermomap/mapping/writers.h"

using namespace thermomap;
namespace fs = std::filesystem;

static void BM_ColormapCountsImage(benchmark::State& state) {
  std::vector<std::uint16_t> counts(640 * 512);
  std::mt19937 rng(1);
  for (auto& c : counts) c = std::uint16_t(7000 + rng() % 800);
  Radiometry r;
  const ColorScale s = ColorScale::fixed(Colormap::Iron, 285, 300);
  std::vector<Rgb8> out(counts.size());
  for (auto _ : state) {
    s.mapCounts(counts.data(), counts.size(), r, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t(counts.size()));
}
BENCHMARK(BM_ColormapCountsImage)->Unit(benchmark::kMillisecond);

namespace {

struct Prepared {
  std::string dir;
  std::size_t keyframes = 0;
  simmap::TemperatureErrors errors;
  simmap::TemperatureErrors errors_2views;  // with MapParams::min_views = 2
  std::size_t with_temp = 0, with_temp_2views = 0;
  std::size_t points = 0;
  double sim_s = 0;
};

// Simulates once per duration and writes RESULT_DIR/map.tmdb.
const Prepared& prepared(double duration_s) {
  static std::map<double, Prepared> cache;
  auto it = cache.find(duration_s);
  if (it != cache.end()) return it->second;
  Prepared p;
  const auto t0 = std::chrono::steady_clock::now();
  sim::SimOptions o;
  o.scene = "campus-loop";
  o.seed = 3;
  simmap::SimMap m = simmap::simulateKeyframes(o, duration_s, 0.5);
  p.sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  p.dir = (fs::temp_directory_path() / ("tm_bench_mapping_" + std::to_string(int(duration_s)))).string();
  std::vector<TimedPose> traj;
  for (const auto& kf : m.keyframes) traj.push_back({kf.stamp_ns, kf.T_world_cam});
  writeMapStore(p.dir, "simulated campus-loop", m.setup.calibration(), m.keyframes, traj, {{"mapping.voxel_m", "0.05"}});
  p.keyframes = m.keyframes.size();
  MapBuilder b(m.setup.calibration());
  for (auto& kf : m.keyframes) b.addKeyframe(std::move(kf));
  const ThermoCloud cloud = b.build();
  p.points = cloud.size();
  p.errors = simmap::temperatureErrors(m, b, cloud);
  p.with_temp = p.errors.with_temperature;
  MapParams strict = b.params();
  strict.min_views = 2;
  b.setParams(strict);
  const ThermoCloud cloud2 = b.build();
  p.errors_2views = simmap::temperatureErrors(m, b, cloud2);
  p.with_temp_2views = p.errors_2views.with_temperature;
  return cache[duration_s] = p;
}

enum class Export { Cloud, Mesh, CloudAndMesh };

// The export, as the CLI does it, in a child: returns wall seconds and peak RSS (MiB). Cloud and mesh share
// the builder's fused map (computed once).
std::pair<double, double> exportInChild(const std::string& dir, Export what) {
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    try {
      const MapStore store = MapStore::open(MapStore::pathIn(dir));
      const MapBuilder b = mapBuilderFromStore(store);
      const ColorScale s;
      if (what != Export::Mesh) writeCloud(dir + "/cloud.ply", b.build(), s);
      if (what != Export::Cloud) writeMesh(dir + "/mesh.glb", buildMesh(b), s);
    } catch (...) {
      _exit(1);
    }
    _exit(0);
  }
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return {-1, -1};
  return {wall, double(ru.ru_maxrss) / 1024.0};
}

void exportBench(benchmark::State& state, Export what) {
  const double duration = double(state.range(0));
  const Prepared& p = prepared(duration);
  double rss = 0;
  for (auto _ : state) {
    const auto [wall, peak] = exportInChild(p.dir, what);
    if (wall < 0) {
      state.SkipWithError("export failed");
      return;
    }
    state.SetIterationTime(wall);
    rss = std::max(rss, peak);
  }
  state.counters["keyframes"] = double(p.keyframes);
  state.counters["points"] = double(p.points);
  state.counters["peak_rss_mib"] = rss;
  state.counters["temp_median_abs_k"] = p.errors.median_abs_k;
  state.counters["temp_above_2k_pct"] = 100.0 * p.errors.fraction_above_2k;
  state.counters["with_temp"] = double(p.with_temp);
  state.counters["temp_median_abs_k_2views"] = p.errors_2views.median_abs_k;
  state.counters["temp_above_2k_pct_2views"] = 100.0 * p.errors_2views.fraction_above_2k;
  state.counters["with_temp_2views"] = double(p.with_temp_2views);
  state.counters["sim_s"] = p.sim_s;
}

}  // namespace

static void BM_ExportCampusLoopCloud(benchmark::State& state) { exportBench(state, Export::Cloud); }
BENCHMARK(BM_ExportCampusLoopCloud)->Arg(15)->Arg(30)->Arg(60)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

static void BM_ExportCampusLoopMesh(benchmark::State& state) { exportBench(state, Export::Mesh); }
BENCHMARK(BM_ExportCampusLoopMesh)->Arg(15)->Arg(60)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

static void BM_ExportCampusLoopCloudAndMesh(benchmark::State& state) { exportBench(state, Export::CloudAndMesh); }
BENCHMARK(BM_ExportCampusLoopCloudAndMesh)->Arg(15)->Arg(60)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

BENCHMARK_MAIN();
