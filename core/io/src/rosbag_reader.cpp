// ROS1 bag reader on Debian's rosbag_storage. sensor_msgs types are deserialised by their generated
// code; velodyne_msgs/VelodyneScan has no Debian package, so its bytes are parsed here:
//   std_msgs/Header header (uint32 seq, time stamp, string frame_id)
//   VelodynePacket[] packets (uint32 count, then per packet: time stamp, uint8[1206] data)
#include "thermomap/io/rosbag_reader.h"

#include <console_bridge/console.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <filesystem>
#include <map>

namespace thermomap {
namespace {

constexpr const char* kImageType = "sensor_msgs/Image";
constexpr const char* kCloudType = "sensor_msgs/PointCloud2";
constexpr const char* kVelodyneScanType = "velodyne_msgs/VelodyneScan";

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

bool containsAny(const std::string& s, std::initializer_list<const char*> words) {
  const std::string l = lower(s);
  for (const char* w : words)
    if (l.find(w) != std::string::npos) return true;
  return false;
}

bool is16bit(const std::string& enc) { return enc == "mono16" || enc == "16UC1"; }
bool is8bit(const std::string& enc) { return enc == "mono8" || enc == "8UC1"; }

// Little helper over the raw message bytes.
struct ByteCursor {
  const std::uint8_t* p;
  std::size_t n;
  std::size_t pos = 0;
  bool u32(std::uint32_t& v) {
    if (n - pos < 4) return false;
    v = std::uint32_t(p[pos]) | std::uint32_t(p[pos + 1]) << 8 | std::uint32_t(p[pos + 2]) << 16 |
        std::uint32_t(p[pos + 3]) << 24;  // ROS serialisation is little-endian
    pos += 4;
    return true;
  }
  bool skip(std::size_t k) {
    if (n - pos < k) return false;
    pos += k;
    return true;
  }
};

double readScalar(const std::uint8_t* p, std::uint8_t datatype, bool big_endian) {
  std::uint8_t b[8];
  std::size_t size = 0;
  switch (datatype) {
    case sensor_msgs::PointField::INT8:
    case sensor_msgs::PointField::UINT8: size = 1; break;
    case sensor_msgs::PointField::INT16:
    case sensor_msgs::PointField::UINT16: size = 2; break;
    case sensor_msgs::PointField::INT32:
    case sensor_msgs::PointField::UINT32:
    case sensor_msgs::PointField::FLOAT32: size = 4; break;
    case sensor_msgs::PointField::FLOAT64: size = 8; break;
    default: return 0;
  }
  for (std::size_t i = 0; i < size; ++i) b[i] = big_endian ? p[size - 1 - i] : p[i];  // host is little-endian
  switch (datatype) {
    case sensor_msgs::PointField::INT8: return double(std::int8_t(b[0]));
    case sensor_msgs::PointField::UINT8: return double(b[0]);
    case sensor_msgs::PointField::INT16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
    case sensor_msgs::PointField::UINT16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
    case sensor_msgs::PointField::INT32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
    case sensor_msgs::PointField::UINT32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
    case sensor_msgs::PointField::FLOAT32: { float v; std::memcpy(&v, b, 4); return v; }
    case sensor_msgs::PointField::FLOAT64: { double v; std::memcpy(&v, b, 8); return v; }
  }
  return 0;
}

std::size_t scalarSize(std::uint8_t datatype) {
  switch (datatype) {
    case 1: case 2: return 1;
    case 3: case 4: return 2;
    case 5: case 6: case 7: return 4;
    case 8: return 8;
    default: return 0;
  }
}

}  // namespace

struct RosbagReader::Impl {
  std::string path;
  RosbagOptions options;
  rosbag::Bag bag;
  std::vector<RosbagTopicInfo> topics;
  std::string thermal_topic, lidar_topic, lidar_type;
  double start_s = 0, end_s = 0;
  std::unique_ptr<rosbag::View> view;
  rosbag::View::iterator it;
  bool iterating = false;
  std::unique_ptr<ScanAssembler> assembler;
  std::deque<RosbagMessage> pending;
  RosbagCounts counts;
  std::vector<std::string> warnings;
  std::uint64_t thermal_index = 0, scan_index = 0, message_no = 0;
  std::vector<std::uint8_t> buffer;

  void warn(const std::string& w) {
    if (warnings.size() < 100) warnings.push_back(w);
  }
  std::string where(const rosbag::MessageInstance& m) const {
    return path + ": topic " + m.getTopic() + " message at " + std::to_string(m.getTime().toSec()) + " s";
  }

  bool convertImage(const rosbag::MessageInstance& m, RosbagMessage& out);
  bool convertCloud(const rosbag::MessageInstance& m, RosbagMessage& out);
  void feedVelodyneScan(const rosbag::MessageInstance& m);
};

bool RosbagReader::Impl::convertImage(const rosbag::MessageInstance& m, RosbagMessage& out) {
  sensor_msgs::Image::ConstPtr img;
  try {
    img = m.instantiate<sensor_msgs::Image>();
  } catch (const std::exception& e) {
    warn(where(m) + ": cannot deserialise sensor_msgs/Image: " + e.what());
    return false;
  }
  if (!img) {
    warn(where(m) + ": not a sensor_msgs/Image with the known definition (md5 mismatch)");
    return false;
  }
  const bool sixteen = is16bit(img->encoding), eight = is8bit(img->encoding);
  if (!sixteen && !eight) {
    warn(where(m) + ": encoding '" + img->encoding + "' is not mono16, 16UC1 or mono8");
    return false;
  }
  const std::size_t bpp = sixteen ? 2 : 1;
  if (img->width == 0 || img->height == 0 || img->step < img->width * bpp ||
      img->data.size() < std::size_t(img->step) * img->height) {
    warn(where(m) + ": image " + std::to_string(img->width) + "x" + std::to_string(img->height) + " step " +
         std::to_string(img->step) + " does not fit its " + std::to_string(img->data.size()) + " data bytes");
    return false;
  }
  out = RosbagMessage{};
  out.kind = RosbagMessage::Kind::Thermal;
  ThermalFrame& f = out.thermal;
  f.width = int(img->width);
  f.height = int(img->height);
  f.stamp_ns = std::int64_t(img->header.stamp.toNSec());
  if (f.stamp_ns == 0) f.stamp_ns = std::int64_t(m.getTime().toNSec());  // drivers that leave the header unset
  f.index = thermal_index++;
  f.counts.resize(std::size_t(f.width) * f.height);
  for (int y = 0; y < f.height; ++y) {
    const std::uint8_t* row = img->data.data() + std::size_t(y) * img->step;
    std::uint16_t* dst = f.counts.data() + std::size_t(y) * f.width;
    if (sixteen) {
      for (int x = 0; x < f.width; ++x) {
        const std::uint8_t a = row[2 * x], b = row[2 * x + 1];
        dst[x] = img->is_bigendian ? std::uint16_t(a << 8 | b) : std::uint16_t(b << 8 | a);
      }
    } else {
      for (int x = 0; x < f.width; ++x) dst[x] = row[x];
    }
  }
  return true;
}

bool RosbagReader::Impl::convertCloud(const rosbag::MessageInstance& m, RosbagMessage& out) {
  sensor_msgs::PointCloud2::ConstPtr pc;
  try {
    pc = m.instantiate<sensor_msgs::PointCloud2>();
  } catch (const std::exception& e) {
    warn(where(m) + ": cannot deserialise sensor_msgs/PointCloud2: " + e.what());
    return false;
  }
  if (!pc) {
    warn(where(m) + ": not a sensor_msgs/PointCloud2 with the known definition (md5 mismatch)");
    return false;
  }
  struct Field {
    int offset = -1;
    std::uint8_t type = 0;
  };
  std::map<std::string, Field> fields;
  for (const auto& f : pc->fields) {
    const std::size_t sz = scalarSize(f.datatype);
    if (sz == 0 || f.offset + sz > pc->point_step) {
      warn(where(m) + ": field '" + f.name + "' (type " + std::to_string(f.datatype) + ", offset " +
           std::to_string(f.offset) + ") does not fit point_step " + std::to_string(pc->point_step));
      return false;
    }
    fields[f.name] = Field{int(f.offset), f.datatype};
  }
  for (const char* k : {"x", "y", "z"})
    if (!fields.count(k)) {
      warn(where(m) + ": PointCloud2 has no '" + std::string(k) + "' field");
      return false;
    }
  const std::size_t n = std::size_t(pc->width) * pc->height;
  if (pc->point_step == 0 || pc->row_step < std::size_t(pc->width) * pc->point_step ||
      pc->data.size() < std::size_t(pc->row_step) * pc->height) {
    warn(where(m) + ": " + std::to_string(n) + " points of " + std::to_string(pc->point_step) +
         " bytes (row_step " + std::to_string(pc->row_step) + ") do not fit " + std::to_string(pc->data.size()) +
         " data bytes");
    return false;
  }
  auto get = [&](const char* name) -> const Field* {
    auto i = fields.find(name);
    return i == fields.end() ? nullptr : &i->second;
  };
  const Field *fx = get("x"), *fy = get("y"), *fz = get("z"), *fi = get("intensity"), *fr = get("ring");
  // Per-point time: "time" (float s relative to the header stamp, velodyne_pointcloud), "t" (uint32 ns
  // relative, Ouster), "timestamp" (float64 s, absolute when it looks like an epoch time).
  const Field *ft = get("time"), *ft_ns = get("t"), *fts = get("timestamp");
  std::int64_t header_ns = std::int64_t(pc->header.stamp.toNSec());
  if (header_ns == 0) header_ns = std::int64_t(m.getTime().toNSec());  // header left unset by the driver
  out = RosbagMessage{};
  out.kind = RosbagMessage::Kind::Lidar;
  LidarScan& scan = out.lidar;
  scan.index = scan_index++;
  scan.sensor = "unknown";
  scan.points.reserve(n);
  std::int64_t tmin = INT64_MAX, tmax = INT64_MIN;
  int max_ring = -1;
  for (std::uint32_t row = 0; row < pc->height; ++row)
    for (std::uint32_t col = 0; col < pc->width; ++col) {
      const std::uint8_t* p = pc->data.data() + std::size_t(row) * pc->row_step + std::size_t(col) * pc->point_step;
      LidarPoint q;
      q.x = float(readScalar(p + fx->offset, fx->type, pc->is_bigendian));
      q.y = float(readScalar(p + fy->offset, fy->type, pc->is_bigendian));
      q.z = float(readScalar(p + fz->offset, fz->type, pc->is_bigendian));
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) continue;
      q.range_m = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
      if (!(q.range_m > 0)) continue;
      // Velodyne convention: azimuth clockwise from above, 0 along x (forward).
      float az = float(std::atan2(-double(q.y), double(q.x)) * 180.0 / M_PI);
      if (az < 0) az += 360.f;
      if (az >= 360.f) az -= 360.f;
      q.azimuth_deg = az;
      if (fi) q.intensity = float(readScalar(p + fi->offset, fi->type, pc->is_bigendian));
      if (fr) {
        const double r = readScalar(p + fr->offset, fr->type, pc->is_bigendian);
        q.ring = r >= 0 && r < 65536 ? std::uint16_t(r) : 0;
        max_ring = std::max(max_ring, int(q.ring));
      }
      std::int64_t t = header_ns;
      if (ft) {
        t = header_ns + std::llround(readScalar(p + ft->offset, ft->type, pc->is_bigendian) * 1e9);
      } else if (ft_ns) {
        t = header_ns + std::llround(readScalar(p + ft_ns->offset, ft_ns->type, pc->is_bigendian));
      } else if (fts) {
        const double v = readScalar(p + fts->offset, fts->type, pc->is_bigendian);
        t = v > 1e8 ? std::llround(v * 1e9) : header_ns + std::llround(v * 1e9);
      }
      q.stamp_ns = t;
      tmin = std::min(tmin, t);
      tmax = std::max(tmax, t);
      scan.points.push_back(q);
    }
  scan.stamp_ns = scan.points.empty() ? header_ns : tmin;
  scan.end_stamp_ns = scan.points.empty() ? header_ns : tmax;
  if (counts.sensor.empty())
    counts.sensor = max_ring >= 0 ? "PointCloud2 (" + std::to_string(max_ring + 1) + " rings)" : "PointCloud2";
  return true;
}

void RosbagReader::Impl::feedVelodyneScan(const rosbag::MessageInstance& m) {
  buffer.resize(m.size());
  try {
    ros::serialization::OStream s(buffer.data(), std::uint32_t(buffer.size()));
    m.write(s);
  } catch (const std::exception& e) {
    warn(where(m) + ": cannot read VelodyneScan bytes: " + e.what());
    ++counts.skipped_messages;
    return;
  }
  ByteCursor c{buffer.data(), buffer.size()};
  std::uint32_t seq, sec, nsec, len, npk;
  if (!c.u32(seq) || !c.u32(sec) || !c.u32(nsec) || !c.u32(len) || !c.skip(len) || !c.u32(npk)) {
    warn(where(m) + ": VelodyneScan header truncated (" + std::to_string(buffer.size()) + " bytes)");
    ++counts.skipped_messages;
    return;
  }
  constexpr std::size_t kPacketBytes = 8 + kVelodyneDataPacketSize;
  if (std::size_t(npk) * kPacketBytes != buffer.size() - c.pos) {
    warn(where(m) + ": VelodyneScan says " + std::to_string(npk) + " packets but carries " +
         std::to_string(buffer.size() - c.pos) + " bytes of them (expected " +
         std::to_string(std::size_t(npk) * kPacketBytes) + ")");
    ++counts.skipped_messages;
    return;
  }
  for (std::uint32_t k = 0; k < npk; ++k) {
    std::uint32_t ps, pns;
    c.u32(ps);
    c.u32(pns);
    const std::uint8_t* data = buffer.data() + c.pos;
    c.skip(kVelodyneDataPacketSize);
    ++counts.velodyne_packets;
    const std::int64_t stamp = std::int64_t(ps) * 1000000000LL + pns;
    const PacketInfo info = assembler->addPacket(data, kVelodyneDataPacketSize, stamp);
    if (!info.ok) {
      ++counts.malformed_packets;
      warn(where(m) + ": packet " + std::to_string(k) + ": " + info.error);
      continue;
    }
    counts.sensor = toString(info.model);
    counts.return_mode = toString(info.return_mode);
  }
  LidarScan scan;
  while (assembler->takeScan(scan)) {
    RosbagMessage out;
    out.kind = RosbagMessage::Kind::Lidar;
    out.topic = m.getTopic();
    out.bag_time_ns = std::int64_t(m.getTime().toNSec());
    scan.index = scan_index++;
    out.lidar = std::move(scan);
    pending.push_back(std::move(out));
    scan = LidarScan{};
  }
}

