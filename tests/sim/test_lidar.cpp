// VLP-16 simulator against the project's pcap reader: ranges, rings, azimuths and per-point times round-trip.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "thermomap/io/pcap_reader.h"
#include "thermomap/io/pcap_writer.h"
#include "thermomap/io/velodyne.h"
#include "thermomap/sim/session_sim.h"

using namespace thermomap;
using namespace thermomap::sim;

namespace {

SimSetup setupFor(const std::string& scene, const std::string& yaml = "") {
  SimOptions o;
  o.scene = scene;
  o.fast = true;
  o.config_yaml = yaml;
  return loadSimSetup(o);
}

std::string tmpPath(const std::string& name) { return std::string(::testing::TempDir()) + "/" + name; }

}  // namespace

TEST(SimLidar, DeviceTables) {
  const auto& e = Vlp16Sim::elevationsDeg();
  EXPECT_EQ(e[0], -15);
  EXPECT_EQ(e[1], 1);
  EXPECT_EQ(e[15], 15);
  std::vector<int> seen(16, 0);
  for (int l = 0; l < 16; ++l) ++seen[Vlp16Sim::ringOfLaser(l)];
  for (int r = 0; r < 16; ++r) EXPECT_EQ(seen[r], 1);
  // Ring order is elevation order.
  for (int l = 0; l < 16; ++l)
    for (int m = 0; m < 16; ++m)
      if (e[l] < e[m]) {
        EXPECT_LT(Vlp16Sim::ringOfLaser(l), Vlp16Sim::ringOfLaser(m));
      }
}

TEST(SimLidar, PacketsAreRealVlp16DataPackets) {
  SimSetup s = setupFor("tunnel-square");
  Vlp16Sim lidar(s.scene, s.lidar, 3);
  std::vector<LidarPacket> packets;
  lidar.fire(0.0, 0.1, [&](double t) { return s.T_world_lidar(t); }, packets);
  std::size_t data = 0, pos = 0;
  for (const auto& p : packets) {
    if (p.port == 2368) {
      ++data;
      ASSERT_EQ(p.bytes.size(), 1206u);
      EXPECT_EQ(p.bytes[1204], 0x37);
      EXPECT_EQ(p.bytes[1205], 0x22);
      for (int b = 0; b < 12; ++b) {
        EXPECT_EQ(p.bytes[b * 100], 0xFF);
        EXPECT_EQ(p.bytes[b * 100 + 1], 0xEE);
      }
    } else {
      ++pos;
      EXPECT_EQ(p.port, 8308);
      EXPECT_EQ(p.bytes.size(), 512u);
      const PositionPacket pp = parsePositionPacket(p.bytes.data(), p.bytes.size());
      EXPECT_TRUE(pp.valid) << pp.error;
      EXPECT_TRUE(pp.checksum_ok) << pp.nmea << " / " << pp.error;
      EXPECT_TRUE(pp.fix_valid);
    }
  }
  // 0.1 s at 1327.104 us per packet = 75.35 packets.
  EXPECT_EQ(data, 76u);
  EXPECT_EQ(pos, 1u);
  // Successive intervals continue the stream: same packets as one call.
  Vlp16Sim a(s.scene, s.lidar, 3);
  std::vector<LidarPacket> pa;
  a.fire(0.0, 0.04, [&](double t) { return s.T_world_lidar(t); }, pa);
  a.fire(0.04, 0.1, [&](double t) { return s.T_world_lidar(t); }, pa);
  ASSERT_EQ(pa.size(), packets.size());
  for (std::size_t i = 0; i < pa.size(); ++i) EXPECT_EQ(pa[i].bytes, packets[i].bytes) << i;
}

TEST(SimLidar, PcapReaderDecodesTheSimulatedReturns) {
  SimSetup s = setupFor("building-corridor");
  Vlp16Sim lidar(s.scene, s.lidar, 5);
  std::vector<LidarPacket> packets;
  std::vector<SimLidarReturn> truth;
  const double dur = 0.35;
  lidar.fire(0.0, dur, [&](double t) { return s.T_world_lidar(t); }, packets, &truth);
  ASSERT_GT(truth.size(), 20000u);
  const std::string path = tmpPath("sim_lidar_roundtrip.pcap");
  {
    PcapWriter w(path);
    for (const auto& p : packets) w.writeUdp(p.bytes.data(), p.bytes.size(), p.stamp_ns, 2368, p.port);
  }
  PcapLidarReader reader(path);
  std::vector<LidarPoint> decoded;
  LidarScan scan;
  while (reader.nextScan(scan)) decoded.insert(decoded.end(), scan.points.begin(), scan.points.end());
  EXPECT_EQ(reader.stats().malformed_packets, 0u);
  EXPECT_EQ(reader.model(), VelodyneModel::VLP16);
  ASSERT_GT(decoded.size(), truth.size() / 2);  // the trailing open rotation is not returned

  // Match by (firing time in us, ring).
  std::map<std::pair<std::int64_t, int>, const SimLidarReturn*> by_key;
  for (const auto& r : truth) {
    const std::int64_t us = std::llround(r.time_s * 1e6);
    by_key[{us, r.ring}] = &r;
  }
  std::size_t matched = 0;
  double max_range_err = 0, max_az_err = 0, max_t_err_us = 0, max_xyz_err = 0, max_range = 0;
  for (const auto& p : decoded) {
    const double t_s = (p.stamp_ns - s.clock_origin_ns) * 1e-9;
    const std::int64_t us = std::llround(t_s * 1e6);
    const SimLidarReturn* r = nullptr;
    for (std::int64_t d = -1; d <= 1 && !r; ++d) {
      auto it = by_key.find({us + d, int(p.ring)});
      if (it != by_key.end()) r = it->second;
    }
    ASSERT_NE(r, nullptr) << "decoded point at " << t_s << " s ring " << p.ring << " has no simulated return";
    ++matched;
    max_range_err = std::max(max_range_err, std::abs(double(p.range_m) - r->range_m));
    max_range = std::max(max_range, r->range_m);
    double daz = std::abs(double(p.azimuth_deg) - r->azimuth_deg);
    daz = std::min(daz, 360 - daz);
    max_az_err = std::max(max_az_err, daz);
    max_t_err_us = std::max(max_t_err_us, std::abs(t_s - r->time_s) * 1e6);
    max_xyz_err = std::max(max_xyz_err, (Vec3(p.x, p.y, p.z) - r->point_lidar).norm());
    EXPECT_EQ(p.intensity, float(r->reflectivity));
  }
  EXPECT_GT(matched, 20000u);
  EXPECT_LE(max_range_err, 0.002);  // the 2 mm distance quantum
  EXPECT_LE(max_az_err, 0.02);      // 0.01 deg block azimuth quantum + interpolation
  EXPECT_LE(max_t_err_us, 1.5);     // top-of-hour microseconds
  EXPECT_LE(max_xyz_err, 0.002 + 0.0004 * max_range);  // azimuth interpolation of the decoder
  std::remove(path.c_str());
}

TEST(SimLidar, RangesAreTheSurfaceDistanceWithConfiguredNoise) {
  SimSetup s = setupFor("tunnel-horseshoe", "lidar: {range_noise_m: 0.02}\n");
  Vlp16Sim lidar(s.scene, s.lidar, 9);
  std::vector<LidarPacket> packets;
  std::vector<SimLidarReturn> truth;
  lidar.fire(0.0, 0.2, [&](double t) { return s.T_world_lidar(t); }, packets, &truth);
  double sum = 0, sum2 = 0;
  for (const auto& r : truth) {
    const double e = r.range_m - r.true_range_m;
    sum += e;
    sum2 += e * e;
    EXPECT_GE(r.range_m, s.lidar.min_range_m);
    EXPECT_LE(r.range_m, s.lidar.max_range_m);
  }
  const double n = double(truth.size());
  EXPECT_NEAR(sum / n, 0.0, 0.002);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.02, 0.002);

  SimSetup q = setupFor("tunnel-horseshoe", "lidar: {range_noise: false, grazing_dropout: false}\n");
  Vlp16Sim exact(q.scene, q.lidar, 9);
  std::vector<SimLidarReturn> t2;
  packets.clear();
  exact.fire(0.0, 0.2, [&](double t) { return q.T_world_lidar(t); }, packets, &t2);
  for (const auto& r : t2) EXPECT_DOUBLE_EQ(r.range_m, r.true_range_m);
  // Dropouts at grazing incidence remove returns.
  EXPECT_GT(t2.size(), truth.size());
}

TEST(SimLidar, MotionDistortionUsesThePoseOfEachFiring) {
  SimSetup s = setupFor("campus-loop");
  auto world = [&](const LidarConfig& cfg, std::vector<SimLidarReturn>& out) {
    Vlp16Sim l(s.scene, cfg, 2);
    std::vector<LidarPacket> pk;
    l.fire(0.0, 0.1, [&](double t) { return s.T_world_lidar(t); }, pk, &out);
  };
  LidarConfig a = s.lidar, b = s.lidar;
  a.range_noise = b.range_noise = false;
  b.motion_distortion = false;
  std::vector<SimLidarReturn> ra, rb;
  world(a, ra);
  world(b, rb);
  // Re-projecting each measured point with the pose of its own firing time lands on the surface.
  double max_err = 0;
  for (const auto& r : ra) max_err = std::max(max_err, (s.T_world_lidar(r.time_s) * r.point_lidar - r.point_world).norm());
  // The 16 firings of a sequence (35 us) share the pose of the sequence start: sub-millimetre at 8 m/s.
  EXPECT_LT(max_err, 1e-3);
  // Without motion distortion the sweep is taken at its start pose: late firings differ by the motion (>= 5 m/s).
  double late = 0;
  for (const auto& r : rb)
    if (r.time_s > 0.08) late = std::max(late, (s.T_world_lidar(r.time_s) * r.point_lidar - r.point_world).norm());
  EXPECT_GT(late, 0.3);
}
