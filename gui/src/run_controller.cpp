#include "thermomap/buildinfo/resources.h"
#include "thermomap/gui/run_controller.h"

#include <QtGlobal>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>

#include "thermomap/engine/parameters.h"
#include "thermomap/engine/pipeline.h"
#include "thermomap/engine/sensor_source.h"
#include "thermomap/engine/threaded_pipeline.h"
#include "thermomap/loop/pipeline_loop_stage.h"
#include "thermomap/loop/vocabulary.h"
#include "thermomap/mapping/map_builder.h"

namespace thermomap::gui {

namespace {
using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Loop corrections (loop-closing thread) waiting for the mapping thread, and the edges to draw.
class LoopDisplay : public LoopClosureListener {
 public:
  explicit LoopDisplay(const LoopCloser* closer) : closer_(closer) {}
  void onPosesCorrected(const PoseCorrectionEvent& e) override {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, T] : e.moved) corrected_[id] = T;
    pending_ = true;
    ++events_;
  }
  // Keyframe poses moved by loops since the last call (empty when none).
  std::vector<std::pair<std::int64_t, SE3>> takeCorrections() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::pair<std::int64_t, SE3>> out;
    if (!pending_) return out;
    pending_ = false;
    for (const auto& [id, T] : corrected_) out.emplace_back(id, T);
    return out;
  }
  std::size_t events() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return events_;
  }

 private:
  const LoopCloser* closer_;
  mutable std::mutex mutex_;
  std::map<std::int64_t, SE3> corrected_;
  bool pending_ = false;
  std::size_t events_ = 0;
};

// Mapping thread (behind AsyncKeyframeSink): keyframes into the MapBuilder, a live map every interval,
// prepared for display here (the subsample the map view draws), not on the GUI thread.
class MapSink : public KeyframeSink {
 public:
  MapSink(const RigCalibration& calib, EngineBridge* bridge, double interval_s, const std::atomic<bool>& abandon,
          LoopDisplay* loops, const LoopCloser* closer)
      : builder_(std::make_shared<MapBuilder>(calib)),
        bridge_(bridge),
        interval_s_(interval_s),
        abandon_(abandon),
        loops_(loops),
        closer_(closer) {}

  void consume(const KeyframePtr& kf) override {
    KeyframeData d;
    d.id = kf->id;
    d.stamp_ns = kf->stamp_ns;
    d.T_world_cam = kf->T_world_cam;
    if (kf->raw) d.frame = *kf->raw;
    d.points_cam = kf->points;
    builder_->addKeyframe(std::move(d));
    ids_.push_back(kf->id);
    poses_[kf->id] = kf->T_world_cam;
    if (secondsSince(last_build_) >= interval_s_ && !abandon_) publish(pointBudgets().stream);
  }
  void finish() override {
    if (!abandon_ && builder_->keyframeCount() > 0) publish(pointBudgets().stream);
  }
  // Loop corrections move keyframes (and the map points anchored to them).
  void applyLoopCorrections() {
    if (!loops_) return;
    const auto moved = loops_->takeCorrections();
    if (moved.empty()) return;
    std::vector<std::pair<std::int64_t, SE3>> known;
    for (const auto& [id, T] : moved)
      if (poses_.count(id)) {
        poses_[id] = T;
        known.emplace_back(id, T);
      }
    if (!known.empty()) builder_->updatePoses(known);
  }
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> loopEdges() const {
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> out;
    if (!closer_) return out;
    for (const LoopRecord& l : closer_->loops()) {
      auto a = poses_.find(l.candidate_id), b = poses_.find(l.current_id);
      if (a != poses_.end() && b != poses_.end()) out.emplace_back(a->second.translation(), b->second.translation());
    }
    return out;
  }
  void publish(std::size_t budget) {
    applyLoopCorrections();
    auto snap = std::make_shared<MapSnapshot>();
    cloud_ = std::make_shared<const ThermoCloud>(builder_->build());
    snap->cloud = cloud_;
    snap->display = makeDisplayCloud(*cloud_, budget);
    snap->keyframes = poses();
    snap->loop_edges = loopEdges();
    bridge_->postMap(snap);
    last_build_ = Clock::now();
  }
  std::shared_ptr<const ThermoCloud> cloud() const { return cloud_; }
  // The final map, once the loop thread is done (its last corrections applied).
  void rebuildFinal() {
    const bool moved = loops_ && !loops_->takeCorrections().empty();
    if (moved || !cloud_) {
      if (loops_) {  // takeCorrections() emptied the queue: re-read every corrected pose from the closer
        std::vector<std::pair<std::int64_t, SE3>> all;
        for (const auto& [id, T] : closer_->correctedKeyframePoses())
          if (poses_.count(id)) {
            poses_[id] = T;
            all.emplace_back(id, T);
          }
        if (!all.empty()) builder_->updatePoses(all);
      }
      if (builder_->keyframeCount() > 0) cloud_ = std::make_shared<const ThermoCloud>(builder_->build());
    }
  }
  std::shared_ptr<MapBuilder> builder() const { return builder_; }
  std::vector<SE3> poses() const {
    std::vector<SE3> out;
    out.reserve(ids_.size());
    for (std::int64_t id : ids_) out.push_back(poses_.at(id));
    return out;
  }

