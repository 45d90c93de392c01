#include "thermomap/engine/pipeline.h"

#include <algorithm>
#include <cmath>

namespace thermomap {

struct Pipeline::Impl {
  RigCalibration calib;
  PipelineParams P;
  Tracker tracker;
  std::vector<PipelineListener*> listeners;
  std::vector<KeyframeSink*> sinks;
  std::deque<ThermalFramePtr> pending;
  std::deque<LidarScanPtr> scans;   // recent sweeps
  std::int64_t offset_ns = 0;
  std::int64_t latest_frame_ns = 0;
  std::int64_t first_stamp_ns = 0, last_stamp_ns = 0;
  bool have_first = false, finished = false;
  PipelineSummary summary;

  Impl(const RigCalibration& c, const PipelineParams& p) : calib(c), P(p), tracker(c, p.tracker) {
    // A frame is paired with the sweep nearest to what its image shows (the tracker's rule: the stamp less the
    // camera's lag, with tracking.image_lag_compensation).
    offset_ns = std::int64_t(std::llround((c.time_offset_s - imageLagUsedS(c, p.tracker)) * 1e9));
  }

  std::int64_t midCamera(const LidarScan& s) const { return (s.stamp_ns + s.end_stamp_ns) / 2 - offset_ns; }

  // A frame is ready when a sweep centred after it has arrived (later sweeps are only farther), or when the
  // stream moved on by sync_max_wait_s without one (LiDAR outage).
  bool ready(const ThermalFrame& f, bool flushing) const {
    if (flushing) return true;
    if (!scans.empty() && midCamera(*scans.back()) >= f.stamp_ns) return true;
    return double(latest_frame_ns - f.stamp_ns) * 1e-9 >= P.sync_max_wait_s;
  }

  LidarScanPtr nearest(const ThermalFrame& f) const {
    LidarScanPtr best;
    double best_dt = 1e30;
    for (const auto& s : scans) {
      const double dt = std::abs(double(midCamera(*s) - f.stamp_ns)) * 1e-9;
      if (dt < best_dt) {
        best_dt = dt;
        best = s;
      }
    }
    return best_dt <= P.lidar_max_dt_s ? best : nullptr;
  }

  void process(bool flushing) {
    while (!pending.empty() && ready(*pending.front(), flushing)) {
      ThermalFramePtr f = pending.front();
      pending.pop_front();
      // Sweeps that ended well before this frame can no longer be the nearest to any later frame.
      while (scans.size() > 1 && midCamera(*scans[1]) <= f->stamp_ns) scans.pop_front();
      const LidarScanPtr scan = nearest(*f);
      FrameTrackedEvent ev;
      ev.frame = f;
      ev.result = tracker.track(f, scan);
      account(ev.result, scan != nullptr);
      for (auto* l : listeners) l->onFrameTracked(ev);
      if (ev.result.new_keyframe) {
        summary.keyframes_list.push_back(ev.result.new_keyframe);
        for (auto* l : listeners) l->onKeyframe(ev.result.new_keyframe);
        for (auto* s : sinks) s->consume(ev.result.new_keyframe);
      }
    }
  }

  void account(const TrackResult& r, bool had_lidar) {
    ++summary.frames;
    if (!have_first) {
      first_stamp_ns = r.stamp_ns;
      have_first = true;
    }
    last_stamp_ns = r.stamp_ns;
    summary.duration_s = double(last_stamp_ns - first_stamp_ns) * 1e-9;
    if (!had_lidar) ++summary.frames_without_lidar;
    switch (r.status) {
      case TrackStatus::Lost: ++summary.lost_frames; break;
      case TrackStatus::Frozen: ++summary.skipped_frozen_frames; break;
      case TrackStatus::Initializing: ++summary.initializing_frames; break;
      case TrackStatus::Reinitialized: ++summary.reinitializations; break;
      default: break;
    }
    if (r.status != TrackStatus::Frozen) {
      summary.tracking_ms.push_back(r.tracking_ms);
      summary.tracking_wall_ms.push_back(r.tracking_wall_ms);
    }
    if (r.lidar_only) ++summary.lidar_only_frames;
    if (r.held) ++summary.held_frames;
    if (r.new_keyframe) ++summary.keyframes;
    summary.trajectory.push_back({r.stamp_ns, r.T_world_cam_at_stamp, r.status});
  }
};

Pipeline::Pipeline(const RigCalibration& calibration, const PipelineParams& params)
    : impl_(std::make_unique<Impl>(calibration, params)) {}
Pipeline::~Pipeline() = default;

void Pipeline::addListener(PipelineListener* l) { impl_->listeners.push_back(l); }
void Pipeline::addKeyframeSink(KeyframeSink* s) { impl_->sinks.push_back(s); }

void Pipeline::pushFrame(const ThermalFramePtr& frame) {
  if (!frame || frame->empty()) return;
  impl_->latest_frame_ns = std::max(impl_->latest_frame_ns, frame->stamp_ns);
  impl_->pending.push_back(frame);
  impl_->process(false);
}

void Pipeline::pushScan(const LidarScanPtr& scan) {
  if (!scan) return;
  ++impl_->summary.scans;
  impl_->scans.push_back(scan);
  impl_->process(false);
}

void Pipeline::finish() {
  if (impl_->finished) return;
  impl_->process(true);
  impl_->finished = true;
  for (auto* s : impl_->sinks) s->finish();
  for (auto* l : impl_->listeners) l->onFinished(impl_->summary);
}

const PipelineSummary& Pipeline::summary() const { return impl_->summary; }
Tracker& Pipeline::tracker() { return impl_->tracker; }
const PipelineParams& Pipeline::params() const { return impl_->P; }

}  // namespace thermomap
