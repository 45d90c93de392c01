// The calibration wizard on simulated `calibration-board` sessions (the simulator's library API, 320x256
// fast rendering, a few poses): the stream capture with its gate, the LiDAR extrinsics from start to the
// calibration.yaml saved into the session (the engine's answer, the nominal kept, the previous file backed
// up, the report written), the verification's edge scores; and a degenerate recording (all boards parallel)
// giving a clear message with nothing saved.
#include <QCheckBox>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QLineEdit>
#include <QListWidget>
#include <QProcess>
#include <QPushButton>
#include <QRadioButton>
#include <QTableWidget>
#include <QTemporaryDir>

#include "calib_scatter3d.h"

#include "calib_wizard_sim_util.h"
#include "calib_wizard_test_util.h"
#include "gui_test_main.h"
#include "thermomap/calib/session_calibration.h"
#include "thermomap/io/session.h"

using namespace thermomap;
using namespace thermomap::gui;
using namespace thermomap::gui::test;

class TestCalibWizardSim : public QObject {
  Q_OBJECT
  QTemporaryDir dir_;
  QString good_, parallel_;

 private slots:
  void initTestCase() {
    QVERIFY(dir_.isValid());
    // THERMOMAP_WIZARD_BOARD_SESSION: a longer recording (copied) for the accuracy measurement of the report.
    const QString ext = qEnvironmentVariable("THERMOMAP_WIZARD_BOARD_SESSION");
    if (!ext.isEmpty()) {
      good_ = dir_.path() + "/good";
      QCOMPARE(QProcess::execute("cp", {"-a", ext, good_}), 0);
    } else {
      good_ = simulate(dir_.path(), "good", "calibration-board", 12.0);
    }
    parallel_ = simulate(dir_.path(), "parallel",
                         sceneWith(dir_.path(), "parallel", {{"max_tilt_deg: 60", "max_tilt_deg: 0\n    max_roll_deg: 0"}}), 7.0);
  }

