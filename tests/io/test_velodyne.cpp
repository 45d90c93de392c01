// Velodyne packet decoding: a real VLP-16 packet against its known field values, packets built here with known
// ranges decoded back (VLP-16, VLP-32C, HDL-32E, dual return), bad packets, rotation assembly, position packets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "test_velodyne_packets.h"
#include "thermomap/io/velodyne.h"

using namespace thermomap;
using thermomap::testing::makeDataPacket;
using thermomap::testing::makePositionPacket;
using thermomap::testing::makeVlp16Packet;
using thermomap::testing::nmeaWithChecksum;
using thermomap::testing::readFileBytes;
using thermomap::testing::Return;

namespace {

constexpr double kPi = 3.14159265358979323846;
const std::string kData = THERMOMAP_SHARED_DATA;
const double kVlp16Elev[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
const double kVlp16VertMm[16] = {11.2, -0.7, 9.7, -2.2, 8.1, -3.7, 6.6, -5.1, 5.1, -6.6, 3.7, -8.1, 2.2, -9.7, 0.7, -11.2};

int vlp16Ring(int laser) { return laser % 2 == 0 ? laser / 2 : 8 + laser / 2; }

double elevationDeg(const LidarPoint& p, double vert_offset_m = 0) {
  return std::atan2(p.z - vert_offset_m, std::hypot(p.x, p.y)) * 180 / kPi;
}

double azimuthFromXyDeg(const LidarPoint& p) {
  double a = std::atan2(-p.y, p.x) * 180 / kPi;
  return a < 0 ? a + 360 : a;
}

}  // namespace

TEST(VelodyneNames, RoundTripAndParsing) {
  EXPECT_EQ(toString(VelodyneModel::VLP16), "VLP-16");
  EXPECT_EQ(toString(VelodyneModel::VLP32C), "VLP-32C");
  EXPECT_EQ(toString(VelodyneModel::HDL32E), "HDL-32E");
  EXPECT_EQ(toString(ReturnMode::Dual), "dual");
  EXPECT_EQ(parseVelodyneModel("VLP-16"), VelodyneModel::VLP16);
  EXPECT_EQ(parseVelodyneModel("vlp16"), VelodyneModel::VLP16);
  EXPECT_EQ(parseVelodyneModel("hdl-32e"), VelodyneModel::HDL32E);
  EXPECT_EQ(parseVelodyneModel("VLP32C"), VelodyneModel::VLP32C);
  EXPECT_FALSE(parseVelodyneModel("HDL-64E").has_value());
  EXPECT_EQ(modelFromFactoryByte(0x22), VelodyneModel::VLP16);
  EXPECT_EQ(modelFromFactoryByte(0x21), VelodyneModel::HDL32E);
  EXPECT_EQ(modelFromFactoryByte(0x28), VelodyneModel::VLP32C);
  EXPECT_EQ(modelFromFactoryByte(0x00), VelodyneModel::Unknown);
  EXPECT_NEAR(packetPeriodUs(VelodyneModel::VLP16, ReturnMode::Strongest), 1327.104, 1e-9);
  EXPECT_NEAR(packetPeriodUs(VelodyneModel::VLP16, ReturnMode::Dual), 663.552, 1e-9);
  EXPECT_NEAR(packetPeriodUs(VelodyneModel::HDL32E, ReturnMode::Strongest), 552.96, 1e-9);
  EXPECT_NEAR(packetPeriodUs(VelodyneModel::VLP32C, ReturnMode::Strongest), 663.552, 1e-9);
}

// einride_vlp16_packet.bin: the README's field values, raw and decoded.
TEST(VelodyneDecoder, EinrideRealPacketFieldValues) {
  const auto pkt = readFileBytes(kData + "/velodyne/einride_vlp16_packet.bin");
  ASSERT_EQ(pkt.size(), 1206u) << "missing or short: " << kData << "/velodyne/einride_vlp16_packet.bin";
  // Raw layout first, so a decoder bug cannot hide behind a misread file.
  EXPECT_EQ(pkt[0] | (pkt[1] << 8), 0xEEFF);
  EXPECT_EQ(pkt[2] | (pkt[3] << 8), 0x2866);
  EXPECT_EQ(pkt[100 + 2] | (pkt[100 + 3] << 8), 0x288E);

  VelodyneDecoder decoder;
  std::vector<LidarPoint> pts;
  const std::int64_t t0 = 1'000'000'000;
  const PacketInfo info = decoder.decode(pkt.data(), pkt.size(), t0, pts);
  ASSERT_TRUE(info.ok) << info.error;
  EXPECT_EQ(info.model, VelodyneModel::VLP16);
  EXPECT_EQ(info.factory_model, VelodyneModel::VLP16);
  EXPECT_EQ(info.return_mode, ReturnMode::Strongest);
  EXPECT_EQ(info.factory_return_byte, 0x37);
  EXPECT_EQ(info.factory_product_byte, 0x22);
  EXPECT_NEAR(info.first_azimuth_deg, 103.42, 1e-4);
  EXPECT_EQ(info.points_emitted, pts.size());
  EXPECT_GT(info.zero_returns, 0u);
  EXPECT_EQ(info.points_emitted + info.zero_returns, 384u);

  // Block 0, first firing: channel c fires at c * 2.304 us.
  std::map<int, LidarPoint> first;  // laser -> point
  for (const auto& p : pts) {
    const std::int64_t dt = p.stamp_ns - t0;
    for (int laser = 0; laser < 16; ++laser)
      if (dt == std::llround(laser * 2304.0) && p.ring == vlp16Ring(laser)) first[laser] = p;
  }
  EXPECT_EQ(first.count(0), 0u) << "channel 0 has distance 0: no return must be emitted";
  ASSERT_EQ(first.count(1), 1u);
  ASSERT_EQ(first.count(3), 1u);
  const LidarPoint& c1 = first[1];
  EXPECT_NEAR(c1.range_m, 1.534, 1e-6);
  EXPECT_EQ(c1.intensity, 3.f);
  EXPECT_EQ(c1.ring, 8);  // +1 deg is the 9th lowest beam
  // Azimuth interpolated inside the block: 0.40 deg gap over 110.592 us.
  EXPECT_NEAR(c1.azimuth_deg, 103.42 + 0.40 * 2.304 / 110.592, 1e-4);
  EXPECT_NEAR(elevationDeg(c1, -0.7e-3), 1.0, 1e-3);
  EXPECT_NEAR(azimuthFromXyDeg(c1), c1.azimuth_deg, 1e-3);
  const LidarPoint& c3 = first[3];
  EXPECT_NEAR(c3.range_m, 1.568, 1e-6);
  EXPECT_EQ(c3.intensity, 75.f);
  EXPECT_EQ(c3.ring, 9);
  EXPECT_NEAR(elevationDeg(c3, -2.2e-3), 3.0, 1e-3);
}

// VLP-16 packets with known ranges: every decoded field against the manual's geometry and timing.
TEST(VelodyneDecoder, Vlp16RoundTripKnownRanges) {
  auto fill = [](int b, int c) {
    Return r;
    r.distance = std::uint16_t(c == 5 ? 0 : 500 + 37 * b + 11 * c);  // channel 5 never returns
    r.reflectivity = std::uint8_t(b * 20 + c);
    return r;
  };
  const int start = 35900, step = 40;  // crosses 360 deg at block 3
  const auto pkt = makeVlp16Packet(start, step, 123456789, fill);
  VelodyneDecoder decoder;
  std::vector<LidarPoint> pts;
  const std::int64_t t0 = 5'000'000'000'000LL;
  const PacketInfo info = decoder.decode(pkt.data(), pkt.size(), t0, pts);
  ASSERT_TRUE(info.ok) << info.error;
  EXPECT_EQ(info.top_of_hour_us, 123456789u);
  EXPECT_EQ(info.zero_returns, 12u);
  ASSERT_EQ(pts.size(), 12u * 31u);

  std::size_t k = 0;
  for (int b = 0; b < 12; ++b) {
    for (int c = 0; c < 32; ++c) {
      if (c == 5) continue;
      ASSERT_LT(k, pts.size());
      const LidarPoint& p = pts[k++];
      const int seq = c / 16, laser = c % 16;
      const double t_us = b * 110.592 + seq * 55.296 + laser * 2.304;
      EXPECT_EQ(p.stamp_ns, t0 + std::llround(t_us * 1000)) << "block " << b << " ch " << c;
      const double range = (500 + 37 * b + 11 * c) * 0.002;
      EXPECT_NEAR(p.range_m, range, 1e-5);
      EXPECT_EQ(p.intensity, float(b * 20 + c));
      EXPECT_EQ(p.ring, vlp16Ring(laser));
      EXPECT_EQ(p.return_index, 0);
      double az = (start + b * step) * 0.01 + 0.40 * (seq * 55.296 + laser * 2.304) / 110.592;
      az = std::fmod(az, 360.0);
      EXPECT_NEAR(p.azimuth_deg, az, 1e-3) << "block " << b << " ch " << c;
      EXPECT_GE(p.azimuth_deg, 0.f);
      EXPECT_LT(p.azimuth_deg, 360.f);
      const double elev = kVlp16Elev[laser] * kPi / 180, a = az * kPi / 180;
      EXPECT_NEAR(p.x, range * std::cos(elev) * std::cos(a), 1e-4);
      EXPECT_NEAR(p.y, -range * std::cos(elev) * std::sin(a), 1e-4);
      EXPECT_NEAR(p.z, range * std::sin(elev) + kVlp16VertMm[laser] * 1e-3, 1e-4);
    }
  }
}

TEST(VelodyneDecoder, DualReturnBlocksComeInPairs) {
  // Even block = last return, odd block = strongest; pairs share azimuth and firing time.
  auto az = [](int b) { return std::uint16_t(1000 + (b / 2) * 40); };
  auto fill = [](int b, int c) {
    Return r;
    if (b % 2 == 0) r.distance = std::uint16_t(2000 + c);  // last
    else r.distance = std::uint16_t(c == 7 ? 2000 + 7 : 1000 + c);  // strongest; channel 7 repeats the last
    r.reflectivity = c == 7 ? 9 : std::uint8_t(b);
    return r;
  };
  const auto pkt = makeDataPacket(az, fill, 42, 0x39, 0x22);
  std::vector<LidarPoint> pts;
  const PacketInfo info = VelodyneDecoder().decode(pkt.data(), pkt.size(), 0, pts);
  ASSERT_TRUE(info.ok) << info.error;
  EXPECT_EQ(info.return_mode, ReturnMode::Dual);
  // 6 firings x 2 blocks x 32 channels, minus one repeated return per odd block.
  EXPECT_EQ(pts.size(), 12u * 32u - 6u);
  std::map<std::pair<std::int64_t, int>, std::vector<LidarPoint>> by_firing;
  for (const auto& p : pts) by_firing[{p.stamp_ns, p.ring}].push_back(p);
  for (const auto& [key, v] : by_firing) {
    ASSERT_LE(v.size(), 2u);
    if (v.size() == 2) {
      const LidarPoint& last = v[0].return_index == 1 ? v[0] : v[1];
      const LidarPoint& strongest = v[0].return_index == 1 ? v[1] : v[0];
      EXPECT_EQ(last.return_index, 1);
      EXPECT_EQ(strongest.return_index, 0);
      EXPECT_GT(last.range_m, strongest.range_m);
      EXPECT_FLOAT_EQ(last.azimuth_deg, strongest.azimuth_deg);
    }
  }
  // Second firing (blocks 2, 3) starts 110.592 us after the first, not 2 x 110.592.
  std::set<std::int64_t> stamps;
  for (const auto& p : pts) stamps.insert(p.stamp_ns);
  EXPECT_TRUE(stamps.count(std::llround(110.592 * 1000)));
  EXPECT_FALSE(stamps.count(std::llround(11 * 110.592 * 1000)));
  EXPECT_EQ(*stamps.rbegin(), std::llround((5 * 110.592 + 55.296 + 15 * 2.304) * 1000));
}

TEST(VelodyneDecoder, Hdl32eTimingRingsAndRange) {
  auto fill = [](int, int c) { return Return{std::uint16_t(1000 + c), 10}; };
  const auto pkt = makeDataPacket([](int b) { return std::uint16_t(b * 15); }, fill, 0, 0x37, 0x21);
  std::vector<LidarPoint> pts;
  const PacketInfo info = VelodyneDecoder().decode(pkt.data(), pkt.size(), 0, pts);
  ASSERT_TRUE(info.ok) << info.error;
  EXPECT_EQ(info.model, VelodyneModel::HDL32E);
  ASSERT_EQ(pts.size(), 384u);
  std::vector<double> elev_by_ring(32, -99);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int b = int(i) / 32, c = int(i) % 32;
    EXPECT_EQ(pts[i].stamp_ns, std::llround((b * 46.08 + c * 1.152) * 1000));
    EXPECT_NEAR(pts[i].range_m, (1000 + c) * 0.002, 1e-5);
    elev_by_ring[pts[i].ring] = elevationDeg(pts[i]);
  }
  EXPECT_NEAR(elev_by_ring[0], -30.67, 1e-3);
  EXPECT_NEAR(elev_by_ring[31], 10.67, 1e-3);
  for (int r = 1; r < 32; ++r) EXPECT_LT(elev_by_ring[r - 1], elev_by_ring[r]) << "ring " << r;
}

