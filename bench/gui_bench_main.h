#pragma once
// main() of a GUI benchmark program: under Xvfb when there is no display (gui_bench_xvfb.h), VTK's surface
// format before the QApplication, settings in a private folder, then Google Benchmark.
#include <QApplication>
#include <QSettings>
#include <QTemporaryDir>

#include <benchmark/benchmark.h>

#include "gui_bench_xvfb.h"
#include "thermomap/gui/app_setup.h"

namespace thermomap::bench {

// App: QApplication, or a subclass (gui_bench_profiling.h's ProfilingApp, which times every event).
template <class App = QApplication>
int runGuiBenchmarks(int argc, char** argv, const char* program) {
  reexecUnderXvfb(argc, argv, program);
  thermomap::gui::prepareApplication();
  int qargc = 1;
  App app(qargc, argv);
  QTemporaryDir settings;
  QSettings::setDefaultFormat(QSettings::IniFormat);
  QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, settings.path());
  thermomap::gui::configureApplication(app, "ThermoMapBench");
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace thermomap::bench