  void boardSessionFromCaptureToSavedYaml() {
    const BoardSpec board = simBoard();
    const QByteArray before = readAll(good_ + "/calibration.yaml");
    CalibWizard wiz;
    wiz.show();
    QVERIFY(QTest::qWaitForWindowExposed(&wiz));
    WorkSpy work(wiz);
    // The stream capture: the SampleSelector keeps the still poses; a short recording cannot fill the bars,
    // so Calibrate stays disabled and says why.
    wiz.setSource(CalibSourceKind::Session, good_);
    setBoardWidgets(wiz, board);
    clickNext(wiz);
    QVERIFY(work.waitFor(CalibWizard::kCapturePage, 900000));
    QVERIFY2(work.ok(CalibWizard::kCapturePage), qPrintable(work.message(CalibWizard::kCapturePage)));
    QVERIFY(wiz.state().detected > 0);
    QVERIFY(!wiz.state().views.empty());
    RigCalibration rig = loadCalibrationYaml((good_ + "/calibration.yaml").toStdString());
    if (!nextEnabled(wiz)) {
      // A short recording: too few views; a longer one may still miss the image corners.
      QVERIFY2(label(wiz, "CalibrateReason").contains("Calibrate is disabled: "), qPrintable(label(wiz, "CalibrateReason")));
      std::printf("capture: %zu views kept; %s\n", wiz.state().views.size(), qPrintable(label(wiz, "CalibrateReason")));
      // Extrinsics with the intrinsics calibrated before (here the session's own).
      wiz.back();
      startExtrinsicsOnly(wiz, good_, board, work);
    } else {
      // A recording long enough for the intrinsics too: Calibrate, then the extrinsics with them.
      std::printf("capture: %zu views kept of %zu frames with the board\n", wiz.state().views.size(), wiz.state().detected);
      clickNext(wiz);
      QVERIFY(work.waitFor(CalibWizard::kIntrinsicsPage, 120000));
      QVERIFY2(work.ok(CalibWizard::kIntrinsicsPage), qPrintable(work.message(CalibWizard::kIntrinsicsPage)));
      const auto& c = wiz.state().intrinsics->camera;
      std::printf("intrinsics: RMS %.3f px, fx %.2f fy %.2f cx %.2f cy %.2f (session's: %.2f %.2f %.2f %.2f)\n",
                  wiz.state().intrinsics->rms_px, c.fx, c.fy, c.cx, c.cy, rig.camera.fx, rig.camera.fy, rig.camera.cx,
                  rig.camera.cy);
      rig.camera = c;
      clickNext(wiz);
      QCOMPARE(wiz.currentId(), int(CalibWizard::kExtrinsicsPage));
      QVERIFY(work.waitFor(CalibWizard::kExtrinsicsPage, 300000));
    }
    QVERIFY2(work.ok(CalibWizard::kExtrinsicsPage), qPrintable(label(wiz, "ExtrinsicsStatus")));
    const SessionExtrinsicsResult& r = *wiz.state().extrinsics;
    saveShot(wiz, "calib-wizard-extrinsics.png");
    // The engine's answer on the same input (what `thermomap-cli calibrate extrinsics` computes).
    const SessionExtrinsicsResult ref = calibrateSessionExtrinsics(good_.toStdString(), rig.camera, board);
    QVERIFY(rotationErrorDeg(r.report.T_cam_lidar, ref.report.T_cam_lidar) < 1e-6);
    QVERIFY(translationError(r.report.T_cam_lidar, ref.report.T_cam_lidar) < 1e-6);
    QVERIFY(r.has_truth);
    const double rot = rotationErrorDeg(r.report.T_cam_lidar, r.truth), trans = translationError(r.report.T_cam_lidar, r.truth);
    const double rot0 = rotationErrorDeg(r.initial, r.truth);
    std::printf("simulated board session: %zu poses, rot err %.3f deg, trans err %.1f mm (nominal start %.3f deg)\n",
                r.report.views_used, rot, 1000 * trans, rot0);
    QVERIFY2(rot < rot0, "the calibration is better than the nominal start");
    QVERIFY(label(wiz, "ExtrinsicsResult").contains("T_cam_lidar") && label(wiz, "ExtrinsicsResult").contains("1-sigma"));
    QVERIFY(label(wiz, "ExtrinsicsResult").contains("held-out"));
    QVERIFY(label(wiz, "TiltAdvice").contains("Condition"));
    QVERIFY(nextEnabled(wiz));
    // The board points of each pose in 3D (LiDAR frame) with the fitted plane: the selected pose's points.
    auto* cloud = wiz.findChild<BoardScatter3D*>("BoardPoints3D");
    QVERIFY(cloud && cloud->isVisible());
    QVERIFY(!r.observations.empty());
    QCOMPARE(cloud->pointCount(), r.observations[0].lidar_points.size());
    QVERIFY(cloud->pointCount() > 0);
    const QImage shot = cloud->grab().toImage();
    int plate_px = 0, point_px = 0;
    for (int y = 0; y < shot.height(); ++y)
      for (int x = 0; x < shot.width(); ++x) {
        const QColor c = shot.pixelColor(x, y);
        if (c.blue() > c.red() + 20 && c.blue() > 45 && c.red() < 120) ++plate_px;  // the translucent plate
        if (c.red() > 200 && c.green() > 120 && c.blue() > 120) ++point_px;        // points near the plane
      }
    QVERIFY2(plate_px > 200 && point_px > 20, qPrintable(QStringLiteral("plate %1 px, points %2 px").arg(plate_px).arg(point_px)));
    if (r.observations.size() > 1) {
      wiz.findChild<QTableWidget*>("ExtrinsicViews")->setCurrentCell(1, 0);
      QCOMPARE(cloud->pointCount(), r.observations[1].lidar_points.size());
    }

    clickNext(wiz);
    QCOMPARE(wiz.currentId(), int(CalibWizard::kVerifyPage));
    QVERIFY(work.waitFor(CalibWizard::kVerifyPage, 60000));
    QVERIFY2(work.ok(CalibWizard::kVerifyPage), qPrintable(work.message(CalibWizard::kVerifyPage)));
    std::printf("edge alignment: new %.3f, before %.3f\n", wiz.state().edge_new, wiz.state().edge_old);
    QVERIFY(wiz.state().edge_new > 1.0);
    saveShot(wiz, "calib-wizard-verify.png");
    QVERIFY(label(wiz, "EdgeScores").contains("new"));

    clickNext(wiz);
    QCOMPARE(wiz.currentId(), int(CalibWizard::kSavePage));
    QVERIFY(wiz.findChild<QRadioButton*>("SaveIntoSession")->isChecked());
    clickButton(wiz, "SaveCalibration");
    QVERIFY(work.waitFor(CalibWizard::kSavePage, 60000));
    QVERIFY2(work.ok(CalibWizard::kSavePage), qPrintable(work.message(CalibWizard::kSavePage)));
    const RigCalibration saved = loadCalibrationYaml((good_ + "/calibration.yaml").toStdString());
    QVERIFY(rotationErrorDeg(saved.T_cam_lidar, r.report.T_cam_lidar) < 1e-4);
    QVERIFY(saved.has_nominal);
    QVERIFY(rotationErrorDeg(saved.T_cam_lidar_nominal, r.initial) < 1e-4);  // the nominal kept
    QVERIFY(std::abs(saved.camera.fx - rig.camera.fx) < 1e-3);
    const QStringList backups = QDir(good_).entryList({"calibration.yaml.before-*"}, QDir::Files);
    QCOMPARE(backups.size(), 1);
    QCOMPARE(readAll(good_ + "/" + backups[0]), before);
    QVERIFY(readAll(good_ + "/calibration-report.html").contains("T_cam_lidar"));
    QVERIFY(pdfHasContent(good_ + "/calibration-report.pdf", dir_.path() + "/sim-page"));
    QVERIFY(QDir(good_).entryList({"*.partial"}, QDir::Files).isEmpty());
    // The new calibration opens as the session's.
    QVERIFY(rotationErrorDeg(SessionReader(good_.toStdString()).calibration().T_cam_lidar, r.report.T_cam_lidar) < 1e-4);
  }

  void parallelBoardsAreRefusedWithTheMissingTilt() {
    const QByteArray before = readAll(parallel_ + "/calibration.yaml");
    CalibWizard wiz;
    wiz.show();
    QVERIFY(QTest::qWaitForWindowExposed(&wiz));
    WorkSpy work(wiz);
    startExtrinsicsOnly(wiz, parallel_, simBoard(), work);
    QVERIFY(!work.ok(CalibWizard::kExtrinsicsPage));
    const QString msg = label(wiz, "ExtrinsicsStatus");
    QVERIFY2(msg.contains("Cannot compute the extrinsics") && msg.contains("too alike") &&
                 msg.contains("tilt the board left/right and up/down"),
             qPrintable(msg));
    QVERIFY(!nextEnabled(wiz));
    QCOMPARE(readAll(parallel_ + "/calibration.yaml"), before);
    QVERIFY(leftovers(parallel_).isEmpty());
  }
};

THERMOMAP_GUI_TEST_MAIN(TestCalibWizardSim)
#include "test_calib_wizard_sim.moc"