TEST(VelodyneDecoder, Vlp32cPairsFireTogetherAndFourMillimetreLsb) {
  auto fill = [](int, int c) { return Return{std::uint16_t(1000 + c), 10}; };
  const auto pkt = makeDataPacket([](int b) { return std::uint16_t(b * 20); }, fill, 0, 0x37, 0x28);
  std::vector<LidarPoint> pts;
  const PacketInfo info = VelodyneDecoder().decode(pkt.data(), pkt.size(), 0, pts);
  ASSERT_TRUE(info.ok) << info.error;
  EXPECT_EQ(info.model, VelodyneModel::VLP32C);
  ASSERT_EQ(pts.size(), 384u);
  std::vector<double> elev_by_ring(32, -99);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int b = int(i) / 32, c = int(i) % 32;
    EXPECT_EQ(pts[i].stamp_ns, std::llround((b * 55.296 + (c / 2) * 2.304) * 1000));
    EXPECT_NEAR(pts[i].range_m, (1000 + c) * 0.004, 1e-5);
    elev_by_ring[pts[i].ring] = elevationDeg(pts[i]);
  }
  EXPECT_NEAR(elev_by_ring[0], -25.0, 1e-3);
  EXPECT_NEAR(elev_by_ring[31], 15.0, 1e-3);
  for (int r = 1; r < 32; ++r) EXPECT_LT(elev_by_ring[r - 1], elev_by_ring[r]) << "ring " << r;
  // Laser 1 has a -4.2 deg azimuth offset: block 0 azimuth 0 puts it just below 360.
  EXPECT_NEAR(pts[1].azimuth_deg, 360.0 - 4.2, 0.05);
}

