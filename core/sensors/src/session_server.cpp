#include "thermomap/sensors/session_server.h"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "thermomap/io/session.h"
#include "thermomap/sensors/fake_gige_camera.h"
#include "thermomap/sensors/resend_relay.h"
#include "thermomap/sensors/udp_replay.h"

namespace thermomap {

struct SessionServer::Impl {
  SessionServerOptions opt;
  std::unique_ptr<SessionReader> reader;
  std::unique_ptr<FakeGigeCamera> camera;
  std::unique_ptr<GvspResendRelay> relay;
  std::size_t n_frames = 0;
  // Frames decoded ahead of the camera (PNG decoding stays off the camera's send thread).
  std::mutex m;
  std::condition_variable cv;
  std::deque<ThermalFrame> ready;
  std::size_t next_decode = 0;
  bool decode_done = false;
  std::atomic<bool> cancel{false};
  std::thread decoder, lidar;
  std::atomic<std::uint64_t> packets{0};
  std::atomic<bool> lidar_done{false};
  std::atomic<std::int64_t> first_frame_stamp{0};
  std::int64_t loops = 0;

  // One pass of the session plus one frame period: a looped session's stamps keep increasing.
  std::int64_t spanNs() const {
    const auto& fr = reader->frames();
    if (fr.empty()) return 1;
    const std::int64_t period = fr.size() > 1 ? (fr[n_frames - 1].stamp_ns - fr[0].stamp_ns) / std::int64_t(n_frames - 1) : 33333333;
    return fr[n_frames - 1].stamp_ns - fr[0].stamp_ns + period;
  }

  ~Impl() {
    cancel = true;
    cv.notify_all();
    relay.reset();
    camera.reset();
    if (decoder.joinable()) decoder.join();
    if (lidar.joinable()) lidar.join();
  }

  void decodeLoop() {
    while (!cancel) {
      std::unique_lock<std::mutex> lk(m);
      cv.wait(lk, [&] { return cancel || ready.size() < 16; });
      if (cancel) break;
      if (next_decode >= n_frames && opt.loop && n_frames > 0) {
        next_decode = 0;
        ++loops;
      }
      if (next_decode >= n_frames) {
        decode_done = true;
        cv.notify_all();
        break;
      }
      const std::size_t i = next_decode++;
      const std::int64_t shift = loops * spanNs();
      lk.unlock();
      ThermalFrame f = reader->readFrame(i);
      f.stamp_ns += shift;
      lk.lock();
      ready.push_back(std::move(f));
      cv.notify_all();
    }
  }

  bool provide(std::vector<std::uint16_t>& counts, std::int64_t& stamp) {
    std::unique_lock<std::mutex> lk(m);
    cv.wait(lk, [&] { return cancel || !ready.empty() || decode_done; });
    if (ready.empty()) return false;
    ThermalFrame f = std::move(ready.front());
    ready.pop_front();
    cv.notify_all();
    lk.unlock();
    counts = std::move(f.counts);
    stamp = f.stamp_ns;
    if (first_frame_stamp == 0) {
      first_frame_stamp = stamp;
      startLidar(stamp);
    }
    return true;
  }

  void startLidar(std::int64_t first_stamp) {
    if (!opt.lidar || lidar.joinable()) return;
    const std::int64_t host0 = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::system_clock::now().time_since_epoch()).count();
    lidar = std::thread([this, first_stamp, host0] {
      UdpReplayOptions o;
      o.host = opt.lidar_host;
      o.data_port = opt.lidar_data_port;
      o.position_port = opt.lidar_position_port;
      o.recorded_data_port = reader->info().lidar_port;
      // Packets stamped up to 0.2 s before the first frame go out at once: their sweep is the frame's.
      o.start_stamp_ns = first_stamp ? first_stamp - 200000000LL : 0;
      for (std::int64_t k = 0; !cancel; ++k) {
        o.sensor_time_shift_us = k * spanNs() / 1000;  // the sensor time keeps increasing over the loops
        UdpReplayer r(reader->lidarPcapPath(), o);
        const UdpReplayStats s = r.run(cancel, host0 - 200000000LL + k * spanNs());
        packets += s.sent;
        if (!opt.loop || !opt.camera) break;
      }
      lidar_done = true;
    });
  }
};

