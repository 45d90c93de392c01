// Maps and sources beyond the session folder, and the map view's bounded rendering:
// - File > Open map (.tmdb): keyframes, trajectory, map points placed with their keyframe poses, loop edges
//   drawn; a store written by `thermomap-cli run` on a simulated session opens and exports meshes (options,
//   OBJ/GLB/PLY parsed); a bad file names itself;
// - a ROS1 bag (simulated) opens with its summary, plays with the LiDAR overlay and runs; a bag without a
//   calibration says which file was expected; a pcap without frames asks for their folder;
// - level of detail on a million points, no renders while hidden, renders coalesced while a run streams.
#include <QComboBox>
#include <QDir>
#include <QFile>
#include <QProcess>
#include <QRegularExpression>
#include <QtEndian>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <cmath>

#include "gui_run_util.h"
#include "gui_test_main.h"
#include "thermomap/gui/display_cloud.h"
#include "thermomap/gui/export_dialog.h"
#include "thermomap/gui/log_dock.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/map_document.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/gui/playback_controller.h"
#include "thermomap/gui/player_bar.h"
#include "thermomap/gui/run_controller.h"
#include "thermomap/gui/session_document.h"
#include "thermomap/gui/session_summary_panel.h"
#include "thermomap/gui/thermal_view.h"
#include "thermomap/mapping/map_store.h"
#include "thermomap/sim/kitti_sim.h"
#include "thermomap/sim/session_sim.h"

using namespace thermomap;
using namespace thermomap::gui;

namespace {
SE3 poseAt(double x, double y, double yaw_deg) {
  const double a = yaw_deg * M_PI / 180.0;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 3>(0, 0) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.block<3, 1>(0, 3) = Eigen::Vector3d(x, y, 0);
  return SE3(T);
}

// Pixels of the loop-edge colour (0.9, 0.3, 0.9) in a grabbed frame.
int loopColouredPixels(const QImage& img) {
  int n = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const QRgb c = img.pixel(x, y);
      n += std::abs(qRed(c) - 230) < 16 && std::abs(qGreen(c) - 77) < 16 && std::abs(qBlue(c) - 230) < 16;
    }
  return n;
}

constexpr int kKeyframes = 3, kPointsPerKeyframe = 400, kTrajectory = 30;