TEST(VelodyneDecoder, BadPacketsAreRejectedWithReasons) {
  VelodyneDecoder decoder;
  auto fill = [](int, int) { return Return{100, 1}; };
  std::vector<LidarPoint> pts;

  auto good = makeVlp16Packet(0, 40, 0, fill);
  PacketInfo info = decoder.decode(good.data(), 1205, 0, pts);
  EXPECT_FALSE(info.ok);
  EXPECT_NE(info.error.find("1205"), std::string::npos) << info.error;
  EXPECT_TRUE(pts.empty());

  info = decoder.decode(nullptr, 0, 0, pts);
  EXPECT_FALSE(info.ok);

  auto bad_flag = good;
  bad_flag[700] = 0x00;  // block 7 flag
  info = decoder.decode(bad_flag.data(), bad_flag.size(), 0, pts);
  EXPECT_FALSE(info.ok);
  EXPECT_NE(info.error.find("block 7"), std::string::npos) << info.error;
  EXPECT_TRUE(pts.empty());

  auto bad_az = good;
  bad_az[302] = 0xFF;
  bad_az[303] = 0xFF;  // 65535 centidegrees
  info = decoder.decode(bad_az.data(), bad_az.size(), 0, pts);
  EXPECT_FALSE(info.ok);
  EXPECT_NE(info.error.find("azimuth"), std::string::npos) << info.error;

  auto unknown = makeVlp16Packet(0, 40, 0, fill, 0x99);
  info = decoder.decode(unknown.data(), unknown.size(), 0, pts);
  EXPECT_FALSE(info.ok);
  EXPECT_NE(info.error.find("0x99"), std::string::npos) << info.error;
  EXPECT_TRUE(pts.empty());
  // Forcing the model decodes it anyway.
  info = VelodyneDecoder(VelodyneModel::VLP16).decode(unknown.data(), unknown.size(), 0, pts);
  EXPECT_TRUE(info.ok) << info.error;
  EXPECT_EQ(info.model, VelodyneModel::VLP16);
  EXPECT_EQ(info.factory_model, VelodyneModel::Unknown);
  EXPECT_EQ(pts.size(), 384u);
}

