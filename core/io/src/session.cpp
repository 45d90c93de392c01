// Session format v1 reader and writer (docs/session-format.md).
#include "thermomap/io/session.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "calibration_yaml_util.h"
#include "thermomap/io/pcap_writer.h"
#include "thermomap/io/thermal_image.h"

namespace fs = std::filesystem;

namespace thermomap {
namespace {

constexpr const char* kSessionYaml = "session.yaml";
constexpr const char* kCalibrationYaml = "calibration.yaml";
constexpr const char* kFramesCsv = "thermal/frames.csv";
constexpr const char* kLidarPcap = "lidar.pcap";
constexpr const char* kGroundTruth = "groundtruth.tum";
constexpr const char* kFramesHeader = "index,stamp_ns,file";

std::string join(const std::string& dir, const std::string& rel) { return (fs::path(dir) / rel).string(); }

// A path inside the session: relative, no "..", not empty.
bool safeRelative(const std::string& rel) {
  if (rel.empty()) return false;
  const fs::path p(rel);
  if (p.is_absolute() || p.has_root_name()) return false;
  for (const auto& part : p)
    if (part == "..") return false;
  return true;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

template <typename T>
bool parseInt(const std::string& s, T& out) {
  const char* b = s.data();
  const char* e = b + s.size();
  auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e && !s.empty();
}

}  // namespace

// ---------------------------------------------------------------------------------------------- reader

struct SessionReader::Impl {
  std::string dir;
  SessionInfo info;
  RigCalibration calib;
  std::vector<FrameIndexEntry> frames;
};

namespace {

SessionInfo parseSessionYaml(const std::string& dir) {
  using namespace yamlutil;
  const std::string path = join(dir, kSessionYaml);
  if (!fs::exists(path)) {
    std::string hint;
    if (fs::exists(dir + ".partial")) hint = " (an unfinished recording is in " + dir + ".partial)";
    throw InputError(path + ": missing: not a ThermoMap session folder" + hint);
  }
  const Doc d = load(path, path);
  const YAML::Node& root = d.root;
  SessionInfo s;
  const std::string format = requiredText(d, root, "", "format");
  if (format != "thermomap-session") fail(d, "format", "expected 'thermomap-session', found '" + format + "'");
  const long long version = requiredInteger(d, root, "", "version");
  if (version != 1) fail(d, "version", "unsupported version " + std::to_string(version) + " (this reader knows 1)");
  s.format_version = int(version);
  if (has(root, "name")) s.name = text(d, root["name"], "name");
  if (has(root, "created_by")) s.created_by = text(d, root["created_by"], "created_by");
  const YAML::Node streams = required(d, root, "", "streams");
  if (!streams.IsMap()) fail(d, "streams", "expected a mapping with thermal and lidar");
  const YAML::Node th = required(d, streams, "streams", "thermal");
  if (!th.IsMap()) fail(d, "streams.thermal", "expected a mapping");
  s.thermal_model = requiredText(d, th, "streams.thermal", "model");
  const long long w = requiredInteger(d, th, "streams.thermal", "width");
  const long long h = requiredInteger(d, th, "streams.thermal", "height");
  if (w <= 0 || w > 65535) fail(d, "streams.thermal.width", "expected a positive width, found " + std::to_string(w));
  if (h <= 0 || h > 65535) fail(d, "streams.thermal.height", "expected a positive height, found " + std::to_string(h));
  s.width = int(w), s.height = int(h);
  s.thermal_rate_hz = requiredNumber(d, th, "streams.thermal", "rate_hz");
  if (s.thermal_rate_hz <= 0) fail(d, "streams.thermal.rate_hz", "expected a positive rate");
  if (has(th, "encoding")) {
    const std::string enc = text(d, th["encoding"], "streams.thermal.encoding");
    if (enc != "png16") fail(d, "streams.thermal.encoding", "expected 'png16', found '" + enc + "'");
  }
  const YAML::Node li = required(d, streams, "streams", "lidar");
  if (!li.IsMap()) fail(d, "streams.lidar", "expected a mapping");
  s.lidar_model = requiredText(d, li, "streams.lidar", "model");
  s.lidar_rate_hz = requiredNumber(d, li, "streams.lidar", "rate_hz");
  if (s.lidar_rate_hz <= 0) fail(d, "streams.lidar.rate_hz", "expected a positive rate");
  const long long port = requiredInteger(d, li, "streams.lidar", "port");
  if (port <= 0 || port > 65535) fail(d, "streams.lidar.port", "expected a UDP port 1..65535");
  s.lidar_port = int(port);
  return s;
}

std::vector<FrameIndexEntry> parseFramesCsv(const std::string& dir) {
  const std::string path = join(dir, kFramesCsv);
  std::ifstream f(path);
  if (!f) throw InputError(path + ": missing or unreadable (the thermal frame index)");
  std::vector<FrameIndexEntry> frames;
  std::string line;
  std::size_t line_no = 0;
  bool header_seen = false;
  std::size_t prev_line = 0;
  while (std::getline(f, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty()) continue;
    if (!header_seen) {
      if (t != kFramesHeader)
        throw InputError(path + ": line " + std::to_string(line_no) + ": expected the header '" + kFramesHeader +
                         "', found '" + t + "'");
      header_seen = true;
      continue;
    }
    std::vector<std::string> fields;
    std::size_t start = 0;
    while (true) {
      const auto comma = t.find(',', start);
      fields.push_back(trim(t.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    const std::string where = path + ": line " + std::to_string(line_no) + ": ";
    if (fields.size() != 3)
      throw InputError(where + "expected 3 comma-separated fields (index,stamp_ns,file), found " +
                       std::to_string(fields.size()));
    FrameIndexEntry e;
    if (!parseInt(fields[0], e.index)) throw InputError(where + "index: expected a non-negative integer, found '" + fields[0] + "'");
    if (!parseInt(fields[1], e.stamp_ns)) throw InputError(where + "stamp_ns: expected an integer, found '" + fields[1] + "'");
    e.file = fields[2];
    if (!safeRelative(e.file))
      throw InputError(where + "file: expected a file name inside thermal/, found '" + e.file + "'");
    if (!frames.empty()) {
      const FrameIndexEntry& p = frames.back();
      if (e.stamp_ns <= p.stamp_ns)
        throw InputError(where + "stamp_ns " + std::to_string(e.stamp_ns) + " is not after the previous frame's " +
                         std::to_string(p.stamp_ns) + " (line " + std::to_string(prev_line) +
                         "): stamps must increase");
      if (e.index <= p.index)
        throw InputError(where + "index " + std::to_string(e.index) + " is not after the previous frame's " +
                         std::to_string(p.index) + " (line " + std::to_string(prev_line) + "): indices must increase");
    }
    const std::string file = join(join(dir, "thermal"), e.file);
    if (!fs::is_regular_file(file))
      throw InputError(where + "frame file " + file + " is missing");
    frames.push_back(e);
    prev_line = line_no;
  }
  if (!header_seen) throw InputError(path + ": empty (expected the header '" + std::string(kFramesHeader) + "')");
  return frames;
}

}  // namespace

SessionReader::SessionReader(const std::string& dir) : impl_(std::make_unique<Impl>()) {
  impl_->dir = dir;
  while (impl_->dir.size() > 1 && impl_->dir.back() == '/') impl_->dir.pop_back();
  const std::string& d = impl_->dir;
  if (!fs::exists(d)) throw InputError(d + ": session folder does not exist");
  if (!fs::is_directory(d)) throw InputError(d + ": not a folder (a session is a folder with session.yaml)");
  impl_->info = parseSessionYaml(d);
  const std::string calib_path = join(d, kCalibrationYaml);
  if (!fs::exists(calib_path)) throw InputError(calib_path + ": missing (every session carries its calibration)");
  impl_->calib = loadCalibrationYaml(calib_path);
  if (impl_->calib.camera.width != impl_->info.width || impl_->calib.camera.height != impl_->info.height)
    throw InputError(calib_path + ": camera.width/height " + std::to_string(impl_->calib.camera.width) + "x" +
                     std::to_string(impl_->calib.camera.height) + " disagree with " + join(d, kSessionYaml) +
                     ": streams.thermal " + std::to_string(impl_->info.width) + "x" +
                     std::to_string(impl_->info.height));
  impl_->frames = parseFramesCsv(d);
  const std::string pcap = join(d, kLidarPcap);
  if (!fs::is_regular_file(pcap)) throw InputError(pcap + ": missing (the LiDAR stream)");
  if (fs::file_size(pcap) < 24) throw InputError(pcap + ": too short for a pcap file header (24 bytes)");
}

SessionReader::~SessionReader() = default;

const SessionInfo& SessionReader::info() const { return impl_->info; }
const RigCalibration& SessionReader::calibration() const { return impl_->calib; }
const std::string& SessionReader::dir() const { return impl_->dir; }
const std::vector<FrameIndexEntry>& SessionReader::frames() const { return impl_->frames; }

ThermalFrame SessionReader::readFrame(std::size_t i) const {
  if (i >= impl_->frames.size())
    throw std::out_of_range("SessionReader::readFrame: index " + std::to_string(i) + " of " +
                            std::to_string(impl_->frames.size()));
  const FrameIndexEntry& e = impl_->frames[i];
  const std::string file = join(join(impl_->dir, "thermal"), e.file);
  ThermalFrame f = readThermalPng(file);
  if (f.width != impl_->info.width || f.height != impl_->info.height)
    throw InputError(file + ": frame is " + std::to_string(f.width) + "x" + std::to_string(f.height) +
                     " but session.yaml streams.thermal says " + std::to_string(impl_->info.width) + "x" +
                     std::to_string(impl_->info.height));
  f.stamp_ns = e.stamp_ns;
  f.index = e.index;
  return f;
}

std::string SessionReader::lidarPcapPath() const { return join(impl_->dir, kLidarPcap); }
bool SessionReader::hasGroundTruth() const { return fs::is_regular_file(join(impl_->dir, kGroundTruth)); }
std::vector<TumPose> SessionReader::groundTruth() const { return readTum(join(impl_->dir, kGroundTruth)); }

// ---------------------------------------------------------------------------------------------- writer

struct SessionWriter::Impl {
  std::string dir, staging;
  SessionInfo info;
  RigCalibration calib;
  std::unique_ptr<PcapWriter> pcap;
  std::FILE* csv = nullptr;
  std::uint64_t frames = 0;
  std::uint64_t data_packets = 0, other_packets = 0;
  bool have_last = false;
  std::int64_t last_stamp = 0;
  std::uint64_t last_index = 0;
  std::int64_t first_frame_ns = 0, last_frame_ns = 0;
  std::int64_t first_packet_ns = 0, last_packet_ns = 0;
  bool finished = false;

  ~Impl() {
    pcap.reset();
    if (csv) std::fclose(csv);
  }
};

SessionWriter::SessionWriter(const std::string& dir, const SessionInfo& info, const RigCalibration& calib)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.dir = dir;
  while (m.dir.size() > 1 && m.dir.back() == '/') m.dir.pop_back();
  m.staging = m.dir + ".partial";
  m.info = info;
  m.calib = calib;
  if (info.width <= 0 || info.height <= 0)
    throw InputError(m.dir + ": session thermal size " + std::to_string(info.width) + "x" +
                     std::to_string(info.height) + " is not valid");
  if (calib.camera.width != info.width || calib.camera.height != info.height)
    throw InputError(m.dir + ": calibration camera " + std::to_string(calib.camera.width) + "x" +
                     std::to_string(calib.camera.height) + " disagrees with the session's thermal size " +
                     std::to_string(info.width) + "x" + std::to_string(info.height));
  std::error_code ec;
  if (fs::exists(m.dir, ec)) throw InputError(m.dir + ": already exists; refusing to overwrite it (remove it or choose another folder)");
  // A stale staging folder is the remains of an interrupted recording to the same target: start over.
  fs::remove_all(m.staging, ec);
  fs::create_directories(fs::path(m.staging) / "thermal", ec);
  if (ec) throw InputError(m.staging + ": cannot create session staging folder: " + ec.message());
  saveCalibrationYaml(calib, join(m.staging, kCalibrationYaml));
  const std::string csv = join(m.staging, kFramesCsv);
  m.csv = std::fopen(csv.c_str(), "w");
  if (!m.csv) throw InputError(csv + ": cannot create: " + std::strerror(errno));
  std::fprintf(m.csv, "%s\n", kFramesHeader);
  m.pcap = std::make_unique<PcapWriter>(join(m.staging, kLidarPcap));
}

SessionWriter::~SessionWriter() = default;

void SessionWriter::addFrame(const ThermalFrame& frame) {
  Impl& m = *impl_;
  if (m.finished || !m.csv) throw std::logic_error("SessionWriter::addFrame after finish()");
  if (frame.width != m.info.width || frame.height != m.info.height)
    throw InputError(m.staging + ": frame " + std::to_string(frame.index) + " is " + std::to_string(frame.width) +
                     "x" + std::to_string(frame.height) + ", the session is " + std::to_string(m.info.width) + "x" +
                     std::to_string(m.info.height));
  if (m.have_last && frame.stamp_ns <= m.last_stamp)
    throw InputError(m.staging + ": frame " + std::to_string(frame.index) + " stamp_ns " +
                     std::to_string(frame.stamp_ns) + " is not after the previous frame's " +
                     std::to_string(m.last_stamp));
  if (m.have_last && frame.index <= m.last_index)
    throw InputError(m.staging + ": frame index " + std::to_string(frame.index) + " is not after the previous " +
                     std::to_string(m.last_index) + " (set ThermalFrame::index)");
  char name[40];
  std::snprintf(name, sizeof name, "%08llu.png", static_cast<unsigned long long>(frame.index));
  writeThermalPng(join(join(m.staging, "thermal"), name), frame, 1);
  std::fprintf(m.csv, "%llu,%lld,%s\n", static_cast<unsigned long long>(frame.index),
               static_cast<long long>(frame.stamp_ns), name);
  if (std::ferror(m.csv)) throw InputError(join(m.staging, kFramesCsv) + ": write failed");
  if (!m.have_last) m.first_frame_ns = frame.stamp_ns;
  m.last_frame_ns = frame.stamp_ns;
  m.have_last = true;
  m.last_stamp = frame.stamp_ns;
  m.last_index = frame.index;
  ++m.frames;
}

void SessionWriter::addLidarPacket(const std::uint8_t* payload, std::size_t size, std::int64_t stamp_ns,
                                   int dst_port) {
  Impl& m = *impl_;
  if (m.finished || !m.pcap) throw std::logic_error("SessionWriter::addLidarPacket after finish()");
  m.pcap->writeUdp(payload, size, stamp_ns, dst_port, dst_port);
  if (dst_port == m.info.lidar_port) {
    if (m.data_packets == 0) m.first_packet_ns = stamp_ns;
    m.last_packet_ns = stamp_ns;
    ++m.data_packets;
  } else {
    ++m.other_packets;
  }
}

void SessionWriter::setGroundTruth(const std::vector<TumPose>& camera_poses, const std::string& file) {
  if (!safeRelative(file)) throw InputError(file + ": ground truth must be a file inside the session");
  writeTum(join(impl_->staging, file), camera_poses);
}

void SessionWriter::addTextFile(const std::string& relative_path, const std::string& content) {
  if (!safeRelative(relative_path))
    throw InputError(relative_path + ": extra session files must be relative paths inside the session");
  const fs::path p = fs::path(impl_->staging) / relative_path;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << content;
  f.flush();
  if (!f) throw InputError(p.string() + ": cannot write");
}

void SessionWriter::finish() {
  Impl& m = *impl_;
  if (m.finished) return;
  if (m.pcap) {
    m.pcap->close();
    m.pcap.reset();
  }
  if (m.csv) {
    const int rc = std::fclose(m.csv);
    m.csv = nullptr;
    if (rc != 0) throw InputError(join(m.staging, kFramesCsv) + ": closing failed");
  }

  YAML::Emitter out;
  out << YAML::Comment("ThermoMap session (format described in docs/session-format.md)");
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "thermomap-session";
  out << YAML::Key << "version" << YAML::Value << 1;
  out << YAML::Key << "name" << YAML::Value << (m.info.name.empty() ? fs::path(m.dir).filename().string() : m.info.name);
  out << YAML::Key << "created_by" << YAML::Value << m.info.created_by;
  out << YAML::Key << "streams" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "thermal" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << m.info.thermal_model;
  out << YAML::Key << "width" << YAML::Value << m.info.width;
  out << YAML::Key << "height" << YAML::Value << m.info.height;
  out << YAML::Key << "rate_hz" << YAML::Value << yamlutil::shortest(m.info.thermal_rate_hz);
  out << YAML::Key << "encoding" << YAML::Value << "png16";
  out << YAML::Key << "index" << YAML::Value << kFramesCsv;
  out << YAML::Key << "frames" << YAML::Value << m.frames;
  out << YAML::Key << "first_stamp_ns" << YAML::Value << m.first_frame_ns;
  out << YAML::Key << "last_stamp_ns" << YAML::Value << m.last_frame_ns;
  out << YAML::EndMap;
  out << YAML::Key << "lidar" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << m.info.lidar_model;
  out << YAML::Key << "rate_hz" << YAML::Value << yamlutil::shortest(m.info.lidar_rate_hz);
  out << YAML::Key << "port" << YAML::Value << m.info.lidar_port;
  out << YAML::Key << "file" << YAML::Value << kLidarPcap;
  out << YAML::Key << "data_packets" << YAML::Value << m.data_packets;
  out << YAML::Key << "other_packets" << YAML::Value << m.other_packets;
  out << YAML::Key << "first_stamp_ns" << YAML::Value << m.first_packet_ns;
  out << YAML::Key << "last_stamp_ns" << YAML::Value << m.last_packet_ns;
  out << YAML::EndMap;
  out << YAML::EndMap;
  out << YAML::Key << "calibration" << YAML::Value << kCalibrationYaml;
  if (fs::exists(join(m.staging, kGroundTruth))) out << YAML::Key << "groundtruth" << YAML::Value << kGroundTruth;
  out << YAML::EndMap;
  {
    const std::string path = join(m.staging, kSessionYaml);
    std::ofstream f(path, std::ios::trunc);
    f << out.c_str() << "\n";
    f.flush();
    if (!f) throw InputError(path + ": cannot write");
  }
  std::error_code ec;
  if (fs::exists(m.dir, ec)) throw InputError(m.dir + ": appeared while recording; the session stays in " + m.staging);
  fs::rename(m.staging, m.dir, ec);
  if (ec) throw InputError(m.dir + ": cannot rename " + m.staging + " into place: " + ec.message());
  m.finished = true;
}

void SessionWriter::flush() {
  Impl& m = *impl_;
  if (m.finished) return;
  if (m.csv && std::fflush(m.csv) != 0)
    throw InputError(join(m.staging, kFramesCsv) + ": write failed: " + std::strerror(errno));
  if (m.pcap) m.pcap->flush();
}

const std::string& SessionWriter::stagingDir() const { return impl_->staging; }

TumPose tumPose(double stamp_s, const SE3& T) {
  TumPose p;
  p.stamp_s = stamp_s;
  p.tx = T.translation().x();
  p.ty = T.translation().y();
  p.tz = T.translation().z();
  const auto& q = T.so3().quaternion();
  p.qx = q.x();
  p.qy = q.y();
  p.qz = q.z();
  p.qw = q.w();
  return p;
}

}  // namespace thermomap
