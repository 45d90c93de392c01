// End to end on a simulated session (real formats: 16-bit PNG frames, VLP-16 pcap, calibration.yaml):
// open it, the thermal view shows the LiDAR overlay where the points project and the temperature of the
// frame under a pixel; run SLAM at full speed until frames are tracked, the map view holds points and the
// trajectory; export writes readable files; a second run is cancelled and stops cleanly, keeping its results.
#include <QComboBox>
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QImage>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTimer>
#include <cmath>
#include <map>

#include "gui_test_main.h"
#include "thermomap/gui/engine_bridge.h"
#include "thermomap/gui/export_dialog.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/gui/playback_controller.h"
#include "thermomap/gui/player_bar.h"
#include "thermomap/gui/preferences_dialog.h"
#include "thermomap/gui/run_controller.h"
#include "thermomap/gui/run_stats_dock.h"
#include "thermomap/gui/session_document.h"
#include "thermomap/gui/session_summary_panel.h"
#include "thermomap/gui/thermal_view.h"
#include "thermomap/sim/session_sim.h"

using namespace thermomap;
using namespace thermomap::gui;

namespace {
// Longest gap between ticks of a 5 ms timer on the GUI thread: the event-loop stall.
class StallProbe : public QObject {
 public:
  StallProbe() {
    timer_.setInterval(5);
    connect(&timer_, &QTimer::timeout, this, [this] {
      const qint64 t = clock_.nsecsElapsed();
      if (last_ > 0 && !paused_) max_gap_ms_ = std::max(max_gap_ms_, double(t - last_) * 1e-6);
      last_ = t;
    });
    clock_.start();
    timer_.start();
  }
  double maxGapMs() const { return max_gap_ms_; }
  // The test's own work on the GUI thread (screenshots) is not the application stalling.
  void pause() { paused_ = true; }
  void resume() {
    paused_ = false;
    last_ = 0;
  }

 private:
  QTimer timer_;
  QElapsedTimer clock_;
  qint64 last_ = 0;
  double max_gap_ms_ = 0;
  bool paused_ = false;
};

// Frames tracked by the engine so far, from the newest snapshot the GUI received (the GUI may skip
// snapshots when it falls behind, so the count of deliveries is not the count of tracked frames).
std::size_t trackedFrames(const QSignalSpy& spy) {
  if (spy.isEmpty()) return 0;
  return spy.last().first().value<FrameSnapshotPtr>()->stats.frames;
}

void saveShot(MainWindow& w, const char* name) {
  const QString dir = qEnvironmentVariable("THERMOMAP_SCREENSHOT_DIR");
  if (!dir.isEmpty()) w.saveScreenshot(QDir(dir).filePath(QLatin1String(name)));
}
}  // namespace

class TestRun : public QObject {
  Q_OBJECT
  QTemporaryDir tmp_;
  QString session_;

 private slots:
  void initTestCase() {
    QVERIFY(tmp_.isValid());
    session_ = tmp_.filePath("corridor");
    sim::SimOptions o;
    o.scene = "building-corridor";
    o.fast = true;
    o.duration_s = 4.0;
    o.seed = 1;
    const sim::SimResult r = sim::simulateSession(o, session_.toStdString());
    QVERIFY(r.frames > 50);
    QVERIFY(QFile::exists(session_ + "/session.yaml"));
  }