RosbagReader::RosbagReader(const std::string& path, const RosbagOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  m.options = options;
  // rosbag logs through console_bridge; errors are reported through our exceptions instead.
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": cannot open: no such file");
  if (std::filesystem::file_size(path, ec) == 0) throw InputError(path + ": empty file (expected a ROS1 bag)");
  try {
    m.bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw InputError(path + ": not a readable ROS1 bag: " + e.what());
  }
  try {
    rosbag::View all(m.bag);
    if (all.size() > 0) {
      m.start_s = all.getBeginTime().toSec();
      m.end_s = all.getEndTime().toSec();
    }
    std::map<std::string, RosbagTopicInfo> by_topic;
    for (const rosbag::ConnectionInfo* ci : all.getConnections()) {
      RosbagTopicInfo& t = by_topic[ci->topic];
      t.topic = ci->topic;
      t.datatype = ci->datatype;
      t.md5sum = ci->md5sum;
      t.supported = t.datatype == kImageType || t.datatype == kCloudType || t.datatype == kVelodyneScanType;
    }
    for (auto& [name, t] : by_topic) {
      rosbag::View v(m.bag, rosbag::TopicQuery(name));
      t.messages = v.size();
    }
    // Thermal: Image topics, preferring 16-bit encodings (peeked from the first message) and thermal names.
    auto imageScore = [&](const RosbagTopicInfo& t) {
      int score = 0;
      rosbag::View v(m.bag, rosbag::TopicQuery(t.topic));
      for (const rosbag::MessageInstance& mi : v) {
        if (auto img = mi.instantiate<sensor_msgs::Image>()) {
          if (is16bit(img->encoding))
            score += 4;
          else if (is8bit(img->encoding))
            score += 1;
          else
            score -= 100;
        }
        break;
      }
      if (containsAny(t.topic, {"thermal", "lwir", "flir", "infrared", "therm"})) score += 2;
      return score;
    };
    auto lidarScore = [&](const RosbagTopicInfo& t) {
      int score = t.datatype == kVelodyneScanType ? 10 : 0;
      if (containsAny(t.topic, {"velodyne", "lidar", "points", "packets"})) score += 1;
      return score;
    };
    auto pick = [&](const std::string& wanted, const char* role, auto accepts, auto score) -> std::string {
      if (!wanted.empty()) {
        auto i = by_topic.find(wanted);
        if (i == by_topic.end()) throw InputError(path + ": " + role + " topic '" + wanted + "' is not in the bag");
        if (!accepts(i->second))
          throw InputError(path + ": " + role + " topic '" + wanted + "' has type " + i->second.datatype +
                           ", which is not a " + role + " type this reader converts");
        return wanted;
      }
      std::string best;
      int best_score = -1000;
      for (auto& [name, t] : by_topic) {
        if (!accepts(t) || t.messages == 0) continue;
        const int s = score(t);
        if (s > best_score) best = name, best_score = s;  // map order breaks ties alphabetically
      }
      if (best_score <= -100) return "";
      return best;
    };
    if (options.read_thermal)
      m.thermal_topic = pick(
          options.thermal_topic, "thermal", [](const RosbagTopicInfo& t) { return t.datatype == kImageType; },
          imageScore);
    if (options.read_lidar)
      m.lidar_topic = pick(
          options.lidar_topic, "lidar",
          [](const RosbagTopicInfo& t) { return t.datatype == kCloudType || t.datatype == kVelodyneScanType; },
          lidarScore);
    if (!m.lidar_topic.empty()) m.lidar_type = by_topic[m.lidar_topic].datatype;
    for (auto& [name, t] : by_topic) {
      t.selected = name == m.thermal_topic || name == m.lidar_topic;
      m.topics.push_back(t);
    }
    std::vector<std::string> selected;
    if (!m.thermal_topic.empty()) selected.push_back(m.thermal_topic);
    if (!m.lidar_topic.empty()) selected.push_back(m.lidar_topic);
    if (!selected.empty()) m.view = std::make_unique<rosbag::View>(m.bag, rosbag::TopicQuery(selected));
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path + ": cannot index the bag: " + e.what());
  }
  m.assembler = std::make_unique<ScanAssembler>(options.force_model);
}