SessionServer::SessionServer(const std::string& session_dir, const SessionServerOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.opt = options;
  m.reader = std::make_unique<SessionReader>(session_dir);
  m.n_frames = m.reader->frames().size();
  if (options.max_frames && options.max_frames < m.n_frames) m.n_frames = options.max_frames;
  if (!options.camera) {
    m.decode_done = true;
    m.startLidar(0);
    return;
  }
  m.decoder = std::thread([this] { impl_->decodeLoop(); });
  FakeGigeCameraOptions co;
  co.interface_address = options.camera_address;
  co.serial = options.camera_serial;
  co.width = m.reader->info().width;
  co.height = m.reader->info().height;
  co.rate_hz = m.reader->info().thermal_rate_hz;
  co.gvsp_loss_ratio = options.resend_relay_address.empty() ? options.gvsp_loss_ratio : 0.0;
  co.mono8_only = options.mono8_only;
  if (options.camera_radiometry != SessionServerOptions::CameraRadiometry::None) {
    co.radiometry = m.reader->calibration().radiometry;
    co.radiometry_features = options.camera_radiometry == SessionServerOptions::CameraRadiometry::Ax5
                                 ? FakeGigeCameraOptions::RadiometryFeatures::Ax5
                                 : FakeGigeCameraOptions::RadiometryFeatures::IRFormat;
  }
  m.camera = std::make_unique<FakeGigeCamera>(co, [this](std::vector<std::uint16_t>& c, std::int64_t& s) {
    return impl_->provide(c, s);
  });
  if (!options.resend_relay_address.empty()) {
    ResendRelayOptions ro;
    ro.camera_address = options.camera_address;
    ro.relay_address = options.resend_relay_address;
    ro.loss_ratio = options.gvsp_loss_ratio;
    m.relay = std::make_unique<GvspResendRelay>(ro);
  }
}

SessionServer::~SessionServer() = default;

std::string SessionServer::cameraDeviceId() const { return impl_->camera ? impl_->camera->deviceId() : ""; }
std::string SessionServer::cameraAddress() const {
  return impl_->relay ? impl_->relay->address() : impl_->opt.camera_address;
}
int SessionServer::width() const { return impl_->reader->info().width; }
int SessionServer::height() const { return impl_->reader->info().height; }
double SessionServer::rateHz() const { return impl_->reader->info().thermal_rate_hz; }
std::size_t SessionServer::frameCount() const { return impl_->n_frames; }

SessionServerStats SessionServer::stats() const {
  SessionServerStats s;
  s.frames_served = impl_->camera ? impl_->camera->framesServed() : 0;
  s.camera_finished = !impl_->camera || impl_->camera->finished();
  s.packets_sent = impl_->packets;
  s.lidar_finished = !impl_->opt.lidar || impl_->lidar_done;
  if (impl_->relay) {
    const ResendRelayStats r = impl_->relay->stats();
    s.link_dropped = r.gvsp_dropped + r.resent_dropped;
    s.resend_requests = r.resend_requests;
    s.packets_resent = r.packets_resent;
    s.resend_misses = r.resend_misses;
  }
  return s;
}

bool SessionServer::finished() const {
  const SessionServerStats s = stats();
  return s.camera_finished && s.lidar_finished;
}

void SessionServer::setLossRatio(double ratio) {
  if (impl_->relay)
    impl_->relay->setLossRatio(ratio);
  else if (impl_->camera)
    impl_->camera->setLossRatio(ratio);
}

}  // namespace thermomap
