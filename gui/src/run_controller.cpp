#include "thermomap/gui/run_controller.h"

#include <QtGlobal>
#include <chrono>
#include <cmath>
#include <deque>
#include <exception>

#include "thermomap/engine/parameters.h"
#include "thermomap/engine/pipeline.h"
#include "thermomap/engine/sensor_source.h"
#include "thermomap/engine/threaded_pipeline.h"
#include "thermomap/mapping/map_builder.h"

namespace thermomap::gui {

namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Mapping thread (behind AsyncKeyframeSink): keyframes into the MapBuilder, a live map every interval.
class MapSink : public KeyframeSink {
 public:
  MapSink(const RigCalibration& calib, EngineBridge* bridge, double interval_s, const std::atomic<bool>& abandon)
      : builder_(std::make_shared<MapBuilder>(calib)), bridge_(bridge), interval_s_(interval_s), abandon_(abandon) {}

  void consume(const KeyframePtr& kf) override {
    KeyframeData d;
    d.id = kf->id;
    d.stamp_ns = kf->stamp_ns;
    d.T_world_cam = kf->T_world_cam;
    if (kf->raw) d.frame = *kf->raw;
    d.points_cam = kf->points;
    builder_->addKeyframe(std::move(d));
    poses_.push_back(kf->T_world_cam);
    if (secondsSince(last_build_) >= interval_s_ && !abandon_) publish();
  }
  void finish() override {
    if (!abandon_ && builder_->keyframeCount() > 0) publish();
  }
  void publish() {
    auto snap = std::make_shared<MapSnapshot>();
    cloud_ = std::make_shared<const ThermoCloud>(builder_->build());
    snap->cloud = cloud_;
    snap->keyframes = poses_;
    bridge_->postMap(snap);
    last_build_ = Clock::now();
  }
  std::shared_ptr<const ThermoCloud> cloud() const { return cloud_; }
  std::shared_ptr<MapBuilder> builder() const { return builder_; }
  const std::vector<SE3>& poses() const { return poses_; }

 private:
  std::shared_ptr<MapBuilder> builder_;
  EngineBridge* bridge_;
  double interval_s_;
  const std::atomic<bool>& abandon_;
  Clock::time_point last_build_ = Clock::now();
  std::vector<SE3> poses_;
  std::shared_ptr<const ThermoCloud> cloud_;
};

// Tracking events (on the worker thread that feeds the pipeline) -> frame snapshots.
class SnapshotListener : public PipelineListener {
 public:
  SnapshotListener(const RigCalibration& calib, EngineBridge* bridge, std::size_t total_frames)
      : calib_(calib), bridge_(bridge), total_(total_frames) {}

  void addScan(const LidarScanPtr& scan) {
    scans_.push_back(scan);
    while (scans_.size() > 6) scans_.pop_front();
    ++stats_.scans;
  }

  void onFrameTracked(const FrameTrackedEvent& e) override {
    const TrackResult& r = e.result;
    ++stats_.frames;
    if (r.status == TrackStatus::Lost) ++stats_.lost;
    if (r.new_keyframe) ++stats_.keyframes;
    if (first_stamp_ < 0) first_stamp_ = r.stamp_ns;
    const Eigen::Vector3d pos = r.T_world_cam.translation();
    if (!trajectory_.empty() && r.stamp_ns > last_stamp_)
      stats_.speed_mps = (pos - trajectory_.back()).norm() / (double(r.stamp_ns - last_stamp_) * 1e-9);
    trajectory_.push_back(pos);
    poses_.push_back({r.stamp_ns, r.T_world_cam});
    last_stamp_ = r.stamp_ns;
    stats_.ms_per_frame = r.tracking_ms;
    total_ms_ += r.tracking_ms;
    stats_.mean_ms_per_frame = total_ms_ / double(stats_.frames);
    stats_.residual_sigma = r.sigma;
    stats_.inlier_ratio = r.inlier_ratio;
    stats_.status = toString(r.status);
    stats_.stream_time_s = double(r.stamp_ns - first_stamp_) * 1e-9;
    stats_.total_frames = total_;
    stats_.progress = total_ ? std::min(1.0, double(stats_.frames) / double(total_)) : 0.0;
    const auto now = Clock::now();
    recent_.push_back(now);
    while (!recent_.empty() && std::chrono::duration<double>(now - recent_.front()).count() > 1.0) recent_.pop_front();
    const double span = recent_.size() > 1 ? std::chrono::duration<double>(recent_.back() - recent_.front()).count() : 0;
    stats_.fps = span > 0 ? double(recent_.size() - 1) / span : 0;

    auto snap = std::make_shared<FrameSnapshot>();
    snap->frame = e.frame;
    snap->T_world_cam = r.T_world_cam;
    snap->tracked_pixels = r.tracked_pixels;
    snap->trajectory = trajectory_;
    snap->stats = stats_;
    if (auto scan = nearestScan(r.stamp_ns)) snap->overlay = SessionSource::project(*scan, calib_);
    bridge_->postFrame(std::move(snap));
  }

  const RunStats& stats() const { return stats_; }
  const std::vector<TimedPose>& poses() const { return poses_; }

