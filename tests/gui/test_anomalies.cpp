// The Anomalies panel on a real map store (a simulated corridor with planted anomalies, keyframes at their
// ground-truth poses, written as map.tmdb): File > Open map, Detect on the worker, the table sorts, a selected
// row flies the map to a region that lies on a planted anomaly and outlines it, hide / accept / note reach the
// report (HTML read back, PDF rendered by pdftoppm), and bad input is named.
#include <QAction>
#include <QFile>
#include <QHeaderView>
#include <QProcess>
#include <QPushButton>
#include <QSignalSpy>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <fstream>

#include "../mapping/sim_map_fixture.h"
#include "cli_map_util.h"
#include "gui_test_main.h"
#include "thermomap/gui/anomalies_dock.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/map_document.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/gui/playback_controller.h"
#include "thermomap/gui/session_document.h"
#include "thermomap/gui/thermal_view.h"
#include "thermomap/inspect/image_tools.h"
#include "thermomap/sim/session_sim.h"
#include "thermomap/inspect/truth.h"
#include "thermomap/mapping/map_store.h"
#include "thermomap/report/survey_report.h"

using namespace thermomap;
using namespace thermomap::gui;

class TestAnomalies : public QObject {
  Q_OBJECT
  QTemporaryDir tmp_;
  QString store_;
  inspect::AnomalyTruth truth_;

  // Distance from a detected centroid to the nearest planted anomaly's centre.
  double nearestTruthM(const Vec3& c) const {
    double best = 1e9;
    for (const auto& t : truth_.anomalies) best = std::min(best, (t.center - c).norm());
    return best;
  }

 private slots:
  void initTestCase() {
    sim::SimOptions o;
    o.scene = "building-corridor";
    o.fast = true;
    o.duration_s = 10.0;
    const simmap::SimMap map = simmap::simulateKeyframes(o, 10.0, 0.4);
    QVERIFY(map.keyframes.size() > 10);
    const std::string dir = tmp_.path().toStdString();
    { std::ofstream(dir + "/anomalies_truth.yaml") << sim::plantedAnomaliesYaml(map.setup); }
    truth_ = inspect::readAnomalyTruth(dir + "/anomalies_truth.yaml");
    QVERIFY(truth_.anomalies.size() >= 2);
    std::vector<TimedPose> traj;
    for (const auto& kf : map.keyframes) traj.push_back({kf.stamp_ns, kf.T_world_cam});
    writeMapStore(dir + "/result", dir + "/session", map.setup.calibration(), map.keyframes, traj);
    store_ = tmp_.filePath("result/map.tmdb");
    QVERIFY(QFile::exists(store_));
  }

