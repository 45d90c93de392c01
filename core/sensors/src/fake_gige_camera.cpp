// The test rig's GigE Vision camera: Aravis's ArvGvFakeCamera filled from a frame provider.
#include "thermomap/sensors/fake_gige_camera.h"

#include <arv.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "thermomap/io/types.h"
#include "fake_genicam.h"

namespace thermomap {

struct FakeGigeCamera::Impl {
  FakeGigeCameraOptions opt;
  FrameProvider provider;
  ArvGvFakeCamera* gv = nullptr;
  std::string genicam_file;
  std::vector<std::uint16_t> counts;
  std::atomic<std::uint64_t> served{0};
  std::atomic<bool> finished{false};
  std::atomic<std::int64_t> first_host_ns{0};

  ~Impl() {
    if (gv) g_object_unref(gv);
    if (!genicam_file.empty()) std::filesystem::remove(genicam_file);
  }

  static void fill(ArvBuffer* buffer, void* data, guint32, guint32, ArvPixelFormat format) {
    auto* self = static_cast<Impl*>(data);
    self->fillBuffer(buffer, format);
  }

  void fillBuffer(ArvBuffer* buffer, ArvPixelFormat format) {
    const std::size_t w = arv_buffer_get_image_width(buffer), h = arv_buffer_get_image_height(buffer);
    size_t ignored = 0;
    auto* dst = static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, &ignored)));
    if (finished) return;
    std::int64_t stamp = 0;
    counts.assign(std::size_t(opt.width) * std::size_t(opt.height), 0);
    if (!provider(counts, stamp)) {
      // End of the recording: nothing of this or any later buffer reaches the wire.
      finished = true;
      g_object_set(gv, "gvsp-lost-ratio", 1.0, nullptr);
      return;
    }
    if (served == 0)
      first_host_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch()).count();
    ++served;
    arv_buffer_set_timestamp(buffer, guint64(stamp));
    if (!dst) return;
    const bool same = w == std::size_t(opt.width) && h == std::size_t(opt.height);
    if (format == ARV_PIXEL_FORMAT_MONO_16 && same) {
      std::memcpy(dst, counts.data(), w * h * 2);
    } else if (format == ARV_PIXEL_FORMAT_MONO_16) {
      auto* d16 = reinterpret_cast<std::uint16_t*>(dst);
      for (std::size_t y = 0; y < h; ++y)
        for (std::size_t x = 0; x < w; ++x)
          d16[y * w + x] = (x < std::size_t(opt.width) && y < std::size_t(opt.height)) ? counts[y * opt.width + x] : 0;
    } else if (format == ARV_PIXEL_FORMAT_MONO_8) {
      for (std::size_t y = 0; y < h; ++y)
        for (std::size_t x = 0; x < w; ++x)
          dst[y * w + x] = (x < std::size_t(opt.width) && y < std::size_t(opt.height))
                               ? std::uint8_t(counts[y * opt.width + x] >> 8) : 0;
    }
  }
};


FakeGigeCamera::FakeGigeCamera(const FakeGigeCameraOptions& options, FrameProvider provider)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.opt = options;
  m.provider = std::move(provider);
  if (options.width <= 0 || options.height <= 0 || options.width > 2048 || options.height > 2048)
    throw InputError("fake camera: size " + std::to_string(options.width) + "x" + std::to_string(options.height) +
                     " not possible (the Aravis fake sensor is at most 2048x2048)");
  if (const auto& r = options.radiometry) {
    const bool ax5 = options.radiometry_features == FakeGigeCameraOptions::RadiometryFeatures::Ax5;
    const double k = r->kelvin_per_count;
    const bool representable = r->mode == Radiometry::Mode::Planck
                                   ? (r->planck.R1 > 0 && r->planck.B > 0)
                                   : (r->offset_k == 0 && (ax5 ? (std::abs(k - 0.04) < 1e-9 || std::abs(k - 0.4) < 1e-9)
                                                               : (std::abs(k - 0.01) < 1e-9 || std::abs(k - 0.1) < 1e-9)));
    if (!representable)
      throw InputError("fake camera: the radiometry cannot be described with FLIR's " +
                       std::string(ax5 ? "Ax5" : "IRFormat") + " features (expected Planck R1 > 0 and B > 0, or a "
                       "temperature-linear output of " + (ax5 ? "0.04 or 0.4" : "0.01 or 0.1") + " K a count, no offset)");
  }
  if (const std::string xml = fakegenicam::xmlFor(options); !xml.empty()) {
    m.genicam_file = (std::filesystem::temp_directory_path() /
                      ("thermomap-fake-" + std::to_string(::getpid()) + "-" + options.serial + ".xml")).string();
    std::ofstream(m.genicam_file) << xml;
  }
  m.gv = m.genicam_file.empty()
             ? arv_gv_fake_camera_new(options.interface_address.c_str(), options.serial.c_str())
             : arv_gv_fake_camera_new_full(options.interface_address.c_str(), options.serial.c_str(),
                                           m.genicam_file.c_str());
  if (!m.gv || !arv_gv_fake_camera_is_running(m.gv))
    throw InputError("fake camera on " + options.interface_address +
                     ": cannot start (expected a local interface with that address and a free GVCP port 3956; is "
                     "another camera or `thermomap-cli serve` already running there?)");
  ArvFakeCamera* fc = arv_gv_fake_camera_get_fake_camera(m.gv);
  arv_fake_camera_write_register(fc, ARV_FAKE_CAMERA_REGISTER_WIDTH, guint32(options.width));
  arv_fake_camera_write_register(fc, ARV_FAKE_CAMERA_REGISTER_HEIGHT, guint32(options.height));
  arv_fake_camera_write_register(fc, ARV_FAKE_CAMERA_REGISTER_PIXEL_FORMAT,
                                 options.mono8_only ? ARV_PIXEL_FORMAT_MONO_8 : ARV_PIXEL_FORMAT_MONO_16);
  arv_fake_camera_write_register(fc, ARV_FAKE_CAMERA_REGISTER_ACQUISITION_FRAME_PERIOD_US,
                                 guint32(1e6 / (options.rate_hz > 0 ? options.rate_hz : 30.0)));
  fakegenicam::writeRadiometry(fc, options);
  setLossRatio(options.gvsp_loss_ratio);
  arv_fake_camera_set_fill_pattern(fc, &Impl::fill, &m);
}

FakeGigeCamera::~FakeGigeCamera() = default;

std::string FakeGigeCamera::address() const { return impl_->opt.interface_address; }
std::string FakeGigeCamera::deviceId() const { return "Aravis-Fake-" + impl_->opt.serial; }
std::uint64_t FakeGigeCamera::framesServed() const { return impl_->served; }
bool FakeGigeCamera::finished() const { return impl_->finished; }
std::int64_t FakeGigeCamera::firstServeHostNs() const { return impl_->first_host_ns; }
void FakeGigeCamera::setLossRatio(double ratio) {
  if (!impl_->finished) g_object_set(impl_->gv, "gvsp-lost-ratio", ratio, nullptr);
}

}  // namespace thermomap
