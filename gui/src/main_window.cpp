#include "thermomap/gui/main_window.h"

#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QDir>
#include <QDockWidget>
#include <QDragEnterEvent>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QPainter>
#include <QPushButton>
#include <QSettings>
#include <QSplitter>
#include <QStatusBar>
#include <QTimer>
#include <QToolBar>
#include <QVBoxLayout>

#include "thermomap/buildinfo/build_info.h"
#include "thermomap/gui/calib_wizard.h"
#include "thermomap/gui/engine_bridge.h"
#include "thermomap/gui/export_dialog.h"
#include "thermomap/gui/live_ui.h"
#include "thermomap/gui/log_dock.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/gui/playback_controller.h"
#include "thermomap/gui/player_bar.h"
#include "thermomap/gui/preferences_dialog.h"
#include "thermomap/gui/recent_files.h"
#include "thermomap/gui/run_controller.h"
#include "thermomap/gui/run_stats_dock.h"
#include "thermomap/gui/session_document.h"
#include "thermomap/gui/session_summary_panel.h"
#include "thermomap/gui/thermal_panel.h"
#include "thermomap/gui/thermal_view.h"

namespace thermomap::gui {

MainWindow::MainWindow(QWidget* parent)
    : QMainWindow(parent),
      actions_(createWindowActions(this)),
      document_(new SessionDocument(this)),
      map_document_(new MapDocument(this)),
      playback_(new PlaybackController(this)),
      run_(new RunController(this)) {
  setObjectName("MainWindow");
  setWindowTitle(QStringLiteral("ThermoMap"));
  setWindowIcon(QIcon(QStringLiteral(":/icons/thermomap.svg")));
  setAcceptDrops(true);
  setDockNestingEnabled(true);

  // Central area: thermal view | map view, player below.
  auto* central = new QWidget(this);
  auto* layout = new QVBoxLayout(central);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->setSpacing(0);
  split_ = new QSplitter(Qt::Horizontal, central);
  split_->setObjectName("ViewSplitter");
  thermal_ = new ThermalPanel(split_);
  map_ = new MapView(split_);
  split_->addWidget(thermal_);
  split_->addWidget(map_);
  split_->setStretchFactor(0, 1);
  split_->setStretchFactor(1, 1);
  layout->addWidget(split_, 1);
  player_ = new PlayerBar(playback_, actions_.play, actions_.stepBack, actions_.stepForward, central);
  layout->addWidget(player_);
  setCentralWidget(central);

  readout_ = new QLabel(this);
  readout_->setObjectName("CursorReadout");
  readout_->setMinimumWidth(300);
  statusBar()->addPermanentWidget(readout_);
  connect(thermalView(), &ThermalView::cursorReadout, readout_, &QLabel::setText);

  buildDocks();
  buildInspection();
  buildMenus();
  buildToolBar();
  connectSession();
  connectRun();
  live_ = new LiveSensorsUi(this);
  restoreLayout();
  statusBar()->showMessage(tr("Open a session (File > Open, or drop it on the window)"));
}

MainWindow::~MainWindow() { live_->shutdown(); }  // before the run controller joins its worker

ThermalView* MainWindow::thermalView() const { return thermal_->view(); }

void MainWindow::buildDocks() {
  auto* summaryDock = new QDockWidget(tr("Session"), this);
  summaryDock->setObjectName("SessionDock");
  summary_ = new SessionSummaryPanel(summaryDock);
  summaryDock->setWidget(summary_);
  addDockWidget(Qt::LeftDockWidgetArea, summaryDock);

  log_ = new LogDock(this);
  addDockWidget(Qt::BottomDockWidgetArea, log_);

  stats_ = new RunStatsDock(this);
  addDockWidget(Qt::RightDockWidgetArea, stats_);
  buildAnomalies();
}

void MainWindow::buildMenus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  file->addAction(actions_.openSession);
  file->addAction(actions_.openFolder);
  file->addAction(actions_.openMap);
  QMenu* recentMenu = file->addMenu(tr("Open &recent"));
  recentMenu->setObjectName("RecentMenu");
  recent_ = new RecentFiles(recentMenu, this);
  connect(recent_, &RecentFiles::openRequested, this, &MainWindow::openPath);
  file->addAction(actions_.closeSession);
  file->addSeparator();
  file->addAction(actions_.exportMap);
  file->addAction(actions_.exportReport);
  file->addAction(actions_.saveScreenshot);
  file->addSeparator();
  file->addAction(actions_.quit);