  void detectSelectFlyAndReport() {
    MainWindow w;
    w.setProperty("quietErrors", true);
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    AnomaliesDock* dock = w.anomaliesDock();
    QVERIFY(dock);
    QVERIFY(!w.actions().exportReport->isEnabled());
    QPushButton* detect = dock->findChild<QPushButton*>("DetectAnomalies");
    QVERIFY(detect && !detect->isEnabled());  // no map yet: disabled, with the reason
    QVERIFY(dock->statusText().contains("Open a map"));

    QSignalSpy opened(w.mapDocument(), &MapDocument::opened);
    w.openPath(store_);
    QVERIFY(QTest::qWaitFor([&] { return opened.count() == 1; }, 60000));
    QCOMPARE(dock->mapStore(), store_);
    QVERIFY(detect->isEnabled());
    QVERIFY(w.actions().exportReport->isEnabled());

    QSignalSpy detected(dock, &AnomaliesDock::detected);
    QTest::mouseClick(detect, Qt::LeftButton);
    QVERIFY(dock->busy());
    QVERIFY(QTest::qWaitFor([&] { return detected.count() == 1; }, 120000));
    QVERIFY2(detected.at(0).at(0).toBool(), qPrintable(detected.at(0).at(1).toString()));
    const int n = dock->anomalyCount();
    QVERIFY2(n >= 2, qPrintable(dock->statusText()));
    QCOMPARE(dock->rowCount(), n);
    // At least two detections lie on planted anomalies (the corridor's radiator pipe and damp corner).
    int on_truth = 0;
    for (const auto& sa : dock->data()->anomalies) on_truth += nearestTruthM(sa.anomaly.centroid) < 0.3;
    QVERIFY2(on_truth >= 2, qPrintable(QString("%1 of %2 on planted anomalies").arg(on_truth).arg(n)));

    // Sorting by the dT column, by a click on its header, orders the rows by dT.
    QTableWidget* table = dock->table();
    const int dt_col = 3;
    table->horizontalHeader()->setSortIndicator(dt_col, Qt::DescendingOrder);
    for (int r = 1; r < table->rowCount(); ++r)
      QVERIFY(table->item(r - 1, dt_col)->data(Qt::DisplayRole).toDouble() >= table->item(r, dt_col)->data(Qt::DisplayRole).toDouble());

    // The row of the detection nearest a planted anomaly: the map flies there and outlines it.
    int best_row = -1;
    double best = 1e9;
    for (int r = 0; r < table->rowCount(); ++r) {
      const int id = dock->anomalyIdAt(r);
      const double d = nearestTruthM(dock->data()->anomalies[std::size_t(id - 1)].anomaly.centroid);
      if (d < best) best = d, best_row = r;
    }
    int selected = 0, outline_edges = 0;
    connect(dock, &AnomaliesDock::regionSelected, this,
            [&](const Eigen::Vector3d&, const Eigen::Vector3d&, double, const std::vector<Eigen::Vector3d>& outline) {
              ++selected;
              outline_edges = int(outline.size() / 2);
            });
    QTest::mouseClick(table->viewport(), Qt::LeftButton, {}, table->visualItemRect(table->item(best_row, 1)).center());
    QVERIFY(selected >= 1);
    const int id = dock->anomalyIdAt(best_row);
    const auto& a = dock->data()->anomalies[std::size_t(id - 1)].anomaly;
    QVERIFY(w.mapView()->focusPoint().has_value());
    QVERIFY((*w.mapView()->focusPoint() - a.centroid).norm() < 1e-9);
    QVERIFY(nearestTruthM(*w.mapView()->focusPoint()) < 0.3);
    QVERIFY(outline_edges >= 4);  // a closed outline has at least four edges
    QCOMPARE(int(w.mapView()->highlightSegmentCount()), outline_edges);
    QVERIFY(!dock->snapshotShown().isNull());
    QVERIFY(!w.mapView()->grabImage().isNull());
    // Beside the map's scalar bar: the histogram of the drawn points over the bar's range, against a direct count
    // of the opened map's display cloud (all of it is drawn: it is below the still-frame budget).
    {
      const std::vector<int> bins = w.mapView()->scaleHistogram();
      QCOMPARE(int(bins.size()), 48);
      const auto& display = *w.mapDocument()->map()->display;
      QCOMPARE(w.mapView()->displayedPointCount(), display.size());
      const auto [lo, hi] = w.mapView()->scalarRange();
      std::vector<int> direct(48, 0);
      for (float v : display.scalars)
        if (std::isfinite(v) && v >= lo && v < hi) ++direct[std::size_t(std::min(47, int(std::floor((v - lo) * 48 / (hi - lo)))))];
      int total = 0;
      for (int b = 0; b < 48; ++b) {
        QVERIFY2(std::abs(bins[std::size_t(b)] - direct[std::size_t(b)]) <= 2, qPrintable(QString("bin %1: %2 vs %3").arg(b).arg(bins[std::size_t(b)]).arg(direct[std::size_t(b)])));
        total += bins[std::size_t(b)];
      }
      QVERIFY(total > 1000);
    }

    // Hide one row, accept another with a note.
    const int hidden_id = dock->anomalyIdAt(best_row == 0 ? 1 : 0);
    dock->setHidden(hidden_id, true);
    QCOMPARE(dock->rowCount(), n - 1);
    dock->setShowHidden(true);
    QCOMPARE(dock->rowCount(), n);
    dock->setShowHidden(false);
    dock->setAccepted(id, true);
    dock->setNote(id, "Radiator pipe: check the lagging");

    QSignalSpy written(dock, &AnomaliesDock::reportWritten);
    const QString html = tmp_.filePath("survey.html");
    dock->exportReport(html);
    QVERIFY(QTest::qWaitFor([&] { return written.count() == 1; }, 120000));
    QVERIFY2(written.at(0).at(1).toBool(), qPrintable(written.at(0).at(2).toString()));
    QFile f(html);
    QVERIFY(f.open(QIODevice::ReadOnly));
    const QString text = QString::fromUtf8(f.readAll());
    QVERIFY(text.contains("Radiator pipe: check the lagging"));
    QVERIFY(text.contains("accepted"));
    QVERIFY(text.contains(QString("id=\"anomaly-%1\"").arg(id)));
    QVERIFY(!text.contains(QString("id=\"anomaly-%1\"").arg(hidden_id)));
    QCOMPARE(text.count("<tr id=\"anomaly-"), n - 1);

    const QString pdf = tmp_.filePath("survey.pdf");
    dock->exportReport(pdf);
    QVERIFY(QTest::qWaitFor([&] { return written.count() == 2; }, 120000));
    QVERIFY2(written.at(1).at(1).toBool(), qPrintable(written.at(1).at(2).toString()));
    QProcess render;
    render.start("pdftoppm", {"-r", "30", "-png", pdf, tmp_.filePath("page")});
    QVERIFY(render.waitForFinished(60000) && render.exitCode() == 0);
    QVERIFY(QFile::exists(tmp_.filePath("page-1.png")) || QFile::exists(tmp_.filePath("page-01.png")));

    // A report to a folder that does not exist is refused with the file named.
    dock->exportReport(tmp_.filePath("missing/survey.pdf"));
    QVERIFY(QTest::qWaitFor([&] { return written.count() == 3; }, 60000));
    QVERIFY(!written.at(2).at(1).toBool());
    QVERIFY2(written.at(2).at(2).toString().contains("missing/survey.pdf"), qPrintable(written.at(2).at(2).toString()));
  }

  void badStoreIsNamed() {
    AnomaliesDock dock;
    const QString bad = tmp_.filePath("nothing/map.tmdb");
    dock.setMapStore(bad);
    QSignalSpy detected(&dock, &AnomaliesDock::detected);
    dock.detect();
    QVERIFY(QTest::qWaitFor([&] { return detected.count() == 1; }, 30000));
    QVERIFY(!detected.at(0).at(0).toBool());
    QVERIFY2(detected.at(0).at(1).toString().contains("nothing/map.tmdb"), qPrintable(detected.at(0).at(1).toString()));
    QVERIFY(dock.statusText().contains("failed"));
    QCOMPARE(dock.anomalyCount(), 0);
  }

  // Thermal view > Show on map: a box on a played frame of the session a map was made from highlights the map
  // points that frame's camera saw inside the box, and the map flies to them.
  void toolOnMapIsThePatchOfSurfaceItCovers() {
    const QString session = tmp_.filePath("tool-session"), result = tmp_.filePath("tool-result");
    const QString failed = testing::simulateCorridorAndRun(session, result);
    QVERIFY2(failed.isEmpty(), qPrintable(failed));

    MainWindow w;
    w.setProperty("quietErrors", true);
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy sessionOpened(w.document(), &SessionDocument::opened);
    w.openPath(session);
    QVERIFY(QTest::qWaitFor([&] { return sessionOpened.count() == 1; }, 60000));
    // Before a map is open the request is refused with the reason (nothing highlighted).
    ThermalView* tv = w.thermalView();
    const auto& src = w.playback()->source();
    QVERIFY(src && src->calibration());
    const int W = src->calibration()->camera.width, H = src->calibration()->camera.height;
    QVERIFY(W > 0 && H > 0);
    const inspect::ImageTool box = inspect::parseImageTool(inspect::ImageToolKind::Box,
        QString("%1,%2,%3,%4").arg(W / 3).arg(H / 3).arg(W / 3).arg(H / 3).toStdString(), "test");
    const int id = tv->addTool(box);
    emit tv->toolOnMapRequested(id);
    QVERIFY(w.toolPatchPoints().empty());

    QSignalSpy mapOpened(w.mapDocument(), &MapDocument::opened);
    w.openPath(result + "/map.tmdb");
    QVERIFY(QTest::qWaitFor([&] { return mapOpened.count() == 1; }, 60000));
    PlaybackStepPtr step;
    connect(w.playback(), &PlaybackController::stepReady, this, [&](const PlaybackStepPtr& s) { step = s; });
    w.playback()->seek(45);
    QVERIFY(QTest::qWaitFor([&] { return step && step->index == 45; }, 30000));
    QTest::qWait(100);
    emit tv->toolOnMapRequested(id);
    const auto& patch = w.toolPatchPoints();
    QVERIFY2(patch.size() > 20, qPrintable(QString("%1 points").arg(patch.size())));
    QCOMPARE(int(w.mapView()->highlightSegmentCount()), int(3 * patch.size()));
    // Every highlighted point projects into the box from the frame's pose in the map's trajectory.
    const auto& traj = w.exportSource()->trajectory;
    const auto it = std::min_element(traj.begin(), traj.end(), [&](const TimedPose& a, const TimedPose& b) {
      return std::llabs(a.stamp_ns - step->stamp_ns) < std::llabs(b.stamp_ns - step->stamp_ns);
    });
    const SE3 T_cam_world = it->T_world_cam.inverse();
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& p : patch) {
      const auto uv = src->calibration()->camera.project(T_cam_world * p.cast<double>());
      QVERIFY(uv.has_value());
      // project() has pixel centres at integers, the tools' image coordinates at i + 0.5.
      const double x = uv->x() + 0.5, y = uv->y() + 0.5;
      QVERIFY2(x >= W / 3 - 1e-6 && x <= W / 3 + W / 3 + 1e-6 && y >= H / 3 - 1e-6 && y <= H / 3 + H / 3 + 1e-6,
               qPrintable(QString("%1 %2 outside the box").arg(x).arg(y)));
      centroid += p.cast<double>();
    }
    centroid /= double(patch.size());
    QVERIFY(w.mapView()->focusPoint().has_value());
    QVERIFY((*w.mapView()->focusPoint() - centroid).norm() < 1e-6);
  }

  void cancelFreesThePanelAndDiscards() {
    AnomaliesDock dock;
    dock.setMapStore(store_);
    QSignalSpy detected(&dock, &AnomaliesDock::detected);
    dock.detect();
    QVERIFY(dock.busy());
    dock.cancel();
    QVERIFY(!dock.busy());
    QCOMPARE(detected.count(), 1);
    QVERIFY(!detected.at(0).at(0).toBool());
    QTest::qWait(200);
    QCOMPARE(dock.anomalyCount(), 0);  // the worker's late result is dropped
  }
};

THERMOMAP_GUI_TEST_MAIN(TestAnomalies)
#include "test_anomalies.moc"