// A stream over 2.5 rotations starting at 180 deg: 2 closed scans, the first partial, the tail not closed.
TEST(ScanAssembler, SplitsAtAzimuthWrap) {
  auto fill = [](int b, int c) { return Return{std::uint16_t(1000 + b + c), 5}; };
  ScanAssembler assembler;
  const int step = 40;  // 0.4 deg per block, 600 rpm
  const int packets = int(900 / (12 * 0.4));  // 2.5 rotations
  const double period_us = 1327.104;
  std::int64_t stamp0 = 7'000'000'000LL;
  for (int i = 0; i < packets; ++i) {
    const int start = 18000 + i * 12 * step;
    const auto pkt = makeVlp16Packet(start, step, std::uint32_t(i * period_us), fill);
    const PacketInfo info = assembler.addPacket(pkt.data(), pkt.size(), stamp0 + std::llround(i * period_us * 1000));
    ASSERT_TRUE(info.ok) << info.error;
  }
  EXPECT_EQ(assembler.closedScans(), 2u);
  LidarScan s0, s1, tail, none;
  ASSERT_TRUE(assembler.takeScan(s0));
  ASSERT_TRUE(assembler.takeScan(s1));
  EXPECT_FALSE(assembler.takeScan(none));
  EXPECT_EQ(s0.index, 0u);
  EXPECT_EQ(s1.index, 1u);
  EXPECT_EQ(s0.sensor, "VLP-16");
  // First scan: 180 -> 360 (partial), second: a full turn.
  EXPECT_NEAR(s0.points.front().azimuth_deg, 180.0, 0.01);
  EXPECT_GT(s0.points.back().azimuth_deg, 359.0);
  EXPECT_NEAR(double(s0.points.size()) / double(s1.points.size()), 0.5, 0.01);
  EXPECT_LT(s1.points.front().azimuth_deg, 0.5f);
  EXPECT_EQ(s1.stamp_ns, s1.points.front().stamp_ns);
  EXPECT_EQ(s1.end_stamp_ns, s1.points.back().stamp_ns);
  EXPECT_NEAR((s1.end_stamp_ns - s1.stamp_ns) * 1e-9, 0.1, 0.002);  // one turn at 600 rpm
  EXPECT_EQ(s0.end_stamp_ns < s1.stamp_ns, true);
  for (std::size_t i = 1; i < s1.points.size(); ++i) ASSERT_LE(s1.points[i - 1].stamp_ns, s1.points[i].stamp_ns);
  ASSERT_TRUE(assembler.flush(tail));
  EXPECT_GT(tail.points.size(), 0u);
  // 187 packets x 4.8 deg = 897.6 deg from 180: the tail runs 0 -> 357.6 deg, almost a turn, but no wrap closed it.
  EXPECT_LT(tail.points.front().azimuth_deg, 0.5f);
  EXPECT_NEAR(tail.points.back().azimuth_deg, 357.6, 0.5);
  EXPECT_EQ(assembler.closedScans(), 2u) << "the tail is not a closed scan";
  EXPECT_EQ(assembler.pointsInClosedScans(), s0.points.size() + s1.points.size());
}

