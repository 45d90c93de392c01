#pragma once
// Shared by the GUI tests that open a map written by the real CLI: a short fast corridor session simulated, then
// `thermomap-cli run` on it into a result folder (map.tmdb). Empty on success, else what failed.
#include <QProcess>
#include <QString>

#include "thermomap/sim/session_sim.h"

namespace thermomap::gui::testing {

inline QString simulateCorridorAndRun(const QString& session, const QString& result, double duration_s = 3.0,
                                      unsigned seed = 3) {
  sim::SimOptions o;
  o.scene = "building-corridor";
  o.fast = true;
  o.duration_s = duration_s;
  o.seed = seed;
  if (sim::simulateSession(o, session.toStdString()).frames <= 50) return "the simulated session has too few frames";
  QProcess cli;
  cli.start(QStringLiteral(THERMOMAP_BINARY_DIR "/app/thermomap-cli"), {"run", session, "--out", result, "--no-loop", "--quiet"});
  if (!cli.waitForFinished(300000) || cli.exitCode() != 0)
    return "thermomap-cli run: " + QString::fromUtf8(cli.readAllStandardError());
  return {};
}

}  // namespace thermomap::gui::testing