// A store with known content: 3 keyframes along x, 400 points each 4 m in front of its keyframe, a trajectory,
// and (optionally) one loop edge from the last keyframe back to the first.
void writeStore(const QString& path, bool with_loop) {
  MapStore store = MapStore::create(path.toStdString());
  store.setSession("/nowhere/test-session");
  for (int k = 0; k < kKeyframes; ++k) {
    KeyframeData kf;
    kf.id = k;
    kf.stamp_ns = 1'000'000'000LL * (k + 1);
    kf.T_world_cam = poseAt(3.0 * k, 0.5 * k, 20.0 * k);
    kf.frame.width = 4;
    kf.frame.height = 4;
    kf.frame.counts.assign(16, 1000);
    kf.frame.stamp_ns = kf.stamp_ns;
    store.writeKeyframe(kf);
    AnchoredPoints a;
    a.keyframe_id = k;
    for (int i = 0; i < kPointsPerKeyframe; ++i) {
      a.xyz_cam.emplace_back(float(i % 20) * 0.1f - 1.0f, float(i / 20) * 0.1f - 1.0f, 4.0f);
      a.temp_k.push_back(float(290.0 + 0.01 * i));
      a.views.push_back(3);
    }
    store.writeMapPoints(a);
  }
  std::vector<TimedPose> traj;
  for (int i = 0; i < kTrajectory; ++i) traj.push_back({1'000'000'000LL + i * 100'000'000LL, poseAt(0.2 * i, 0.05 * i, 2.0 * i)});
  store.writeTrajectory(traj);
  if (with_loop) store.writeLoopEdge({kKeyframes - 1, 0, poseAt(-6, -1, -40), 1.0});
}

LoadedMapPtr openMapIn(MainWindow& w, const QString& path) {
  QSignalSpy opened(w.mapDocument(), &MapDocument::opened);
  QSignalSpy failed(w.mapDocument(), &MapDocument::failed);
  w.openPath(path);
  if (!QTest::qWaitFor([&] { return opened.count() + failed.count() > 0; }, 60000)) return nullptr;
  if (!failed.isEmpty()) qWarning("%s", qPrintable(failed.first().at(1).toString()));
  return opened.isEmpty() ? nullptr : opened.first().first().value<LoadedMapPtr>();
}
}  // namespace

class TestMapAndSources : public QObject {
  Q_OBJECT
  QTemporaryDir tmp_;

  // The map.tmdb of `thermomap-cli run` on a short simulated corridor (made once).
  QString cliMap(QString* session_out = nullptr) {
    const QString session = tmp_.filePath("cli-session");
    const QString result = tmp_.filePath("cli-result");
    if (session_out) *session_out = session;
    if (QFile::exists(result + "/map.tmdb")) return result + "/map.tmdb";
    sim::SimOptions o;
    o.scene = "building-corridor";
    o.fast = true;
    o.duration_s = 3.0;
    o.seed = 3;
    if (sim::simulateSession(o, session.toStdString()).frames <= 50) return QString();
    QProcess cli;
    cli.start(QStringLiteral(THERMOMAP_BINARY_DIR "/app/thermomap-cli"),
              {"run", session, "--out", result, "--no-loop", "--quiet"});
    if (!cli.waitForFinished(300000) || cli.exitCode() != 0) {
      qWarning("%s", cli.readAllStandardError().constData());
      return QString();
    }
    return result + "/map.tmdb";
  }

 private slots:
  void openMapShowsKeyframesTrajectoryPointsAndLoops() {
    const QString path = tmp_.filePath("known/map.tmdb");
    writeStore(path, true);
    MainWindow w;
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    const LoadedMapPtr m = openMapIn(w, path);
    QVERIFY(m);
    QCOMPARE(w.summaryPanel()->value("Kind"), QStringLiteral("map"));
    QCOMPARE(w.summaryPanel()->value("Keyframes"), QString::number(kKeyframes));
    QCOMPARE(w.summaryPanel()->value("Loop edges"), QStringLiteral("1"));
    QCOMPARE(w.summaryPanel()->value("Session"), QStringLiteral("/nowhere/test-session"));
    MapView* v = w.mapView();
    QCOMPARE(v->pointCount(), std::size_t(kKeyframes * kPointsPerKeyframe));
    QCOMPARE(v->colourMode(), MapView::ColourMode::Temperature);
    QCOMPARE(v->keyframeCount(), std::size_t(kKeyframes));
    QCOMPARE(v->trajectoryPointCount(), std::size_t(kTrajectory));
    QCOMPARE(v->loopEdgeCount(), std::size_t(1));
    // Map points are anchored to their keyframe: world = T_world_cam(keyframe) * p_cam.
    const RunOutcomePtr out = w.exportSource();
    QVERIFY(out && out->cloud);
    QCOMPARE(out->cloud->size(), std::size_t(kKeyframes * kPointsPerKeyframe));
    const Eigen::Vector3d expect = poseAt(3.0 * 2, 0.5 * 2, 40.0) * Eigen::Vector3d(-1.0, -1.0, 4.0);
    const Eigen::Vector3f got = out->cloud->xyz[2 * kPointsPerKeyframe];
    QVERIFY2((got.cast<double>() - expect).norm() < 1e-4, qPrintable(QStringLiteral("%1 %2 %3").arg(got.x()).arg(got.y()).arg(got.z())));
    QVERIFY(std::abs(out->cloud->temp_k[1] - 290.01f) < 1e-3f);
    QVERIFY(w.actions().exportMap->isEnabled());
    // The loop edge is drawn: pixels of its colour, which a map without loops does not have.
    const QImage shot = v->grabImage();
    if (qEnvironmentVariableIsSet("TM_SHOT")) shot.save(qEnvironmentVariable("TM_SHOT"));
    const int with_loop = loopColouredPixels(shot);
    QVERIFY2(with_loop > 20, qPrintable(QString::number(with_loop)));

    const QString plain = tmp_.filePath("noloop/map.tmdb");
    writeStore(plain, false);
    QVERIFY(openMapIn(w, plain));
    QCOMPARE(v->loopEdgeCount(), std::size_t(0));
    const int without = loopColouredPixels(v->grabImage());
    QVERIFY2(without < with_loop / 4, qPrintable(QStringLiteral("%1 vs %2").arg(without).arg(with_loop)));
  }

  void badMapFileNamesItself() {
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    const QString bad = tmp_.filePath("garbage.tmdb");
    QFile f(bad);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("this is not an SQLite database, just text\n");
    f.close();
    QSignalSpy failed(w.mapDocument(), &MapDocument::failed);
    w.openPath(bad);
    QTRY_COMPARE_WITH_TIMEOUT(failed.count(), 1, 20000);
    QVERIFY2(failed.first().at(1).toString().contains("garbage.tmdb"), qPrintable(failed.first().at(1).toString()));
    QVERIFY(w.logDock()->text().contains("garbage.tmdb"));
    QCOMPARE(w.mapView()->pointCount(), std::size_t(0));
  }

  void opensTheMapThatTheCliRunWrote() {
    QString session;
    const QString map = cliMap(&session);
    QVERIFY(!map.isEmpty());
    const QString result = QFileInfo(map).absolutePath();
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    const LoadedMapPtr m = openMapIn(w, result + "/map.tmdb");
    QVERIFY(m);
    QVERIFY(w.mapView()->pointCount() > 100);
    QVERIFY(w.mapView()->keyframeCount() >= 1);
    QVERIFY(w.mapView()->trajectoryPointCount() >= 50);
    QCOMPARE(w.summaryPanel()->value("Session"), session);
    const QString shots = qEnvironmentVariable("THERMOMAP_SCREENSHOT_DIR");
    if (!shots.isEmpty()) {
      w.resize(1500, 900);
      QTest::qWait(500);
      w.saveScreenshot(QDir(shots).filePath("open-map.png"));
    }
  }

  // Open map, then File > Export > Mesh: the mesh is rebuilt from the store on the dialog's worker, the mesh
  // options change what is built, and the files parse (OBJ: every face indexes a vertex; PLY: the binary body
  // is exactly what the header declares; GLB: the container header and length).
  void exportsAMeshFromAnOpenedMap() {
    const QString map = cliMap();
    QVERIFY(!map.isEmpty());
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QVERIFY(openMapIn(w, map));
    QVERIFY(w.actions().exportMap->isEnabled());
    w.actions().exportMap->trigger();
    ExportDialog* dlg = w.findChild<ExportDialog*>("ExportDialog");
    QVERIFY(dlg);
    QTRY_VERIFY(dlg->isVisible());
    QWidget* method = dlg->findChild<QWidget*>("ExportMeshMethod");
    QVERIFY(method && !method->isVisible());  // mesh options only for meshes
    dlg->setKind(ExportDialog::Kind::Mesh);
    QVERIFY(method->isVisible());
    auto exportTo = [&](const QString& path, const MeshParams& mp) -> QString {
      dlg->setMeshParams(mp);
      dlg->setPath(path);
      QSignalSpy done(dlg, &ExportDialog::exportFinished);
      if (!dlg->startExport()) return "not started";
      if (!QTest::qWaitFor([&] { return done.count() == 1; }, 240000)) return "timeout";
      const QString r = (done.first().at(0).toBool() ? "ok: " : "failed: ") + done.first().at(1).toString();
      qInfo("export: %s", qPrintable(r));
      return r;
    };
    auto count = [](const QString& msg, const QString& what) {  // "... N vertices, M triangles ..."
      const QStringList words = msg.split(' ');
      const int i = words.indexOf(QRegularExpression(what + ",?"));
      return i > 0 ? words[i - 1].toLongLong() : -1;
    };
    // Greedy projection, default options otherwise -> OBJ.
    const QString obj = tmp_.filePath("mesh/map.obj");
    QDir().mkpath(tmp_.filePath("mesh"));
    MeshParams greedy;
    greedy.method = MeshMethod::GreedyProjection;
    const QString r1 = exportTo(obj, greedy);
    QVERIFY2(r1.startsWith("ok: wrote " + obj) && r1.contains("(greedy)"), qPrintable(r1));
    const qint64 v1 = count(r1, "vertices"), t1 = count(r1, "triangles");
    QVERIFY2(v1 > 100 && t1 > 100, qPrintable(r1));
    {
      QFile f(obj);
      QVERIFY(f.open(QIODevice::ReadOnly | QIODevice::Text));
      qint64 v = 0, faces = 0;
      bool in_range = true;
      while (!f.atEnd()) {
        const QList<QByteArray> fl = f.readLine().simplified().split(' ');
        if (fl[0] == "v") {
          ++v;
          QCOMPARE(fl.size(), 7);  // x y z r g b
        } else if (fl[0] == "f") {
          ++faces;
          QCOMPARE(fl.size(), 4);
          for (int k = 1; k < 4; ++k) {
            const qint64 idx = fl[k].split('/')[0].toLongLong();
            in_range = in_range && idx >= 1 && idx <= v1;
          }
        }
      }
      QCOMPARE(v, v1);
      QCOMPARE(faces, t1);
      QVERIFY(in_range);
    }
    // A stricter support keeps fewer vertices: the options reach the mesher. Same method as the first export
    // (the support filter is the point-based meshers'; the TSDF default ignores it, so comparing a TSDF mesh's
    // count with the greedy one's held only by chance, until the joint tracker's map had a few more vertices).
    MeshParams strict;
    strict.method = MeshMethod::GreedyProjection;
    strict.min_support = 8;
    const QString r2 = exportTo(tmp_.filePath("mesh/strict.glb"), strict);
    QVERIFY2(r2.startsWith("ok: "), qPrintable(r2));
    QVERIFY2(count(r2, "vertices") < v1, qPrintable(r1 + " / " + r2));
    {
      QFile f(tmp_.filePath("mesh/strict.glb"));
      QVERIFY(f.open(QIODevice::ReadOnly));
      const QByteArray head = f.read(12);
      QVERIFY(head.startsWith("glTF"));
      const quint32 version = qFromLittleEndian<quint32>(head.constData() + 4);
      const quint32 length = qFromLittleEndian<quint32>(head.constData() + 8);
      QCOMPARE(version, 2u);
      QCOMPARE(qint64(length), f.size());
    }
    // Poisson -> binary PLY whose size is what its header declares.
    MeshParams poisson;
    poisson.method = MeshMethod::Poisson;
    const QString ply = tmp_.filePath("mesh/poisson.ply");
    const QString r3 = exportTo(ply, poisson);
    QVERIFY2(r3.startsWith("ok: ") && r3.contains("(poisson)"), qPrintable(r3));
    {
      QFile f(ply);
      QVERIFY(f.open(QIODevice::ReadOnly));
      qint64 nv = -1, nf = -1, vertex_bytes = 0;
      QByteArray element;
      while (!f.atEnd()) {
        const QByteArray line = f.readLine().trimmed();
        const QList<QByteArray> fl = line.split(' ');
        if (fl[0] == "element") {
          element = fl[1];
          (element == "vertex" ? nv : nf) = fl[2].toLongLong();
        } else if (fl[0] == "property" && element == "vertex") {
          vertex_bytes += (fl[1] == "uchar" || fl[1] == "char") ? 1 : (fl[1] == "double" ? 8 : 4);
        } else if (fl[0] == "property" && element == "face") {
          QCOMPARE(line, QByteArray("property list uchar int vertex_indices"));
        } else if (line == "end_header") {
          break;
        }
      }
      QCOMPARE(nv, count(r3, "vertices"));
      QCOMPARE(nf, count(r3, "triangles"));
      QCOMPARE(f.size() - f.pos(), nv * vertex_bytes + nf * 13);
    }
    QVERIFY(w.logDock()->text().contains(ply));
    dlg->close();
  }

  // A handheld square walked twice in the campus scene (as the loop-closing CLI test): the live run closes
  // loops, moves the keyframes and draws the loop edges.
  void runClosesLoopsAndDrawsTheirEdges() {
    const QString dir = tmp_.filePath("loops");
    QDir().mkpath(dir);
    QFile cfg(dir + "/square.yaml");
    QVERIFY(cfg.open(QIODevice::WriteOnly));
    cfg.write("trajectory:\n  style: handheld\n"
              "  waypoints: [[96, -4, 1.55], [104, -4, 1.55], [104, 4, 1.55], [96, 4, 1.55]]\n"
              "  closed: true\n  corner_radius_m: 1.0\n  speed_mps: 1.4\n  jitter_rot_deg: 0.5\n");
    cfg.close();
    QProcess sim;
    sim.start(QStringLiteral(THERMOMAP_BINARY_DIR "/app/thermomap-cli"),
              {"simulate", "--scene", "campus-loop", "--fast", "--seed", "3", "--duration", "27", "--quiet", "--config",
               dir + "/square.yaml", "--out", dir + "/session"});
    QVERIFY(sim.waitForFinished(600000));
    QVERIFY2(sim.exitCode() == 0, sim.readAllStandardError().constData());
    MainWindow w;
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy opened(w.document(), &SessionDocument::opened);
    w.openPath(dir + "/session");
    QTRY_COMPARE_WITH_TIMEOUT(opened.count(), 1, 60000);
    const RunOutcomePtr out = thermomap::gui::testing::runToEnd(w, 300000);
    QVERIFY2(out && !out->failed, out ? out->message.c_str() : "no outcome");
    QVERIFY2(out->stats.loops >= 1, out->message.c_str());
    QCOMPARE(out->loop_edges.size(), out->stats.loops);
    QCOMPARE(w.mapView()->loopEdgeCount(), out->loop_edges.size());
    // Each edge joins two (loop-corrected) keyframe positions; after the correction a revisit's two keyframes
    // stand close together (an edge spans metres only if the correction failed).
    auto isKeyframe = [&](const Eigen::Vector3d& p) {
      for (const SE3& T : out->keyframes)
        if ((T.translation() - p).norm() < 1e-9) return true;
      return false;
    };
    for (const auto& [a, b] : out->loop_edges) {
      QVERIFY(isKeyframe(a) && isKeyframe(b));
      QVERIFY2((a - b).norm() < 5.0, qPrintable(QString::number((a - b).norm())));
    }
  }

  void bagOpensPlaysAndRuns() {
    const QString bag = tmp_.filePath("bag/corridor.bag");
    QDir().mkpath(tmp_.filePath("bag"));
    sim::SimOptions o;
    o.scene = "building-corridor";
    o.fast = true;
    o.duration_s = 3.0;
    o.seed = 2;
    o.format = "bag";
    QVERIFY(sim::simulateSession(o, bag.toStdString()).frames > 50);
    MainWindow w;
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy opened(w.document(), &SessionDocument::opened);
    QSignalSpy failed(w.document(), &SessionDocument::failed);
    w.openPath(bag);
    QTRY_VERIFY_WITH_TIMEOUT(opened.count() + failed.count() == 1, 60000);
    QVERIFY2(failed.isEmpty(), failed.isEmpty() ? "" : qPrintable(failed.first().at(1).toString()));
    QCOMPARE(w.summaryPanel()->value("Kind"), QStringLiteral("rosbag"));
    QVERIFY(w.summaryPanel()->value("Thermal frames").toInt() > 50);
    QVERIFY(w.summaryPanel()->value("Scans").toInt() >= 20);
    QCOMPARE(w.summaryPanel()->value("Calibration"), QStringLiteral("yes"));
    QVERIFY(w.actions().runPipeline->isEnabled());
    // Playback: a later frame (seek forward), then an earlier one (the bag is reopened).
    ThermalView* v = w.thermalView();
    w.playback()->seek(40);
    QTRY_VERIFY_WITH_TIMEOUT(w.playback()->position() == 40 && v->frame() && !v->overlayPoints().empty(), 30000);
    const std::int64_t t40 = v->frame()->stamp_ns;
    w.playback()->seek(5);
    QTRY_VERIFY_WITH_TIMEOUT(w.playback()->position() == 5 && v->frame() && v->frame()->stamp_ns < t40, 30000);
    QCOMPARE(v->frame()->stamp_ns, w.document()->source()->stepStamp(5));
    // The engine runs on the bag.
    const RunOutcomePtr out = thermomap::gui::testing::runToEnd(w, 120000);
    QVERIFY2(out && !out->failed, out ? out->message.c_str() : "no outcome");
    QVERIFY(out->stats.frames > 50);
    QVERIFY(w.mapView()->trajectoryPointCount() > 50);

    // The same bag alone in a folder: no calibration; the error names what was expected.
    const QString lone = tmp_.filePath("lone/corridor.bag");
    QDir().mkpath(tmp_.filePath("lone"));
    QVERIFY(QFile::copy(bag, lone));
    w.openPath(lone);
    QTRY_COMPARE_WITH_TIMEOUT(failed.count(), 1, 30000);
    const QString msg = failed.first().at(1).toString();
    QVERIFY2(msg.contains("corridor.bag") && msg.contains("calibration.yaml"), qPrintable(msg));
  }

  // A KITTI odometry folder (simulated): opens through the engine's source, plays with the overlay, the readout
  // shows intensities (8-bit non-radiometric camera), and runs.
  void kittiOpensPlaysAndRuns() {
    const QString dir = tmp_.filePath("kitti");
    sim::SimOptions o;
    o.scene = "campus-loop";
    o.fast = true;
    o.duration_s = 1.0;
    o.seed = 2;
    QVERIFY(sim::writeKittiSession(o, dir.toStdString()).frames == 10);
    MainWindow w;
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy opened(w.document(), &SessionDocument::opened);
    QSignalSpy failed(w.document(), &SessionDocument::failed);
    w.openPath(dir);
    QTRY_VERIFY_WITH_TIMEOUT(opened.count() + failed.count() == 1, 60000);
    QVERIFY2(failed.isEmpty(), failed.isEmpty() ? "" : qPrintable(failed.first().at(1).toString()));
    QCOMPARE(w.summaryPanel()->value("Kind"), QStringLiteral("kitti"));
    QCOMPARE(w.summaryPanel()->value("Thermal frames").toInt(), 10);
    QCOMPARE(w.summaryPanel()->value("Scans").toInt(), 10);
    QVERIFY(w.logDock()->text().contains("not deskewed"));
    ThermalView* v = w.thermalView();
    w.playback()->seek(5);
    QTRY_VERIFY_WITH_TIMEOUT(w.playback()->position() == 5 && v->frame() && !v->overlayPoints().empty(), 30000);
    QVERIFY(!v->temperatureCAt(100, 100));  // no temperature from an 8-bit camera
    const RunOutcomePtr out = thermomap::gui::testing::runToEnd(w, 120000);
    QVERIFY2(out && !out->failed, out ? out->message.c_str() : "no outcome");
    QCOMPARE(int(out->stats.frames), 10);
  }

  // A real pcap beside an empty thermal/ folder: not a frames folder; the window asks for one (the chooser),
  // and without an answer the pcap opens LiDAR only, the warnings naming every folder looked for.
  void pcapWithoutFramesAsksForTheFolder() {
    const QString pcap = QStringLiteral(THERMOMAP_SHARED_DATA "/velodyne/mrpt_vlp16_gps.pcap");
    if (!QFile::exists(pcap)) qFatal("missing shared test data %s", qPrintable(pcap));
    const QString dir = tmp_.filePath("pcap-and-frames");
    QDir().mkpath(dir + "/thermal");
    QVERIFY(QFile::link(pcap, dir + "/lidar.pcap"));
    MainWindow w;
    QStringList asked;
    w.setFramesFolderChooser([&](const QString& p, const QString& msg) {
      asked << p << msg;
      return QString();
    });
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QSignalSpy opened(w.document(), &SessionDocument::opened);
    w.openPath(dir + "/lidar.pcap");
    QTRY_COMPARE_WITH_TIMEOUT(opened.count(), 1, 30000);
    QTRY_COMPARE_WITH_TIMEOUT(asked.size(), 2, 10000);
    QCOMPARE(asked[0], dir + "/lidar.pcap");
    for (const QString& folder : {dir + "/lidar/", dir + "/thermal/", dir + "/frames/"})
      QVERIFY2(asked[1].contains(folder), qPrintable(asked[1]));
    const QString log = w.logDock()->text();
    QVERIFY2(log.contains(dir + "/thermal: holds no .png/.tif/.tiff files"), qPrintable(log));
    QCOMPARE(w.summaryPanel()->value("Thermal frames"), QStringLiteral("0"));
    QVERIFY(!w.actions().runPipeline->isEnabled());  // LiDAR only: nothing to track
  }

  void millionPointsKeepBoundedLevelsOfDetail() {
    MapView v;
    v.resize(640, 480);
    v.show();
    QVERIFY(QTest::qWaitForWindowExposed(&v));
    auto cloud = std::make_shared<ThermoCloud>();
    const std::size_t n = 1'000'000;
    cloud->reserve(n);
    for (std::size_t i = 0; i < n; ++i)
      cloud->push_back(Eigen::Vector3f(float(i % 1000) * 0.05f, float(i / 1000) * 0.05f, std::sin(float(i) * 1e-3f)),
                       float(280.0 + double(i % 997) * 0.02), 2);
    v.setCloud(cloud);
    QCOMPARE(v.pointCount(), n);
    QVERIFY(v.displayedPointCount() <= pointBudgets().still);
    QVERIFY(v.displayedPointCount() > 0);
    QVERIFY(!v.lodActive());
    v.simulateInteraction(true);
    QVERIFY(v.lodActive());
    QVERIFY(v.lodPointCount() > 0);
    QVERIFY(v.lodPointCount() <= pointBudgets().interactive);
    v.simulateInteraction(false);
    QVERIFY(!v.lodActive());
    // The display cloud keeps the whole cloud's colour range (quantiles of the strided sample).
    const auto r = v.scalarRange();
    QVERIFY(r.first > 280.0 - kZeroCelsiusK - 0.5 && r.second < 300.0 - kZeroCelsiusK);
    // A streamed (budgeted) display cloud is drawn as given.
    const DisplayCloudPtr streamed = makeDisplayCloud(*cloud, pointBudgets().stream);
    v.setDisplayCloud(streamed);
    QCOMPARE(v.pointCount(), n);
    QVERIFY(v.displayedPointCount() <= pointBudgets().stream);
  }

  void hiddenViewDoesNotRenderAndStreamingCoalesces() {
    MapView v;
    v.resize(400, 300);
    v.show();
    QVERIFY(QTest::qWaitForWindowExposed(&v));
    QTest::qWait(300);
    const auto before = v.renderCount();
    v.setTrajectory({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()});
    QTRY_VERIFY_WITH_TIMEOUT(v.renderCount() > before, 5000);
    // Hidden: changes are kept, nothing is rendered until it shows again.
    v.hide();
    const auto hidden = v.renderCount();
    v.setTrajectory({Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()});
    QTest::qWait(400);
    QCOMPARE(v.renderCount(), hidden);
    v.show();
    QTRY_VERIFY_WITH_TIMEOUT(v.renderCount() > hidden, 5000);
    QCOMPARE(v.trajectoryPointCount(), std::size_t(3));
    // Streaming: a burst of per-frame updates is one render.
    QTest::qWait(400);
    v.setStreaming(true);
    const auto burst = v.renderCount();
    for (int i = 0; i < 50; ++i) {
      v.setRigPose(SE3(poseAt(0.1 * i, 0, i)));
      v.setTrajectory(std::vector<Eigen::Vector3d>(std::size_t(i + 2), Eigen::Vector3d(0.1 * i, 0, 0)));
    }
    QTest::qWait(800);
    QCOMPARE(v.renderCount(), burst + 1);
    v.setStreaming(false);
  }
};

THERMOMAP_GUI_TEST_MAIN(TestMapAndSources)
#include "test_map_and_sources.moc"