TEST(ScanAssembler, IgnoresBadPacketsAndSmallBackwardSteps) {
  auto fill = [](int, int) { return Return{1000, 5}; };
  ScanAssembler assembler;
  auto a = makeVlp16Packet(10000, 40, 0, fill);
  auto back = makeVlp16Packet(9990, 40, 1327, fill);  // slight backward jitter, not a wrap
  std::vector<std::uint8_t> junk(1206, 0xAB);
  EXPECT_TRUE(assembler.addPacket(a.data(), a.size(), 0).ok);
  EXPECT_FALSE(assembler.addPacket(junk.data(), junk.size(), 1).ok);
  EXPECT_TRUE(assembler.addPacket(back.data(), back.size(), 2).ok);
  EXPECT_EQ(assembler.closedScans(), 0u);
  LidarScan tail;
  ASSERT_TRUE(assembler.flush(tail));
  EXPECT_EQ(tail.points.size(), 2u * 384u);
}

TEST(ModelEvidence, FactoryByteContradictingTimingIsReported) {
  auto fill = [](int, int) { return Return{1000, 5}; };
  ModelEvidenceCollector labelled_hdl, honest;
  for (int i = 0; i < 20; ++i) {
    // VLP-16 timing (1327.104 us per packet, 0.4 deg per block) labelled as HDL-32E.
    const auto lie = makeVlp16Packet(i * 480, 40, std::uint32_t(i * 1327.104), fill, 0x21);
    const auto ok = makeVlp16Packet(i * 480, 40, std::uint32_t(i * 1327.104), fill, 0x22);
    labelled_hdl.add(lie.data(), lie.size());
    honest.add(ok.data(), ok.size());
  }
  const ModelEvidence e = labelled_hdl.result();
  EXPECT_EQ(e.factory_model, VelodyneModel::HDL32E);
  EXPECT_EQ(e.timing_model, VelodyneModel::VLP16);
  EXPECT_TRUE(e.contradiction);
  EXPECT_NEAR(e.packet_period_us, 1327, 1.5);
  EXPECT_NEAR(e.block_azimuth_step_deg, 0.4, 1e-6);
  EXPECT_NE(e.message.find("HDL-32E"), std::string::npos);
  EXPECT_NE(e.message.find("VLP-16"), std::string::npos);
  const ModelEvidence h = honest.result();
  EXPECT_FALSE(h.contradiction) << h.message;
  EXPECT_EQ(h.timing_model, VelodyneModel::VLP16);
  EXPECT_NEAR(h.rpm, 0.4 / 110.592e-6 / 6.0, 0.5);
}

