// Live sensors in the window, end to end over the real protocols: the test rig (Aravis's fake GigE camera on
// 127.0.0.1 + the session's LiDAR packets replayed over UDP on loopback) serves a short simulated session; File >
// Connect sensors lists the camera opened by address (model, serial, address, resolution, pixel format) and
// the capture interfaces, and connects; the live thermal view shows the frames with the LiDAR overlay and the
// temperatures of the frame; Record writes a session while Run live tracks and maps; the camera is killed
// (the window says which device was lost), comes back (reconnected, the recording resumes in the same
// session); the recording re-opens as a session with frames and LiDAR scans.
#include <QDialogButtonBox>
#include <QFile>
#include <QLabel>
#include <QPushButton>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTreeWidget>
#include <QComboBox>
#include <QLineEdit>
#include <QSpinBox>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <memory>

#include "gui_test_main.h"
#include "thermomap/engine/sensor_source.h"
#include "thermomap/gui/connect_dialog.h"
#include "thermomap/gui/engine_bridge.h"
#include "thermomap/gui/live_controller.h"
#include "thermomap/gui/live_ui.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/run_controller.h"
#include "thermomap/gui/thermal_view.h"
#include "thermomap/io/session.h"
#include "thermomap/sensors/session_server.h"
#include "thermomap/sim/session_sim.h"

using namespace thermomap;
using namespace thermomap::gui;

namespace {
int freeUdpPort() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t n = sizeof a;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) != 0) {
    if (fd >= 0) ::close(fd);
    return 0;
  }
  const int port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

bool anyEvent(const QSignalSpy& spy, const QString& a, const QString& b) {
  for (const auto& args : spy)
    if (args.at(0).toString().contains(a) && args.at(0).toString().contains(b)) return true;
  return false;
}
}  // namespace

class TestLive : public QObject {
  Q_OBJECT
  QTemporaryDir tmp_;
  std::string session_;
  SessionServerOptions serve_;

 private slots:
  void initTestCase() {
    QVERIFY(tmp_.isValid());
    sim::SimOptions o;
    o.scene = "campus-loop";
    o.fast = true;  // 320x256
    o.duration_s = 3.0;
    session_ = sim::simulateSession(o, tmp_.filePath("served").toStdString()).output;
    serve_.loop = true;
    serve_.lidar_data_port = freeUdpPort();
    serve_.lidar_position_port = freeUdpPort();
    QVERIFY(serve_.lidar_data_port > 0 && serve_.lidar_position_port > 0);
  }

  // Bad choices in the dialog come back as a message naming what is wrong, in the banner and the log.
  void connectFailuresNamed() {
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    LiveSensorsUi* live = w.liveSensors();
    QSignalSpy failed(live->controller(), &LiveController::connectFailed);
    LiveConnection c;
    c.camera = "127.0.0.1";
    live->connectWith(c);  // no calibration
    QTRY_VERIFY_WITH_TIMEOUT(failed.count() == 1, 10000);
    QVERIFY2(failed.last().at(0).toString().contains("calibration"), qPrintable(failed.last().at(0).toString()));
    c.camera = "127.0.0.9";  // nothing answers there
    c.calibration = session_ + "/calibration.yaml";
    live->connectWith(c);
    QTRY_VERIFY_WITH_TIMEOUT(failed.count() == 2, 20000);
    QVERIFY2(failed.last().at(0).toString().contains("127.0.0.9"), qPrintable(failed.last().at(0).toString()));
    qInfo("%s", qPrintable(failed.last().at(0).toString()));
    QVERIFY(live->banner()->isVisible() && live->banner()->text().contains("127.0.0.9"));
    QVERIFY(!live->controller()->isConnected());
    QVERIFY(!live->recordAction()->isEnabled() && !live->runLiveAction()->isEnabled());
  }

