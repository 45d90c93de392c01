// The stress scenes of issue 19 at full resolution (640x512, 4 samples per pixel), each simulated once for a short
// duration (THERMOMAP_STRESS_BENCH_S, default 10 s) into the build folder (bench-cache/, kept: a rerun skips the
// simulation) and run through the synchronous Pipeline with its defaults (no loop closure), as
// `thermomap-cli run SESSION --no-loop` does. Counters: ATE (% of path and m, SE(3)-aligned as `eval`), frames per
// second and realtime factor of the whole run (wall time, one pipeline thread), LiDAR-carried frames.
// BM_StressScene/0 tunnel-long, /1 tunnel-blackout, /2 building-stairs. Not a test: it asserts nothing.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "thermomap/engine/pipeline.h"
#include "thermomap/engine/run_source.h"
#include "thermomap/engine/sensor_source.h"
#include "thermomap/engine/trajectory_eval.h"
#include "thermomap/sim/session_sim.h"

using namespace thermomap;
namespace fs = std::filesystem;

namespace {

const char* const kScenes[] = {"tunnel-long", "tunnel-blackout", "building-stairs"};

double benchDuration() {
  const char* s = std::getenv("THERMOMAP_STRESS_BENCH_S");
  const double d = s ? std::atof(s) : 10.0;
  return d > 0 ? d : 10.0;
}

// The cached session of `scene` (simulated when its folder has no complete marker).
fs::path session(const std::string& scene, double duration_s) {
  const fs::path dir = fs::path(THERMOMAP_BINARY_DIR) / "bench-cache" /
                       ("stress-" + scene + "-" + std::to_string(int(duration_s * 1000)) + "ms");
  const fs::path done = dir / ".complete";
  if (fs::exists(done)) return dir;
  fs::remove_all(dir);
  sim::SimOptions o;
  o.scene = scene;
  o.duration_s = duration_s;
  o.seed = 1;
  sim::simulateSession(o, dir.string());
  std::FILE* f = std::fopen(done.string().c_str(), "w");
  if (f) std::fclose(f);
  return dir;
}

}  // namespace

static void BM_StressScene(benchmark::State& state) {
  const std::string scene = kScenes[state.range(0)];
  const double duration_s = benchDuration();
  const fs::path dir = session(scene, duration_s);
  PipelineSummary summary;
  EvalResult eval;
  double wall_s = 0;
  for (auto _ : state) {
    auto src = SensorSource::open(dir.string());
    PipelineParams params;
    params.loop_closure = false;
    const auto t0 = std::chrono::steady_clock::now();
    Pipeline p(src->calibration(), params);
    runToEnd(*src, p);
    wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    summary = p.summary();
    const PoseTrajectory gt = tumTrajectory(src->groundTruth()), est = stampedTrajectory(summary.trajectory);
    EvalOptions eo;
    eo.alignment = TrajectoryAlignment::SE3;
    eo.max_dt_s = 0.005;
    eval = evaluateTrajectory(gt, est, eo);
  }
  state.SetLabel(scene);
  state.counters["ate_percent"] = eval.ape_percent();
  state.counters["ate_m"] = eval.ape.rmse;
  state.counters["path_m"] = eval.path_length_m;
  state.counters["fps"] = wall_s > 0 ? double(summary.frames) / wall_s : 0.0;
  state.counters["realtime"] = wall_s > 0 ? summary.duration_s / wall_s : 0.0;
  state.counters["lidar_only"] = double(summary.lidar_only_frames);
  state.counters["held"] = double(summary.held_frames);
}
BENCHMARK(BM_StressScene)->DenseRange(0, 2)->Iterations(1)->Unit(benchmark::kSecond);

BENCHMARK_MAIN();