TEST(PositionPacket, ParsesGprmcAndPps) {
  const std::string s = nmeaWithChecksum("GPRMC,123519.50,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W");
  const auto pkt = makePositionPacket(1234567, 2, s + "\r\n");
  const PositionPacket pp = parsePositionPacket(pkt.data(), pkt.size());
  ASSERT_TRUE(pp.valid) << pp.error;
  EXPECT_TRUE(pp.checksum_ok);
  EXPECT_EQ(pp.top_of_hour_us, 1234567u);
  EXPECT_EQ(pp.pps_status, 2);
  EXPECT_EQ(pp.pps_status_text, "locked");
  EXPECT_EQ(pp.nmea, s);
  EXPECT_EQ(pp.utc_hour, 12);
  EXPECT_EQ(pp.utc_minute, 35);
  EXPECT_DOUBLE_EQ(pp.utc_second, 19.5);
  EXPECT_TRUE(pp.fix_valid);
  EXPECT_NEAR(pp.latitude_deg, 48 + 7.038 / 60, 1e-9);
  EXPECT_NEAR(pp.longitude_deg, 11 + 31.0 / 60, 1e-9);
  EXPECT_DOUBLE_EQ(pp.speed_knots, 22.4);
  EXPECT_DOUBLE_EQ(pp.course_deg, 84.4);
  EXPECT_EQ(pp.day, 23);
  EXPECT_EQ(pp.month, 3);
  EXPECT_EQ(pp.year, 2094);  // NMEA's two-digit year read as 20yy
}