  void connectViewRecordRunLoseAndReconnect() {
    auto server = std::make_unique<SessionServer>(session_, serve_);
    MainWindow w;
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    LiveSensorsUi* live = w.liveSensors();
    QVERIFY(live);
    LiveController* ctl = live->controller();

    // --- File > Connect sensors: the dialog lists, then opens the loopback camera by address.
    live->connectAction()->trigger();
    ConnectDialog* d = live->dialog();
    QVERIFY(d);
    QSignalSpy listed(d, &ConnectDialog::listed);
    QTRY_VERIFY_WITH_TIMEOUT(listed.count() >= 1, 20000);  // broadcast discovery + capture interfaces
    bool has_lo = false;
    for (int i = 0; i < d->interfaceList()->topLevelItemCount(); ++i)
      has_lo |= d->interfaceList()->topLevelItem(i)->text(0) == QLatin1String("lo");
    QVERIFY(has_lo);
    QSignalSpy probed(d, &ConnectDialog::probed);
    d->addressEdit()->setText(QStringLiteral("127.0.0.1"));
    QTest::mouseClick(d->findChild<QPushButton*>("ProbeButton"), Qt::LeftButton);
    QTRY_VERIFY_WITH_TIMEOUT(probed.count() == 1, 15000);
    QVERIFY2(probed.first().at(1).toBool(), qPrintable(d->findChild<QLabel*>("ConnectState")->text()));
    QTreeWidgetItem* row = d->cameraList()->currentItem();
    QVERIFY(row);
    QCOMPARE(row->text(2), QStringLiteral("127.0.0.1"));   // address
    QCOMPARE(row->text(1), QStringLiteral("TM01"));        // serial
    QVERIFY(!row->text(0).isEmpty());                       // model
    QCOMPARE(row->text(3), QStringLiteral("320x256"));     // resolution
    QCOMPARE(row->text(4), QStringLiteral("Mono16"));      // pixel format
    QCOMPARE(row->text(5), QStringLiteral("from the calibration"));  // no radiometric features of its own
    // Camera settings applied on Connect (as the CLI's --pixel-format / --packet-size).
    d->pixelFormatBox()->setCurrentIndex(1);
    d->packetSizeBox()->setValue(8000);
    QCOMPARE(d->connection().pixel_format, std::string("Mono16"));
    QCOMPARE(d->connection().packet_size, 8000);
    QCOMPARE(d->connection().width, 0);   // the camera's
    QVERIFY(d->connection().packet_resend);
    d->lidarKindBox()->setCurrentIndex(0);  // UDP socket
    d->lidarBindEdit()->setText(QStringLiteral("127.0.0.1"));
    d->lidarPortBox()->setValue(serve_.lidar_data_port);
    d->lidarPositionPortBox()->setValue(serve_.lidar_position_port);
    d->calibrationEdit()->setText(QString::fromStdString(session_ + "/calibration.yaml"));
    QSignalSpy connected(ctl, &LiveController::connected);
    QSignalSpy failed(ctl, &LiveController::connectFailed);
    QSignalSpy events(ctl, &LiveController::deviceEvent);
    d->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok)->click();
    QTRY_VERIFY_WITH_TIMEOUT(connected.count() == 1 || failed.count() == 1, 20000);
    QVERIFY2(failed.isEmpty(), failed.isEmpty() ? "" : qPrintable(failed.first().at(0).toString()));
    QVERIFY(ctl->isConnected());

    // --- The live thermal view: frames with the LiDAR overlay, temperatures from the frame's counts.
    ThermalView* v = w.thermalView();
    v->setOverlayVisible(true);
    QTRY_VERIFY_WITH_TIMEOUT(v->frame() && !v->overlayPoints().empty(), 15000);
    const ThermalFramePtr frame = v->frame();
    QCOMPARE(frame->width, 320);
    QCOMPARE(frame->height, 256);
    const Radiometry& rad = v->radiometry();
    for (auto [x, y] : {std::pair{5, 7}, {160, 128}, {300, 200}}) {
      const auto t = v->temperatureCAt(x, y);
      QVERIFY(t);
      QVERIFY(std::abs(*t - (rad.countsToKelvin(frame->at(x, y)) - kZeroCelsiusK)) < 1e-3);
    }
    QTRY_VERIFY_WITH_TIMEOUT(live->statusLabel()->text().contains("frames"), 5000);
    QVERIFY(!ctl->displayLatenciesMs().empty());

    // --- Record (the counters on the toolbar), and Run live while recording.
    const QString rec_dir = tmp_.filePath("recorded");
    live->setRecordFolderChooser([rec_dir] { return rec_dir; });
    QSignalSpy rec_started(ctl, &LiveController::recordingStarted);
    QSignalSpy rec_done(ctl, &LiveController::recordingFinished);
    live->recordAction()->trigger();
    QCOMPARE(rec_started.count(), 1);
    QVERIFY(live->recordAction()->isChecked());
    QTRY_VERIFY_WITH_TIMEOUT(ctl->status().rec_frames >= 20 && ctl->status().rec_packets > 100, 15000);
    QTRY_VERIFY_WITH_TIMEOUT(live->statusLabel()->text().contains("REC"), 5000);

