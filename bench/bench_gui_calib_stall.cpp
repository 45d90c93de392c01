// bench_gui_calib_stall: the longest GUI event-loop stall while the calibration wizard detects the board in
// the shared real chessboard images, solves the intrinsics, shows a view's residuals and its undistorted
// preview, and saves the YAML and the report (issue 15: target under 50 ms). A 2 ms heartbeat QTimer on the
// GUI thread records the gap between its ticks, as bench_gui_stall does. Counters: max_gap_ms, p99_gap_ms,
// p50_gap_ms, stalls_over_50ms, views, rms_px, and max_gap_cpu_ms: the most CPU time the GUI thread itself
// used inside one gap (CLOCK_THREAD_CPUTIME_ID), i.e. the wizard's own longest piece of GUI-thread work; on a
// loaded machine the rest of a gap is the thread waiting for a core.
//
//   bench_gui_calib_stall [--benchmark_format=json]      (re-runs itself under xvfb-run without a display)
//   THERMOMAP_BENCH_VERBOSE=1: on stderr every gap over 20 ms with the GUI thread's own CPU time in it (the
//   rest is the thread waiting for a core), every event over 20 ms (receiver, type), and the bench's steps.
#include <QApplication>
#include <QCheckBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QLineEdit>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QTemporaryDir>
#include <QTimer>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <unistd.h>
#include <vector>

#include <benchmark/benchmark.h>

#include "gui_bench_main.h"
#include "gui_bench_profiling.h"

#include "thermomap/gui/app_setup.h"
#include "thermomap/gui/calib_wizard.h"

using namespace thermomap::gui;

namespace {
using thermomap::bench::guiBenchSeconds;
using thermomap::bench::threadCpuMs;

// A step the bench runs on the GUI thread itself (a click's handler), timed under THERMOMAP_BENCH_VERBOSE.
template <class F>
void step(const char* what, F&& f) {
  QElapsedTimer t;
  t.start();
  const double cpu0 = threadCpuMs();
  f();
  if (thermomap::bench::guiBenchVerbose())
    std::fprintf(stderr, "step %-20s %.1f ms (on CPU %.1f ms) at %.3f s\n", what, double(t.nsecsElapsed()) * 1e-6,
                 threadCpuMs() - cpu0, guiBenchSeconds());
}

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

void BM_CalibWizardStall(benchmark::State& state) {
  for (auto _ : state) {
    QTemporaryDir out;
    CalibWizard wiz;
    wiz.show();
    waitFor([&] { return wiz.isVisible(); }, 10000);
    wiz.setSource(CalibSourceKind::Folder, QStringLiteral(THERMOMAP_SHARED_DATA "/calibration/thermal_chessboard_6x5_100mm"));
    wiz.findChild<QSpinBox*>("BoardCols")->setValue(6);
    wiz.findChild<QSpinBox*>("BoardRows")->setValue(5);
    wiz.findChild<QDoubleSpinBox*>("BoardSquareMm")->setValue(100);
    wiz.findChild<QDoubleSpinBox*>("PlateWidth")->setValue(0);
    wiz.findChild<QDoubleSpinBox*>("PlateHeight")->setValue(0);
    int done_page = -1;
    QObject::connect(&wiz, &CalibWizard::workFinished, [&](int page, bool, const QString&) { done_page = page; });
    std::vector<double> gaps;
    QElapsedTimer clock;
    clock.start();
    qint64 last = 0;
    double last_cpu = 0, max_gap_cpu = 0;
    QTimer beat;
    beat.setTimerType(Qt::PreciseTimer);
    QObject::connect(&beat, &QTimer::timeout, [&] {
      const qint64 now = clock.nsecsElapsed();
      if (last) gaps.push_back(double(now - last) * 1e-6);
      const double cpu = threadCpuMs();
      if (last) max_gap_cpu = std::max(max_gap_cpu, cpu - last_cpu);
      if (thermomap::bench::guiBenchVerbose() && last && now - last > 20000000)  // the GUI thread's own CPU time in the gap: the rest is waiting
        std::fprintf(stderr, "gap %.1f ms (GUI thread on CPU %.1f ms) ending at %.3f s\n", double(now - last) * 1e-6,
                     cpu - last_cpu, guiBenchSeconds());
      last_cpu = cpu;
      last = now;
    });
    beat.start(2);
    QElapsedTimer wall;
    wall.start();
    step("next: capture", [&] { wiz.next(); });
    const bool captured = waitFor([&] { return done_page == CalibWizard::kCapturePage; }, 600000);
    done_page = -1;
    step("next: calibrate", [&] { wiz.next(); });
    const bool solved = captured && waitFor([&] { return done_page == CalibWizard::kIntrinsicsPage; }, 600000);
    step("undistort preview", [&] { wiz.findChild<QCheckBox*>("UndistortPreview")->setChecked(true); });
    waitFor([] { return false; }, 1000);
    done_page = -1;
    step("next: save page", [&] { wiz.next(); });
    step("set path", [&] { wiz.findChild<QLineEdit*>("SaveYamlPath")->setText(out.path() + "/bench.yaml"); });
    step("save click", [&] { wiz.findChild<QPushButton*>("SaveCalibration")->click(); });
    const bool saved = solved && waitFor([&] { return done_page == CalibWizard::kSavePage; }, 120000);
    beat.stop();
    state.SetIterationTime(double(wall.nsecsElapsed()) * 1e-9);
    if (!saved) {
      state.SkipWithError("the wizard did not get through capture, solve and save");
      return;
    }
    std::sort(gaps.begin(), gaps.end());
    const auto q = [&](double f) { return gaps.empty() ? 0.0 : gaps[std::size_t(f * double(gaps.size() - 1))]; };
    state.counters["max_gap_ms"] = gaps.empty() ? 0 : gaps.back();
    state.counters["max_gap_cpu_ms"] = max_gap_cpu;
    state.counters["p99_gap_ms"] = q(0.99);
    state.counters["p50_gap_ms"] = q(0.5);
    state.counters["stalls_over_50ms"] = double(std::count_if(gaps.begin(), gaps.end(), [](double g) { return g > 50; }));
    state.counters["views"] = double(wiz.state().views.size());
    state.counters["rms_px"] = wiz.state().intrinsics ? wiz.state().intrinsics->rms_px : 0;
  }
}
BENCHMARK(BM_CalibWizardStall)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

}  // namespace

int main(int argc, char** argv) {
  return thermomap::bench::runGuiBenchmarks<thermomap::bench::ProfilingApp>(argc, argv, "bench_gui_calib_stall");
}