  QMenu* play = menuBar()->addMenu(tr("&Playback"));
  play->addAction(actions_.play);
  play->addAction(actions_.stepBack);
  play->addAction(actions_.stepForward);

  QMenu* run = menuBar()->addMenu(tr("&Run"));
  run->addAction(actions_.runPipeline);
  run->addAction(actions_.cancelRun);

  QMenu* view = menuBar()->addMenu(tr("&View"));
  view->addAction(actions_.followCamera);
  view->addAction(actions_.resetView);
  view->addAction(actions_.showMesh);
  view->addSeparator();
  for (QDockWidget* dock : findChildren<QDockWidget*>()) view->addAction(dock->toggleViewAction());

  QMenu* tools = menuBar()->addMenu(tr("&Tools"));
  tools->addAction(actions_.calibrateRig);
  tools->addSeparator();
  tools->addAction(actions_.preferences);

  QMenu* help = menuBar()->addMenu(tr("&Help"));
  help->addAction(actions_.about);

  connect(actions_.openSession, &QAction::triggered, this, &MainWindow::chooseSession);
  connect(actions_.openFolder, &QAction::triggered, this, &MainWindow::chooseFolder);
  connect(actions_.openMap, &QAction::triggered, this, &MainWindow::chooseMap);
  connect(actions_.closeSession, &QAction::triggered, document_, &SessionDocument::close);
  connect(actions_.quit, &QAction::triggered, this, &QWidget::close);
  connect(actions_.saveScreenshot, &QAction::triggered, this, &MainWindow::chooseScreenshot);
  connect(actions_.about, &QAction::triggered, this, &MainWindow::showAbout);
  connect(actions_.preferences, &QAction::triggered, this, &MainWindow::showPreferences);
  connect(actions_.exportMap, &QAction::triggered, this, &MainWindow::showExport);
  connect(actions_.calibrateRig, &QAction::triggered, this, &MainWindow::showCalibrationWizard);
  connect(actions_.followCamera, &QAction::toggled, map_, &MapView::setFollow);
  connect(actions_.resetView, &QAction::triggered, this, [this] {
    actions_.followCamera->setChecked(false);
    map_->resetView();
  });
  for (QAction* a : {actions_.play, actions_.stepBack, actions_.stepForward, actions_.closeSession})
    a->setEnabled(false);
  actions_.runPipeline->setEnabled(false);
  actions_.exportMap->setEnabled(false);
}

void MainWindow::buildToolBar() {
  QToolBar* tb = addToolBar(tr("Main"));
  tb->setObjectName("MainToolBar");
  tb->setIconSize(QSize(22, 22));
  tb->addAction(actions_.openSession);
  tb->addSeparator();
  tb->addAction(actions_.runPipeline);
  tb->addAction(actions_.cancelRun);
  tb->addSeparator();
  tb->addAction(actions_.followCamera);
  tb->addAction(actions_.resetView);
  tb->addSeparator();
  tb->addAction(actions_.exportMap);
  tb->addAction(actions_.saveScreenshot);
  tb->addAction(actions_.preferences);
}

