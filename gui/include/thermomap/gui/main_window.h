#pragma once
// The main window only assembles: the views (thermal, map), the player, the docks (session summary, log,
// run statistics) and the actions; each piece owns its behaviour.
#include <QElapsedTimer>
#include <QMainWindow>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "thermomap/gui/actions.h"
#include "thermomap/gui/engine_bridge.h"
#include "thermomap/gui/map_document.h"
#include "thermomap/gui/session_source.h"

class QLabel;
class QSplitter;

namespace thermomap::gui {

struct FrameSnapshot;
class AnomaliesDock;
class CalibWizard;
class LiveSensorsUi;
class LogDock;
class MapView;
class PlaybackController;
class PlayerBar;
class RecentFiles;
class RunController;
class RunStatsDock;
class PickPanel;
class SessionDocument;
class SessionSummaryPanel;
class ThermalPanel;
class ThermalView;

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  const WindowActions& actions() const { return actions_; }
  SessionDocument* document() const { return document_; }
  MapDocument* mapDocument() const { return map_document_; }
  // What File > Export writes: the last run's outcome or the opened map.
  const RunOutcomePtr& exportSource() const { return export_outcome_; }
  PlaybackController* playback() const { return playback_; }
  SessionSummaryPanel* summaryPanel() const { return summary_; }
  LogDock* logDock() const { return log_; }
  ThermalView* thermalView() const;
  ThermalPanel* thermalPanel() const { return thermal_; }
  MapView* mapView() const { return map_; }
  PlayerBar* playerBar() const { return player_; }
  RecentFiles* recentFiles() const { return recent_; }
  RunController* runController() const { return run_; }
  RunStatsDock* runStatsDock() const { return stats_; }
  PickPanel* pickPanel() const { return pick_; }
  LiveSensorsUi* liveSensors() const { return live_; }  // File > Connect sensors, Record, Run live
  AnomaliesDock* anomaliesDock() const { return anomalies_; }
  // Asked when a .pcap opens without a folder of frames beside it: returns the folder to open it with (empty:
  // stay LiDAR only). Unset (default): a modeless question offering a folder dialog. Tests set it.
  using FramesFolderChooser = std::function<QString(const QString& pcap, const QString& message)>;
  void setFramesFolderChooser(FramesFolderChooser chooser) { frames_chooser_ = std::move(chooser); }

 public slots:
  void openPath(const QString& path);  // a session folder, .pcap, .bag, or a map (.tmdb)
  void openMap(const QString& path);
  // A .pcap with the folder of 16-bit frames recorded with it (File > Open session's follow-up).
  void openPcapWithFrames(const QString& pcap, const QString& frames_dir);
  void startRun();
  bool saveScreenshot(const QString& png_path);
  // Tools > Calibrate rig...: the wizard (modeless, one at a time), preset to the open session if any.
  CalibWizard* showCalibrationWizard();
  CalibWizard* calibrationWizard() const { return calib_wizard_; }

 protected:
  void dragEnterEvent(QDragEnterEvent* e) override;
  void dropEvent(QDropEvent* e) override;
  void closeEvent(QCloseEvent* e) override;

 private:
  void buildMenus();
  void buildToolBar();
  void buildDocks();
  void buildInspection();  // the pick dock; picks and the mesh hover readout in the status bar
  void inspectOutcome(const RunOutcomePtr& o);  // the map the picks read (points, keyframe images)
  void connectSession();
  void connectRun();
  void connectColourScale();  // the thermal panel's colour model -> the map view (main_window_colour.cpp)
  bool canRun() const;
  void showAlignedGroundTruth(const FrameSnapshot& s);
  void onOpened(const std::shared_ptr<SessionSource>& src);
  void onMapOpened(const LoadedMapPtr& map);
  void onStep(const PlaybackStepPtr& step);
  void askForFrames(const QString& pcap, const QString& message);
  void chooseSession();
  void chooseFolder();
  void chooseMap();
  void chooseScreenshot();
  void showAbout();
  void showPreferences();
  void showExport();
  void buildAnomalies();  // the Anomalies dock, File > Export report (main_window_anomalies.cpp)
  void chooseReport();
  // Thermal view > Show on map: the surface a tool covers on the frame shown, highlighted in the 3D view (the map
  // points that frame's camera saw inside the tool; needs a map whose trajectory holds the frame).
  void showToolOnMap(int tool_id);

 public:
  // The 3D points last highlighted by Show on map (tests).
  const std::vector<Eigen::Vector3f>& toolPatchPoints() const { return tool_patch_; }

 private:
  void restoreLayout();

  WindowActions actions_;
  SessionDocument* document_;
  MapDocument* map_document_;
  RunOutcomePtr export_outcome_;
  PlaybackController* playback_;
  RunController* run_;
  SessionSummaryPanel* summary_ = nullptr;
  LogDock* log_ = nullptr;
  ThermalPanel* thermal_ = nullptr;
  MapView* map_ = nullptr;
  PlayerBar* player_ = nullptr;
  RecentFiles* recent_ = nullptr;
  RunStatsDock* stats_ = nullptr;
  PickPanel* pick_ = nullptr;
  LiveSensorsUi* live_ = nullptr;
  AnomaliesDock* anomalies_ = nullptr;
  std::int64_t shown_stamp_ns_ = -1;  // the playback frame the thermal view shows (-1: none)
  std::vector<Eigen::Vector3f> tool_patch_;
  QSplitter* split_ = nullptr;
  QLabel* readout_ = nullptr;
  bool gt_aligned_ = false;
  FramesFolderChooser frames_chooser_;
  QElapsedTimer stats_clock_;
  CalibWizard* calib_wizard_ = nullptr;
};

}  // namespace thermomap::gui
