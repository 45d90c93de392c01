#include "thermomap/engine/live_source.h"

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>

namespace thermomap {

namespace {
std::int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}
}  // namespace

struct LiveSensorSource::Impl {
  LiveSourceOptions opt;
  std::mutex rec_m;                   // held while a device thread hands an item to the recorder
  SessionRecorder* recorder = nullptr;  // guarded by rec_m
  std::chrono::steady_clock::time_point last_arrival{};
  RigCalibration calib;
  std::unique_ptr<GigeCamera> camera;
  std::unique_ptr<LiveLidarSource> lidar;
  std::int64_t offset_ns = 0;  // t_lidar = t_camera + offset

  mutable std::mutex m;
  std::condition_variable cv;
  struct PendingFrame {
    ThermalFramePtr frame;
    std::chrono::steady_clock::time_point arrived;
  };
  std::deque<PendingFrame> frames;
  std::deque<LidarScanPtr> scans;
  std::int64_t last_scan_cam_t = INT64_MIN;  // camera-clock end of the newest sweep received
  bool lidar_receiving = true;
  bool stopped = false;
  std::uint64_t frames_out = 0, scans_out = 0, frames_dropped = 0;
  std::deque<double> latency_ms;
  std::vector<std::string> events;

  void onFrame(const ThermalFramePtr& f) {
    {
      std::lock_guard<std::mutex> lk(rec_m);
      if (recorder) recorder->addFrame(f);
    }
    {
      std::lock_guard<std::mutex> lk(m);
      if (stopped) return;
      if (frames.size() >= opt.max_queued_frames) {
        frames.pop_front();
        ++frames_dropped;
      }
      frames.push_back({f, std::chrono::steady_clock::now()});
    }
    cv.notify_all();
  }
  void onScan(const LidarScanPtr& s) {
    {
      std::lock_guard<std::mutex> lk(m);
      if (stopped) return;
      scans.push_back(s);
      last_scan_cam_t = std::max(last_scan_cam_t, s->end_stamp_ns - offset_ns);
    }
    cv.notify_all();
  }
  void onPacket(const std::uint8_t* p, std::size_t n, std::int64_t s, int port) {
    std::lock_guard<std::mutex> lk(rec_m);
    if (recorder) recorder->addLidarPacket(p, n, s, port);
  }
  void onEvent(const std::string& e, bool ok, bool is_lidar) {
    {
      std::lock_guard<std::mutex> lk(rec_m);
      if (recorder) recorder->addEvent(nowNs(), e);
    }
    {
      std::lock_guard<std::mutex> lk(m);
      events.push_back(e);
      if (is_lidar) lidar_receiving = ok;
    }
    cv.notify_all();
  }

  // With m held: the next item that may go out now, if any.
  bool pick(SensorItem& item) {
    const bool have_lidar = lidar != nullptr;
    if (!scans.empty()) {
      const std::int64_t st = scans.front()->end_stamp_ns - offset_ns;
      if (frames.empty() || st <= frames.front().frame->stamp_ns) {
        item.scan = scans.front();
        scans.pop_front();
        ++scans_out;
        return true;
      }
    }
    if (!frames.empty()) {
      const PendingFrame f = frames.front();
      const bool covered = !have_lidar || !lidar_receiving || last_scan_cam_t > f.frame->stamp_ns || stopped;
      const bool waited = std::chrono::steady_clock::now() - f.arrived > std::chrono::duration<double>(opt.lidar_wait_s);
      if (covered || waited) {
        item.frame = f.frame;
        frames.pop_front();
        ++frames_out;
        last_arrival = f.arrived;
        latency_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - f.arrived).count());
        if (latency_ms.size() > 10000) latency_ms.pop_front();
        return true;
      }
    }
    if (stopped && !scans.empty()) {
      item.scan = scans.front();
      scans.pop_front();
      ++scans_out;
      return true;
    }
    return false;
  }
};