RosbagReader::~RosbagReader() = default;

std::vector<RosbagTopicInfo> RosbagReader::topics() const { return impl_->topics; }
const std::string& RosbagReader::thermalTopic() const { return impl_->thermal_topic; }
const std::string& RosbagReader::lidarTopic() const { return impl_->lidar_topic; }
double RosbagReader::startTimeS() const { return impl_->start_s; }
double RosbagReader::endTimeS() const { return impl_->end_s; }
const RosbagCounts& RosbagReader::counts() const { return impl_->counts; }
const std::vector<std::string>& RosbagReader::warnings() const { return impl_->warnings; }
const std::string& RosbagReader::path() const { return impl_->path; }

bool RosbagReader::next(RosbagMessage& msg) {
  Impl& m = *impl_;
  if (!m.view) return false;
  try {
    if (!m.iterating) {
      m.it = m.view->begin();
      m.iterating = true;
    }
    while (true) {
      if (!m.pending.empty()) {
        msg = std::move(m.pending.front());
        m.pending.pop_front();
        ++m.counts.lidar_scans;
        m.counts.lidar_points += msg.lidar.points.size();
        return true;
      }
      if (m.it == m.view->end()) return false;
      const rosbag::MessageInstance& mi = *m.it;
      const std::string topic = mi.getTopic();
      bool produced = false;
      if (topic == m.thermal_topic) {
        produced = m.convertImage(mi, msg);
        if (produced) ++m.counts.thermal_frames;
        else ++m.counts.skipped_messages;
      } else if (topic == m.lidar_topic) {
        if (m.lidar_type == kVelodyneScanType) {
          m.feedVelodyneScan(mi);
        } else {
          produced = m.convertCloud(mi, msg);
          if (produced) {
            ++m.counts.lidar_scans;
            m.counts.lidar_points += msg.lidar.points.size();
          } else {
            ++m.counts.skipped_messages;
          }
        }
      }
      if (produced) {
        msg.topic = topic;
        msg.bag_time_ns = std::int64_t(mi.getTime().toNSec());
      }
      ++m.it;
      if (produced) return true;
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(m.path + ": reading the bag failed: " + e.what());
  }
}

}  // namespace thermomap