void MainWindow::connectSession() {
  connect(document_, &SessionDocument::opening, this, [this](const QString& path) {
    summary_->showOpening(path);
    log_->appendInfo(tr("opening %1").arg(path));
    statusBar()->showMessage(tr("Opening %1 ...").arg(path));
  });
  connect(document_, &SessionDocument::failed, this, [this](const QString& path, const QString& msg) {
    summary_->showError(path, msg);
    log_->append(QtCriticalMsg, msg);
    statusBar()->showMessage(tr("Cannot open %1").arg(QFileInfo(path).fileName()), 10000);
  });
  connect(document_, &SessionDocument::opened, this, &MainWindow::onOpened);
  connect(map_document_, &MapDocument::opening, this, [this](const QString& path) {
    summary_->showOpening(path);
    log_->appendInfo(tr("opening map %1").arg(path));
    statusBar()->showMessage(tr("Opening map %1 ...").arg(path));
  });
  connect(map_document_, &MapDocument::failed, this, [this](const QString& path, const QString& msg) {
    summary_->showError(path, msg);
    log_->append(QtCriticalMsg, msg);
    statusBar()->showMessage(tr("Cannot open %1").arg(QFileInfo(path).fileName()), 10000);
  });
  connect(map_document_, &MapDocument::opened, this, &MainWindow::onMapOpened);
  connect(actions_.showMesh, &QAction::toggled, this, [this](bool on) {
    if (on) map_document_->buildMesh();
    else map_->setTexturedMesh(nullptr);
  });
  connect(map_document_, &MapDocument::meshReady, this, [this](const TexturedMeshPtr& m) {
    if (actions_.showMesh->isChecked()) map_->setTexturedMesh(m);
  });
  connect(document_, &SessionDocument::closed, this, [this] {
    playback_->setSource(nullptr);
    summary_->clear();
    thermalView()->clear();
    map_->clearAll();
    setWindowTitle(QStringLiteral("ThermoMap"));
    for (QAction* a : {actions_.play, actions_.stepBack, actions_.stepForward, actions_.closeSession})
      a->setEnabled(false);
    actions_.runPipeline->setEnabled(false);
  });
  connect(playback_, &PlaybackController::stepReady, this, &MainWindow::onStep);
  connect(playback_, &PlaybackController::loadFailed, this, [this](const QString& msg) {
    log_->append(QtCriticalMsg, msg);
    statusBar()->showMessage(msg, 10000);
  });
  connectColourScale();  // main_window_colour.cpp
}

void MainWindow::connectRun() {
  EngineBridge* bridge = run_->bridge();
  connect(actions_.runPipeline, &QAction::triggered, this, &MainWindow::startRun);
  connect(actions_.cancelRun, &QAction::triggered, run_, &RunController::cancel);
  connect(bridge, &EngineBridge::logMessage, log_, &LogDock::append);
  // The bridge composes live frames with the thermal view's settings (off the GUI thread).
  auto pushSettings = [this] {
    run_->bridge()->setThermalSettings(thermalView()->displaySettings());
    playback_->setThermalSettings(thermalView()->displaySettings());
  };
  connect(thermalView(), &ThermalView::displaySettingsChanged, this, pushSettings);
  pushSettings();
  connect(bridge, &EngineBridge::frameSnapshot, this, [this](const FrameSnapshotPtr& s) {
    if (s->image)
      thermalView()->setImage(s->image);
    else
      thermalView()->setFrame(s->frame, s->overlay);
    std::vector<QPointF> tracked;
    tracked.reserve(s->tracked_pixels.size());
    for (const auto& p : s->tracked_pixels) tracked.emplace_back(p.x(), p.y());
    thermalView()->setTrackedPixels(std::move(tracked));
    map_->setTrajectory(s->trajectory);
    map_->setRigPose(s->T_world_cam);
    showAlignedGroundTruth(*s);
    stats_->showStats(s->stats, run_->bridge()->droppedFrames());
  });
  connect(bridge, &EngineBridge::mapSnapshot, this, [this](const MapSnapshotPtr& s) {
    if (!run_->isRunning()) return;  // a live map retried after the outcome (the final map) was shown
    if (s->display)
      map_->setDisplayCloud(s->display);
    else if (s->cloud)
      map_->setCloud(s->cloud);
    map_->setKeyframes(s->keyframes);
    map_->setLoopEdges(s->loop_edges);
  });
  connect(run_, &RunController::runFinished, this, [this](const RunOutcomePtr& o) {
    const QString msg = QString::fromStdString(o->message);
    if (o->failed) {
      log_->append(QtCriticalMsg, tr("run failed: %1").arg(msg));
      stats_->showOutcome(tr("failed"));
      QMessageBox::warning(this, tr("Run"), msg);
    } else {
      log_->appendInfo(tr("run %1 (%2 s wall)").arg(msg).arg(o->wall_s, 0, 'f', 1));
      stats_->showOutcome(o->cancelled ? tr("cancelled: %1 frames").arg(o->stats.frames)
                                       : tr("done: %1 frames").arg(o->stats.frames));
      if (o->display)
        map_->setDisplayCloud(o->display, o->display_lod);
      else if (o->cloud)
        map_->setCloud(o->cloud);
      map_->setKeyframes(o->keyframes);
      map_->setLoopEdges(o->loop_edges);
      inspectOutcome(o);
      std::vector<Eigen::Vector3d> traj;
      traj.reserve(o->trajectory.size());
      for (const TimedPose& p : o->trajectory) traj.push_back(p.T_world_cam.translation());
      if (!traj.empty()) map_->setTrajectory(traj);  // loop-corrected
      stats_->showStats(o->stats, run_->bridge()->droppedFrames());
    }
    map_->setStreaming(false);
    actions_.cancelRun->setEnabled(false);
    actions_.runPipeline->setEnabled(canRun());
    if (!o->failed) export_outcome_ = o;
    actions_.exportMap->setEnabled(export_outcome_ && export_outcome_->cloud && !export_outcome_->cloud->empty());
    for (QAction* a : {actions_.play, actions_.stepBack, actions_.stepForward}) a->setEnabled(playback_->stepCount() > 0);
    statusBar()->showMessage(msg, 10000);
  });
  connect(player_->speedBox(), qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this](int i) { run_->setSpeed(PlayerBar::speedAt(i)); });
}

void MainWindow::showAlignedGroundTruth(const FrameSnapshot& s) {
  const auto& src = document_->source();
  if (gt_aligned_ || !src || src->groundTruth().empty() || !s.frame) return;
  // The estimate starts at its own origin: express the ground truth in the estimate's frame by matching
  // the first tracked pose (what evo's "origin alignment" does).
  const std::optional<SE3> gt_first = src->groundTruthAt(s.frame->stamp_ns);
  if (!gt_first) return;
  const SE3 align = s.T_world_cam * gt_first->inverse();
  std::vector<Eigen::Vector3d> gt;
  gt.reserve(src->groundTruth().size());
  for (const TumPose& p : src->groundTruth()) gt.push_back(align * Eigen::Vector3d(p.tx, p.ty, p.tz));
  map_->setGroundTruth(gt);
  gt_aligned_ = true;
}

bool MainWindow::canRun() const {
  const auto& src = document_->source();
  // Enabled too when something is missing that the user can supply (a pcap's calibration): Run then says what.
  return src && !run_->isRunning() && (!src->runPath().empty() || !src->runBlocker().empty()) && src->stepCount() > 0;
}

void MainWindow::startRun() {
  if (!canRun()) return;
  if (const auto& src = document_->source(); !src->runBlocker().empty()) {
    const QString msg = tr("cannot run: %1").arg(QString::fromStdString(src->runBlocker()));
    log_->append(QtCriticalMsg, msg);
    statusBar()->showMessage(msg, 15000);
    return;
  }
  playback_->pause();
  RunOptions opt;
  opt.parameters = PreferencesDialog::pipelineOverrides();
  opt.speed = PlayerBar::speedAt(player_->speedBox()->currentIndex());
  map_->clearAll();
  const auto& src = document_->source();
  opt.frames_dir = src->framesDir();
  opt.calibration = src->calibrationPath();
  gt_aligned_ = false;  // shown once the first estimated pose anchors it
  stats_->reset();
  stats_->show();
  stats_clock_.invalidate();
  map_->setStreaming(true);
  if (!run_->start(src->runPath(), opt)) {
    map_->setStreaming(false);
    return;
  }
  log_->appendInfo(tr("run started on %1").arg(QString::fromStdString(src->path())));
  actions_.runPipeline->setEnabled(false);
  actions_.cancelRun->setEnabled(true);
  actions_.exportMap->setEnabled(false);
  for (QAction* a : {actions_.play, actions_.stepBack, actions_.stepForward}) a->setEnabled(false);
}

void MainWindow::openPath(const QString& path) {
  if (path.isEmpty()) return;
  const QString p = QDir::cleanPath(QFileInfo(path).absoluteFilePath());
  if (p.endsWith(QLatin1String(".tmdb"), Qt::CaseInsensitive)) {
    openMap(p);
    return;
  }
  document_->open(p);
}

void MainWindow::openPcapWithFrames(const QString& pcap, const QString& frames_dir) {
  if (pcap.isEmpty() || frames_dir.isEmpty()) return;
  document_->open(QDir::cleanPath(QFileInfo(pcap).absoluteFilePath()),
                  QDir::cleanPath(QFileInfo(frames_dir).absoluteFilePath()));
}

