// thermomap-cli convert FLIRFILE --lidar PCAP --calibration C --out SESSION: a session (v1) from a FLIR
// recording (.seq, .csq, .fff or radiometric JPEGs) and a Velodyne capture. The radiometry comes from the
// file's own Planck constants, emissivity and reflected temperature; the LiDAR packets are copied with their
// capture times; the thermal frames are put on the capture's clock (see docs/session-format.md, "convert").
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "thermomap/io/calibration.h"
#include "thermomap/io/flir_file.h"
#include "thermomap/io/pcap_reader.h"
#include "thermomap/io/session.h"

namespace thermomap::cli {
namespace {

struct ConvertArgs {
  std::string input;
  std::string lidar;
  std::string calibration;
  std::string out;
  double frame_rate_hz = 0;
  double time_offset_s = 0;
  std::string model;
  int data_port = kVelodyneDataPort;
  int position_port = kVelodynePositionPort;
  bool capture_clock = false;
  bool json = false;
};

std::string seconds(std::int64_t ns) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(3) << double(ns) * 1e-9;
  return s.str();
}

int runConvert(const ConvertArgs& a) {
  FlirRecording rec = readFlirFile(a.input);
  if (rec.frames.empty()) throw InputError(a.input + ": no thermal frame");
  const int w = rec.frames[0].raw.width, h = rec.frames[0].raw.height;
  for (const auto& f : rec.frames)
    if (f.raw.width != w || f.raw.height != h)
      throw InputError(a.input + ": frame " + std::to_string(f.raw.index) + " (at offset " +
                       std::to_string(f.record_offset) + ") is " + std::to_string(f.raw.width) + "x" +
                       std::to_string(f.raw.height) + ", the first is " + std::to_string(w) + "x" +
                       std::to_string(h) + "; a session holds frames of one size");

  RigCalibration calib = loadCalibrationYaml(a.calibration);
  if (calib.camera.width != w || calib.camera.height != h)
    throw InputError(a.calibration + ": camera is " + std::to_string(calib.camera.width) + "x" +
                     std::to_string(calib.camera.height) + " but " + a.input + " holds " + std::to_string(w) + "x" +
                     std::to_string(h) + " frames; calibrate this camera at its recording resolution");
  std::string radiometry_from = a.calibration;
  std::vector<std::string> warnings;
  if (rec.frames[0].has_camera_info) {
    calib.radiometry = rec.frames[0].radiometry();
    radiometry_from = a.input;
    const auto& c0 = rec.frames[0].camera;
    for (const auto& f : rec.frames) {
      const auto& c = f.camera;
      if (f.has_camera_info && (c.planck.R1 != c0.planck.R1 || c.planck.B != c0.planck.B ||
                                c.emissivity != c0.emissivity || c.reflected_temp_k != c0.reflected_temp_k)) {
        warnings.push_back("frame " + std::to_string(f.raw.index) +
                           " has other Planck constants or object parameters than frame 0; the session uses frame 0's");
        break;
      }
    }
  } else {
    warnings.push_back(a.input + " has no camera-info record: the radiometry is the calibration's");
  }

  SessionInfo info;
  info.name = std::filesystem::path(a.out).filename().string();
  if (info.name.empty()) info.name = std::filesystem::path(a.out).parent_path().filename().string();
  info.thermal_model = rec.frames[0].has_camera_info && !rec.frames[0].camera.camera_model.empty()
                           ? "FLIR " + rec.frames[0].camera.camera_model
                           : "FLIR";
  info.width = w;
  info.height = h;
  info.lidar_port = a.data_port;
  info.created_by = "thermomap-cli convert " + std::string(flirFileKindName(rec.kind));

  // The thermal times are only known after the capture's span: packets first, frames second (the two
  // streams are independent in a session).
  if (!rec.has_times && !(a.frame_rate_hz > 0))
    throw InputError(a.input + ": the frames carry no Date/Time Original; give the recording's --frame-rate HZ");
  if (rec.has_times)
    for (std::size_t i = 1; i < rec.frames.size(); ++i)
      if (rec.frames[i].raw.stamp_ns <= rec.frames[i - 1].raw.stamp_ns)
        throw InputError(a.input + ": frame " + std::to_string(i) + " is not later than frame " +
                         std::to_string(i - 1) + " (camera times " + seconds(rec.frames[i - 1].raw.stamp_ns) + " and " +
                         seconds(rec.frames[i].raw.stamp_ns) + " s); give --frame-rate HZ to use evenly spaced times");
  if (rec.has_times && a.frame_rate_hz > 0) rec.has_times = false;  // the user's rate wins when given

  PcapReadOptions po;
  po.data_port = a.data_port;
  po.position_port = a.position_port;
  po.anchor_to_capture_clock = a.capture_clock;
  if (!a.model.empty()) po.force_model = parseVelodyneModel(a.model);
  std::unique_ptr<SessionWriter> writer;
  std::int64_t first_ns = 0, last_ns = 0;
  std::uint64_t data_packets = 0, position_packets = 0;
  po.on_udp = [&](const std::uint8_t* p, std::size_t n, std::int64_t t, int port) {
    writer->addLidarPacket(p, n, t, port);
    if (port == a.data_port) {
      if (data_packets++ == 0) first_ns = t;
      last_ns = t;
    } else {
      ++position_packets;
    }
  };
  PcapLidarReader reader(a.lidar, po);  // opens and checks the capture before any folder is made
  writer = std::make_unique<SessionWriter>(a.out, info, calib);
  std::vector<std::int64_t> stamps(rec.frames.size());
  std::string alignment;
  try {
    reader.readToEnd();
    if (data_packets == 0)
      throw InputError(a.lidar + ": no LiDAR data packet on UDP port " + std::to_string(a.data_port) +
                       " (check --data-port)");
    for (const auto& wmsg : reader.warnings()) warnings.push_back(a.lidar + ": " + wmsg);

    // Thermal stamps on the capture clock: the camera's own times when they fall inside the capture, else
    // the camera's spacing (or --frame-rate) from the first LiDAR packet; --time-offset shifts either.
    const std::int64_t offset_ns = std::llround(a.time_offset_s * 1e9);
    if (rec.has_times) {
      const std::int64_t t0 = rec.frames.front().raw.stamp_ns, t1 = rec.frames.back().raw.stamp_ns;
      const bool overlap = t0 + offset_ns <= last_ns && t1 + offset_ns >= first_ns;
      const std::int64_t shift = overlap ? offset_ns : first_ns - t0 + offset_ns;
      for (std::size_t i = 0; i < stamps.size(); ++i) stamps[i] = rec.frames[i].raw.stamp_ns + shift;
      alignment = overlap ? "camera clock (the FLIR times fall inside the capture)"
                          : "the FLIR clock does not overlap the capture's: the first frame was put at the first "
                            "LiDAR packet, keeping the camera's spacing";
      if (!overlap)
        warnings.push_back("thermal and LiDAR clocks do not overlap; frames aligned to the first packet" +
                           std::string(offset_ns ? " plus --time-offset" : "") + " (adjust with --time-offset S)");
    } else {
      for (std::size_t i = 0; i < stamps.size(); ++i)
        stamps[i] = first_ns + offset_ns + std::llround(double(i) * 1e9 / a.frame_rate_hz);
      alignment = "evenly spaced at --frame-rate from the first LiDAR packet";
    }
    for (std::size_t i = 0; i < rec.frames.size(); ++i) {
      ThermalFrame f = std::move(rec.frames[i].raw);
      f.index = i;
      f.stamp_ns = stamps[i];
      writer->addFrame(f);
    }
    writer->finish();
  } catch (...) {
    // Nothing half-made is left: the staging folder of a failed conversion goes.
    const std::string staging = writer->stagingDir();
    writer.reset();
    std::error_code ec;
    std::filesystem::remove_all(staging, ec);
    throw;
  }

  const double thermal_span = double(stamps.back() - stamps.front()) * 1e-9;
  const double rate = stamps.size() > 1 && thermal_span > 0 ? double(stamps.size() - 1) / thermal_span : 0.0;
  std::size_t inside = 0;
  for (auto t : stamps) inside += (t >= first_ns && t <= last_ns);
  if (inside < stamps.size())
    warnings.push_back(std::to_string(stamps.size() - inside) + " of " + std::to_string(stamps.size()) +
                       " thermal frames fall outside the LiDAR capture's time span (they cannot be tracked)");
  nlohmann::ordered_json j{{"session", a.out},
                           {"source", {{"path", a.input}, {"kind", flirFileKindName(rec.kind)}}},
                           {"thermal_frames", stamps.size()},
                           {"width", w},
                           {"height", h},
                           {"thermal_rate_hz", std::round(rate * 1000) / 1000},
                           {"lidar", {{"path", a.lidar}, {"sensor", toString(reader.model())},
                                      {"data_packets", data_packets}, {"position_packets", position_packets},
                                      {"duration_s", double(last_ns - first_ns) * 1e-9}}},
                           {"alignment", alignment},
                           {"frames_inside_capture", inside},
                           {"radiometry_from", radiometry_from},
                           {"warnings", warnings}};
  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << a.out << ": session from " << a.input << " (" << flirFileKindName(rec.kind) << ") and " << a.lidar
              << "\n  thermal  " << stamps.size() << " frames " << w << "x" << h << ", " << std::fixed
              << std::setprecision(2) << rate << " Hz over " << std::setprecision(3) << thermal_span << " s ("
              << alignment << ")\n  lidar    " << data_packets << " data + " << position_packets << " position packets, "
              << toString(reader.model()) << ", " << double(last_ns - first_ns) * 1e-9 << " s\n  radiometry from "
              << radiometry_from << "\n";
    for (const auto& wmsg : warnings) std::cout << "  warning: " << wmsg << "\n";
  }
  return kOk;
}

