#pragma once
// The window's actions, created in one place with their icons, shortcuts and object names (tests find them
// by name). Each is wired by the widget that owns the behaviour, not by a giant window class.
#include <QAction>

namespace thermomap::gui {

struct WindowActions {
  QAction* openSession = nullptr;   // folder, .pcap or .bag
  QAction* openFolder = nullptr;    // a session folder through a folder chooser
  QAction* openMap = nullptr;       // .tmdb
  QAction* closeSession = nullptr;
  QAction* quit = nullptr;
  QAction* play = nullptr;          // checkable: play / pause
  QAction* stepForward = nullptr;
  QAction* stepBack = nullptr;
  QAction* runPipeline = nullptr;   // process the session with the engine
  QAction* cancelRun = nullptr;
  QAction* exportMap = nullptr;
  QAction* exportReport = nullptr;  // File > Export report...: the survey report (PDF / HTML)
  QAction* preferences = nullptr;
  QAction* calibrateRig = nullptr;  // Tools > Calibrate rig...: the calibration wizard
  QAction* followCamera = nullptr;  // checkable: map camera follows the rig
  QAction* resetView = nullptr;
  QAction* showMesh = nullptr;      // checkable: the open map's textured TSDF mesh (built on demand)
  QAction* saveScreenshot = nullptr;
  QAction* about = nullptr;

  QList<QAction*> all() const;
};

WindowActions createWindowActions(QObject* parent);

}  // namespace thermomap::gui
