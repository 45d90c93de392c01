#pragma once
// Shared by the GUI tests: run the open session through the engine at full speed and wait for the end.
#include <QComboBox>
#include <QSignalSpy>
#include <QtTest>

#include "thermomap/gui/main_window.h"
#include "thermomap/gui/player_bar.h"
#include "thermomap/gui/run_controller.h"

namespace thermomap::gui::testing {

// The run's outcome, or null when it has not finished within timeout_ms.
inline RunOutcomePtr runToEnd(MainWindow& w, int timeout_ms) {
  w.playerBar()->speedBox()->setCurrentIndex(PlayerBar::speedCount() - 1);
  QSignalSpy done(w.runController(), &RunController::runFinished);
  w.actions().runPipeline->trigger();
  if (!QTest::qWaitFor([&] { return done.count() == 1; }, timeout_ms)) return nullptr;
  return w.runController()->lastOutcome();
}

}  // namespace thermomap::gui::testing