  void openShowsOverlayAndTemperatures() {
    MainWindow w;
    w.resize(1500, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy opened(w.document(), &SessionDocument::opened);
    w.openPath(session_);
    QTRY_COMPARE_WITH_TIMEOUT(opened.count(), 1, 60000);
    QCOMPARE(w.summaryPanel()->value("Kind"), QStringLiteral("session"));
    QVERIFY(w.summaryPanel()->value("Thermal frames").toInt() > 50);
    QCOMPARE(w.summaryPanel()->value("Calibration"), QStringLiteral("yes"));
    QVERIFY(w.actions().runPipeline->isEnabled());

    ThermalView* v = w.thermalView();
    v->setOverlayPointSize(1);
    v->setOverlayOpacity(1.0);
    v->setOverlayVisible(true);
    // Play a few frames; wait for one with projected points.
    QTest::qWait(100);
    const std::uint64_t composed_before = v->composedFrames();
    w.playback()->seek(10);
    QTRY_VERIFY_WITH_TIMEOUT(w.playback()->position() == 10 && !v->overlayPoints().empty(), 30000);
    // Playback frames arrive composed by the loading worker, with the view's current settings.
    QCOMPARE(v->composedFrames(), composed_before);
    const ThermalFramePtr frame = v->frame();
    QVERIFY(frame);
    // Temperature under known pixels = the frame's counts through the session's radiometry.
    const Radiometry& rad = w.document()->source()->calibration()->radiometry;
    for (auto [x, y] : {std::pair{5, 7}, {160, 128}, {300, 200}}) {
      auto t = v->temperatureCAt(x, y);
      QVERIFY(t);
      const double expect = rad.countsToKelvin(frame->at(x, y)) - kZeroCelsiusK;
      QVERIFY2(std::abs(*t - expect) < 1e-3, qPrintable(QStringLiteral("%1 vs %2").arg(*t).arg(expect)));
    }
    // Overlay: each covered pixel has the depth colour of the nearest point projected there.
    std::map<std::pair<int, int>, float> nearest;
    for (const auto& p : v->overlayPoints()) {
      auto key = std::make_pair(int(std::lround(p.u)), int(std::lround(p.v)));
      auto it = nearest.find(key);
      if (it == nearest.end() || p.depth_m < it->second) nearest[key] = p.depth_m;
    }
    QVERIFY2(nearest.size() > 200, qPrintable(QString::number(nearest.size())));
    int match = 0, total = 0;
    for (const auto& [px, depth] : nearest) {
      if (px.first < 0 || px.second < 0 || px.first >= frame->width || px.second >= frame->height) continue;
      ++total;
      match += v->composedImage().pixel(px.first, px.second) == v->overlayColor(depth);
    }
    QVERIFY2(match == total, qPrintable(QStringLiteral("%1 of %2").arg(match).arg(total)));
    // Overlay off: those pixels show the palette again.
    v->setOverlayVisible(false);
    int still = 0;
    for (const auto& [px, depth] : nearest) still += v->composedImage().pixel(px.first, px.second) == v->overlayColor(depth);
    QVERIFY(still < total / 2);
    v->setOverlayVisible(true);
    QTest::qWait(200);
    saveShot(w, "playback-overlay.png");
  }

  void runTracksMapsAndExports() {
    MainWindow w;
    w.resize(1500, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy opened(w.document(), &SessionDocument::opened);
    w.openPath(session_);
    QTRY_COMPARE_WITH_TIMEOUT(opened.count(), 1, 60000);
    w.playerBar()->speedBox()->setCurrentIndex(PlayerBar::speedCount() - 1);  // max
    EngineBridge* bridge = w.runController()->bridge();
    QSignalSpy frames(bridge, &EngineBridge::frameSnapshot);
    QSignalSpy maps(bridge, &EngineBridge::mapSnapshot);
    QSignalSpy done(w.runController(), &RunController::runFinished);
    StallProbe probe;
    const std::uint64_t composed_before = w.thermalView()->composedFrames();
    w.actions().runPipeline->trigger();
    QVERIFY(w.runController()->isRunning());
    QVERIFY(w.actions().cancelRun->isEnabled());
    QTRY_VERIFY_WITH_TIMEOUT(trackedFrames(frames) >= 20 || done.count() == 1, 60000);
    QTRY_VERIFY_WITH_TIMEOUT(maps.count() >= 1 || done.count() == 1, 60000);
    probe.pause();
    saveShot(w, "run-live.png");
    probe.resume();
    QTRY_COMPARE_WITH_TIMEOUT(done.count(), 1, 80000);
    qInfo("longest GUI event-loop stall during the run: %.1f ms (GUI frames delivered %llu, dropped %llu)",
          probe.maxGapMs(), (unsigned long long)bridge->deliveredFrames(), (unsigned long long)bridge->droppedFrames());
    const RunOutcomePtr out = w.runController()->lastOutcome();
    QVERIFY(out);
    QVERIFY2(!out->failed, out->message.c_str());
    QVERIFY(!out->cancelled);
    // Live frames arrive composed by the bridge's worker (palette, range, overlay): the GUI thread composed none.
    QVERIFY(!frames.isEmpty());
    QVERIFY(frames.last().first().value<FrameSnapshotPtr>()->image);
    QCOMPARE(w.thermalView()->composedFrames(), composed_before);
    QVERIFY(!w.thermalView()->composedImage().isNull());
    // The map drawn while streaming stayed within its budget; the final one is complete (small map here).
    QVERIFY(!w.mapView()->streaming());
    QCOMPARE(w.mapView()->displayedPointCount(), out->cloud->size());
    QVERIFY(out->stats.frames >= 20);
    QVERIFY(out->stats.keyframes >= 1);
    // The dock shows the last statistics it was sent, with the LiDAR-carried frames beside the lost ones.
    QTRY_COMPARE_WITH_TIMEOUT(w.runStatsDock()->fieldText("Keyframes"), QString::number(out->stats.keyframes), 5000);
    QCOMPARE(w.runStatsDock()->fieldText("Lost frames"), QString::number(out->stats.lost));
    QCOMPARE(w.runStatsDock()->fieldText("LiDAR-carried frames"), QString::number(out->stats.lidar_only));
    QVERIFY(out->cloud && out->cloud->size() > 100);
    QTest::qWait(100);
    QVERIFY(w.mapView()->pointCount() > 100);
    QCOMPARE(w.mapView()->colourMode(), MapView::ColourMode::Temperature);
    QVERIFY(w.mapView()->trajectoryPointCount() >= 20);
    QVERIFY(w.mapView()->keyframeCount() >= 1);
    QVERIFY(w.runStatsDock()->plottedPoints() > 0);
    QVERIFY(w.runStatsDock()->value("Keyframes").toInt() >= 1);
    QVERIFY(w.actions().exportMap->isEnabled());
    QVERIFY(w.actions().runPipeline->isEnabled());
    w.mapView()->resetView();
    QTest::qWait(300);
    saveShot(w, "run-finished.png");

    // Export the cloud and the trajectory through the dialog's worker.
    for (auto [kind, file] : {std::pair{ExportDialog::Kind::Cloud, "map.ply"},
                              std::pair{ExportDialog::Kind::Trajectory, "trajectory.tum"}}) {
      ExportDialog dlg(out, Colormap::Iron, &w);
      dlg.show();
      dlg.setKind(kind);
      const QString path = tmp_.filePath(QLatin1String(file));
      dlg.setPath(path);
      QSignalSpy exported(&dlg, &ExportDialog::exportFinished);
      QVERIFY(dlg.startExport());
      QTRY_COMPARE_WITH_TIMEOUT(exported.count(), 1, 40000);
      QVERIFY2(exported.first().at(0).toBool(), qPrintable(exported.first().at(1).toString()));
      QFile f(path);
      QVERIFY(f.open(QIODevice::ReadOnly));
      const QByteArray head = f.read(1024);
      if (kind == ExportDialog::Kind::Cloud) {
        QVERIFY(head.startsWith("ply\n"));
        QVERIFY(head.contains(QByteArray("element vertex ") + QByteArray::number(qulonglong(out->cloud->size()))));
      } else {
        QByteArray first;
        for (const QByteArray& line : head.split('\n'))
          if (!line.startsWith('#') && !line.trimmed().isEmpty()) {
            first = line;
            break;
          }
        const QList<QByteArray> fields = first.simplified().split(' ');
        QVERIFY2(fields.size() == 8, first.constData());  // stamp tx ty tz qx qy qz qw
      }
      QVERIFY(!QFile::exists(path + ".partial"));
    }
    // The trajectory figure (plot/, as `eval --plot`): against the session's ground truth when the dialog has it,
    // else the path alone, and the dialog says which.
    const auto gt = w.document()->source()->groundTruth();
    QVERIFY(!gt.empty());
    for (bool with_gt : {true, false}) {
      ExportDialog dlg(out, Colormap::Iron, &w);
      if (with_gt) dlg.setGroundTruth(gt);
      dlg.setKind(ExportDialog::Kind::Trajectory);
      const QString path = tmp_.filePath(with_gt ? "trajectory-gt.png" : "trajectory.png");
      dlg.setPath(path);
      QSignalSpy exported(&dlg, &ExportDialog::exportFinished);
      QVERIFY(dlg.startExport());
      QTRY_COMPARE_WITH_TIMEOUT(exported.count(), 1, 40000);
      QVERIFY2(exported.first().at(0).toBool(), qPrintable(exported.first().at(1).toString()));
      QCOMPARE(exported.first().at(1).toString().contains("no ground truth"), !with_gt);
      const QImage fig(path);
      QCOMPARE(fig.size(), QSize(1600, 800));
    }
  }

  void cancelStopsARunCleanly() {
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy opened(w.document(), &SessionDocument::opened);
    w.openPath(session_);
    QTRY_COMPARE_WITH_TIMEOUT(opened.count(), 1, 60000);
    w.playerBar()->speedBox()->setCurrentIndex(2);  // 1x: real time, so the run is still going when cancelled
    QSignalSpy frames(w.runController()->bridge(), &EngineBridge::frameSnapshot);
    QSignalSpy done(w.runController(), &RunController::runFinished);
    w.actions().runPipeline->trigger();
    QTRY_VERIFY_WITH_TIMEOUT(trackedFrames(frames) >= 5, 60000);
    w.actions().cancelRun->trigger();
    QTRY_COMPARE_WITH_TIMEOUT(done.count(), 1, 60000);
    const RunOutcomePtr out = w.runController()->lastOutcome();
    QVERIFY(out && out->cancelled && !out->failed);
    QVERIFY(out->stats.frames >= 5);
    QVERIFY(out->stats.frames < out->stats.total_frames);
    QVERIFY(!out->trajectory.empty());  // nothing lost: the frames tracked so far are kept
    QVERIFY(!w.runController()->isRunning());
    QVERIFY(w.actions().runPipeline->isEnabled());
    QVERIFY(!w.actions().cancelRun->isEnabled());
  }

  void preferencesComeFromTheRegistry() {
    PreferencesDialog dlg;
    QVERIFY(dlg.parameterCount() > 5);
    QVERIFY(!dlg.setParameterText("no.such.parameter", "1"));
  }
};

THERMOMAP_GUI_TEST_MAIN(TestRun)
#include "test_run.moc"