 private:
  std::shared_ptr<MapBuilder> builder_;
  EngineBridge* bridge_;
  double interval_s_;
  const std::atomic<bool>& abandon_;
  LoopDisplay* loops_;
  const LoopCloser* closer_;
  Clock::time_point last_build_ = Clock::now();
  std::vector<std::int64_t> ids_;
  std::map<std::int64_t, SE3> poses_;
  std::shared_ptr<const ThermoCloud> cloud_;
};

// The loop-closing vocabulary: $THERMOMAP_VOCABULARY, the installed package's resources, the source tree's.
std::string findVocabulary() {
  if (const char* e = std::getenv("THERMOMAP_VOCABULARY"); e && *e) return e;
  return findResource("vocabulary/thermal_orb_k10d4.tmvoc");
}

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
    if (r.lidar_only) ++stats_.lidar_only;
    if (r.new_keyframe) ++stats_.keyframes;
    if (first_stamp_ < 0) first_stamp_ = r.stamp_ns;
    const Eigen::Vector3d pos = r.T_world_cam.translation();
    if (!trajectory_.empty() && r.stamp_ns > last_stamp_)
      stats_.speed_mps = (pos - trajectory_.back()).norm() / (double(r.stamp_ns - last_stamp_) * 1e-9);
    trajectory_.push_back(pos);
    poses_.push_back({r.stamp_ns, r.T_world_cam_at_stamp});  // the trajectory reports the pose at the stamp
    last_stamp_ = r.stamp_ns;
    stats_.ms_per_frame = r.tracking_ms;
    total_ms_ += r.tracking_ms;
    stats_.mean_ms_per_frame = total_ms_ / double(stats_.frames);
    stats_.residual_sigma = r.sigma;
    stats_.inlier_ratio = r.inlier_ratio;
    stats_.status = r.lidar_only ? "tracked by the LiDAR" : toString(r.status);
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
    // Not joined here: the worker (nice +15) still has to return, and on a loaded machine a low-priority
    // thread waits long for a core (bench_gui_stall: a 250 ms stall). start() and the destructor join it.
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
  // The engine runs below the GUI's priority (Linux: per-thread nice, inherited by every thread the run
  // starts: tracking, mapping, loop closing). At full speed it takes all the CPU the GUI leaves; the GUI
  // thread and the software-GL threads that draw for it get the CPU first, so the event loop does not stall.
#ifdef __linux__
  if (opt.worker_nice > 0) setpriority(PRIO_PROCESS, id_t(syscall(SYS_gettid)), opt.worker_nice);
