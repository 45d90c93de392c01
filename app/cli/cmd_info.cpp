// thermomap-cli info PATH [--json] [--model M]: what a recording holds. A .pcap is described here; a session
// folder and a .bag by describeSession / describeRosbag (app/cli/info_session.h), a FLIR file by
// describeFlirFile (info_flir.h).
#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "info_flir.h"
#include "thermomap/io/flir_file.h"
#include "thermomap/io/kitti.h"
#include "thermomap/io/pcap_reader.h"

#if __has_include("info_session.h")
#include "info_session.h"
#define THERMOMAP_CLI_HAS_SESSION_INFO 1
#else
#define THERMOMAP_CLI_HAS_SESSION_INFO 0
#endif

namespace thermomap::cli {

namespace {

struct InfoArgs {
  std::string path;
  bool json = false;
  std::string model;
  int data_port = kVelodyneDataPort;
  int position_port = kVelodynePositionPort;
  bool capture_clock = false;
};

std::string utcString(std::int64_t stamp_ns) {
  const std::time_t t = std::time_t(stamp_ns / 1000000000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  char ms[16];
  std::snprintf(ms, sizeof ms, ".%03d", int((stamp_ns / 1000000) % 1000));
  return std::string(buf) + ms + " UTC";
}

nlohmann::ordered_json positionJson(const PositionPacket& g) {
  return {{"utc_time", [&] {
             char b[32];
             std::snprintf(b, sizeof b, "%02d:%02d:%05.2f", g.utc_hour, g.utc_minute, g.utc_second);
             return std::string(b);
           }()},
          {"date", [&] {
             char b[32];
             std::snprintf(b, sizeof b, "%04d-%02d-%02d", g.year, g.month, g.day);
             return std::string(b);
           }()},
          {"fix_valid", g.fix_valid},
          {"latitude_deg", g.latitude_deg},
          {"longitude_deg", g.longitude_deg},
          {"speed_knots", g.speed_knots},
          {"course_deg", g.course_deg},
          {"pps_status", g.pps_status_text},
          {"nmea", g.nmea}};
}

// Measured values to a sensible precision, so the JSON reads 0.110149 rather than 0.11014900000000001.
double rounded(double v, int digits) {
  const double f = std::pow(10.0, digits);
  return std::round(v * f) / f;
}

nlohmann::ordered_json pcapJson(const PcapSummary& s) {
  nlohmann::ordered_json j;
  j["kind"] = "pcap";
  j["path"] = s.path;
  j["sensor"] = s.sensor;
  j["return_mode"] = s.return_mode;
  j["data_packets"] = s.data_packets;
  j["position_packets"] = s.position_packets;
  j["malformed_packets"] = s.malformed_packets;
  j["foreign_packets"] = s.foreign_packets;
  j["scans"] = s.scans;
  j["points"] = s.points;
  j["duration_s"] = rounded(s.duration_s, 6);
  j["thermal_frames"] = 0;
  j["gps_fixes"] = s.gps_fixes;
  j["link_type"] = s.link_type;
  j["first_stamp_ns"] = s.first_stamp_ns;
  j["last_stamp_ns"] = s.last_stamp_ns;
  j["rpm"] = rounded(s.rpm, 1);
  j["sensor_clock_offset_s"] = rounded(s.sensor_clock_offset_s, 6);
  j["model_check"] = nlohmann::ordered_json{{"factory_model", toString(s.evidence.factory_model)},
                      {"timing_model", toString(s.evidence.timing_model)},
                      {"packet_period_us", rounded(s.evidence.packet_period_us, 3)},
                      {"block_azimuth_step_deg", rounded(s.evidence.block_azimuth_step_deg, 4)},
                      {"contradiction", s.evidence.contradiction},
                      {"message", s.evidence.message}};
  j["gps"] = s.first_gps ? positionJson(*s.first_gps) : nlohmann::ordered_json(nullptr);
  j["warnings"] = s.warnings;
  return j;
}

void printPcapText(const PcapSummary& s, std::ostream& out) {
  out << s.path << ": pcap (" << s.link_type << ")\n";
  out << std::fixed;
  out << "  sensor      " << s.sensor << ", " << s.return_mode << " return, " << std::setprecision(0) << s.rpm
      << " rpm\n";
  out << "  packets     " << s.data_packets << " data, " << s.position_packets << " position, "
      << s.malformed_packets << " malformed, " << s.foreign_packets << " foreign\n";
  out << "  scans       " << s.scans << " (rotations closed by an azimuth wrap)\n";
  out << "  points      " << s.points << " returns with a non-zero distance\n";
  out << "  duration    " << std::setprecision(3) << s.duration_s << " s, from " << utcString(s.first_stamp_ns)
      << "\n";
  out << "  gps         " << s.gps_fixes << " fixes";
  if (s.first_gps) {
    const PositionPacket& g = *s.first_gps;
    out << "; first " << std::setprecision(6) << std::abs(g.latitude_deg) << (g.latitude_deg >= 0 ? " N " : " S ")
        << std::abs(g.longitude_deg) << (g.longitude_deg >= 0 ? " E" : " W") << ", "
        << positionJson(g)["date"].get<std::string>() << " " << positionJson(g)["utc_time"].get<std::string>()
        << " UTC, " << (g.fix_valid ? "valid fix" : "no fix") << ", PPS " << g.pps_status_text;
  }
  out << "\n";
  out << "  thermal     0 frames (a pcap holds LiDAR only)\n";
  if (!s.warnings.empty()) {
    out << "  warnings:\n";
    for (const auto& w : s.warnings) out << "    - " << w << "\n";
  }
}

template <class Json>
void printJsonText(const Json& j, std::ostream& out, int indent = 2) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    out << std::string(indent, ' ') << it.key() << ": ";
    if (it->is_object()) {
      out << "\n";
      printJsonText(*it, out, indent + 2);
    } else if (it->is_string()) {
      out << it->template get<std::string>() << "\n";
    } else {
      out << it->dump() << "\n";
    }
  }
}

bool endsWith(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  std::string tail = s.substr(s.size() - suffix.size());
  for (auto& c : tail) c = char(std::tolower(static_cast<unsigned char>(c)));
  return tail == suffix;
}

// A KITTI folder (docs/session-format.md): layout, camera, counts; points from the .bin sizes (16 bytes each).
nlohmann::json describeKitti(const std::string& path) {
  const KittiReader r(path);
  const auto& f = r.frames();
  std::uintmax_t points = 0;
  for (const auto& fr : f) points += std::filesystem::file_size(fr.cloud) / 16;
  nlohmann::json j;
  j["kind"] = "kitti";
  j["layout"] = r.layout() == KittiLayout::Raw ? "raw" : "odometry";
  j["dir"] = r.dir();
  j["camera"] = r.camera();
  j["width"] = r.calibration().camera.width;
  j["height"] = r.calibration().camera.height;
  j["radiometric"] = false;
  j["thermal_frames"] = f.size();
  j["scans"] = f.size();
  j["points"] = points;
  j["duration_s"] = f.size() > 1 ? double(f.back().stamp_ns - f.front().stamp_ns) * 1e-9 : 0.0;
  j["ground_truth"] = r.hasGroundTruth();
  j["notes"] = r.notes();
  return j;
}

int runInfo(const InfoArgs& a) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(a.path, ec);
  if (ec || !fs::exists(st)) throw InputError(a.path + ": no such file or directory");

