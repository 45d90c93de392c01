#include "thermomap/gui/live_ui.h"

#include <QAction>
#include <QDateTime>
#include <QDir>
#include <QFileDialog>
#include <QLabel>
#include <QMenu>
#include <QMenuBar>
#include <QSettings>
#include <QStatusBar>
#include <QTimer>
#include <QToolBar>
#include <QVBoxLayout>

#include "thermomap/engine/sensor_source.h"
#include "thermomap/gui/connect_dialog.h"
#include "thermomap/gui/log_dock.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/gui/preferences_dialog.h"
#include "thermomap/gui/run_controller.h"
#include "thermomap/gui/run_stats_dock.h"
#include "thermomap/gui/session_document.h"
#include "thermomap/gui/thermal_view.h"

namespace thermomap::gui {

namespace {
QMenu* menuHolding(QMenuBar* bar, QAction* a) {
  for (QAction* m : bar->actions())
    if (m->menu() && m->menu()->actions().contains(a)) return m->menu();
  return nullptr;
}

QString clockText(double s) {
  const int t = int(s);
  return QString("%1:%2").arg(t / 60, 2, 10, QChar('0')).arg(t % 60, 2, 10, QChar('0'));
}

// The last connection, remembered between sessions.
LiveConnection loadLast() {
  QSettings st;
  LiveConnection c;
  c.camera = st.value("live/camera").toString().toStdString();
  c.lidar = st.value("live/lidar", "udp:0.0.0.0:2368").toString().toStdString();
  c.lidar_position_port = st.value("live/lidar_position_port", 8308).toInt();
  c.calibration = st.value("live/calibration").toString().toStdString();
  c.width = st.value("live/width", 0).toInt();
  c.height = st.value("live/height", 0).toInt();
  c.pixel_format = st.value("live/pixel_format").toString().toStdString();
  c.frame_rate_hz = st.value("live/frame_rate_hz", 0.0).toDouble();
  c.packet_size = st.value("live/packet_size", 0).toInt();
  c.packet_resend = st.value("live/packet_resend", true).toBool();
  c.reconnect = st.value("live/reconnect", true).toBool();
  return c;
}

void saveLast(const LiveConnection& c) {
  QSettings st;
  st.setValue("live/camera", QString::fromStdString(c.camera));
  st.setValue("live/lidar", QString::fromStdString(c.lidar));
  st.setValue("live/lidar_position_port", c.lidar_position_port);
  st.setValue("live/calibration", QString::fromStdString(c.calibration));
  st.setValue("live/width", c.width);
  st.setValue("live/height", c.height);
  st.setValue("live/pixel_format", QString::fromStdString(c.pixel_format));
  st.setValue("live/frame_rate_hz", c.frame_rate_hz);
  st.setValue("live/packet_size", c.packet_size);
  st.setValue("live/packet_resend", c.packet_resend);
  st.setValue("live/reconnect", c.reconnect);
}
}  // namespace

LiveSensorsUi::LiveSensorsUi(MainWindow* window) : QObject(window), w_(window), live_(new LiveController(this)) {
  setObjectName("LiveSensors");
  connect_ = new QAction(QIcon(QStringLiteral(":/icons/camera.svg")), tr("Connect &sensors..."), this);
  connect_->setObjectName("ConnectSensorsAction");
  connect_->setToolTip(tr("Connect a GigE Vision thermal camera and a live Velodyne"));
  disconnect_ = new QAction(tr("&Disconnect sensors"), this);
  disconnect_->setObjectName("DisconnectSensorsAction");
  record_ = new QAction(tr("Record"), this);
  record_->setObjectName("RecordAction");
  record_->setCheckable(true);
  record_->setToolTip(tr("Record the live sensors into a session folder"));
  run_live_ = new QAction(QIcon(QStringLiteral(":/icons/run.svg")), tr("Run &live"), this);
  run_live_->setObjectName("RunLiveAction");
  run_live_->setToolTip(tr("Track and map the live sensors (while recording, if Record is on)"));

  const WindowActions& a = w_->actions();
  if (QMenu* file = menuHolding(w_->menuBar(), a.exportMap)) {
    file->insertAction(a.exportMap, connect_);
    file->insertAction(a.exportMap, disconnect_);
    file->insertAction(a.exportMap, record_);
    file->insertSeparator(a.exportMap);
  }
  if (QMenu* run = menuHolding(w_->menuBar(), a.runPipeline)) run->insertAction(a.cancelRun, run_live_);

  w_->addToolBarBreak();  // its own row: the counters need the width
  toolbar_ = w_->addToolBar(tr("Live sensors"));
  toolbar_->setObjectName("LiveToolBar");
  toolbar_->addAction(connect_);
  toolbar_->addAction(record_);
  toolbar_->addAction(run_live_);
  status_ = new QLabel(toolbar_);
  status_->setObjectName("LiveStatusLabel");
  status_->setText(tr("no sensors"));
  toolbar_->addWidget(status_);

  banner_ = new QLabel(w_);
  banner_->setObjectName("DeviceBanner");
  banner_->setWordWrap(true);
  banner_->setMargin(6);
  banner_->hide();
  if (auto* layout = qobject_cast<QVBoxLayout*>(w_->centralWidget()->layout())) layout->insertWidget(0, banner_);
  banner_timer_ = new QTimer(this);
  banner_timer_->setSingleShot(true);
  connect(banner_timer_, &QTimer::timeout, banner_, &QWidget::hide);

  connect(connect_, &QAction::triggered, this, &LiveSensorsUi::showConnectDialog);
  connect(disconnect_, &QAction::triggered, this, [this] {
    if (live_run_) w_->runController()->cancel();
    live_->disconnectDevices();
  });
  connect(record_, &QAction::triggered, this, &LiveSensorsUi::setRecording);
  connect(run_live_, &QAction::triggered, this, &LiveSensorsUi::runLive);

  // Live frames: the same composed snapshots (palette, range, LiDAR overlay) as playback and runs.
  EngineBridge* bridge = live_->bridge();
  auto pushSettings = [this] { live_->bridge()->setThermalSettings(w_->thermalView()->displaySettings()); };
  connect(w_->thermalView(), &ThermalView::displaySettingsChanged, this, pushSettings);
  pushSettings();
  connect(bridge, &EngineBridge::frameSnapshot, this, [this](const FrameSnapshotPtr& s) {
    if (live_run_) return;  // the tracker's snapshots show the frames now
    if (s->image)
      w_->thermalView()->setImage(s->image);
    else
      w_->thermalView()->setFrame(s->frame, s->overlay);
    w_->thermalView()->setTrackedPixels({});
    live_->noteShown(s->frame.get());
  });
  connect(w_->runController()->bridge(), &EngineBridge::frameSnapshot, this, [this](const FrameSnapshotPtr& s) {
    if (live_run_ && s->frame) live_->noteShown(s->frame.get());
  });

  connect(live_, &LiveController::connected, this, [this](const QString& d) {
    w_->thermalView()->setRadiometry(live_->radiometry());
    w_->logDock()->appendInfo(tr("connected: %1").arg(d));
    w_->statusBar()->showMessage(tr("Connected: %1").arg(d), 10000);
    w_->setWindowTitle(tr("ThermoMap - live"));
    updateActions();
  });
  connect(live_, &LiveController::connectFailed, this, [this](const QString& reason) {
    w_->logDock()->append(QtCriticalMsg, tr("cannot connect the sensors: %1").arg(reason));
    w_->statusBar()->showMessage(tr("Cannot connect: %1").arg(reason), 15000);
    banner_->setStyleSheet("background:#7a1f1f;color:white;");
    banner_->setText(tr("Cannot connect the sensors: %1").arg(reason));
    banner_->show();
    banner_timer_->start(15000);
    updateActions();
  });
  connect(live_, &LiveController::disconnected, this, [this] {
    w_->logDock()->appendInfo(tr("sensors disconnected"));
    status_->setText(tr("no sensors"));
    updateActions();
  });
  connect(live_, &LiveController::deviceEvent, this, &LiveSensorsUi::onDeviceEvent);
  connect(live_, &LiveController::statusChanged, this, &LiveSensorsUi::onStatus);
  connect(live_, &LiveController::recordingStarted, this, [this](const QString& dir) {
    w_->logDock()->appendInfo(tr("recording into %1").arg(dir));
    updateActions();
  });
  connect(live_, &LiveController::recordingFinished, this, [this](const QString& dir, const QString& summary) {
    w_->logDock()->appendInfo(tr("recorded %1: %2").arg(dir, summary));
    w_->statusBar()->showMessage(tr("Recorded %1: %2").arg(dir, summary), 15000);
    updateActions();
  });
  connect(live_, &LiveController::recordingFailed, this, [this](const QString& reason) {
    w_->logDock()->append(QtCriticalMsg, tr("recording: %1").arg(reason));
    w_->statusBar()->showMessage(tr("Recording: %1").arg(reason), 15000);
    updateActions();
  });
  connect(a.cancelRun, &QAction::triggered, this, [this] {
    if (live_run_) live_->endRun();  // the run's source returns at once, even with both devices silent
  });
  connect(w_->runController(), &RunController::runFinished, this, [this] {
    if (!live_run_) return;
    live_run_ = false;
    live_->endRun();
    updateActions();
  });
  updateActions();
}

LiveSensorsUi::~LiveSensorsUi() = default;

void LiveSensorsUi::shutdown() {
  live_->endRun();
  live_->disconnectDevices();
}

void LiveSensorsUi::updateActions() {
  const bool on = live_->isConnected();
  const bool running = w_->runController()->isRunning();
  disconnect_->setEnabled(on || live_->isConnecting());
  record_->setEnabled(on);
  record_->setChecked(live_->isRecording());
  record_->setText(live_->isRecording() ? tr("Stop recording") : tr("Record"));
  run_live_->setEnabled(on && !running);
  connect_->setEnabled(!live_->isConnecting());
}

void LiveSensorsUi::showConnectDialog() {
  if (dialog_) {
    dialog_->raise();
    return;
  }
  dialog_ = new ConnectDialog(w_);
  dialog_->setAttribute(Qt::WA_DeleteOnClose);
  dialog_->setConnection(loadLast());
  connect(dialog_, &QDialog::accepted, this, [this] { connectWith(dialog_->connection()); });
  connect(dialog_, &QObject::destroyed, this, [this] { dialog_ = nullptr; });
  dialog_->open();
  dialog_->refresh();
}

void LiveSensorsUi::connectWith(const LiveConnection& c) {
  if (live_run_) w_->runController()->cancel();
  // A recording being played would mix with the live view: live input replaces it.
  if (w_->document()->source()) w_->document()->close();
  saveLast(c);
  w_->logDock()->appendInfo(tr("connecting camera '%1', LiDAR '%2' ...")
                                .arg(QString::fromStdString(c.camera), QString::fromStdString(c.lidar)));
  w_->statusBar()->showMessage(tr("Connecting the sensors ..."));
  banner_->hide();
  live_->connectDevices(c);
  updateActions();
}

void LiveSensorsUi::setRecording(bool on) {
  if (!on) {
    live_->stopRecording();
    updateActions();
    return;
  }
  QString dir;
  if (choose_folder_) {
    dir = choose_folder_();
  } else {
    const QString base = QDir::homePath() + "/session-" + QDateTime::currentDateTime().toString("yyyyMMdd-HHmmss");
    dir = QFileDialog::getSaveFileName(w_, tr("Record into a new session folder"), base);
  }
  QString error;
  if (dir.isEmpty() || !live_->startRecording(dir, &error)) {
    if (!error.isEmpty()) {
      w_->logDock()->append(QtCriticalMsg, tr("cannot record: %1").arg(error));
      w_->statusBar()->showMessage(tr("Cannot record: %1").arg(error), 15000);
    }
  }
  updateActions();
}

void LiveSensorsUi::runLive() {
  RunController* run = w_->runController();
  if (!live_->isConnected() || run->isRunning()) return;
  RunOptions opt;
  opt.parameters = PreferencesDialog::pipelineOverrides();
  opt.speed = 0;  // the devices pace the stream
  opt.source = std::shared_ptr<SensorSource>(live_->runSource());
  if (!opt.source) return;
  w_->mapView()->clearAll();
  w_->runStatsDock()->reset();
  w_->runStatsDock()->show();
  w_->mapView()->setStreaming(true);
  live_run_ = true;
  if (!run->start("live", opt)) {
    live_run_ = false;
    live_->endRun();
    w_->mapView()->setStreaming(false);
    return;
  }
  w_->logDock()->appendInfo(tr("live run started on %1").arg(live_->description()));
  w_->actions().runPipeline->setEnabled(false);
  w_->actions().cancelRun->setEnabled(true);
  updateActions();
}

void LiveSensorsUi::onStatus(const LiveStatus& s) {
  QString t;
  if (s.recording)
    t += tr("\u25cf REC %1 | ").arg(clockText(s.recording_s));
  else
    t += s.running ? tr("LIVE RUN | ") : tr("LIVE | ");
  if (s.has_camera)
    t += tr("frames %1 (%2 fps) incomplete %3 dropped %4%5")
             .arg(s.frames)
             .arg(s.fps, 0, 'f', 1)
             .arg(s.incomplete)
             .arg(s.dropped)
             .arg(s.camera_connected ? QString() : tr(" LOST"));
  if (s.has_lidar)
    t += tr(" | packets %1 lost %2 bad %3 %4 rpm").arg(s.packets).arg(s.packets_lost).arg(s.packets_bad).arg(s.rpm, 0, 'f', 0);
  if (s.recording)
    t += tr(" | rec %1 frames, %2 packets, drops %3, %4 MB%5")
             .arg(s.rec_frames)
             .arg(s.rec_packets)
             .arg(s.rec_drops)
             .arg(s.rec_mb, 0, 'f', 1)
             .arg(s.rec_failed ? tr(" DISK ERROR") : QString());
  status_->setText(t);
  status_->setStyleSheet(s.recording ? "color:#c00000;font-weight:bold;" : "");
}

void LiveSensorsUi::onDeviceEvent(const QString& text, bool ok) {
  w_->logDock()->append(ok ? QtInfoMsg : QtWarningMsg, text);
  w_->statusBar()->showMessage(text, ok ? 8000 : 0);
  banner_->setText(ok ? text : tr("Device lost: %1 (what was recorded is kept; waiting for it to come back)").arg(text));
  banner_->setStyleSheet(ok ? "background:#1f5f2a;color:white;" : "background:#7a1f1f;color:white;font-weight:bold;");
  banner_->show();
  if (ok)
    banner_timer_->start(8000);
  else
    banner_timer_->stop();
}

}  // namespace thermomap::gui
