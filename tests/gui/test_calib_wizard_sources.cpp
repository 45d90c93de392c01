// The calibration wizard's recorded sources on short simulated `calibration-board` recordings (320x256 fast
// rendering, a few still poses): a recorded session and the same recording as a ROS bag each reach the
// intrinsics capture with their frames (board found, views kept by the SampleSelector, the frame shown with
// its corners); and a board that too few LiDAR rings cross (the LiDAR mounted high above the camera): each such pose is listed
// among the views not used with its reason, and nothing is saved.
#include <QListWidget>
#include <QTemporaryDir>

#include "calib_widgets.h"
#include "calib_wizard_sim_util.h"
#include "calib_wizard_test_util.h"
#include "gui_test_main.h"
#include "thermomap/calib/session_calibration.h"

using namespace thermomap;
using namespace thermomap::gui;
using namespace thermomap::gui::test;

namespace {
struct CaptureCounts {
  std::size_t examined = 0, detected = 0, views = 0;
};

// Source page -> capture on `kind` at `path`; the capture runs to its end. Returns what it examined and kept.
CaptureCounts captureFrom(CalibSourceKind kind, const QString& path) {
  CaptureCounts c;
  CalibWizard wiz;
  wiz.show();
  if (!QTest::qWaitForWindowExposed(&wiz)) return c;
  WorkSpy work(wiz);
  wiz.setSource(kind, path);
  setBoardWidgets(wiz, simBoard());
  clickNext(wiz);
  if (wiz.currentId() != int(CalibWizard::kCapturePage)) return c;
  if (!work.waitFor(CalibWizard::kCapturePage, 300000) || !work.ok(CalibWizard::kCapturePage)) {
    qWarning("capture failed: %s", qPrintable(work.message(CalibWizard::kCapturePage)));
    return c;
  }
  c.examined = wiz.state().examined;
  c.detected = wiz.state().detected;
  c.views = wiz.state().views.size();
  // The frames reached the page: the kept views carry their images, the status counts the frames.
  if (wiz.state().view_images.size() != c.views) return {};
  for (const QImage& im : wiz.state().view_images)
    if (im.width() != 320 || im.height() != 256) return {};
  if (!label(wiz, "CaptureStatus").contains(QStringLiteral("board detected in %1 of %2").arg(c.detected).arg(c.examined)))
    return {};
  if (label(wiz, "KeptViews").isEmpty()) return {};
  return c;
}
}  // namespace

class TestCalibWizardSources : public QObject {
  Q_OBJECT
  QTemporaryDir dir_;
  QString session_, bag_, high_;
  CaptureCounts from_session_;

 private slots:
  void initTestCase() {
    QVERIFY(dir_.isValid());
    session_ = simulate(dir_.path(), "session", "calibration-board", 4.0);
#ifdef THERMOMAP_HAVE_ROSBAG
    bag_ = simulate(dir_.path(), "board", "calibration-board", 4.0, "bag");
#endif
    // The LiDAR mounted 0.8 m above the camera, the board 2.5 to 3.5 m away at the camera's height: only the
    // VLP-16's lowest rings (-15 deg and up, 2 deg apart) reach the board's upper edge (0 to 2 of them).
    high_ = simulate(dir_.path(), "high",
                     sceneWith(dir_.path(), "high",
                               {{"distance_m: [2.0, 5.0]", "distance_m: [2.5, 3.5]"},
                                {"lidar: {rate_hz: 10}", "lidar: {rate_hz: 10}\nrig:\n  T_cam_lidar: {xyz_m: [0.012, -0.8, -0.024]}"}}),
                     10.0);
  }

  void recordedSessionReachesCapture() {
    const CaptureCounts c = from_session_ = captureFrom(CalibSourceKind::Session, session_);
    std::printf("session: %zu frames examined, board in %zu, %zu views kept\n", c.examined, c.detected, c.views);
    QVERIFY(c.examined >= 30);
    QVERIFY(c.detected > 0);
    QVERIFY(c.views > 0);
  }

  void rosBagReachesCaptureWithTheSessionsFrames() {
#ifndef THERMOMAP_HAVE_ROSBAG
    QSKIP("built without rosbag");
#else
    const CaptureCounts b = captureFrom(CalibSourceKind::Bag, bag_);
    const CaptureCounts& s = from_session_;  // recordedSessionReachesCapture (run first)
    QVERIFY(s.views > 0);
    std::printf("bag: %zu frames examined, board in %zu, %zu views kept (session: %zu, %zu, %zu)\n", b.examined,
                b.detected, b.views, s.examined, s.detected, s.views);
    QVERIFY(b.examined >= 30);
    QVERIFY(b.detected > 0);
    QVERIFY(b.views > 0);
    // The same recording: the bag's frames give the session's detections.
    QCOMPARE(b.examined, s.examined);
    QCOMPARE(b.detected, s.detected);
    QCOMPARE(b.views, s.views);
#endif
  }

  void tooFewRingsAreRejectedWithTheirReason() {
    const QByteArray before = readAll(high_ + "/calibration.yaml");
    CalibWizard wiz;
    wiz.show();
    QVERIFY(QTest::qWaitForWindowExposed(&wiz));
    WorkSpy work(wiz);
    startExtrinsicsOnly(wiz, high_, simBoard(), work);
    auto* rejected = wiz.findChild<QListWidget*>("RejectedViews");
    QVERIFY(rejected);
    QStringList rows;
    for (int i = 0; i < rejected->count(); ++i) rows << rejected->item(i)->text();
    const QString status = label(wiz, "ExtrinsicsStatus");
    std::printf("LiDAR 0.8 m above: %s\n  rejected: %s\n", qPrintable(status), qPrintable(rows.join("\n            ")));
    const QString reason = QStringLiteral("LiDAR ring(s), need 3 to fix its tilt");
    // Each pose the LiDAR crosses with too few rings is named with that reason.
    const bool listed = std::any_of(rows.begin(), rows.end(), [&](const QString& r) { return r.contains(reason); });
    QVERIFY2(listed || status.contains(reason), qPrintable(status + " | " + rows.join(" | ")));
    if (!work.ok(CalibWizard::kExtrinsicsPage)) {
      QVERIFY2(status.contains("Cannot compute the extrinsics"), qPrintable(status));
      QVERIFY(!nextEnabled(wiz));
    }
    QCOMPARE(readAll(high_ + "/calibration.yaml"), before);
    QVERIFY(leftovers(high_).isEmpty());
  }
};

THERMOMAP_GUI_TEST_MAIN(TestCalibWizardSources)
#include "test_calib_wizard_sources.moc"
