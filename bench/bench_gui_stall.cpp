// bench_gui_stall: the longest GUI event-loop stall while the main window runs a session at full speed
// through the real EngineBridge (issue 8: target under 50 ms). A 2 ms heartbeat QTimer on the GUI thread
// records the gap between its ticks from Run until the outcome is shown (plus 0.5 s for the final map);
// reported as Google Benchmark counters: max_gap_ms, p99_gap_ms, p50_gap_ms, stalls_over_50ms, and what
// the bridge delivered/dropped.
//
//   bench_gui_stall [--session DIR] [--benchmark_format=json]
//   session: --session, else $THERMOMAP_BENCH_GUI_SESSION, else a simulated building-corridor (fast, 10 s).
// Without a display it re-runs itself under xvfb-run (software OpenGL, like the GUI tests).
#include <QApplication>
#include <QComboBox>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QSettings>
#include <QTemporaryDir>
#include <QTimer>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <unistd.h>
#include <vector>

#include <benchmark/benchmark.h>

#include "gui_bench_profiling.h"
#include "gui_bench_xvfb.h"

#include "thermomap/gui/actions.h"
#include "thermomap/gui/app_setup.h"
#include "thermomap/gui/display_cloud.h"
#include "thermomap/gui/engine_bridge.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/gui/player_bar.h"
#include "thermomap/gui/run_controller.h"
#include "thermomap/gui/session_document.h"
#include "thermomap/sim/session_sim.h"

using namespace thermomap::gui;