void MainWindow::askForFrames(const QString& pcap, const QString& message) {
  auto* box = new QMessageBox(QMessageBox::Question, tr("Thermal frames"), message, QMessageBox::NoButton, this);
  box->setObjectName("FramesFolderQuestion");
  box->setAttribute(Qt::WA_DeleteOnClose);
  QPushButton* choose = box->addButton(tr("Choose folder..."), QMessageBox::AcceptRole);
  box->addButton(tr("LiDAR only"), QMessageBox::RejectRole);
  connect(choose, &QPushButton::clicked, this, [this, pcap] {
    const QString dir = QFileDialog::getExistingDirectory(
        this, tr("Folder of 16-bit frames for %1").arg(QFileInfo(pcap).fileName()), QFileInfo(pcap).absolutePath());
    if (!dir.isEmpty()) openPcapWithFrames(pcap, dir);
  });
  box->open();  // window-modal look, but the event loop is not blocked
}

void MainWindow::openMap(const QString& path) {
  if (run_->isRunning()) {
    log_->appendWarning(tr("a run is active: cancel it before opening a map"));
    return;
  }
  map_document_->open(QDir::cleanPath(QFileInfo(path).absoluteFilePath()));
}

void MainWindow::onMapOpened(const LoadedMapPtr& m) {
  // A map replaces what the views show; the session (if any) stays open for playback and runs.
  playback_->pause();
  const QString path = QString::fromStdString(m->path);
  summary_->showRows(QFileInfo(path).fileName(), m->rows);
  recent_->add(path);
  setWindowTitle(QStringLiteral("%1 - ThermoMap").arg(QFileInfo(path).fileName()));
  map_->clearAll();
  if (m->display) map_->setDisplayCloud(m->display, m->display_lod);
  map_->setTrajectory(m->trajectory);
  map_->setKeyframes(m->outcome->keyframes);
  map_->setLoopEdges(m->loop_edges);
  map_->resetView();
  inspectOutcome(m->outcome);
  actions_.showMesh->setChecked(false);
  actions_.showMesh->setEnabled(true);
  export_outcome_ = m->outcome;
  actions_.exportMap->setEnabled(m->outcome->cloud && !m->outcome->cloud->empty());
  log_->appendInfo(tr("opened map %1: %2 keyframes, %3 map points, %4 loop edges")
                       .arg(path)
                       .arg(m->outcome->keyframes.size())
                       .arg(m->outcome->cloud ? m->outcome->cloud->size() : 0)
                       .arg(m->loop_edges.size()));
  statusBar()->showMessage(tr("Opened map %1").arg(QFileInfo(path).fileName()), 5000);
}

void MainWindow::onOpened(const std::shared_ptr<SessionSource>& src) {
  const SessionSummary& s = src->summary();
  summary_->showSummary(s);
  recent_->add(QString::fromStdString(s.path));
  setWindowTitle(QStringLiteral("%1 - ThermoMap").arg(QString::fromStdString(s.name)));
  log_->appendInfo(tr("opened %1: %2 %3 frames, %4 %5 scans, %6 s")
                       .arg(QString::fromStdString(s.path), QString::fromStdString(s.thermal_model))
                       .arg(s.thermal_frames)
                       .arg(QString::fromStdString(s.lidar_model))
                       .arg(s.scans)
                       .arg(s.duration_s, 0, 'f', 2));
  for (const auto& w : s.warnings) log_->appendWarning(QString::fromStdString(w));
  thermalView()->clear();
  if (src->radiometry()) thermalView()->setRadiometry(*src->radiometry());
  thermalView()->setRadiometric(!src->calibration() || src->calibration()->radiometric);
  map_->clearAll();
  if (!src->groundTruth().empty()) {
    std::vector<Eigen::Vector3d> gt;
    gt.reserve(src->groundTruth().size());
    for (const TumPose& p : src->groundTruth()) gt.emplace_back(p.tx, p.ty, p.tz);
    map_->setGroundTruth(gt);
  }
  playback_->setSource(src);
  const bool steps = src->stepCount() > 0;
  for (QAction* a : {actions_.play, actions_.stepBack, actions_.stepForward}) a->setEnabled(steps);
  actions_.closeSession->setEnabled(true);
  actions_.runPipeline->setEnabled(canRun());
  actions_.runPipeline->setStatusTip(QString::fromStdString(src->runBlocker()));
  statusBar()->showMessage(tr("Opened %1").arg(QString::fromStdString(s.name)), 5000);
  if (!src->framesMissing().empty()) {
    // A bare pcap with no frames folder beside it: ask for one (after this slot returns).
    const QString pcap = QString::fromStdString(s.path), msg = QString::fromStdString(src->framesMissing());
    QTimer::singleShot(0, this, [this, pcap, msg] {
      const auto& cur = document_->source();
      if (!cur || cur->path() != pcap.toStdString()) return;  // something else was opened meanwhile
      if (!frames_chooser_) {
        askForFrames(pcap, msg);  // modeless: nothing waits for the answer
        return;
      }
      const QString dir = frames_chooser_(pcap, msg);
      if (!dir.isEmpty()) openPcapWithFrames(pcap, dir);
    });
  }
}