TEST(PositionPacket, SouthWestVoidAndBroken) {
  PositionPacket pp;
  ASSERT_TRUE(parseGprmc(nmeaWithChecksum("GPRMC,000000,A,3649.7478,S,00224.4542,W,0.0,0.0,010120,,"), pp)) << pp.error;
  EXPECT_LT(pp.latitude_deg, 0);
  EXPECT_LT(pp.longitude_deg, 0);
  EXPECT_EQ(pp.year, 2020);

  ASSERT_TRUE(parseGprmc(nmeaWithChecksum("GPRMC,,V,,,,,,,,,N"), pp)) << pp.error;
  EXPECT_FALSE(pp.fix_valid);

  std::string bad = nmeaWithChecksum("GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W");
  bad[10] = '9';  // checksum no longer matches
  EXPECT_FALSE(parseGprmc(bad, pp));
  EXPECT_NE(pp.error.find("checksum"), std::string::npos) << pp.error;

  EXPECT_FALSE(parseGprmc("$GPRMC,12x519,A", pp));
  EXPECT_FALSE(parseGprmc("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47", pp));
  EXPECT_FALSE(parseGprmc(nmeaWithChecksum("GPRMC,123519,A,9907.038,N,01131.000,E,0,0,230394,,"), pp));

  const auto empty = makePositionPacket(5, 0, "");
  const PositionPacket none = parsePositionPacket(empty.data(), empty.size());
  EXPECT_FALSE(none.valid);
  EXPECT_EQ(none.top_of_hour_us, 5u);
  EXPECT_EQ(none.pps_status_text, "absent");
  EXPECT_NE(none.error.find("no NMEA"), std::string::npos) << none.error;

  EXPECT_FALSE(parsePositionPacket(empty.data(), 100).valid);
  // A sentence filling all 128 bytes with no terminator must not read past the field.
  auto full = makePositionPacket(0, 1, std::string(306, 'A'));
  EXPECT_FALSE(parsePositionPacket(full.data(), full.size()).valid);
}

TEST(TopOfHourClock, NearestHourRolloverLatePacketsAndCaptureAnchor) {
  const std::int64_t hour = 1700002800LL * 1000000000LL;  // a whole hour
  TopOfHourClock clock;
  // Captured 0.2 s after the hour, but the sensor still says 3599.9 s: that is the previous hour.
  EXPECT_EQ(clock.stamp(hour + 200'000'000, 3'599'900'000u), hour - 100'000'000);
  EXPECT_NEAR(clock.offsetSeconds(), 0.3, 1e-9);
  // The counter wraps: time keeps going forward.
  EXPECT_EQ(clock.stamp(hour + 300'000'000, 50'000u), hour + 50'000'000);
  // A packet stamped before the rollover arriving late stays in the previous hour.
  EXPECT_EQ(clock.stamp(hour + 310'000'000, 3'599'990'000u), hour - 10'000'000);
  EXPECT_EQ(clock.stamp(hour + 320'000'000, 60'000u), hour + 60'000'000);

  TopOfHourClock free_running(true);
  EXPECT_EQ(free_running.stamp(hour + 123, 1'000'000u), hour + 123);
  EXPECT_EQ(free_running.stamp(hour + 999'999, 1'500'000u), hour + 123 + 500'000'000);
  EXPECT_EQ(free_running.offsetSeconds(), 0.0);
}