namespace {
std::string g_session;
// Runs the event loop until pred() or the timeout; false on timeout.
bool waitFor(const std::function<bool()>& pred, int timeout_ms) {
  QElapsedTimer t;
  t.start();
  while (!pred()) {
    if (t.elapsed() > timeout_ms) return false;
    QEventLoop loop;
    QTimer::singleShot(5, &loop, &QEventLoop::quit);
    loop.exec();
  }
  return true;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const auto k = std::size_t(q * double(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
  return v[k];
}

void BM_GuiStallFullSpeedRun(benchmark::State& state) {
  for (auto _ : state) {
    MainWindow w;
    w.resize(1500, 900);
    w.show();
    if (!waitFor([&] { return w.isVisible(); }, 10000)) state.SkipWithError("window not shown");
    bool opened = false;
    QString error;
    QObject::connect(w.document(), &SessionDocument::opened, [&] { opened = true; });
    QObject::connect(w.document(), &SessionDocument::failed, [&](const QString&, const QString& m) { error = m; });
    w.openPath(QString::fromStdString(g_session));
    if (!waitFor([&] { return opened || !error.isEmpty(); }, 120000) || !opened) {
      state.SkipWithError(("cannot open " + g_session + ": " + error.toStdString()).c_str());
      break;
    }
    waitFor([] { return false; }, 500);  // shader warm-up and first paint are start-up, not the run
    w.playerBar()->speedBox()->setCurrentIndex(PlayerBar::speedCount() - 1);  // max

    std::vector<double> gaps;
    gaps.reserve(1 << 16);
    QElapsedTimer clock;
    qint64 last = -1;
    QTimer beat;
    beat.setTimerType(Qt::PreciseTimer);
    beat.setInterval(2);
    QObject::connect(&beat, &QTimer::timeout, [&] {
      const qint64 now = clock.nsecsElapsed();
      if (last >= 0) gaps.push_back(double(now - last) * 1e-6);
      if (last >= 0 && std::getenv("THERMOMAP_BENCH_VERBOSE") && gaps.back() > 30)
        std::fprintf(stderr, "gap %.1f ms at %.3f s\n", gaps.back(), thermomap::bench::guiBenchSeconds());
      last = now;
    });
    bool done = false;
    QObject::connect(w.runController(), &RunController::runFinished, [&] { done = true; });
    clock.start();
    beat.start();
    w.actions().runPipeline->trigger();
    if (!w.runController()->isRunning()) {
      state.SkipWithError("the run did not start");
      break;
    }
    waitFor([&] { return done; }, 30 * 60 * 1000);
    waitFor([] { return false; }, 500);
    beat.stop();
    const double wall_s = double(clock.nsecsElapsed()) * 1e-9;
    state.SetIterationTime(wall_s);

    const RunOutcomePtr out = w.runController()->lastOutcome();
    const EngineBridge* b = w.runController()->bridge();
    const double max_gap = gaps.empty() ? 0 : *std::max_element(gaps.begin(), gaps.end());
    const auto over = std::count_if(gaps.begin(), gaps.end(), [](double g) { return g > 50; });
    state.counters["max_gap_ms"] = max_gap;
    state.counters["p99_gap_ms"] = quantile(gaps, 0.99);
    state.counters["p50_gap_ms"] = quantile(gaps, 0.5);
    state.counters["stalls_over_50ms"] = double(over);
    state.counters["heartbeats"] = double(gaps.size());
    state.counters["frames_tracked"] = out ? double(out->stats.frames) : 0;
    state.counters["loops"] = out ? double(out->stats.loops) : 0;
    state.counters["loop_edges_shown"] = double(w.mapView()->loopEdgeCount());
    state.counters["map_points"] = out && out->cloud ? double(out->cloud->size()) : 0;
    state.counters["map_points_shown"] = double(w.mapView()->displayedPointCount());
    state.counters["map_renders"] = double(w.mapView()->renderCount());
    state.counters["map_render_max_ms"] = w.mapView()->maxRenderMs();
    state.counters["gui_frames_delivered"] = double(b->deliveredFrames());
    state.counters["gui_frames_dropped"] = double(b->droppedFrames());
    // The machine's load matters (software OpenGL competes with everything else for the cores).
    double load[3] = {0, 0, 0};
    if (getloadavg(load, 3) < 1) load[0] = -1;
    state.counters["load_average_1min"] = load[0];
    std::fprintf(stderr,
                 "bench_gui_stall: %s: %zu frames in %.1f s; event-loop gaps max %.1f ms, p99 %.1f ms, p50 %.1f ms, "
                 "%ld over 50 ms (of %zu heartbeats); GUI frames delivered %llu, dropped %llu; map renders %llu "
                 "(max %.1f ms, %zu points drawn); load average %.2f\n",
                 g_session.c_str(), out ? out->stats.frames : 0, wall_s, max_gap, quantile(gaps, 0.99),
                 quantile(gaps, 0.5), long(over), gaps.size(), (unsigned long long)b->deliveredFrames(),
                 (unsigned long long)b->droppedFrames(), (unsigned long long)w.mapView()->renderCount(),
                 w.mapView()->maxRenderMs(), w.mapView()->displayedPointCount(), load[0]);
    if (!out || out->failed) state.SkipWithError(out ? out->message.c_str() : "no outcome");
  }
}
BENCHMARK(BM_GuiStallFullSpeedRun)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

// The cost of one map render (software OpenGL under Xvfb) against the points in the cloud: the still
// frame draws at most kStillPointBudget points, the moving camera (and a streaming run) the LOD subsample.
void BM_MapViewRender(benchmark::State& state) {
  const std::size_t n = std::size_t(state.range(0));
  const bool moving = state.range(1) != 0;
  MapView v;
  v.resize(700, 700);
  v.show();
  waitFor([&] { return v.isVisible(); }, 10000);
  waitFor([] { return false; }, 300);
  auto cloud = std::make_shared<thermomap::ThermoCloud>();
  cloud->reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    cloud->push_back(Eigen::Vector3f(float(i % 1000) * 0.05f, float(i / 1000 % 1000) * 0.05f, float(i % 7) * 0.1f),
                     float(280.0 + double(i % 997) * 0.02), 2);
  v.setCloud(cloud);
  v.simulateInteraction(moving);
  v.renderImmediately();  // first upload of the arrays
  double total = 0;
  for (auto _ : state) {
    const double ms = v.renderImmediately();
    total += ms;
    state.SetIterationTime(ms * 1e-3);
  }
  state.counters["points"] = double(n);
  state.counters["points_drawn"] = double(moving ? v.lodPointCount() : v.displayedPointCount());
  state.counters["ms_per_render"] = total / double(state.iterations());
}
BENCHMARK(BM_MapViewRender)
    ->Args({10000, 0})
    ->Args({100000, 0})
    ->Args({1000000, 0})
    ->Args({1000000, 1})
    ->Iterations(20)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// One map render while a run streams: a new display cloud (the mapping thread's), a longer trajectory and
// more keyframe frusta before each render, as the live map view gets them. Arg 0: points drawn; arg 1: what
// is new before each render: 0 everything, 1 only the cloud, 2 only the trajectory and frusta.
void BM_MapViewStreamingRender(benchmark::State& state) {
  const std::size_t n = std::size_t(state.range(0));
  const int what = int(state.range(1));  // 0: everything new, 1: only the cloud, 2: only the lines
  const bool range_moves = true;
  MapView v;
  v.resize(740, 800);
  v.show();
  waitFor([&] { return v.isVisible(); }, 10000);
  waitFor([] { return false; }, 300);
  v.setStreaming(true);
  std::vector<Eigen::Vector3d> traj;
  std::vector<thermomap::SE3> kfs;
  double total = 0, worst = 0;
  int k = 0;
  for (auto _ : state) {
    auto dc = std::make_shared<DisplayCloud>();
    dc->xyz.reserve(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      dc->xyz.insert(dc->xyz.end(), {float(i % 200) * 0.1f + 0.01f * float(k), float(i / 200 % 200) * 0.1f, float(i % 7) * 0.1f});
      dc->scalars.push_back(float(5.0 + double(i % 997) * 0.02));
    }
    dc->source_points = n * 3;
    dc->range = range_moves ? std::pair<double, double>{5.0 + 0.1 * k, 25.0 + 0.05 * k} : std::pair<double, double>{5.0, 25.0};
    for (int j = 0; j < 10; ++j) traj.emplace_back(0.01 * double(traj.size()), 0.0, 1.5);
    kfs.emplace_back(thermomap::SO3(), thermomap::Vec3(0.05 * double(kfs.size()), 0, 1.5));
    if (k == 0 || what != 2) v.setDisplayCloud(dc, nullptr);
    if (k == 0 || what != 1) {
      v.setTrajectory(traj);
      v.setKeyframes(kfs);
    }
    const double ms = v.renderImmediately();
    if (std::getenv("THERMOMAP_BENCH_VERBOSE")) std::fprintf(stderr, "render %d: %.1f ms\n", k, ms);
    total += ms;
    worst = std::max(worst, ms);
    state.SetIterationTime(ms * 1e-3);
    ++k;
  }
  state.counters["ms_per_render"] = total / double(state.iterations());
  state.counters["max_ms"] = worst;
}
BENCHMARK(BM_MapViewStreamingRender)
    ->Args({17500, 0})
    ->Args({17500, 1})
    ->Args({17500, 2})
    ->Args({30000, 0})
    ->Iterations(30)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  thermomap::bench::reexecUnderXvfb(argc, argv, "bench_gui_stall");
  // Our own option first; the rest goes to Google Benchmark.
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--session") == 0 && i + 1 < argc) {
      g_session = argv[++i];
    } else if (std::strncmp(argv[i], "--session=", 10) == 0) {
      g_session = argv[i] + 10;
    } else {
      rest.push_back(argv[i]);
    }
  }
  if (g_session.empty())
    if (const char* e = std::getenv("THERMOMAP_BENCH_GUI_SESSION")) g_session = e;
  prepareApplication();
  int qargc = 1;
  thermomap::bench::ProfilingApp app(qargc, argv);
  QTemporaryDir settings;
  QSettings::setDefaultFormat(QSettings::IniFormat);
  QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, settings.path());
  configureApplication(app, "ThermoMapBench");
  QTemporaryDir sim_dir;
  if (g_session.empty()) {
    g_session = sim_dir.filePath("building-corridor").toStdString();
    thermomap::sim::SimOptions o;
    o.scene = "building-corridor";
    o.fast = true;
    o.duration_s = 10.0;
    o.seed = 1;
    std::fprintf(stderr, "bench_gui_stall: simulating %s (building-corridor, fast, 10 s)\n", g_session.c_str());
    thermomap::sim::simulateSession(o, g_session);
  }
  int bargc = int(rest.size());
  benchmark::Initialize(&bargc, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
