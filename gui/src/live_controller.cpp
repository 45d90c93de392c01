#include "thermomap/gui/live_controller.h"

#include <QMetaObject>
#include <QPointer>
#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>

#include "thermomap/engine/live_source.h"
#include "thermomap/io/calibration.h"
#include "thermomap/sensors/recorder.h"

namespace thermomap::gui {

namespace {
using Clock = std::chrono::steady_clock;
constexpr std::size_t kMaxRunQueue = 300;  // frames waiting for the tracker: as LiveSensorSource's own bound
}  // namespace

// The pump -> Run live hand-over: a bounded queue; frames beyond kMaxRunQueue are dropped (oldest first) and
// counted, as LiveSensorSource does for a slow consumer.
struct LiveController::Forward {
  std::mutex m;
  std::condition_variable cv;
  std::deque<SensorItem> items;
  std::size_t frames = 0;
  std::uint64_t dropped = 0;
  bool closed = false;

  void push(const SensorItem& it) {
    {
      std::lock_guard<std::mutex> lk(m);
      if (closed) return;
      if (it.frame && frames >= kMaxRunQueue) {
        auto f = std::find_if(items.begin(), items.end(), [](const SensorItem& x) { return bool(x.frame); });
        if (f != items.end()) {
          items.erase(f);
          --frames;
          ++dropped;
        }
      }
      items.push_back(it);
      if (it.frame) ++frames;
    }
    cv.notify_all();
  }
  bool pop(SensorItem& it) {
    std::unique_lock<std::mutex> lk(m);
    cv.wait(lk, [&] { return closed || !items.empty(); });
    if (items.empty()) return false;
    it = std::move(items.front());
    items.pop_front();
    if (it.frame) --frames;
    return true;
  }
  void close() {
    {
      std::lock_guard<std::mutex> lk(m);
      closed = true;
    }
    cv.notify_all();
  }
  bool isClosed() {
    std::lock_guard<std::mutex> lk(m);
    return closed;
  }
};

namespace {
// What the RunController reads during Run live.
class ForwardSource : public SensorSource {
 public:
  ForwardSource(std::shared_ptr<LiveController::Forward> q, RigCalibration calib, std::string description)
      : q_(std::move(q)), calib_(std::move(calib)), description_(std::move(description)) {}
  ~ForwardSource() override { q_->close(); }
  bool next(SensorItem& item) override { return q_->pop(item); }
  const RigCalibration& calibration() const override { return calib_; }
  std::string description() const override { return description_; }