LiveSensorSource::LiveSensorSource(const LiveSourceOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.opt = options;
  m.calib = options.calibration;
  m.offset_ns = std::int64_t(std::llround(m.calib.time_offset_s * 1e9));
  if (!options.use_camera && !options.use_lidar) throw InputError("live input: neither a camera nor a LiDAR given");
  if (options.use_camera) {
    m.camera = std::make_unique<GigeCamera>(options.camera);
    if (m.calib.camera.width != m.camera->width() || m.calib.camera.height != m.camera->height())
      throw InputError(m.camera->description() + ": the calibration's camera is " + std::to_string(m.calib.camera.width) +
                       "x" + std::to_string(m.calib.camera.height) + "; expected the camera's size (pass the rig's "
                       "calibration for this camera, or --width/--height)");
    if (auto r = m.camera->radiometry()) {
      const double e = m.calib.radiometry.emissivity, refl = m.calib.radiometry.reflected_temp_k;
      m.calib.radiometry = *r;
      m.calib.radiometry.emissivity = e;
      m.calib.radiometry.reflected_temp_k = refl;
    }
  }
  if (options.use_lidar) m.lidar = std::make_unique<LiveLidarSource>(options.lidar);
}

void LiveSensorSource::start(SessionRecorder* recorder) {
  Impl& m = *impl_;
  setRecorder(recorder);
  if (m.lidar)
    m.lidar->start([this](const std::uint8_t* p, std::size_t n, std::int64_t s, int port) { impl_->onPacket(p, n, s, port); },
                   [this](const LidarScanPtr& s) { impl_->onScan(s); },
                   [this](const std::string& e, bool ok) { impl_->onEvent(e, ok, true); });
  if (m.camera)
    m.camera->start([this](const ThermalFramePtr& f, std::int64_t) { impl_->onFrame(f); },
                    [this](const std::string& e, bool ok) { impl_->onEvent(e, ok, false); });
}

void LiveSensorSource::setRecorder(SessionRecorder* recorder) {
  std::lock_guard<std::mutex> lk(impl_->rec_m);
  impl_->recorder = recorder;
}

std::chrono::steady_clock::time_point LiveSensorSource::lastFrameArrival() const {
  std::lock_guard<std::mutex> lk(impl_->m);
  return impl_->last_arrival;
}

LiveSensorSource::~LiveSensorSource() {
  stop();
  stopDevices();
}

void LiveSensorSource::stopDevices() {
  if (impl_->camera) impl_->camera->stop();
  if (impl_->lidar) impl_->lidar->stop();
}

bool LiveSensorSource::next(SensorItem& item) {
  item = SensorItem{};
  std::unique_lock<std::mutex> lk(impl_->m);
  for (;;) {
    if (impl_->pick(item)) return true;
    if (impl_->stopped) return false;
    impl_->cv.wait_for(lk, std::chrono::milliseconds(20));
  }
}

void LiveSensorSource::stop() {
  {
    std::lock_guard<std::mutex> lk(impl_->m);
    impl_->stopped = true;
  }
  impl_->cv.notify_all();
}

const RigCalibration& LiveSensorSource::calibration() const { return impl_->calib; }

std::vector<TumPose> LiveSensorSource::groundTruth() const {
  std::vector<TumPose> gt = impl_->opt.groundtruth_device_clock;
  if (gt.empty() || !impl_->camera) return gt;
  const CameraStats cs = impl_->camera->stats();
  // The mapping the frames' stamps use (device-mapped stamps), else the fitted receive offset.
  const double offset = cs.stamp_offset_s != 0 ? cs.stamp_offset_s : cs.device_offset_s;
  for (auto& p : gt) p.stamp_s += offset;
  return gt;
}

std::string LiveSensorSource::description() const {
  std::string d = "live";
  if (impl_->camera) d += " camera " + impl_->camera->description();
  if (impl_->lidar) d += (impl_->camera ? " +" : "") + std::string(" ") + impl_->lidar->description();
  return d;
}

LiveSourceStats LiveSensorSource::stats() const {
  LiveSourceStats s;
  if (impl_->camera) s.camera = impl_->camera->stats();
  if (impl_->lidar) s.lidar = impl_->lidar->stats();
  std::lock_guard<std::mutex> lk(impl_->m);
  s.frames_out = impl_->frames_out;
  s.scans_out = impl_->scans_out;
  s.frames_dropped = impl_->frames_dropped;
  s.latency_ms.assign(impl_->latency_ms.begin(), impl_->latency_ms.end());
  return s;
}

std::vector<std::string> LiveSensorSource::takeEvents() {
  std::lock_guard<std::mutex> lk(impl_->m);
  std::vector<std::string> e;
  e.swap(impl_->events);
  return e;
}

const GigeCamera* LiveSensorSource::camera() const { return impl_->camera.get(); }
const LiveLidarSource* LiveSensorSource::lidar() const { return impl_->lidar.get(); }

}  // namespace thermomap
