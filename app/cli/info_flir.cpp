// thermomap-cli info FILE.{fff,seq,csq,jpg}: see info_flir.h.
#include "info_flir.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>

#include "thermomap/io/flir_file.h"

namespace thermomap::cli {
namespace {

double round3(double v) { return std::round(v * 1000.0) / 1000.0; }
double celsius(double k) { return std::isfinite(k) ? round3(k - kZeroCelsiusK) : NAN; }

std::string utc(std::int64_t ns) {
  const std::time_t t = std::time_t(ns / 1000000000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  char ms[16];
  std::snprintf(ms, sizeof ms, ".%03d", int((ns / 1000000) % 1000));
  return std::string(buf) + ms + " UTC";
}

const char* rawCoding(const FlirFrame& f) { return f.raw_was_jpegls ? "jpeg-ls" : f.raw_was_png ? "png" : "raw16"; }

}  // namespace

nlohmann::ordered_json describeFlirFile(const std::string& path) {
  const FlirRecording r = readFlirFile(path);
  const FlirFrame& f0 = r.frames.front();
  const FlirCameraInfo& c = f0.camera;
  nlohmann::ordered_json j;
  j["kind"] = flirFileKindName(r.kind);
  j["path"] = path;
  j["thermal_frames"] = r.frames.size();
  j["width"] = f0.raw.width;
  j["height"] = f0.raw.height;
  j["raw_coding"] = rawCoding(f0);
  std::size_t other_size = 0;
  for (const auto& f : r.frames) other_size += (f.raw.width != f0.raw.width || f.raw.height != f0.raw.height);
  if (other_size) j["frames_of_another_size"] = other_size;
  if (!f0.has_camera_info) {
    j["camera"] = nullptr;
    j["temperatures"] = "none: the file has no camera-info record (no Planck constants)";
  } else {
    j["camera"] = {{"model", c.camera_model}, {"part_number", c.camera_part_number},
                   {"serial_number", c.camera_serial_number}, {"software", c.camera_software}};
    j["planck"] = {{"R1", c.planck.R1}, {"B", c.planck.B}, {"F", c.planck.F}, {"O", c.planck.O}, {"R2", c.planck.R2}};
    j["object"] = {{"emissivity", round3(c.emissivity)},
                   {"reflected_temp_c", celsius(c.reflected_temp_k)},
                   {"object_distance_m", round3(c.object_distance_m)},
                   {"atmospheric_temp_c", celsius(c.atmospheric_temp_k)},
                   {"relative_humidity", round3(c.relative_humidity)}};
  }
  if (r.has_times) {
    const std::int64_t a = r.frames.front().raw.stamp_ns, b = r.frames.back().raw.stamp_ns;
    const double dur = double(b - a) * 1e-9;
    j["time"] = {{"first_utc", utc(a)},
                 {"last_utc", utc(b)},
                 {"timezone_minutes_east", -c.timezone_minutes},
                 {"duration_s", round3(dur)},
                 {"frame_rate_hz", r.frames.size() > 1 && dur > 0 ? round3(double(r.frames.size() - 1) / dur) : 0.0}};
  } else {
    j["time"] = "not recorded in every frame (convert needs --frame-rate)";
  }
  // The first frame: raw counts and, with the file's own constants and object parameters, temperatures.
  std::vector<std::uint16_t> raw = f0.raw.counts;
  std::sort(raw.begin(), raw.end());
  nlohmann::ordered_json first{{"raw_min", raw.front()}, {"raw_median", raw[raw.size() / 2]}, {"raw_max", raw.back()}};
  if (f0.has_camera_info) {
    const Radiometry rad = f0.radiometry();
    std::vector<float> k(raw.size());
    rad.countsToKelvin(raw.data(), k.data(), k.size());
    std::vector<float> finite;
    for (float v : k)
      if (std::isfinite(v)) finite.push_back(v);
    if (!finite.empty()) {
      first["temp_min_c"] = celsius(finite.front());
      first["temp_median_c"] = celsius(finite[finite.size() / 2]);
      first["temp_max_c"] = celsius(finite.back());
    }
    first["pixels_without_temperature"] = raw.size() - finite.size();
  }
  j["first_frame"] = first;
  return j;
}

}  // namespace thermomap::cli
