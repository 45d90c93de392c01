// --format bag: the simulated recording as a ROS1 bag, the way public thermal-LiDAR datasets are published:
// sensor_msgs/Image (mono16) frames on /thermal/image_raw and velodyne_msgs/VelodyneScan (one rotation of raw
// 1206-byte packets per message) on /velodyne_packets. velodyne_msgs has no Debian package, so its message is
// serialised here from its definition (md5 as genmsg computes it). Ground truth and calibration go beside the
// bag as <bag>.groundtruth.tum, <bag>.groundtruth_lidar.tum and <bag>.calibration.yaml.
#include <rosbag/bag.h>
#include <sensor_msgs/Image.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "internal.h"
#include "thermomap/io/calibration.h"
#include "thermomap/io/session.h"
#include "thermomap/sim/session_sim.h"

namespace thermomap::sim::detail {
struct VelodyneScanBytes {
  std::vector<std::uint8_t> bytes;  // serialised velodyne_msgs/VelodyneScan
};
}  // namespace thermomap::sim::detail

namespace ros {
namespace message_traits {
template <>
struct MD5Sum<thermomap::sim::detail::VelodyneScanBytes> {
  static const char* value() { return "50804fc9533a0e579e6322c04ae70566"; }
  static const char* value(const thermomap::sim::detail::VelodyneScanBytes&) { return value(); }
};
template <>
struct DataType<thermomap::sim::detail::VelodyneScanBytes> {
  static const char* value() { return "velodyne_msgs/VelodyneScan"; }
  static const char* value(const thermomap::sim::detail::VelodyneScanBytes&) { return value(); }
};
template <>
struct Definition<thermomap::sim::detail::VelodyneScanBytes> {
  static const char* value() {
    return "Header header\nVelodynePacket[] packets\n\n"
           "================================================================================\n"
           "MSG: std_msgs/Header\n"
           "uint32 seq\ntime stamp\nstring frame_id\n\n"
           "================================================================================\n"
           "MSG: velodyne_msgs/VelodynePacket\n"
           "time stamp\nuint8[1206] data\n";
  }
  static const char* value(const thermomap::sim::detail::VelodyneScanBytes&) { return value(); }
};
}  // namespace message_traits
namespace serialization {
template <>
struct Serializer<thermomap::sim::detail::VelodyneScanBytes> {
  template <typename Stream>
  inline static void write(Stream& s, const thermomap::sim::detail::VelodyneScanBytes& m) {
    std::memcpy(s.advance(std::uint32_t(m.bytes.size())), m.bytes.data(), m.bytes.size());
  }
  template <typename Stream>
  inline static void read(Stream& s, thermomap::sim::detail::VelodyneScanBytes& m) {
    m.bytes.resize(s.getLength());
    std::memcpy(m.bytes.data(), s.advance(s.getLength()), m.bytes.size());
  }
  inline static std::uint32_t serializedLength(const thermomap::sim::detail::VelodyneScanBytes& m) {
    return std::uint32_t(m.bytes.size());
  }
};
}  // namespace serialization
}  // namespace ros

namespace thermomap::sim::detail {

namespace {
void put32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(std::uint8_t((v >> (8 * i)) & 0xFF));
}
ros::Time rosTime(std::int64_t ns) { return ros::Time(std::uint32_t(ns / 1000000000LL), std::uint32_t(ns % 1000000000LL)); }

std::string tum(const std::vector<std::pair<double, SE3>>& poses) {
  std::ostringstream s;
  s << "# timestamp tx ty tz qx qy qz qw\n" << std::fixed;
  for (const auto& [t, T] : poses) {
    const auto& q = T.so3().quaternion();
    s << std::setprecision(9) << t << ' ' << std::setprecision(6) << T.translation().x() << ' ' << T.translation().y()
      << ' ' << T.translation().z() << ' ' << std::setprecision(9) << q.x() << ' ' << q.y() << ' ' << q.z() << ' '
      << q.w() << '\n';
  }
  return s.str();
}
}  // namespace

