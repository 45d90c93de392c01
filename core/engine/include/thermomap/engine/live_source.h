#pragma once
// Live input for the pipeline: a GigE Vision camera and a live Velodyne (core/sensors) merged into one
// time-ordered stream behind the same SensorSource interface as a recording, so the pipeline does not know
// which fed it. Optionally every frame and packet also goes to a SessionRecorder (recording while tracking).
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "thermomap/engine/sensor_source.h"
#include "thermomap/sensors/gige_camera.h"
#include "thermomap/sensors/live_lidar.h"
#include "thermomap/sensors/recorder.h"

namespace thermomap {

struct LiveSourceOptions {
  bool use_camera = true;
  GigeCameraOptions camera;
  bool use_lidar = true;
  LiveLidarOptions lidar;
  RigCalibration calibration;     // the rig's; its radiometry is replaced by the camera's when it has one
  double lidar_wait_s = 0.3;      // a frame waits at most this (wall time) for a sweep ending after it
  std::size_t max_queued_frames = 300;  // frames waiting for the consumer; beyond: dropped and counted
  // Camera poses on the camera's device clock (e.g. the served session's groundtruth.tum): groundTruth()
  // returns them moved onto the host clock with the estimated device clock offset.
  std::vector<TumPose> groundtruth_device_clock;
};

struct LiveSourceStats {
  CameraStats camera;
  LidarStreamStats lidar;
  std::uint64_t frames_out = 0, scans_out = 0;
  std::uint64_t frames_dropped = 0;   // by ThermoMap: the consumer fell behind by max_queued_frames
  // per frame: complete buffer popped by the acquisition thread -> handed to the consumer (last 10000)
  std::vector<double> latency_ms;
};

class LiveSensorSource : public SensorSource {
 public:
  // Opens the devices (InputError naming the device on failure); start() starts streaming.
  explicit LiveSensorSource(const LiveSourceOptions& options);
  ~LiveSensorSource() override;
  // Starts both streams; every frame and packet also goes to `recorder` when given (not owned).
  void start(SessionRecorder* recorder = nullptr);
  // Attaches (or, with nullptr, detaches) the recorder while streaming, e.g. a Record button. Returns once no
  // device thread uses the previous one any more, so it may then be finished and destroyed.
  void setRecorder(SessionRecorder* recorder);

  // Blocks until the next item in time order; false once stop() was called and everything was handed out.
  bool next(SensorItem& item) override;
  const RigCalibration& calibration() const override;
  std::string description() const override;
  std::vector<TumPose> groundTruth() const override;

  void stop();   // thread-safe (e.g. from a signal watcher or a timer)
  // Stops the camera and LiDAR threads (after stop(): nothing more reaches the recorder).
  void stopDevices();
  LiveSourceStats stats() const;
  // When the frame last handed out by next() arrived (its complete buffer popped); for arrival -> display
  // latencies measured downstream (the GUI).
  std::chrono::steady_clock::time_point lastFrameArrival() const;
  std::vector<std::string> takeEvents();  // device lost / back since the last call
  const GigeCamera* camera() const;
  const LiveLidarSource* lidar() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap
