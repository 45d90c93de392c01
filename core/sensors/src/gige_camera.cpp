// GigE Vision camera through Aravis 0.8 (see gige_camera.h). Aravis/GLib only in this file.
#include "thermomap/sensors/gige_camera.h"

#include <arv.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>

#include "aravis_util.h"

namespace thermomap {

std::vector<CameraDeviceInfo> discoverCameras() {
  arv_update_device_list();
  std::vector<CameraDeviceInfo> out;
  const unsigned n = arv_get_n_devices();
  for (unsigned i = 0; i < n; ++i) {
    CameraDeviceInfo d;
    d.id = arvutil::str(arv_get_device_id(i));
    d.vendor = arvutil::str(arv_get_device_vendor(i));
    d.model = arvutil::str(arv_get_device_model(i));
    d.serial = arvutil::str(arv_get_device_serial_nbr(i));
    d.address = arvutil::str(arv_get_device_address(i));
    d.protocol = arvutil::str(arv_get_device_protocol(i));
    out.push_back(d);
  }
  return out;
}

namespace {

std::int64_t hostNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

bool isRawCountFormat(const std::string& f) { return f == "Mono16" || f == "Mono14" || f == "Mono12"; }

// The device clock against the host's, from (host receive - device) over the recent frames. Receive latency
// only adds (scheduling, a busy network), so the clock relation is the lower envelope: the offset is the
// smallest value in the newest third of the samples, the drift the slope between the smallest values of the
// oldest and the newest third (robust to latency spikes and stalls, unlike a least-squares line).
class ClockFit {
 public:
  void add(std::int64_t host_ns, std::int64_t device_ns) {
    if (device_ns == 0) return;
    if (samples_.empty()) t0_ = host_ns, d0_ = host_ns - device_ns;
    samples_.push_back({double(host_ns - t0_) * 1e-9, double((host_ns - device_ns) - d0_) * 1e-9});
    if (samples_.size() > 3000) samples_.pop_front();
  }
  void result(double& offset_s, double& drift_ppm) const {
    if (samples_.empty()) return;
    const std::size_t n = samples_.size(), third = std::max<std::size_t>(1, n / 3);
    auto lowest = [&](std::size_t from, std::size_t to) {
      std::pair<double, double> best = samples_[from];
      for (std::size_t i = from; i < to; ++i)
        if (samples_[i].second < best.second) best = samples_[i];
      return best;
    };
    const auto late = lowest(n - third, n);
    offset_s = double(d0_) * 1e-9 + late.second;
    if (n < 30 || samples_.back().first - samples_.front().first < 2.0) return;
    const auto early = lowest(0, third);
    if (late.first - early.first > 0.5) drift_ppm = (late.second - early.second) / (late.first - early.first) * 1e6;
  }

 private:
  std::deque<std::pair<double, double>> samples_;
  std::int64_t t0_ = 0, d0_ = 0;
};

}  // namespace

struct GigeCamera::Impl {
  GigeCameraOptions opt;
  CameraDeviceInfo info;
  std::string open_name;  // what reconnects open (the address once known)
  ArvCamera* camera = nullptr;
  ArvStream* stream = nullptr;
  int width = 0, height = 0;
  std::string pixel_format;
  double frame_rate = 0;
  std::optional<Radiometry> radiometry;

  mutable std::mutex m;
  CameraStats stats;
  ClockFit clock;
  std::deque<std::int64_t> recent;  // delivery times for fps
  std::thread thread;
  std::atomic<bool> running{false};
  FrameCallback on_frame;
  EventCallback on_event;
  std::uint64_t next_index = 0;
  std::optional<std::uint64_t> last_frame_id;
  std::uint64_t failed_since_delivery = 0;

  ~Impl() { close(); }

  std::string who() const {
    std::string s = "camera '" + opt.device + "'";
    if (!info.model.empty()) s += " (" + info.vendor + " " + info.model + (info.serial.empty() ? "" : ", serial " + info.serial) + ")";
    return s;
  }