 private:
  LidarScanPtr nearestScan(std::int64_t frame_stamp_ns) const {
    const std::int64_t t = frame_stamp_ns + std::int64_t(std::llround(calib_.time_offset_s * 1e9));
    LidarScanPtr best;
    std::int64_t best_d = 200'000'000;  // 0.2 s
    for (const auto& s : scans_) {
      const std::int64_t mid = (s->stamp_ns + s->end_stamp_ns) / 2;
      const std::int64_t d = std::llabs(mid - t);
      if (d < best_d) best_d = d, best = s;
    }
    return best;
  }

  RigCalibration calib_;
  EngineBridge* bridge_;
  std::size_t total_;
  std::deque<LidarScanPtr> scans_;
  std::vector<Eigen::Vector3d> trajectory_;
  std::vector<TimedPose> poses_;
  std::deque<Clock::time_point> recent_;
  RunStats stats_;
  double total_ms_ = 0;
  std::int64_t first_stamp_ = -1, last_stamp_ = 0;
};
}  // namespace

RunController::RunController(QObject* parent) : QObject(parent), bridge_(new EngineBridge(this)) {
  connect(bridge_, &EngineBridge::finished, this, [this](RunOutcomePtr outcome) {
    join();
    running_ = false;
    outcome_ = outcome;
    emit runFinished(outcome);
  });
}

RunController::~RunController() {
  abandon_ = true;
  cancel_ = true;
  join();
}

void RunController::join() {
  if (thread_.joinable()) thread_.join();  // only after the worker posted its outcome: it is ending
}

bool RunController::start(const std::string& session_path, const RunOptions& options) {
  if (running_) return false;
  join();
  cancel_ = false;
  abandon_ = false;
  speed_ = options.speed;
  running_ = true;
  outcome_.reset();
  thread_ = std::thread([this, session_path, options] { work(session_path, options); });
  emit started();
  return true;
}

void RunController::cancel() {
  if (running_) bridge_->postLog(QtInfoMsg, "cancelling the run: results so far are kept");
  cancel_ = true;
}

void RunController::work(std::string path, RunOptions opt) {
  auto outcome = std::make_shared<RunOutcome>();
  const auto t0 = Clock::now();
  try {
    std::unique_ptr<SensorSource> source = SensorSource::open(path);
    const RigCalibration calib = source->calibration();
    ParameterRegistry registry;
    declarePipelineParameters(registry);
    for (const auto& [name, value] : opt.parameters) {
      try {
        registry.set(name, value, "preferences");
      } catch (const InputError& e) {
        bridge_->postLog(QtWarningMsg, e.what());  // a stale preference must not stop the run
      }
    }
    const PipelineParams params = pipelineParamsFrom(registry);
    bridge_->postLog(QtInfoMsg, "run: " + source->description());

    Pipeline pipeline(calib, params);
    MapSink mapper(calib, bridge_, opt.map_interval_s, abandon_);
    AsyncKeyframeSink async(mapper, std::size_t(std::max(1, params.keyframe_queue_capacity)), OverflowPolicy::Block);
    SnapshotListener listener(calib, bridge_, source->frameCount());
    pipeline.addListener(&listener);
    pipeline.addKeyframeSink(&async);

    // Pacing on the stream clock: at speed s a frame stamped t is pushed at wall time (t - t_anchor) / s.
    double anchor_speed = -1;
    std::int64_t anchor_stamp = 0;
    Clock::time_point anchor_wall;
    SensorItem item;
    std::size_t pushed = 0;
    while (!cancel_ && source->next(item)) {
      if (item.scan) {
        listener.addScan(item.scan);
        pipeline.pushScan(item.scan);
        continue;
      }
      if (!item.frame) continue;
      const double speed = speed_;
      if (speed > 0) {
        if (speed != anchor_speed) {
          anchor_speed = speed;
          anchor_stamp = item.frame->stamp_ns;
          anchor_wall = Clock::now();
        }
        const double due_s = double(item.frame->stamp_ns - anchor_stamp) * 1e-9 / speed;
        while (!cancel_ && secondsSince(anchor_wall) < due_s && speed_ == speed)
          std::this_thread::sleep_for(std::chrono::milliseconds(2));
      } else {
        anchor_speed = -1;
      }
      if (cancel_) break;
      pipeline.pushFrame(item.frame);
      ++pushed;
    }
    outcome->cancelled = cancel_;
    pipeline.finish();  // drains the synchroniser; finishes the async sink (its last map build)
    async.finish();     // idempotent join, in case finish() did not reach it
    outcome->stats = listener.stats();
    outcome->trajectory = listener.poses();
    outcome->keyframes = mapper.poses();
    outcome->cloud = mapper.cloud();
    outcome->map_builder = mapper.builder();
    outcome->message = std::string(outcome->cancelled ? "cancelled after " : "finished: ") +
                       std::to_string(outcome->stats.frames) + " frames, " +
                       std::to_string(outcome->stats.keyframes) + " keyframes, " +
                       std::to_string(outcome->cloud ? outcome->cloud->size() : 0) + " map points";
    (void)pushed;
  } catch (const std::exception& e) {
    outcome->failed = true;
    outcome->message = e.what();
  }
  outcome->wall_s = secondsSince(t0);
  bridge_->postFinished(outcome);
}

}  // namespace thermomap::gui