    QSignalSpy run_frames(w.runController()->bridge(), &EngineBridge::frameSnapshot);
    QSignalSpy run_maps(w.runController()->bridge(), &EngineBridge::mapSnapshot);
    QSignalSpy run_done(w.runController(), &RunController::runFinished);
    QVERIFY(live->runLiveAction()->isEnabled());
    live->runLiveAction()->trigger();
    QVERIFY(w.runController()->isRunning());
    auto tracked = [&] {
      return run_frames.isEmpty() ? std::size_t(0) : run_frames.last().first().value<FrameSnapshotPtr>()->stats.frames;
    };
    QTRY_VERIFY_WITH_TIMEOUT(tracked() >= 30, 30000);
    QTRY_VERIFY_WITH_TIMEOUT(!run_maps.isEmpty(), 15000);  // the map grows while running
    const MapSnapshotPtr map = run_maps.last().first().value<MapSnapshotPtr>();
    QVERIFY(map->cloud && !map->cloud->empty());
    QVERIFY(!map->keyframes.empty());
    w.actions().cancelRun->trigger();
    QTRY_VERIFY_WITH_TIMEOUT(run_done.count() == 1, 20000);
    const RunOutcomePtr outcome = run_done.first().first().value<RunOutcomePtr>();
    QVERIFY2(!outcome->failed, outcome->message.c_str());
    QVERIFY(outcome->trajectory.size() >= 30);
    double travelled = 0;
    for (std::size_t i = 1; i < outcome->trajectory.size(); ++i)
      travelled += (outcome->trajectory[i].T_world_cam.translation() - outcome->trajectory[i - 1].T_world_cam.translation()).norm();
    QVERIFY2(travelled > 0.5, qPrintable(QString::number(travelled)));  // the rig moves ~1 m/s in this scene
    QVERIFY(!live->isLiveRun());

    // --- The camera (and the LiDAR) go away: the window says which device and when, the recording stays.
    const std::uint64_t frames_before_loss = ctl->status().rec_frames;
    server.reset();
    const auto killed = std::chrono::steady_clock::now();
    QTRY_VERIFY_WITH_TIMEOUT(anyEvent(events, "camera", "lost at"), 10000);
    qInfo("camera loss reported after %.2f s",
          std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count());
    QTRY_VERIFY_WITH_TIMEOUT(live->banner()->isVisible() && live->banner()->text().contains("lost"), 5000);
    QVERIFY(live->banner()->text().contains("127.0.0.1"));
    QVERIFY(ctl->isRecording());

    // --- It comes back: reconnected, and the recording goes on in the same session.
    server = std::make_unique<SessionServer>(session_, serve_);
    QTRY_VERIFY_WITH_TIMEOUT(anyEvent(events, "camera", "reconnected"), 15000);
    QTRY_VERIFY_WITH_TIMEOUT(ctl->status().rec_frames >= frames_before_loss + 10, 15000);
    live->recordAction()->trigger();  // stop
    QTRY_VERIFY_WITH_TIMEOUT(rec_done.count() == 1, 20000);
    QVERIFY(!live->recordAction()->isChecked());

    // --- The recording re-opens as a session with frames and LiDAR scans.
    SessionReader rec(rec_dir.toStdString());
    QVERIFY(rec.frames().size() >= frames_before_loss + 10);
    QCOMPARE(rec.calibration().camera.width, 320);
    const ThermalFrame f0 = rec.readFrame(0);
    QCOMPARE(f0.width, 320);
    std::unique_ptr<SensorSource> src = SensorSource::open(rec_dir.toStdString());
    std::size_t frames = 0, scans = 0;
    SensorItem item;
    while (src->next(item)) {
      frames += item.frame ? 1 : 0;
      scans += item.scan ? 1 : 0;
    }
    QCOMPARE(frames, rec.frames().size());
    QVERIFY(scans > 5);
    QFile ev(rec_dir + "/events.csv");
    QVERIFY(ev.open(QIODevice::ReadOnly));
    const QString evs = QString::fromUtf8(ev.readAll());
    QVERIFY2(evs.contains("lost") && evs.contains("reconnected"), qPrintable(evs));

    const std::vector<double> lat = ctl->displayLatenciesMs();
    QVERIFY(!lat.empty());
    live->controller()->disconnectDevices();
    QVERIFY(!ctl->isConnected());
  }
};

THERMOMAP_GUI_TEST_MAIN(TestLive)
#include "test_live.moc"