  void close() {
    if (stream) {
      g_object_unref(stream);
      stream = nullptr;
    }
    if (camera) {
      g_object_unref(camera);
      camera = nullptr;
    }
  }

  // Opens and configures; throws InputError. `initial` false: a reconnect (same settings, no new checks).
  void open(bool initial) {
    GError* err = nullptr;
    const std::string name = open_name.empty() ? opt.device : open_name;
    camera = arv_camera_new(name.c_str(), &err);
    if (!camera) {
      const std::string why = arvutil::take(err);
      throw InputError("camera '" + opt.device + "': not found or not answering (" + why +
                       "); expected a GigE Vision camera at that IPv4 address, or an Aravis device id / serial "
                       "from `thermomap-cli devices`");
    }
    if (initial) {
      info.id = arvutil::str(arv_camera_get_device_id(camera, nullptr));
      info.vendor = arvutil::str(arv_camera_get_vendor_name(camera, nullptr));
      info.model = arvutil::str(arv_camera_get_model_name(camera, nullptr));
      info.serial = arvutil::str(arv_camera_get_device_serial_number(camera, nullptr));
      info.protocol = arv_camera_is_gv_device(camera) ? "GigEVision" : (arv_camera_is_uv_device(camera) ? "USB3Vision" : "other");
      ArvDevice* dev = arv_camera_get_device(camera);
      if (ARV_IS_GV_DEVICE(dev)) {
        GSocketAddress* sa = arv_gv_device_get_device_address(ARV_GV_DEVICE(dev));
        GInetAddress* a = sa && G_IS_INET_SOCKET_ADDRESS(sa) ? g_inet_socket_address_get_address(G_INET_SOCKET_ADDRESS(sa)) : nullptr;
        if (a) {
          gchar* s = g_inet_address_to_string(a);
          info.address = s;
          g_free(s);
        }
      }
      open_name = info.address.empty() ? opt.device : info.address;
    }
    configure(initial);
  }

  void configure(bool initial) {
    GError* err = nullptr;
    if (opt.width > 0 || opt.height > 0) {
      if (opt.width > 0) arv_camera_set_integer(camera, "Width", opt.width, &err);
      if (!err && opt.height > 0) arv_camera_set_integer(camera, "Height", opt.height, &err);
      if (err)
        throw InputError(who() + ": cannot set the size " + std::to_string(opt.width) + "x" + std::to_string(opt.height) +
                         ": " + arvutil::take(err));
    }
    // Pixel format: raw 14/16-bit counts only.
    guint n = 0;
    const char** formats = arv_camera_dup_available_pixel_formats_as_strings(camera, &n, &err);
    std::vector<std::string> offered;
    for (guint i = 0; formats && i < n; ++i) offered.push_back(formats[i]);
    g_free(formats);
    g_clear_error(&err);
    std::string want = opt.pixel_format;
    if (want.empty()) {
      for (const char* f : {"Mono16", "Mono14"})
        if (std::find(offered.begin(), offered.end(), f) != offered.end()) {
          want = f;
          break;
        }
    }
    std::string list;
    for (const auto& f : offered) list += (list.empty() ? "" : ", ") + f;
    if (want == "Mono8" || (!want.empty() && !isRawCountFormat(want)))
      throw InputError(who() + ": pixel format " + want + " refused: an 8-bit or colour image has lost the camera's "
                       "radiometry; ThermoMap needs 16-bit raw counts (Mono16 or Mono14)");
    if (want.empty())
      throw InputError(who() + ": offers only " + (list.empty() ? std::string("no pixel format") : list) +
                       "; expected Mono16 or Mono14 (raw radiometric counts). An 8-bit image has lost the radiometry: "
                       "switch the camera to its 14/16-bit radiometric output (e.g. FLIR: Mono16, TLinear or raw)");
    if (!offered.empty() && std::find(offered.begin(), offered.end(), want) == offered.end())
      throw InputError(who() + ": pixel format " + want + " not offered (the camera has " + list + ")");
    arv_camera_set_pixel_format_from_string(camera, want.c_str(), &err);
    if (err) throw InputError(who() + ": cannot set PixelFormat " + want + ": " + arvutil::take(err));
    pixel_format = want;
    if (opt.frame_rate_hz > 0) {
      if (arv_camera_is_frame_rate_available(camera, nullptr)) {
        arv_camera_set_frame_rate(camera, opt.frame_rate_hz, &err);
        if (err) throw InputError(who() + ": cannot set AcquisitionFrameRate " + std::to_string(opt.frame_rate_hz) + ": " + arvutil::take(err));
      } else if (initial) {
        info.protocol += " (no AcquisitionFrameRate)";
      }
    }
    frame_rate = arv_camera_is_frame_rate_available(camera, nullptr) ? arv_camera_get_frame_rate(camera, nullptr) : 0.0;
    if (opt.packet_size > 0 && arv_camera_is_gv_device(camera)) {
      arv_camera_gv_set_packet_size(camera, opt.packet_size, &err);
      if (err) throw InputError(who() + ": cannot set GevSCPSPacketSize " + std::to_string(opt.packet_size) + ": " + arvutil::take(err));
    }
    width = int(arv_camera_get_integer(camera, "Width", nullptr));
    height = int(arv_camera_get_integer(camera, "Height", nullptr));
    if (initial) readRadiometry();
    createStream();
  }

  // FLIR's GenICam radiometry. Ax5 (A35/A65): TemperatureLinearMode (a Boolean on the Ax5, an enumeration
  // elsewhere) with TemperatureLinearResolution (High 0.04 K, Low 0.4 K a count); A50/A70/A400/A700: IRFormat
  // (TemperatureLinear10mK / 100mK); otherwise raw counts with the Planck constants R (= R1 / R2), B, F, O.
  void readRadiometry() {
    auto has = [&](const char* f) { return arvutil::hasFeature(camera, f); };
    auto linear = [&](double k) {
      Radiometry r;
      r.mode = Radiometry::Mode::TemperatureLinear;
      r.kelvin_per_count = k;
      radiometry = r;
    };
    if (has("IRFormat")) {
      const std::string f = arvutil::str(arv_camera_get_string(camera, "IRFormat", nullptr));
      if (f == "TemperatureLinear10mK") return linear(0.01);
      if (f == "TemperatureLinear100mK") return linear(0.1);
    } else if (has("TemperatureLinearMode")) {
      ArvGcNode* node = arv_device_get_feature(arv_camera_get_device(camera), "TemperatureLinearMode");
      bool on = false;
      if (ARV_IS_GC_BOOLEAN(node)) {
        on = arv_camera_get_boolean(camera, "TemperatureLinearMode", nullptr);
      } else {
        const std::string mode = arvutil::str(arv_camera_get_string(camera, "TemperatureLinearMode", nullptr));
        on = mode == "On" || mode == "Enabled" || mode == "True";
      }
      if (on) {
        const std::string res = has("TemperatureLinearResolution")
                                    ? arvutil::str(arv_camera_get_string(camera, "TemperatureLinearResolution", nullptr))
                                    : "High";
        return linear(res == "Low" ? 0.4 : 0.04);
      }
    }
    if (has("R") && has("B") && has("F") && has("O")) {
      Radiometry r;
      r.mode = Radiometry::Mode::Planck;
      r.planck.R1 = arvutil::number(camera, "R");
      r.planck.R2 = has("R2") ? arvutil::number(camera, "R2") : 1.0;
      r.planck.B = arvutil::number(camera, "B");
      r.planck.F = arvutil::number(camera, "F");
      r.planck.O = arvutil::number(camera, "O");
      if (r.planck.R1 > 0 && r.planck.B > 0 && r.planck.R2 > 0) radiometry = r;
    }
  }

  void createStream() {
    GError* err = nullptr;
    stream = arv_camera_create_stream(camera, nullptr, nullptr, &err);
    if (!stream) throw InputError(who() + ": cannot open its stream channel: " + arvutil::take(err));
    if (ARV_IS_GV_STREAM(stream)) {
      g_object_set(stream, "packet-resend",
                   opt.packet_resend ? ARV_GV_STREAM_PACKET_RESEND_ALWAYS : ARV_GV_STREAM_PACKET_RESEND_NEVER, nullptr);
    }
    const guint payload = arv_camera_get_payload(camera, &err);
    if (err) throw InputError(who() + ": cannot read PayloadSize: " + arvutil::take(err));
    for (int i = 0; i < std::max(2, opt.buffers); ++i) arv_stream_push_buffer(stream, arv_buffer_new(payload, nullptr));
  }

  void startAcquisition() {
    GError* err = nullptr;
    arv_camera_set_acquisition_mode(camera, ARV_ACQUISITION_MODE_CONTINUOUS, nullptr);
    arv_camera_start_acquisition(camera, &err);
    if (err) throw InputError(who() + ": cannot start acquisition: " + arvutil::take(err));
    std::lock_guard<std::mutex> lk(m);
    stats.connected = true;
  }

  void event(const std::string& e, bool connected) {
    {
      std::lock_guard<std::mutex> lk(m);
      stats.last_event = e;
      stats.connected = connected;
    }
    if (on_event) on_event(e, connected);
  }

  void collectStreamCounters(ArvStream* s, std::uint64_t& resent, std::uint64_t& missing, std::uint64_t& underruns) {
    if (!s) return;
    guint64 completed = 0, failures = 0, under = 0;
    arv_stream_get_statistics(s, &completed, &failures, &under);
    underruns = under;
    if (ARV_IS_GV_STREAM(s)) {
      guint64 r = 0, mi = 0;
      arv_gv_stream_get_statistics(ARV_GV_STREAM(s), &r, &mi);
      resent = r, missing = mi;
    }
  }

  // Counters of earlier connections (a reconnect starts a new stream whose counters start at 0).
  std::uint64_t base_resent = 0, base_missing = 0, base_underruns = 0;

  // The frame's session-clock stamp. Host receive times carry the network and scheduling jitter (tens of ms
  // under load), which the tracker's motion model and the frame/sweep matching feel; the device clock ticks
  // evenly. So, while the device timestamps increase, the stamp is the device time moved onto the host clock
  // by the smallest receive latency seen over the last 1800 frames (the lower envelope of host - device): the host
  // receive time without its jitter. Otherwise (no or erratic device time) the raw receive time.
  std::int64_t stampFor(std::int64_t host, std::int64_t dev) {
    if (opt.stamp_source == GigeCameraOptions::StampSource::HostReceive || dev <= 0 ||
        (last_dev && dev <= *last_dev)) {
      envelope.clear();
      last_dev.reset();
      if (dev > 0) last_dev = dev;
      return host;
    }
    last_dev = dev;
    envelope.push_back(host - dev);
    if (envelope.size() > 1800) envelope.pop_front();
    std::int64_t lo = envelope.front();
    for (const std::int64_t v : envelope) lo = std::min(lo, v);
    const std::int64_t s = dev + lo;
    // Never later than the frame actually arrived, never before the previous frame.
    return std::max(std::min(s, host), last_stamp + 1);
  }
  std::deque<std::int64_t> envelope;
  std::optional<std::int64_t> last_dev;
  std::int64_t last_stamp = 0;
  std::int64_t mapping_offset_ns = 0;

