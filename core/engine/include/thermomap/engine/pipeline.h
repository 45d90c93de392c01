#pragma once
// The synchronous pipeline: thermal frames and LiDAR sweeps in stream order -> synchroniser (each frame gets
// the sweep nearest its time) -> Tracker -> events. No thread here (see threaded_pipeline.h); tests drive
// it directly. Listeners are called on the thread that feeds the pipeline; KeyframeSinks get every new
// keyframe (wrap a slow one, e.g. mapping/loop closing, in AsyncKeyframeSink).
#include <atomic>
#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

#include "thermomap/engine/parameters.h"
#include "thermomap/io/calibration.h"
#include "thermomap/io/types.h"
#include "thermomap/tracking/tracker.h"

namespace thermomap {

struct PipelineParams {
  TrackerParams tracker;
  double lidar_max_dt_s = 0.06;   // a sweep is "near" a frame when its mid time is within this
  double sync_max_wait_s = 0.25;  // stream time a frame waits for the sweep after it before going without
  bool loop_closure = false;
  int keyframe_queue_capacity = 32;
  int input_queue_capacity = 64;
};

// Declares every pipeline parameter (defaults from PipelineParams{}) and reads them back.
void declarePipelineParameters(ParameterRegistry& registry);
PipelineParams pipelineParamsFrom(const ParameterRegistry& registry);

struct FrameTrackedEvent {
  ThermalFramePtr frame;
  TrackResult result;             // pose, status, residual statistics, tracked pixels
};

struct PipelineSummary {
  std::size_t frames = 0, keyframes = 0, lost_frames = 0, skipped_frozen_frames = 0, initializing_frames = 0;
  std::size_t scans = 0, frames_without_lidar = 0, reinitializations = 0;
  std::size_t lidar_only_frames = 0;  // tracked by the LiDAR alignment and the motion model alone
  std::size_t held_frames = 0;        // ... with the height, pitch and roll held (no floor / ceiling plane)
  double duration_s = 0;          // first to last frame stamp
  std::vector<double> tracking_ms;       // CPU time per tracked frame (one core)
  std::vector<double> tracking_wall_ms;  // wall time per tracked frame
  struct StampedPose {
    std::int64_t stamp_ns;
    SE3 T_world_cam;
    TrackStatus status;
  };
  std::vector<StampedPose> trajectory;  // every frame, in order
  std::vector<KeyframePtr> keyframes_list;
};

class PipelineListener {
 public:
  virtual ~PipelineListener() = default;
  virtual void onFrameTracked(const FrameTrackedEvent&) {}
  virtual void onKeyframe(const KeyframePtr&) {}
  virtual void onFinished(const PipelineSummary&) {}
};

// Consumer of keyframes (the mapping and loop-closing thread plugs in here).
class KeyframeSink {
 public:
  virtual ~KeyframeSink() = default;
  virtual void consume(const KeyframePtr& keyframe) = 0;
  virtual void finish() {}
};

class Pipeline {
 public:
  Pipeline(const RigCalibration& calibration, const PipelineParams& params);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  void addListener(PipelineListener* listener);  // not owned
  void addKeyframeSink(KeyframeSink* sink);      // not owned

  // Stream order (by arrival). Scans carry LiDAR-clock stamps (t_camera = t_lidar - time_offset_s).
  void pushFrame(const ThermalFramePtr& frame);
  void pushScan(const LidarScanPtr& scan);
  // Processes what is still waiting, then tells listeners and sinks the stream ended. Idempotent.
  void finish();

  const PipelineSummary& summary() const;
  Tracker& tracker();
  const PipelineParams& params() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap
