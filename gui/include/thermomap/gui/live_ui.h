#pragma once
// The window's live-sensor part: File > Connect sensors (ConnectDialog), Disconnect, the Record button with
// its live counters (elapsed time, frames, packets, drops), Run > Run live, and the device banner (which
// device was lost and when; its return). It plugs into MainWindow through the window's public views and
// controllers, so the main window only creates it: the live thermal view is the same ThermalView fed the same
// composed snapshots as playback and runs, and Run live is the RunController with the live stream as source.
#include <QObject>
#include <QString>
#include <functional>

#include "thermomap/gui/live_controller.h"

class QAction;
class QLabel;
class QTimer;
class QToolBar;

namespace thermomap::gui {

class ConnectDialog;
class MainWindow;

class LiveSensorsUi : public QObject {
  Q_OBJECT
 public:
  explicit LiveSensorsUi(MainWindow* window);
  ~LiveSensorsUi() override;

  LiveController* controller() const { return live_; }
  QAction* connectAction() const { return connect_; }
  QAction* disconnectAction() const { return disconnect_; }
  QAction* recordAction() const { return record_; }  // checkable
  QAction* runLiveAction() const { return run_live_; }
  QLabel* statusLabel() const { return status_; }
  QLabel* banner() const { return banner_; }
  ConnectDialog* dialog() const { return dialog_; }  // the open Connect sensors dialog (null when closed)
  bool isLiveRun() const { return live_run_; }

  // Asked for the folder a recording goes to (must not exist). Unset: a save dialog. Tests set it.
  using FolderChooser = std::function<QString()>;
  void setRecordFolderChooser(FolderChooser f) { choose_folder_ = std::move(f); }

  // Stops a live run's input and the devices (finishing a recording): the window is closing.
  void shutdown();

 public slots:
  void showConnectDialog();
  void connectWith(const thermomap::gui::LiveConnection& c);
  void setRecording(bool on);
  void runLive();

 private:
  void onStatus(const LiveStatus& s);
  void onDeviceEvent(const QString& text, bool ok);
  void updateActions();

  MainWindow* w_;
  LiveController* live_;
  QAction *connect_, *disconnect_, *record_, *run_live_;
  QToolBar* toolbar_;
  QLabel* status_;
  QLabel* banner_;
  QTimer* banner_timer_;
  ConnectDialog* dialog_ = nullptr;
  FolderChooser choose_folder_;
  bool live_run_ = false;
};

}  // namespace thermomap::gui