void writeBag(const SimSetup& s, const SimOptions& o, const std::string& path, SimResult& res) {
  rosbag::Bag bag;
  try {
    bag.open(path + ".partial", rosbag::bagmode::Write);
  } catch (const std::exception& e) {
    throw InputError(path + ": cannot create the bag: " + e.what());
  }
  ThermalCameraSim cam(s.scene, s.camera, o.seed, o.threads);
  Vlp16Sim lidar(s.scene, s.lidar, o.seed);
  auto cam_pose = [&](double t) { return s.T_world_cam(t); };
  auto lidar_pose = [&](double t) { return s.T_world_lidar(t); };
  const std::size_t nframes = std::size_t(std::floor(s.duration_s * s.camera.rate_hz - 1e-9)) + 1;
  std::vector<std::pair<double, SE3>> gt_cam, gt_lidar;
  std::vector<LidarPacket> rotation;  // data packets of the current 1/rate interval
  std::uint32_t scan_seq = 0;
  const double rot_period = 1.0 / s.lidar.rate_hz;
  auto flushScan = [&]() {
    if (rotation.empty()) return;
    VelodyneScanBytes msg;
    const std::int64_t stamp = rotation.back().stamp_ns;
    put32(msg.bytes, scan_seq++);
    put32(msg.bytes, std::uint32_t(stamp / 1000000000LL));
    put32(msg.bytes, std::uint32_t(stamp % 1000000000LL));
    const std::string frame = "velodyne";
    put32(msg.bytes, std::uint32_t(frame.size()));
    msg.bytes.insert(msg.bytes.end(), frame.begin(), frame.end());
    put32(msg.bytes, std::uint32_t(rotation.size()));
    for (const auto& p : rotation) {
      put32(msg.bytes, std::uint32_t(p.stamp_ns / 1000000000LL));
      put32(msg.bytes, std::uint32_t(p.stamp_ns % 1000000000LL));
      msg.bytes.insert(msg.bytes.end(), p.bytes.begin(), p.bytes.end());
    }
    bag.write("/velodyne_packets", rosTime(stamp), msg);
    rotation.clear();
  };
  std::int64_t rot_index = 0;
  Vec3 last = s.T_world_cam(0).translation();
  std::vector<LidarPacket> packets;
  for (std::size_t k = 0; k < nframes; ++k) {
    const double t = double(k) / s.camera.rate_hz;
    const ThermalFrame f = cam.render(cam_pose, t, k);
    if (cam.frozenAt(t)) ++res.frozen_frames;
    const std::int64_t stamp = s.clock_origin_ns + std::llround(t * 1e9);
    sensor_msgs::Image img;
    img.header.seq = std::uint32_t(k);
    img.header.stamp = rosTime(stamp);
    img.header.frame_id = "thermal";
    img.height = std::uint32_t(f.height);
    img.width = std::uint32_t(f.width);
    img.encoding = "mono16";
    img.is_bigendian = 0;
    img.step = std::uint32_t(2 * f.width);
    img.data.resize(f.counts.size() * 2);
    for (std::size_t i = 0; i < f.counts.size(); ++i) {
      img.data[2 * i] = std::uint8_t(f.counts[i] & 0xFF);
      img.data[2 * i + 1] = std::uint8_t(f.counts[i] >> 8);
    }
    bag.write("/thermal/image_raw", img.header.stamp, img);
    gt_cam.emplace_back(stamp * 1e-9, s.T_world_cam(t));
    const Vec3 pos = s.T_world_cam(t).translation();
    res.path_length_m += (pos - last).norm();
    last = pos;
    const double t1 = k + 1 == nframes ? s.duration_s : double(k + 1) / s.camera.rate_hz;
    packets.clear();
    std::vector<SimLidarReturn> truth;
    lidar.fire(t, t1, lidar_pose, packets, &truth);
    res.lidar_points += truth.size();
    for (auto& p : packets) {
      if (p.port != 2368) continue;  // position packets are not part of VelodyneScan
      ++res.lidar_packets;
      // In a bag the packet stamp is the time of its first firing (what the decoder expects).
      p.stamp_ns -= std::llround(Vlp16Sim::kSequencesPerPacket * Vlp16Sim::kSequencePeriodUs * 1e3);
      const double tp = (p.stamp_ns - s.clock_origin_ns) * 1e-9;
      const std::int64_t r = std::int64_t(std::floor(tp / rot_period + 1e-9));
      if (r != rot_index) {
        flushScan();
        rot_index = r;
      }
      rotation.push_back(std::move(p));
    }
    if (o.progress) o.progress(double(k + 1) / nframes);
  }
  flushScan();
  bag.close();
  if (std::rename((path + ".partial").c_str(), path.c_str()) != 0) throw InputError(path + ": cannot rename the bag into place");
  for (double t = 0; t < s.duration_s; t += rot_period)
    gt_lidar.emplace_back((s.clock_origin_ns + std::llround(t * 1e9)) * 1e-9, s.T_world_lidar(t));
  std::ofstream(path + ".groundtruth.tum") << tum(gt_cam);
  std::ofstream(path + ".groundtruth_lidar.tum") << tum(gt_lidar);
  saveCalibrationYaml(s.calibration(), path + ".calibration.yaml");
  res.frames = nframes;
}

}  // namespace thermomap::sim::detail