  void deliver(ArvBuffer* b) {
    const std::int64_t host = arv_buffer_get_system_timestamp(b) ? std::int64_t(arv_buffer_get_system_timestamp(b)) : hostNowNs();
    const std::int64_t dev = std::int64_t(arv_buffer_get_timestamp(b));
    const std::uint64_t fid = arv_buffer_get_frame_id(b);
    std::uint64_t gap = 0;
    bool late = false;  // an older frame completed after a newer one (its resends came later)
    if (last_frame_id) {
      // GigE Vision 1.x frame (block) ids are 16 bits and skip 0 on wrap.
      const bool legacy = *last_frame_id < 65536 && fid < 65536;
      std::uint64_t d = legacy ? ((fid + 65536 - *last_frame_id) & 0xFFFF) : fid - *last_frame_id;
      late = legacy ? d == 0 || d >= 32768 : fid <= *last_frame_id;
      if (!late && legacy && fid < *last_frame_id && d > 0) d -= 1;  // the skipped 0
      if (!late && d > 1 && d < 100000) gap = d - 1;
    }
    if (late) {
      // Delivered, it would break the stream's time order (the recorder refuses it, the tracker would get a
      // frame from the past): counted, not delivered.
      std::lock_guard<std::mutex> lk(m);
      ++stats.late;
      return;
    }
    last_frame_id = fid;
    next_index += gap;
    // Numbers skipped by buffers that came incomplete are counted there, not as dropped.
    const std::uint64_t not_arrived = gap > failed_since_delivery ? gap - failed_since_delivery : 0;
    failed_since_delivery = 0;
    auto f = std::make_shared<ThermalFrame>();
    f->width = int(arv_buffer_get_image_width(b));
    f->height = int(arv_buffer_get_image_height(b));
    f->stamp_ns = stampFor(host, dev);
    f->index = next_index++;
    last_stamp = f->stamp_ns;
    if (dev > 0) mapping_offset_ns = f->stamp_ns - dev;
    size_t size = 0;
    const void* data = arv_buffer_get_data(b, &size);
    const std::size_t px = std::size_t(f->width) * std::size_t(f->height);
    if (size < px * 2 || px == 0) {
      std::lock_guard<std::mutex> lk(m);
      ++stats.incomplete;
      return;
    }
    f->counts.resize(px);
    std::memcpy(f->counts.data(), data, px * 2);  // GigE Vision Mono16/Mono14: little-endian, as this host
    {
      std::lock_guard<std::mutex> lk(m);
      ++stats.completed;
      stats.dropped += not_arrived;
      stats.last_frame_host_ns = host;
      clock.add(host, dev);
      clock.result(stats.device_offset_s, stats.device_drift_ppm);
      stats.stamp_offset_s = double(mapping_offset_ns) * 1e-9;
      stats.receive_jitter_ms = double(host - f->stamp_ns) * 1e-6;
      recent.push_back(host);
      while (!recent.empty() && recent.front() < host - 1000000000LL) recent.pop_front();
      stats.fps = double(recent.size());
    }
    if (on_frame) on_frame(f, dev);
  }

  void run() {
    auto last_frame = std::chrono::steady_clock::now();
    bool lost = false;
    auto next_try = last_frame;
    while (running) {
      if (lost) {
        if (!opt.reconnect) {
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
          continue;
        }
        const auto now = std::chrono::steady_clock::now();
        if (now < next_try) {
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
          continue;
        }
        next_try = now + std::chrono::milliseconds(int(opt.reconnect_interval_s * 1000));
        try {
          open(false);
          startAcquisition();
          last_frame_id.reset();
          ++next_index;  // a reconnect always leaves a gap in the numbering
          lost = false;
          last_frame = std::chrono::steady_clock::now();
          {
            std::lock_guard<std::mutex> lk(m);
            ++stats.reconnects;
          }
          event(who() + " reconnected", true);
        } catch (const std::exception&) {
          close();
        }
        continue;
      }
      ArvBuffer* b = arv_stream_timeout_pop_buffer(stream, 100000);
      if (b) {
        // Any buffer, complete or not, shows the camera is there.
        last_frame = std::chrono::steady_clock::now();
        const ArvBufferStatus st = arv_buffer_get_status(b);
        if (st == ARV_BUFFER_STATUS_SUCCESS) {
          deliver(b);
        } else {
          std::lock_guard<std::mutex> lk(m);
          // Missing packets, or a frame whose resends never came in time: incomplete, never delivered.
          if (st == ARV_BUFFER_STATUS_MISSING_PACKETS || st == ARV_BUFFER_STATUS_TIMEOUT) ++stats.incomplete;
          else ++stats.dropped;
          ++failed_since_delivery;
        }
        arv_stream_push_buffer(stream, b);
      }
      {
        std::uint64_t r = 0, mi = 0, u = 0;
        collectStreamCounters(stream, r, mi, u);
        std::lock_guard<std::mutex> lk(m);
        stats.resent_packets = base_resent + r;
        stats.missing_packets = base_missing + mi;
        (void)u;
      }
      const double silent = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_frame).count();
      if (silent > opt.lost_after_s) {
        std::uint64_t r = 0, mi = 0, u = 0;
        collectStreamCounters(stream, r, mi, u);
        base_resent += r, base_missing += mi, base_underruns += u;
        lost = true;
        {
          std::lock_guard<std::mutex> lk(m);
          ++stats.lost_events;
        }
        char when[64];
        const std::time_t t = std::time(nullptr);
        std::strftime(when, sizeof when, "%H:%M:%S", std::localtime(&t));
        event(who() + " lost at " + when + ": no frame for " + std::to_string(int(silent * 1000)) + " ms" +
                  (opt.reconnect ? "; reconnecting" : ""),
              false);
        close();
        next_try = std::chrono::steady_clock::now();
      }
    }
  }
};

