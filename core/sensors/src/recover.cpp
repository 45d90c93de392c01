// thermomap-cli recover: a killed recording's DIR.partial -> the session DIR (see recorder.h).
#include <pcap/pcap.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "thermomap/io/thermal_image.h"
#include "thermomap/sensors/recorder.h"
#include "udp_frame.h"

namespace fs = std::filesystem;

namespace thermomap {

namespace {

SessionInfo readRecordingYaml(const std::string& path) {
  YAML::Node y;
  try {
    y = YAML::LoadFile(path);
  } catch (const std::exception& e) {
    throw InputError(path + ": unreadable: " + e.what());
  }
  if (!y["format"] || y["format"].as<std::string>() != "thermomap-recording")
    throw InputError(path + ": format: expected 'thermomap-recording'");
  SessionInfo s;
  try {
    if (y["name"]) s.name = y["name"].as<std::string>();
    if (y["created_by"]) s.created_by = y["created_by"].as<std::string>();
    s.thermal_model = y["thermal_model"].as<std::string>();
    s.width = y["width"].as<int>();
    s.height = y["height"].as<int>();
    s.thermal_rate_hz = y["thermal_rate_hz"].as<double>();
    s.lidar_model = y["lidar_model"].as<std::string>();
    s.lidar_rate_hz = y["lidar_rate_hz"].as<double>();
    s.lidar_port = y["lidar_port"].as<int>();
  } catch (const std::exception& e) {
    throw InputError(path + ": missing or malformed key (" + e.what() + ")");
  }
  return s;
}

struct Row {
  std::uint64_t index;
  std::int64_t stamp;
  std::string file;
};

// frames.csv rows up to the first incomplete one (a killed writer may leave half a line).
std::vector<Row> readRows(const std::string& path, std::vector<std::string>& notes) {
  std::ifstream f(path);
  std::vector<Row> rows;
  std::string line;
  bool header = false;
  std::size_t no = 0;
  while (std::getline(f, line)) {
    ++no;
    if (line.empty()) continue;
    if (!header) {
      header = true;
      continue;
    }
    std::stringstream ss(line);
    std::string a, b, c;
    if (!std::getline(ss, a, ',') || !std::getline(ss, b, ',') || !std::getline(ss, c) || c.size() < 5 ||
        c.substr(c.size() - 4) != ".png") {
      notes.push_back(path + ": line " + std::to_string(no) + " incomplete, left out");
      break;
    }
    try {
      rows.push_back({std::stoull(a), std::stoll(b), c});
    } catch (const std::exception&) {
      notes.push_back(path + ": line " + std::to_string(no) + " unreadable, left out");
      break;
    }
  }
  return rows;
}

}  // namespace

RecoverReport recoverSession(const std::string& partial_in) {
  std::string partial = partial_in;
  while (partial.size() > 1 && partial.back() == '/') partial.pop_back();
  const std::string suffix = ".partial";
  if (partial.size() <= suffix.size() || partial.compare(partial.size() - suffix.size(), suffix.size(), suffix) != 0)
    throw InputError(partial + ": expected a recording's staging folder named DIR.partial");
  if (!fs::is_directory(partial)) throw InputError(partial + ": no such folder");
  const std::string rec = (fs::path(partial) / "recording.yaml").string();
  if (!fs::exists(rec))
    throw InputError(rec + ": missing: not a ThermoMap recording (recover needs recording.yaml, written when a recording starts)");
  const std::string calib_path = (fs::path(partial) / "calibration.yaml").string();
  if (!fs::exists(calib_path)) throw InputError(calib_path + ": missing (every recording writes its calibration first)");
  const SessionInfo info = readRecordingYaml(rec);
  const RigCalibration calib = loadCalibrationYaml(calib_path);
  const std::string target = partial.substr(0, partial.size() - suffix.size());
  if (fs::exists(target)) throw InputError(target + ": already exists; move it away to recover " + partial);

  RecoverReport r;
  r.session_dir = target;
  const std::string work = target + ".recovering";
  fs::remove_all(work);
  fs::rename(partial, work);
  try {
    SessionWriter w(target, info, calib);
    for (const Row& row : readRows((fs::path(work) / "thermal" / "frames.csv").string(), r.notes)) {
      const std::string file = (fs::path(work) / "thermal" / row.file).string();
      try {
        ThermalFrame f = readThermalPng(file);
        f.index = row.index;
        f.stamp_ns = row.stamp;
        w.addFrame(f);
        ++r.frames;
      } catch (const std::exception& e) {
        ++r.frames_unreadable;
        r.notes.push_back(std::string(e.what()) + ": left out");
      }
    }
    const std::string pcap_path = (fs::path(work) / "lidar.pcap").string();
    char err[PCAP_ERRBUF_SIZE] = {0};
    pcap_t* p = fs::exists(pcap_path) && fs::file_size(pcap_path) >= 24
                    ? pcap_open_offline_with_tstamp_precision(pcap_path.c_str(), PCAP_TSTAMP_PRECISION_NANO, err)
                    : nullptr;
    if (!p) r.notes.push_back(pcap_path + ": no readable packets");
    pcap_pkthdr* h = nullptr;
    const u_char* d = nullptr;
    int rc = 0;
    while (p && (rc = pcap_next_ex(p, &h, &d)) == 1) {
      std::size_t n = 0;
      int port = 0;
      const std::uint8_t* payload = udpframe::udpPayload(pcap_datalink(p), d, h->caplen, n, port);
      if (!payload) continue;
      w.addLidarPacket(payload, n, std::int64_t(h->ts.tv_sec) * 1000000000LL + h->ts.tv_usec, port);
      ++r.packets;
    }
    if (p && rc == PCAP_ERROR) {
      r.pcap_truncated = true;
      r.notes.push_back(pcap_path + ": last record cut short (" + pcap_geterr(p) + "), left out");
    }
    if (p) pcap_close(p);
    for (const char* extra : {"drops.csv", "events.csv", "recording.yaml"}) {
      const fs::path e = fs::path(work) / extra;
      if (!fs::exists(e)) continue;
      std::ifstream in(e);
      std::stringstream ss;
      ss << in.rdbuf();
      w.addTextFile(extra, ss.str());
    }
    w.finish();
  } catch (...) {
    std::error_code ec;
    fs::remove_all(target + ".partial", ec);
    fs::rename(work, partial, ec);
    throw;
  }
  fs::remove_all(work);
  return r;
}

}  // namespace thermomap
