#pragma once
// Live sensors in the GUI: a GigE Vision camera and a live Velodyne (the engine's LiveSensorSource) opened on
// a worker, a pump thread that is the source's only consumer, and a status thread. While previewing, each
// frame goes with the nearest LiDAR sweep (projected as in playback) through its own EngineBridge, so the
// thermal view composes and shows it exactly as a played-back or tracked frame. Run live hands the same
// stream to the RunController through runSource() (the pump forwards to it; the tracker's snapshots then
// feed the view). Recording (SessionRecorder) starts and stops at any time while connected. Device events
// (lost / back, with the device and the time) and the counters reach the GUI thread as queued signals; the
// GUI thread never waits on these threads.
#include <QObject>
#include <QString>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "thermomap/geometry/radiometry.h"
#include "thermomap/gui/engine_bridge.h"

namespace thermomap {
class LiveSensorSource;
class SensorSource;
class SessionRecorder;
}  // namespace thermomap

namespace thermomap::gui {

// What File > Connect sensors chose.
struct LiveConnection {
  std::string camera;          // IPv4 address, Aravis device id or serial; empty: no camera
  std::string lidar;           // parseLidarSpec() form: udp[:ADDR:PORT] | pcap:IFACE[:PORT]; empty: no LiDAR
  int lidar_position_port = 8308;
  std::string calibration;     // the rig calibration YAML (required)
  std::string lidar_model = "VLP-16";
  int width = 0, height = 0;   // 0: the camera's
  std::string pixel_format;    // "" = Mono16, else Mono14
  double frame_rate_hz = 0;
  int packet_size = 0;
  bool packet_resend = true;
  bool reconnect = true;
};

// The counters the Record button and the status bar show (a copy, posted ~4 times a second).
struct LiveStatus {
  bool connected = false, running = false, recording = false;
  bool camera_connected = false, lidar_receiving = false, has_camera = false, has_lidar = false;
  double recording_s = 0;                 // elapsed since Record
  std::uint64_t frames = 0, incomplete = 0, dropped = 0;  // camera: complete / incomplete / dropped (+ by ThermoMap)
  double fps = 0;
  std::uint64_t packets = 0, packets_lost = 0, packets_bad = 0;
  double rpm = 0;
  std::uint64_t rec_frames = 0, rec_packets = 0, rec_drops = 0;  // written / dropped by the recorder
  double rec_mb = 0;
  double rec_writer_cpu_s = 0;             // CPU time of the recorder's writer thread
  bool rec_failed = false;
  std::string rec_error;
  std::string recording_dir;
};

class LiveController : public QObject {
  Q_OBJECT
 public:
  struct Forward;  // the Run live queue (live_controller.cpp)
  explicit LiveController(QObject* parent = nullptr);
  ~LiveController() override;  // stops everything; a running recording is finished (nothing is lost)

  // Opens the devices on a worker and starts streaming: connected() or connectFailed(reason) follow.
  void connectDevices(const LiveConnection& c);
  void disconnectDevices();  // finishes a recording first
  bool isConnected() const { return connected_; }
  bool isConnecting() const { return connecting_; }
  QString description() const { return description_; }
  const LiveConnection& connection() const { return connection_; }
  const Radiometry& radiometry() const { return radiometry_; }  // the source's (camera's, else the rig's)

  // Starts recording into `dir` (must not exist; written as dir.partial until the end). false + reason.
  bool startRecording(const QString& dir, QString* error);
  // Finishes on a worker (drains the queue): recordingFinished() follows.
  void stopRecording();
  bool isRecording() const { return recording_; }

  // Run live: a SensorSource fed by the pump (the RunController's worker consumes it). While it exists the
  // preview stops (the run's snapshots show the frames); endRun() (or the source's destruction) resumes it.
  std::unique_ptr<SensorSource> runSource();
  void endRun();
  bool isRunning() const;

  EngineBridge* bridge() const { return bridge_; }  // preview frames
  LiveStatus status() const { return status_; }     // the last posted (GUI thread)

  // Frame arrival (complete buffer popped by the acquisition thread) -> this frame handed to the thermal view
  // on the GUI thread, for the frames the GUI showed (last 10000), in ms. Call on the GUI thread when a
  // snapshot is shown; it finds the frame's arrival time by the frame's address.
  void noteShown(const ThermalFrame* frame);
  std::vector<double> displayLatenciesMs() const;

 signals:
  void connected(const QString& description);
  void connectFailed(const QString& reason);
  void disconnected();
  void deviceEvent(const QString& text, bool ok);  // "camera '127.0.0.1' (...) lost at 06:01:06: ..."
  void statusChanged(const thermomap::gui::LiveStatus& status);
  void recordingStarted(const QString& dir);
  void recordingFinished(const QString& dir, const QString& summary);
  void recordingFailed(const QString& reason);

 private:
  void onOpened(std::shared_ptr<LiveSensorSource> source, const QString& error, quint64 generation);
  void pump();
  void watch();
  void stopThreads();
  LiveStatus gatherStatus();

  EngineBridge* bridge_;
  LiveConnection connection_;
  QString description_;
  Radiometry radiometry_;
  bool connected_ = false, connecting_ = false, recording_ = false;
  quint64 generation_ = 0;
  std::shared_ptr<LiveSensorSource> source_;
  std::thread opener_, pump_, watcher_;
  std::vector<std::thread> finishers_;  // stopRecording()'s, joined by the destructor
  std::atomic<bool> stop_{false};

  mutable std::mutex rec_m_;  // recorder_, rec_dir_, rec_t0_ (the status thread reads them)
  std::shared_ptr<SessionRecorder> recorder_;
  std::string rec_dir_;
  std::chrono::steady_clock::time_point rec_t0_;

  std::shared_ptr<Forward> forward_;  // the run's queue while Run live is on (guarded by its own mutex)
  mutable std::mutex forward_m_;

  mutable std::mutex arrival_m_;  // frame address -> arrival (pump writes, GUI thread reads)
  std::vector<std::pair<const ThermalFrame*, std::chrono::steady_clock::time_point>> arrivals_;
  std::vector<double> display_latency_ms_;
  LiveStatus status_;
};

}  // namespace thermomap::gui

Q_DECLARE_METATYPE(thermomap::gui::LiveStatus)