 private:
  std::shared_ptr<LiveController::Forward> q_;
  RigCalibration calib_;
  std::string description_;
};

LidarScanPtr nearestScan(const std::deque<LidarScanPtr>& scans, std::int64_t frame_stamp_ns, double offset_s) {
  const std::int64_t t = frame_stamp_ns + std::int64_t(std::llround(offset_s * 1e9));
  LidarScanPtr best;
  std::int64_t best_d = 200'000'000;  // 0.2 s, as the run's overlay
  for (const auto& s : scans) {
    const std::int64_t d = std::llabs((s->stamp_ns + s->end_stamp_ns) / 2 - t);
    if (d < best_d) best_d = d, best = s;
  }
  return best;
}
}  // namespace

LiveController::LiveController(QObject* parent) : QObject(parent), bridge_(new EngineBridge(this)) {
  qRegisterMetaType<LiveStatus>();
}

LiveController::~LiveController() {
  ++generation_;
  if (opener_.joinable()) opener_.join();
  for (std::thread& t : finishers_)  // recordings being finished: everything reaches the disk first
    if (t.joinable()) t.join();
  if (recorder_) {
    if (source_) source_->setRecorder(nullptr);
    try {
      recorder_->finish();
    } catch (const std::exception&) {
      // the .partial folder stays for `thermomap-cli recover`
    }
  }
  stopThreads();
}

void LiveController::connectDevices(const LiveConnection& c) {
  if (connected_ || connecting_) disconnectDevices();
  if (opener_.joinable()) opener_.join();
  connection_ = c;
  connecting_ = true;
  const quint64 gen = ++generation_;
  opener_ = std::thread([this, c, gen] {
    std::shared_ptr<LiveSensorSource> source;
    QString error;
    try {
      if (c.calibration.empty()) throw InputError("live sensors: no rig calibration chosen (a calibration.yaml is required)");
      if (c.camera.empty() && c.lidar.empty()) throw InputError("live sensors: choose a camera and/or a LiDAR source");
      LiveSourceOptions lo;
      lo.calibration = loadCalibrationYaml(c.calibration);
      lo.use_camera = !c.camera.empty();
      lo.camera.device = c.camera;
      lo.camera.width = c.width;
      lo.camera.height = c.height;
      lo.camera.pixel_format = c.pixel_format;
      lo.camera.frame_rate_hz = c.frame_rate_hz;
      lo.camera.packet_size = c.packet_size;
      lo.camera.packet_resend = c.packet_resend;
      lo.camera.reconnect = c.reconnect;
      lo.use_lidar = !c.lidar.empty();
      if (lo.use_lidar) {
        lo.lidar = parseLidarSpec(c.lidar);
        lo.lidar.stream.position_port = c.lidar_position_port;
      }
      source = std::make_shared<LiveSensorSource>(lo);
      source->start();
    } catch (const std::exception& e) {
      source.reset();
      error = QString::fromStdString(e.what());
    }
    QMetaObject::invokeMethod(this, [this, source, error, gen] { onOpened(source, error, gen); }, Qt::QueuedConnection);
  });
}

void LiveController::onOpened(std::shared_ptr<LiveSensorSource> source, const QString& error, quint64 generation) {
  if (generation != generation_) {  // disconnected meanwhile: close the devices off the GUI thread
    if (source) std::thread([s = std::move(source)]() mutable { s.reset(); }).detach();
    return;
  }
  connecting_ = false;
  if (!source) {
    emit connectFailed(error);
    return;
  }
  source_ = std::move(source);
  description_ = QString::fromStdString(source_->description());
  radiometry_ = source_->calibration().radiometry;
  connected_ = true;
  stop_ = false;
  pump_ = std::thread([this] { pump(); });
  watcher_ = std::thread([this] { watch(); });
  emit connected(description_);
}

void LiveController::stopThreads() {
  stop_ = true;
  endRun();
  if (source_) source_->stop();
  if (pump_.joinable()) pump_.join();
  if (watcher_.joinable()) watcher_.join();
  source_.reset();
}

void LiveController::disconnectDevices() {
  ++generation_;
  connecting_ = false;
  // The recorder is detached first (it keeps everything received so far) and finished on a worker.
  if (recording_) stopRecording();
  const bool was = connected_;
  connected_ = false;
  stopThreads();
  if (was) emit disconnected();
}

bool LiveController::startRecording(const QString& dir, QString* error) {
  auto fail = [&](const QString& m) {
    if (error) *error = m;
    return false;
  };
  if (!connected_ || !source_) return fail(tr("no sensors connected (File > Connect sensors)"));
  if (recording_) return fail(tr("already recording"));
  const std::string out = dir.toStdString();
  if (out.empty()) return fail(tr("no output folder chosen"));
  if (std::filesystem::exists(out))
    return fail(tr("%1: already exists; refusing to overwrite it (choose a new folder name)").arg(dir));
  try {
    RecorderOptions ro;
    ro.out_dir = out;
    ro.calibration = source_->calibration();
    ro.info.width = ro.calibration.camera.width;
    ro.info.height = ro.calibration.camera.height;
    ro.info.lidar_model = connection_.lidar_model;
    ro.info.created_by = "thermomap (GUI) record";
    if (const GigeCamera* cam = source_->camera()) {
      ro.info.thermal_model = cam->info().vendor + " " + cam->info().model;
      if (cam->frameRate() > 0) ro.info.thermal_rate_hz = cam->frameRate();
      ro.camera_description = cam->description();
    }
    if (const LiveLidarSource* l = source_->lidar()) {
      ro.lidar_description = l->description();
      ro.source_data_port = l->dataPort();
      ro.source_position_port = l->positionPort();
    }
    auto rec = std::make_shared<SessionRecorder>(ro);
    {
      std::lock_guard<std::mutex> lk(rec_m_);
      recorder_ = rec;
      rec_dir_ = out;
      rec_t0_ = Clock::now();
    }
    source_->setRecorder(rec.get());
  } catch (const std::exception& e) {
    return fail(QString::fromStdString(e.what()));
  }
  recording_ = true;
  emit recordingStarted(dir);
  return true;
}

void LiveController::stopRecording() {
  if (!recording_) return;
  recording_ = false;
  if (source_) source_->setRecorder(nullptr);  // no device thread uses it after this returns
  std::shared_ptr<SessionRecorder> rec;
  std::string dir;
  {
    std::lock_guard<std::mutex> lk(rec_m_);
    rec = std::move(recorder_);
    dir = rec_dir_;
  }
  // The queue drains on a worker; the result comes back queued.
  QPointer<LiveController> self(this);
  finishers_.emplace_back([self, rec, dir] {
    QString summary, error;
    try {
      rec->finish();
      const RecorderStats r = rec->stats();
      summary = QString("%1 frames (%2 dropped), %3 LiDAR packets (%4 dropped), %5 MB")
                    .arg(r.frames_written)
                    .arg(r.frames_dropped)
                    .arg(r.packets_written)
                    .arg(r.packets_dropped)
                    .arg(double(r.bytes_written) / 1e6, 0, 'f', 1);
    } catch (const std::exception& e) {
      error = QString::fromStdString(e.what());
    }
    if (!self) return;  // the window is gone; the recording is finished on disk anyway
    QMetaObject::invokeMethod(self.data(), [self, dir, summary, error] {
      if (!self) return;
      if (error.isEmpty())
        emit self->recordingFinished(QString::fromStdString(dir), summary);
      else
        emit self->recordingFailed(error);
    }, Qt::QueuedConnection);
  });
}

std::unique_ptr<SensorSource> LiveController::runSource() {
  if (!connected_ || !source_) return nullptr;
  auto q = std::make_shared<Forward>();
  {
    std::lock_guard<std::mutex> lk(forward_m_);
    if (forward_) forward_->close();
    forward_ = q;
  }
  return std::make_unique<ForwardSource>(q, source_->calibration(), source_->description());
}

void LiveController::endRun() {
  std::lock_guard<std::mutex> lk(forward_m_);
  if (forward_) forward_->close();
  forward_.reset();
}

bool LiveController::isRunning() const {
  std::lock_guard<std::mutex> lk(forward_m_);
  return forward_ && !forward_->isClosed();
}

void LiveController::pump() {
  std::shared_ptr<LiveSensorSource> source = source_;
  const RigCalibration calib = source->calibration();
  std::deque<LidarScanPtr> scans;
  SensorItem item;
  while (source->next(item)) {
    if (item.frame) {
      std::lock_guard<std::mutex> lk(arrival_m_);
      arrivals_.emplace_back(item.frame.get(), source->lastFrameArrival());
      if (arrivals_.size() > 256) arrivals_.erase(arrivals_.begin(), arrivals_.begin() + 128);
    }
    std::shared_ptr<Forward> fw;
    {
      std::lock_guard<std::mutex> lk(forward_m_);
      fw = forward_;
    }
    if (fw && !fw->isClosed()) {
      fw->push(item);
      continue;
    }
    if (item.scan) {
      scans.push_back(item.scan);
      while (scans.size() > 6) scans.pop_front();
      continue;
    }
    if (!item.frame) continue;
    auto snap = std::make_shared<FrameSnapshot>();
    snap->frame = item.frame;
    if (auto scan = nearestScan(scans, item.frame->stamp_ns, calib.time_offset_s))
      snap->overlay = SessionSource::project(*scan, calib);
    snap->stats.status = "live (not tracking)";
    bridge_->postFrame(std::move(snap));
  }
}

LiveStatus LiveController::gatherStatus() {
  LiveStatus st;
  st.connected = true;
  st.running = isRunning();
  const LiveSourceStats s = source_->stats();
  st.has_camera = source_->camera() != nullptr;
  st.has_lidar = source_->lidar() != nullptr;
  st.camera_connected = s.camera.connected;
  st.frames = s.camera.completed;
  st.incomplete = s.camera.incomplete;
  st.dropped = s.camera.dropped + s.frames_dropped;
  st.fps = s.camera.fps;
  st.packets = s.lidar.data_packets;
  st.packets_lost = s.lidar.lost_packets;
  st.packets_bad = s.lidar.malformed_packets;
  st.rpm = s.lidar.rpm;
  std::lock_guard<std::mutex> lk(rec_m_);
  if (recorder_) {
    const RecorderStats r = recorder_->stats();
    st.recording = true;
    st.recording_dir = rec_dir_;
    st.recording_s = std::chrono::duration<double>(Clock::now() - rec_t0_).count();
    st.rec_frames = r.frames_written;
    st.rec_packets = r.packets_written;
    st.rec_drops = r.frames_dropped + r.packets_dropped;
    st.rec_mb = double(r.bytes_written) / 1e6;
    st.rec_writer_cpu_s = r.write_cpu_s;
    st.rec_failed = r.failed;
    st.rec_error = r.error;
  }
  return st;
}

void LiveController::watch() {
  auto last = Clock::now() - std::chrono::seconds(1);
  while (!stop_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    for (const std::string& e : source_->takeEvents()) {
      // The source's events say which device and when; "back"/"reconnected" ones end a loss.
      const bool ok = e.find("lost") == std::string::npos && e.find("silent") == std::string::npos;
      const QString text = QString::fromStdString(e);
      QMetaObject::invokeMethod(this, [this, text, ok] { emit deviceEvent(text, ok); }, Qt::QueuedConnection);
    }
    if (Clock::now() - last >= std::chrono::milliseconds(250)) {
      last = Clock::now();
      const LiveStatus st = gatherStatus();
      QMetaObject::invokeMethod(this, [this, st] {
        if (!connected_) return;
        status_ = st;
        emit statusChanged(st);
      }, Qt::QueuedConnection);
    }
  }
}

void LiveController::noteShown(const ThermalFrame* frame) {
  const auto now = Clock::now();
  std::lock_guard<std::mutex> lk(arrival_m_);
  for (auto it = arrivals_.rbegin(); it != arrivals_.rend(); ++it)
    if (it->first == frame) {
      display_latency_ms_.push_back(std::chrono::duration<double, std::milli>(now - it->second).count());
      if (display_latency_ms_.size() > 10000) display_latency_ms_.erase(display_latency_ms_.begin());
      return;
    }
}

std::vector<double> LiveController::displayLatenciesMs() const {
  std::lock_guard<std::mutex> lk(arrival_m_);
  return display_latency_ms_;
}

}  // namespace thermomap::gui
