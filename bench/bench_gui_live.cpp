// bench_gui_live: the live path through the main window, against `thermomap-cli serve` in its own process
// (Aravis's fake GigE camera on 127.0.0.1 + the session's VLP-16 packets over UDP on loopback, looped):
// connect (the Connect sensors dialog's code path), then for a fixed time: view only / view + record /
// view + record + Run live. Counters per mode:
//   display_latency_ms_p50/p95/max  a frame's arrival (complete buffer popped by the acquisition thread) to its
//                                   hand-over to the thermal view on the GUI thread (the frames the GUI showed)
//   source_latency_ms_p50           arrival -> handed out by LiveSensorSource (the wait for the LiDAR sweep)
//   cpu_percent                     this process's CPU (acquisition, decoding, display, recorder, tracker)
//                                   over the wall time, in % of one core
//   writer_cpu_percent              the recorder's writer thread (PNG + pcap), % of one core
//   frames, frames_incomplete, frames_dropped, rec_frames, rec_drops, gui_frames_shown, tracked
//
//   bench_gui_live [--session DIR] [--seconds S] [--benchmark_format=json]
//   session: --session, else a simulated campus-loop at 640x512 (12 s, served in a loop). Default 15 s a mode.
// Without a display it re-runs itself under xvfb-run (software OpenGL, like the GUI tests).
#include <QApplication>
#include <QEventLoop>
#include <QSettings>
#include <QTemporaryDir>
#include <QTimer>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include <benchmark/benchmark.h>

#include "gui_bench_xvfb.h"

#include "thermomap/engine/live_source.h"
#include "thermomap/gui/app_setup.h"
#include "thermomap/gui/engine_bridge.h"
#include "thermomap/gui/live_controller.h"
#include "thermomap/gui/live_ui.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/run_controller.h"
#include "thermomap/sim/session_sim.h"

using namespace thermomap::gui;