  if (fs::is_directory(st) && KittiReader::looksLikeKitti(a.path)) {
    const nlohmann::json j = describeKitti(a.path);
    if (a.json) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << a.path << ": kitti\n";
      printJsonText(j, std::cout);
    }
    return kOk;
  }
  const bool is_session = fs::is_directory(st);
  if (!is_session && sniffFlirFile(a.path) != FlirFileKind::None) {
    const nlohmann::ordered_json j = describeFlirFile(a.path);
    if (a.json) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << a.path << ": FLIR " << j["kind"].get<std::string>() << "\n";
      printJsonText(j, std::cout);
    }
    return kOk;
  }
  const bool is_bag = !is_session && endsWith(a.path, ".bag");
  if (is_session || is_bag) {
#if THERMOMAP_CLI_HAS_SESSION_INFO
    const nlohmann::json j = is_session ? describeSession(a.path) : describeRosbag(a.path);
    if (a.json) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << a.path << ": " << j.value("kind", std::string(is_session ? "session" : "rosbag")) << "\n";
      printJsonText(j, std::cout);
    }
    return kOk;
#else
    throw InputError(a.path + ": " + (is_session ? "session folders" : "ROS bags") +
                     " are not supported yet by this build of 'info' (only .pcap)");
#endif
  }

  PcapReadOptions o;
  o.data_port = a.data_port;
  o.position_port = a.position_port;
  o.anchor_to_capture_clock = a.capture_clock;
  if (!a.model.empty()) o.force_model = parseVelodyneModel(a.model);
  const PcapSummary s = summarizePcap(a.path, o);
  if (a.json) {
    std::cout << pcapJson(s).dump(2) << "\n";
  } else {
    printPcapText(s, std::cout);
  }
  return kOk;
}

const CLI::Validator kModelValidator(
    [](std::string& s) -> std::string {
      return parseVelodyneModel(s) ? std::string() : "unknown LiDAR model '" + s + "' (VLP-16, VLP-32C, HDL-32E)";
    },
    "VLP-16|VLP-32C|HDL-32E", "velodyne model");

const CommandRegistrar kInfo(10, [](CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* sub = app.add_subcommand("info", "Describe a recording: a .pcap, a session folder, a KITTI folder, a .bag or a FLIR .fff/.seq/.csq/radiometric .jpg");
  sub->add_option("path", args->path, "Recording to describe")->required();
  sub->add_flag("--json", args->json, "Print one JSON object instead of text");
  sub->add_option("--model", args->model, "Decode LiDAR packets as this model, whatever the factory byte says")
      ->check(kModelValidator);
  sub->add_option("--data-port", args->data_port, "UDP port of LiDAR data packets")
      ->capture_default_str()
      ->check(CLI::Range(1, 65535));
  sub->add_option("--position-port", args->position_port, "UDP port of LiDAR position packets")
      ->capture_default_str()
      ->check(CLI::Range(1, 65535));
  sub->add_flag("--capture-clock", args->capture_clock,
                "Anchor LiDAR times to the capture clock (sensors without GPS) instead of the sensor's top of hour");
  sub->callback([args] { guarded("info", [args] { return runInfo(*args); }); });
});

}  // namespace

}  // namespace thermomap::cli
