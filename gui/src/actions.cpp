#include "thermomap/gui/actions.h"

#include <QIcon>
#include <QKeySequence>

namespace thermomap::gui {

namespace {
QAction* make(QObject* parent, const char* name, const QString& text, const char* icon,
              const QKeySequence& key = {}, const QString& tip = {}) {
  auto* a = new QAction(text, parent);
  a->setObjectName(QString::fromLatin1(name));
  if (icon) a->setIcon(QIcon(QStringLiteral(":/icons/%1.svg").arg(QLatin1String(icon))));
  if (!key.isEmpty()) a->setShortcut(key);
  a->setStatusTip(tip.isEmpty() ? QString(text).remove('&').remove(QStringLiteral("...")) : tip);
  a->setToolTip(a->statusTip() + (key.isEmpty() ? QString() : QStringLiteral(" (%1)").arg(key.toString())));
  return a;
}
}  // namespace

QList<QAction*> WindowActions::all() const {
  return {openSession, openFolder, openMap, closeSession, quit,        play,           stepForward, stepBack,
          runPipeline, cancelRun,  exportMap, preferences, followCamera, resetView, saveScreenshot, about,
          showMesh,    calibrateRig, exportReport};
}

WindowActions createWindowActions(QObject* p) {
  WindowActions a;
  a.openSession = make(p, "actionOpenSession", QObject::tr("&Open session..."), "open", QKeySequence::Open,
                       QObject::tr("Open a session folder, a .pcap or a ROS .bag"));
  a.openFolder = make(p, "actionOpenFolder", QObject::tr("Open session &folder..."), "folder",
                      QKeySequence(QObject::tr("Ctrl+Shift+O")));
  a.openMap = make(p, "actionOpenMap", QObject::tr("Open &map..."), "map", {},
                   QObject::tr("Open a saved thermographic map (.tmdb)"));
  a.closeSession = make(p, "actionCloseSession", QObject::tr("&Close session"), nullptr, QKeySequence::Close);
  a.quit = make(p, "actionQuit", QObject::tr("&Quit"), nullptr, QKeySequence::Quit);
  a.play = make(p, "actionPlay", QObject::tr("&Play"), "play", QKeySequence(Qt::Key_Space),
                QObject::tr("Play / pause the session"));
  a.play->setCheckable(true);
  a.stepForward = make(p, "actionStepForward", QObject::tr("Step &forward"), "step-forward",
                       QKeySequence(Qt::Key_Period));
  a.stepBack = make(p, "actionStepBack", QObject::tr("Step &back"), "step-back", QKeySequence(Qt::Key_Comma));
  a.runPipeline = make(p, "actionRunPipeline", QObject::tr("&Run SLAM"), "run", QKeySequence(Qt::Key_F5),
                       QObject::tr("Track and map the whole session in the background"));
  a.cancelRun = make(p, "actionCancelRun", QObject::tr("&Cancel run"), "cancel", QKeySequence(Qt::Key_Escape),
                     QObject::tr("Stop the running pipeline (results so far are kept)"));
  a.cancelRun->setEnabled(false);
  a.exportMap = make(p, "actionExport", QObject::tr("&Export..."), "export", QKeySequence(QObject::tr("Ctrl+E")),
                     QObject::tr("Export clouds, meshes and trajectories"));
  a.exportReport = make(p, "actionExportReport", QObject::tr("Export &report..."), "export", {},
                        QObject::tr("The survey report of the open map: summary, map views, anomalies with snapshots (PDF or HTML)"));
  a.exportReport->setEnabled(false);
  a.preferences = make(p, "actionPreferences", QObject::tr("&Preferences..."), "preferences",
                       QKeySequence::Preferences);
  a.calibrateRig = make(p, "actionCalibrateRig", QObject::tr("&Calibrate rig..."), "camera", {},
                        QObject::tr("Guided chessboard calibration: thermal intrinsics, LiDAR extrinsics, verification"));
  a.followCamera = make(p, "actionFollowCamera", QObject::tr("&Follow rig"), "follow", QKeySequence(Qt::Key_F),
                        QObject::tr("Map camera follows the rig (off: free camera)"));
  a.followCamera->setCheckable(true);
  a.resetView = make(p, "actionResetView", QObject::tr("&Reset view"), "reset-view", QKeySequence(Qt::Key_R));
  a.showMesh = make(p, "actionShowMesh", QObject::tr("Textured &mesh"), "reset-view", QKeySequence(Qt::Key_M),
                    QObject::tr("Show the open map's TSDF mesh with its thermal texture atlas (built on demand)"));
  a.showMesh->setCheckable(true);
  a.showMesh->setEnabled(false);
  a.saveScreenshot = make(p, "actionSaveScreenshot", QObject::tr("Save &screenshot..."), "camera",
                          QKeySequence(QObject::tr("Ctrl+Shift+S")));
  a.about = make(p, "actionAbout", QObject::tr("&About ThermoMap"), nullptr);
  return a;
}

}  // namespace thermomap::gui