void MainWindow::onStep(const PlaybackStepPtr& step) {
  if (run_->isRunning()) return;  // the run owns the views
  shown_stamp_ns_ = step->frame ? step->stamp_ns : -1;
  if (step->image)
    thermalView()->setImage(step->image);  // composed by the loading worker
  else
    thermalView()->showStep(step);
  const auto& src = playback_->source();
  if (!src) return;
  // Raw playback: the scan of this step, placed with the ground truth when the session has one.
  std::optional<SE3> T_world_cam = src->groundTruthAt(step->stamp_ns);
  std::optional<SE3> T_world_lidar;
  if (T_world_cam && src->calibration()) T_world_lidar = *T_world_cam * src->calibration()->T_cam_lidar.inverse();
  map_->showScan(step->scan, T_world_lidar);
  map_->setRigPose(T_world_cam);
}

void MainWindow::chooseSession() {
  const QString dir = QSettings().value("dialogs/openDir", QDir::homePath()).toString();
  const QString path = QFileDialog::getOpenFileName(
      this, tr("Open session"), dir,
      tr("Sessions and maps (session.yaml *.pcap *.bag *.tmdb *.seq *.csq *.fff *.jpg);;LiDAR capture (*.pcap);;ROS bag (*.bag);;FLIR recording (*.seq *.csq *.fff *.jpg);;ThermoMap map (*.tmdb);;All files (*)"));
  if (path.isEmpty()) return;
  QSettings().setValue("dialogs/openDir", QFileInfo(path).absolutePath());
  // Picking a session.yaml opens its folder.
  openPath(QFileInfo(path).fileName() == "session.yaml" ? QFileInfo(path).absolutePath() : path);
}

void MainWindow::chooseFolder() {
  const QString dir = QSettings().value("dialogs/openDir", QDir::homePath()).toString();
  const QString path = QFileDialog::getExistingDirectory(this, tr("Open session folder"), dir);
  if (path.isEmpty()) return;
  QSettings().setValue("dialogs/openDir", QFileInfo(path).absolutePath());
  openPath(path);
}

void MainWindow::chooseMap() {
  const QString dir = QSettings().value("dialogs/openMapDir", QDir::homePath()).toString();
  const QString path =
      QFileDialog::getOpenFileName(this, tr("Open map"), dir, tr("ThermoMap map (*.tmdb);;All files (*)"));
  if (path.isEmpty()) return;
  QSettings().setValue("dialogs/openMapDir", QFileInfo(path).absolutePath());
  openMap(path);
}

void MainWindow::showPreferences() {
  PreferencesDialog dlg(this);
  if (dlg.exec() == QDialog::Accepted) {
    thermal_->loadSettings();
    map_->setPointSize(QSettings().value("map/pointSize", 2).toInt());
    log_->appendInfo(tr("preferences saved (%1 pipeline overrides)").arg(PreferencesDialog::pipelineOverrides().size()));
  }
}

void MainWindow::showExport() {
  auto* dlg = new ExportDialog(export_outcome_, thermalView()->colormap(), this);
  dlg->setAttribute(Qt::WA_DeleteOnClose);
  if (const auto& src = document_->source()) dlg->setGroundTruth(src->groundTruth());
  connect(dlg, &ExportDialog::exportFinished, this, [this](bool ok, const QString& msg) {
    log_->append(ok ? QtInfoMsg : QtWarningMsg, msg);
  });
  dlg->show();  // modeless: the window stays usable while the export runs
}