namespace {
std::string g_session;
double g_seconds = 15;
constexpr int kDataPort = 42368, kPositionPort = 42308;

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

double processCpuS() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + double(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

// `thermomap-cli serve SESSION --loop` in a child process (its CPU is not this process's).
pid_t startServer() {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string dp = std::to_string(kDataPort), pp = std::to_string(kPositionPort);
    execl(THERMOMAP_CLI, THERMOMAP_CLI, "serve", g_session.c_str(), "--loop", "--lidar-port", dp.c_str(),
          "--lidar-position-port", pp.c_str(), static_cast<char*>(nullptr));
    std::perror("bench_gui_live: thermomap-cli serve");
    _exit(127);
  }
  return pid;
}

// Arg 0: 0 view only, 1 view + record, 2 view + record + Run live.
void BM_GuiLive(benchmark::State& state) {
  const int mode = int(state.range(0));
  for (auto _ : state) {
    const pid_t server = startServer();
    usleep(1500 * 1000);  // the camera is on the network
    {
      MainWindow w;
      w.resize(1500, 900);
      w.show();
      waitFor([&] { return w.isVisible(); }, 10000);
      LiveSensorsUi* ui = w.liveSensors();
      LiveController* live = ui->controller();
      bool connected = false;
      QString error;
      QObject::connect(live, &LiveController::connected, [&] { connected = true; });
      QObject::connect(live, &LiveController::connectFailed, [&](const QString& m) { error = m; });
      LiveConnection c;
      c.camera = "127.0.0.1";
      c.lidar = "udp:127.0.0.1:" + std::to_string(kDataPort);
      c.lidar_position_port = kPositionPort;
      c.calibration = g_session + "/calibration.yaml";
      ui->connectWith(c);
      if (!waitFor([&] { return connected || !error.isEmpty(); }, 20000) || !connected) {
        state.SkipWithError(("cannot connect: " + error.toStdString()).c_str());
      } else {
        std::uint64_t shown = 0;
        QObject::connect(live->bridge(), &EngineBridge::frameSnapshot, [&] { ++shown; });
        QObject::connect(w.runController()->bridge(), &EngineBridge::frameSnapshot, [&] { ++shown; });
        waitFor([] { return false; }, 2000);  // first frames, window painted
        QTemporaryDir out;
        if (mode >= 1) {
          const QString dir = out.filePath("rec");
          ui->setRecordFolderChooser([dir] { return dir; });
          ui->recordAction()->trigger();
        }
        if (mode >= 2) ui->runLive();
        const std::size_t lat0 = live->displayLatenciesMs().size();
        const std::uint64_t shown0 = shown;
        const LiveStatus st0 = live->status();
        const double cpu0 = processCpuS();
        QElapsedTimer wall;
        wall.start();
        waitFor([] { return false; }, int(g_seconds * 1000));
        const double wall_s = double(wall.nsecsElapsed()) * 1e-9;
        const double cpu_s = processCpuS() - cpu0;
        const LiveStatus st = live->status();
        std::vector<double> lat = live->displayLatenciesMs();
        lat.erase(lat.begin(), lat.begin() + std::ptrdiff_t(std::min(lat0, lat.size())));
        state.SetIterationTime(wall_s);
        state.counters["display_latency_ms_p50"] = quantile(lat, 0.5);
        state.counters["display_latency_ms_p95"] = quantile(lat, 0.95);
        state.counters["display_latency_ms_max"] = lat.empty() ? 0 : *std::max_element(lat.begin(), lat.end());
        state.counters["cpu_percent"] = 100.0 * cpu_s / wall_s;
        state.counters["writer_cpu_percent"] = 100.0 * st.rec_writer_cpu_s / wall_s;
        state.counters["frames"] = double(st.frames - st0.frames);
        state.counters["frames_incomplete"] = double(st.incomplete - st0.incomplete);
        state.counters["frames_dropped"] = double(st.dropped - st0.dropped);
        state.counters["rec_frames"] = double(st.rec_frames);
        state.counters["rec_drops"] = double(st.rec_drops);
        state.counters["gui_frames_shown"] = double(shown - shown0);
        std::size_t tracked = 0;
        if (mode >= 2) {
          RunController* run = w.runController();
          bool done = false;
          QObject::connect(run, &RunController::runFinished, [&] { done = true; });
          w.actions().cancelRun->trigger();
          waitFor([&] { return done; }, 60000);
          if (run->lastOutcome()) tracked = run->lastOutcome()->stats.frames;
        }
        state.counters["tracked"] = double(tracked);
        double load[3] = {0, 0, 0};
        if (getloadavg(load, 3) < 1) load[0] = -1;
        state.counters["load_average_1min"] = load[0];
        std::fprintf(stderr,
                     "bench_gui_live mode %d (%s): %.1f s; display latency p50 %.1f ms p95 %.1f ms max %.1f ms over %zu "
                     "frames shown; CPU %.1f %% of a core (writer %.1f %%); frames %llu incomplete %llu dropped %llu; "
                     "recorded %llu (drops %llu); tracked %zu; load %.2f\n",
                     mode, mode == 0 ? "view" : mode == 1 ? "view + record" : "view + record + run live", wall_s,
                     quantile(lat, 0.5), quantile(lat, 0.95), lat.empty() ? 0.0 : *std::max_element(lat.begin(), lat.end()),
                     lat.size(), 100.0 * cpu_s / wall_s, 100.0 * st.rec_writer_cpu_s / wall_s,
                     (unsigned long long)(st.frames - st0.frames), (unsigned long long)(st.incomplete - st0.incomplete),
                     (unsigned long long)(st.dropped - st0.dropped), (unsigned long long)st.rec_frames,
                     (unsigned long long)st.rec_drops, tracked, load[0]);
        if (mode >= 1) ui->recordAction()->trigger();  // stop
        waitFor([&] { return !live->isRecording(); }, 5000);
        live->disconnectDevices();
      }
    }
    kill(server, SIGTERM);
    waitpid(server, nullptr, 0);
  }
}
BENCHMARK(BM_GuiLive)->Arg(0)->Arg(1)->Arg(2)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

}  // namespace

int main(int argc, char** argv) {
  thermomap::bench::reexecUnderXvfb(argc, argv, "bench_gui_live");
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--session") == 0 && i + 1 < argc)
      g_session = argv[++i];
    else if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc)
      g_seconds = std::atof(argv[++i]);
    else
      rest.push_back(argv[i]);
  }
  QTemporaryDir sim_dir;
  if (g_session.empty()) {
    thermomap::sim::SimOptions o;
    o.scene = "campus-loop";
    o.duration_s = 12.0;  // 640x512
    g_session = thermomap::sim::simulateSession(o, sim_dir.filePath("campus12").toStdString()).output;
  }
  prepareApplication();
  int qargc = 1;
  QApplication app(qargc, argv);
  QTemporaryDir settings;
  QSettings::setDefaultFormat(QSettings::IniFormat);
  QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, settings.path());
  configureApplication(app, "ThermoMapBench");
  int bargc = int(rest.size());
  benchmark::Initialize(&bargc, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