#endif
  auto outcome = std::make_shared<RunOutcome>();
  const auto t0 = Clock::now();
  try {
    std::shared_ptr<SensorSource> source = std::move(opt.source);
    if (source) {
      // live input: opened and paced by its devices
    } else if (!opt.frames_dir.empty()) {
      if (opt.calibration.empty())
        throw InputError(path + ": no rig calibration for the frames in " + opt.frames_dir + "; cannot run");
      source = SensorSource::openPcapFrames(path, opt.frames_dir, opt.calibration);
    } else {
      source = SensorSource::open(path);
    }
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
    for (const auto& [name, value] : source->parameterDefaults())  // the input's own defaults (as the CLI)
      if (!registry.isAssigned(name)) {
        registry.set(name, value, "source");
        bridge_->postLog(QtInfoMsg, "run: " + name + " = " + value + " (this input's default)");
      }
    PipelineParams params = pipelineParamsFrom(registry);
    bridge_->postLog(QtInfoMsg, "run: " + source->description());
    // Loops are closed unless the preferences turn engine.loop_closure off (as `thermomap-cli run`).
    params.loop_closure = opt.loop_closure && (params.loop_closure || registry.isDefault("engine.loop_closure"));
    std::unique_ptr<LoopClosingStage> loop;
    std::unique_ptr<LoopDisplay> loop_display;
    if (params.loop_closure) {
      const std::string vocab = findVocabulary();
      if (vocab.empty()) {
        bridge_->postLog(QtWarningMsg, "loop closing off: vocabulary thermal_orb_k10d4.tmvoc not found "
                                       "(set THERMOMAP_VOCABULARY)");
      } else {
        loop = std::make_unique<LoopClosingStage>(calib, std::make_shared<Vocabulary>(Vocabulary::load(vocab)));
        loop_display = std::make_unique<LoopDisplay>(&loop->closer());
        loop->closer().addListener(loop_display.get());
      }
    }

    Pipeline pipeline(calib, params);
    MapSink mapper(calib, bridge_, opt.map_interval_s, abandon_, loop_display.get(), loop ? &loop->closer() : nullptr);
    const std::size_t capacity = std::size_t(std::max(1, params.keyframe_queue_capacity));
    AsyncKeyframeSink async(mapper, capacity, OverflowPolicy::Block);
    std::unique_ptr<AsyncKeyframeSink> loop_async;
    SnapshotListener listener(calib, bridge_, source->frameCount());
    pipeline.addListener(&listener);
    pipeline.addKeyframeSink(&async);
    if (loop) {
      loop_async = std::make_unique<AsyncKeyframeSink>(*loop, capacity, OverflowPolicy::Block);
      pipeline.addKeyframeSink(loop_async.get());
      pipeline.addListener(loop.get());
    }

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
    pipeline.finish();  // drains the synchroniser; finishes the async sinks (the last map build)
    async.finish();     // idempotent joins, in case finish() did not reach them
    if (loop_async) loop_async->finish();
    outcome->stats = listener.stats();
    outcome->trajectory = listener.poses();
    if (loop) {
      outcome->stats.loops = loop->closer().stats().accepted;
      // Every frame moves with its reference keyframe's correction (as the CLI's trajectory.tum).
      std::vector<PipelineSummary::StampedPose> raw;
      for (const auto& p : outcome->trajectory) raw.push_back({p.stamp_ns, p.T_world_cam, TrackStatus{}});
      const auto corrected = loop->correctedTrajectory(raw);
      for (std::size_t i = 0; i < corrected.size() && i < outcome->trajectory.size(); ++i)
        outcome->trajectory[i].T_world_cam = corrected[i].T_world_cam;
    }
    if (!abandon_) mapper.rebuildFinal();
    outcome->keyframes = mapper.poses();
    outcome->loop_edges = mapper.loopEdges();
    outcome->cloud = mapper.cloud();
    if (outcome->cloud && !abandon_) {
      outcome->display = makeDisplayCloud(*outcome->cloud, pointBudgets().still);
      outcome->display_lod = outcome->display->size() > pointBudgets().interactive
                                 ? subsample(*outcome->display, pointBudgets().interactive)
                                 : outcome->display;
    }
    outcome->map_builder = mapper.builder();
    outcome->message = std::string(outcome->cancelled ? "cancelled after " : "finished: ") +
                       std::to_string(outcome->stats.frames) + " frames, " +
                       std::to_string(outcome->stats.keyframes) + " keyframes, " +
                       std::to_string(outcome->cloud ? outcome->cloud->size() : 0) + " map points" +
                       (loop ? ", " + std::to_string(outcome->stats.loops) + " loops" : std::string());
    (void)pushed;
  } catch (const std::exception& e) {
    outcome->failed = true;
    outcome->message = e.what();
  }
  outcome->wall_s = secondsSince(t0);
  bridge_->postFinished(outcome);
}

}  // namespace thermomap::gui