const CommandRegistrar kConvert(25, [](CLI::App& app) {
  auto a = std::make_shared<ConvertArgs>();
  CLI::App* cmd = app.add_subcommand(
      "convert", "Make a session from a FLIR recording (.seq, .csq, .fff, radiometric .jpg) and a LiDAR capture");
  cmd->add_option("input", a->input, "FLIR file: .seq, .csq, .fff or radiometric JPEG")->required();
  cmd->add_option("--lidar", a->lidar, "Velodyne capture (.pcap) recorded with the camera")->required();
  cmd->add_option("--calibration", a->calibration, "Rig calibration (YAML) of this camera and LiDAR")->required();
  cmd->add_option("--out", a->out, "Session folder to create (must not exist)")->required();
  cmd->add_option("--frame-rate", a->frame_rate_hz, "Frame rate (Hz) for files without per-frame times; overrides them")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--time-offset", a->time_offset_s, "Seconds added to the thermal times (clock offset to the capture)");
  cmd->add_option("--model", a->model, "Decode LiDAR packets as this model, whatever the factory byte says");
  cmd->add_option("--data-port", a->data_port, "UDP port of LiDAR data packets")->capture_default_str()->check(CLI::Range(1, 65535));
  cmd->add_option("--position-port", a->position_port, "UDP port of LiDAR position packets")
      ->capture_default_str()
      ->check(CLI::Range(1, 65535));
  cmd->add_flag("--capture-clock", a->capture_clock, "Anchor LiDAR times to the capture clock (sensors without GPS)");
  cmd->add_flag("--json", a->json, "Print one JSON object instead of text");
  cmd->callback([a] { guarded("convert", [a] { return runConvert(*a); }); });
});

}  // namespace
}  // namespace thermomap::cli
