#pragma once
// Simulated calibration-board recordings for the wizard's GUI tests (the simulator's library API, 320x256
// fast rendering): the built-in scene with some of its keys replaced, simulated as a session or a ROS bag.
#include <QCheckBox>
#include <QDir>
#include <QFile>
#include <QList>
#include <QPair>
#include <QString>

#include "../calib/synthetic.h"
#include "calib_wizard_test_util.h"
#include "thermomap/calib/board.h"
#include "thermomap/sim/session_sim.h"

namespace thermomap::gui::test {

// The board of the calibration-board scene (the calibration tests' synthetic board: 9x7, 8 cm squares, 1 x 0.8 m).
inline BoardSpec simBoard() { return thermomap::test::testBoard(); }

// The built-in scene with some keys of its board replaced, written to dir/name.yaml.
inline QString sceneWith(const QString& dir, const QString& name, const QList<QPair<QString, QString>>& replace) {
  QFile in(QStringLiteral(THERMOMAP_SOURCE_DIR "/resources/scenes/calibration-board.yaml"));
  if (!in.open(QIODevice::ReadOnly)) qFatal("missing the calibration-board scene");
  QString text = QString::fromUtf8(in.readAll());
  for (const auto& [from, to] : replace) {
    if (!text.contains(from)) qFatal("scene has no '%s'", qPrintable(from));
    text.replace(from, to);
  }
  const QString path = dir + "/" + name + ".yaml";
  QFile out(path);
  if (!out.open(QIODevice::WriteOnly)) qFatal("cannot write %s", qPrintable(path));
  out.write(text.toUtf8());
  return path;
}

// Simulates `scene` (a built-in name or a YAML path) for `duration` s into dir/name (format "session"), or
// into dir/name.bag (format "bag"); returns the path.
inline QString simulate(const QString& dir, const QString& name, const QString& scene, double duration,
                        const std::string& format = "session") {
  sim::SimOptions o;
  o.scene = scene.toStdString();
  o.duration_s = duration;
  o.seed = 2;
  o.fast = true;
  o.format = format;
  const QString out = dir + "/" + name + (format == "bag" ? ".bag" : "");
  sim::simulateSession(o, out.toStdString());
  return out;
}

inline QByteArray readAll(const QString& p) {
  QFile f(p);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

inline QStringList leftovers(const QString& dir) { return QDir(dir).entryList({"*.partial", "*-report.*", "*.before-*"}, QDir::Files); }

// Source page: a session, the board, extrinsics only with the session's intrinsics; on to the extrinsics.
inline void startExtrinsicsOnly(CalibWizard& wiz, const QString& session, const BoardSpec& board, WorkSpy& work) {
  wiz.setSource(CalibSourceKind::Session, session);
  setBoardWidgets(wiz, board);
  wiz.findChild<QCheckBox*>("ExtrinsicsOnly")->setChecked(true);
  QVERIFY(nextEnabled(wiz));
  clickNext(wiz);
  QCOMPARE(wiz.currentId(), int(CalibWizard::kExtrinsicsPage));
  QVERIFY(work.waitFor(CalibWizard::kExtrinsicsPage, 900000));
}

}  // namespace thermomap::gui::test