CalibWizard* MainWindow::showCalibrationWizard() {
  if (!calib_wizard_) {
    calib_wizard_ = new CalibWizard(live_->controller(), this);
    calib_wizard_->setAttribute(Qt::WA_DeleteOnClose);
    connect(calib_wizard_, &QObject::destroyed, this, [this] { calib_wizard_ = nullptr; });
    connect(calib_wizard_, &CalibWizard::workFinished, this, [this](int, bool ok, const QString& msg) {
      log_->append(ok ? QtInfoMsg : QtWarningMsg, tr("calibration: %1").arg(msg));
    });
    // The open session (or bag) is the natural source.
    if (const auto& src = document_->source()) {
      const QString p = QString::fromStdString(src->path());
      if (src->kind() == SessionKind::Folder) calib_wizard_->setSource(CalibSourceKind::Session, p);
      else if (src->kind() == SessionKind::RosBag) calib_wizard_->setSource(CalibSourceKind::Bag, p);
    }
  }
  calib_wizard_->show();  // modeless: the window (and the live view) stay usable
  calib_wizard_->raise();
  calib_wizard_->activateWindow();
  return calib_wizard_;
}

void MainWindow::chooseScreenshot() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Save screenshot"), QDir::homePath() + "/thermomap.png",
                                                    tr("PNG image (*.png)"));
  if (!path.isEmpty() && !saveScreenshot(path))
    QMessageBox::warning(this, tr("Save screenshot"), tr("Cannot write %1").arg(path));
}

bool MainWindow::saveScreenshot(const QString& png_path) {
  // QWidget::grab() paints the widgets; the VTK view is read from its render window and painted over it.
  QPixmap shot = grab();
  if (map_->isVisible() && map_->width() > 0) {
    const QImage map = map_->grabImage();
    if (!map.isNull()) {
      QPainter p(&shot);
      p.drawImage(QRect(map_->mapTo(this, QPoint(0, 0)), map_->size()), map);
    }
  }
  const bool ok = shot.save(png_path, "PNG");
  log_->appendInfo(ok ? tr("screenshot saved to %1").arg(png_path) : tr("cannot save screenshot %1").arg(png_path));
  return ok;
}

void MainWindow::showAbout() {
  QString libs = QStringLiteral("<tr><td>Qt</td><td>%1</td></tr>").arg(QString::fromLatin1(qVersion()));
  for (const auto& [lib, ver] : libraryVersions())
    libs += QStringLiteral("<tr><td>%1</td><td>%2</td></tr>").arg(QString::fromStdString(lib), QString::fromStdString(ver));
  QMessageBox box(QMessageBox::Information, tr("About ThermoMap"),
                  tr("<b>ThermoMap %1</b> (git %2)<p>Thermal-infrared + LiDAR SLAM and 3D thermographic mapping.</p>"
                     "<p>Built with:</p><table>%3</table>")
                      .arg(QString::fromLatin1(versionString()), QString::fromLatin1(gitRevision()), libs),
                  QMessageBox::Ok, this);
  box.setObjectName(QStringLiteral("AboutBox"));
  box.exec();
}

void MainWindow::dragEnterEvent(QDragEnterEvent* e) {
  if (e->mimeData()->hasUrls() && !e->mimeData()->urls().isEmpty() && e->mimeData()->urls().first().isLocalFile())
    e->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* e) {
  const QList<QUrl> urls = e->mimeData()->urls();
  if (urls.isEmpty()) return;
  QString path = urls.first().toLocalFile();
  if (QFileInfo(path).fileName() == "session.yaml") path = QFileInfo(path).absolutePath();
  e->acceptProposedAction();
  openPath(path);
}

void MainWindow::restoreLayout() {
  QSettings s;
  if (!restoreGeometry(s.value("window/geometry").toByteArray())) resize(1500, 920);
  if (!restoreState(s.value("window/state").toByteArray())) {
    resizeDocks({log_}, {130}, Qt::Vertical);
    resizeDocks({stats_}, {250}, Qt::Horizontal);
  }
  if (!split_->restoreState(s.value("window/split").toByteArray())) split_->setSizes({600, 600});
}

void MainWindow::closeEvent(QCloseEvent* e) {
  playback_->pause();
  run_->cancel();
  QSettings s;
  s.setValue("window/geometry", saveGeometry());
  s.setValue("window/state", saveState());
  s.setValue("window/split", split_->saveState());
  e->accept();
}

}  // namespace thermomap::gui