GigeCamera::GigeCamera(const GigeCameraOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->opt = options;
  if (options.device.empty()) throw InputError("camera: no device given (expected an IPv4 address or a device id)");
  impl_->open(true);
}

GigeCamera::~GigeCamera() { stop(); }

const CameraDeviceInfo& GigeCamera::info() const { return impl_->info; }
int GigeCamera::width() const { return impl_->width; }
int GigeCamera::height() const { return impl_->height; }
std::string GigeCamera::pixelFormat() const { return impl_->pixel_format; }
double GigeCamera::frameRate() const { return impl_->frame_rate; }
std::optional<Radiometry> GigeCamera::radiometry() const { return impl_->radiometry; }

std::string GigeCamera::description() const {
  const Impl& m = *impl_;
  return m.info.vendor + " " + m.info.model + (m.info.serial.empty() ? "" : " (serial " + m.info.serial + ")") + " at " +
         (m.info.address.empty() ? m.opt.device : m.info.address) + ", " + std::to_string(m.width) + "x" +
         std::to_string(m.height) + " " + m.pixel_format + radiometrySummary();
}

// ", radiometric: ..." when the camera describes its own radiometry (then it replaces the calibration's).
std::string GigeCamera::radiometrySummary() const {
  const auto& r = impl_->radiometry;
  if (!r) return {};
  char b[160];
  if (r->mode == Radiometry::Mode::TemperatureLinear)
    std::snprintf(b, sizeof b, ", radiometric: temperature-linear %.3g K a count", r->kelvin_per_count);
  else
    std::snprintf(b, sizeof b, ", radiometric: Planck R %.6g B %.6g F %.6g O %.6g", r->planck.R1 / r->planck.R2,
                  r->planck.B, r->planck.F, r->planck.O);
  return b;
}

void GigeCamera::start(FrameCallback on_frame, EventCallback on_event) {
  if (impl_->running) return;
  impl_->on_frame = std::move(on_frame);
  impl_->on_event = std::move(on_event);
  if (!impl_->camera) impl_->open(false);
  impl_->startAcquisition();
  impl_->running = true;
  impl_->thread = std::thread([this] { impl_->run(); });
}

void GigeCamera::stop() {
  if (!impl_->running) return;
  impl_->running = false;
  if (impl_->thread.joinable()) impl_->thread.join();
  if (impl_->camera) arv_camera_stop_acquisition(impl_->camera, nullptr);
  impl_->close();
  std::lock_guard<std::mutex> lk(impl_->m);
  impl_->stats.connected = false;
}

CameraStats GigeCamera::stats() const {
  std::lock_guard<std::mutex> lk(impl_->m);
  return impl_->stats;
}

}  // namespace thermomap
