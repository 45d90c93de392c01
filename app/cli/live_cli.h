#pragma once
// Live input shared by `record` and `run --live`: the device options, the recorder, the status line, and
// the stop conditions (--duration, Ctrl-C / SIGTERM).
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <thread>
#include <memory>
#include <string>

#include "thermomap/engine/live_source.h"
#include "thermomap/sensors/recorder.h"

namespace thermomap::cli {

struct LiveCliOptions {
  std::string camera;        // --camera ID|ADDRESS
  std::string lidar;         // --lidar udp[:ADDR:PORT] | pcap:IFACE
  int position_port = 8308;  // --lidar-position-port
  std::string calibration;   // --calibration FILE
  std::string record_dir;    // --out (record) / --record (run --live)
  double duration_s = 0;     // 0: until Ctrl-C
  int width = 0, height = 0;
  std::string pixel_format;
  double frame_rate = 0;
  int packet_size = 0;
  bool no_reconnect = false;
  bool no_resend = false;
  bool host_stamps = false;  // raw host receive times instead of device-mapped stamps
  std::string lidar_model = "VLP-16";
  std::string groundtruth;   // run --live: ground truth on the camera's device clock
  bool quiet = false;
  bool json = false;
};

// Adds the device options to a command (record and run --live share them).
void addLiveDeviceOptions(CLI::App* cmd, LiveCliOptions& o);

// The devices (and recorder) of one live session, with the status line and the stop watcher.
class LiveSession {
 public:
  explicit LiveSession(const LiveCliOptions& o);
  ~LiveSession();
  LiveSensorSource& source() { return *source_; }
  SessionRecorder* recorder() { return recorder_.get(); }
  // Stops the source (and so the consumer loop); then finishRecording().
  void stop();
  // Finishes the recording (if any) and prints its totals; returns the final folder ("" without recording).
  std::string finishRecording();
  std::string statusLine() const;
  bool interrupted() const;

 private:
  void watch();
  LiveCliOptions o_;
  std::unique_ptr<SessionRecorder> recorder_;
  std::unique_ptr<LiveSensorSource> source_;
  std::atomic<bool> stop_{false};
  std::thread watcher_;
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace thermomap::cli
