// The pcap reader on the real recordings in THERMOMAP_SHARED_DATA, on files written here by PcapWriter or by
// hand (other link types, damaged records), and on bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <random>

#include "test_velodyne_packets.h"
#include "thermomap/io/pcap_reader.h"
#include "thermomap/io/pcap_writer.h"

using namespace thermomap;
using thermomap::testing::makePositionPacket;
using thermomap::testing::makeVlp16Packet;
using thermomap::testing::nmeaWithChecksum;
using thermomap::testing::readFileBytes;
using thermomap::testing::Return;
using thermomap::testing::writeFileBytes;
namespace fs = std::filesystem;

namespace {

const std::string kVelodyne = std::string(THERMOMAP_SHARED_DATA) + "/velodyne/";
const std::string kMrptVlp16 = kVelodyne + "mrpt_vlp16_gps.pcap";
const std::string kMrptHdl32 = kVelodyne + "mrpt_hdl32.pcap";
const std::string kRustlidar = kVelodyne + "rustlidar_vlp16_mislabelled.pcap";

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() / ("thermomap_test_pcap_" + std::to_string(::getpid()) + "_" +
                                         std::to_string(counter_++));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
  static inline int counter_ = 0;
};

bool anyContains(const std::vector<std::string>& v, const std::string& needle) {
  return std::any_of(v.begin(), v.end(), [&](const std::string& s) { return s.find(needle) != std::string::npos; });
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& w : v) s += w + "\n";
  return s;
}

// Expects `fn` to throw InputError whose message contains every needle.
template <typename Fn>
void expectInputError(Fn fn, const std::vector<std::string>& needles) {
  try {
    fn();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    for (const auto& n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
  }
}

// Classic pcap with an arbitrary link type, frames given whole.
void writeRawPcap(const std::string& path, std::uint32_t linktype,
                  const std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>>& frames) {
  std::vector<std::uint8_t> b;
  auto put32 = [&](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(std::uint8_t(v >> (8 * i)));
  };
  put32(0xA1B2C3D4);
  b.push_back(2), b.push_back(0), b.push_back(4), b.push_back(0);
  put32(0), put32(0), put32(65535), put32(linktype);
  for (const auto& [ns, f] : frames) {
    put32(std::uint32_t(ns / 1000000000)), put32(std::uint32_t(ns % 1000000000 / 1000));
    put32(std::uint32_t(f.size())), put32(std::uint32_t(f.size()));
    b.insert(b.end(), f.begin(), f.end());
  }
  writeFileBytes(path, b);
}

// IPv4 + UDP around a payload.
std::vector<std::uint8_t> ipUdp(const std::vector<std::uint8_t>& payload, int dst_port) {
  std::vector<std::uint8_t> f = {0x45, 0, 0, 0, 0, 0, 0x40, 0, 64, 17, 0, 0, 192, 168, 1, 201, 255, 255, 255, 255};
  const std::size_t total = 28 + payload.size();
  f[2] = std::uint8_t(total >> 8), f[3] = std::uint8_t(total);
  const std::size_t ul = 8 + payload.size();
  const std::vector<std::uint8_t> udp = {0x09, 0x40, std::uint8_t(dst_port >> 8), std::uint8_t(dst_port),
                                         std::uint8_t(ul >> 8), std::uint8_t(ul), 0, 0};
  f.insert(f.end(), udp.begin(), udp.end());
  f.insert(f.end(), payload.begin(), payload.end());
  return f;
}

// n VLP-16 packets at 600 rpm starting at azimuth start_deg, top-of-hour from toh0_us.
std::vector<std::vector<std::uint8_t>> vlp16Stream(int n, double start_deg, std::uint32_t toh0_us) {
  auto fill = [](int b, int c) { return Return{std::uint16_t(c == 0 ? 0 : 1500 + b + c), std::uint8_t(c)}; };
  std::vector<std::vector<std::uint8_t>> v;
  for (int i = 0; i < n; ++i)
    v.push_back(makeVlp16Packet(int(start_deg * 100) + i * 480, 40,
                                std::uint32_t((toh0_us + std::llround(i * 1327.104)) % 3600000000LL), fill));
  return v;
}

}  // namespace

TEST(PcapReaderReal, MrptVlp16WithGps) {
  const PcapSummary s = summarizePcap(kMrptVlp16);
  EXPECT_EQ(s.sensor, "VLP-16");
  EXPECT_EQ(s.return_mode, "strongest");
  EXPECT_EQ(s.link_type, "EN10MB");
  EXPECT_EQ(s.data_packets, 293u);
  EXPECT_EQ(s.position_packets, 57u);
  EXPECT_EQ(s.malformed_packets, 0u);
  EXPECT_EQ(s.foreign_packets, 0u);
  EXPECT_EQ(s.scans, 4u);
  EXPECT_GT(s.points, 50000u);
  EXPECT_LT(s.points, 293u * 384u);
  EXPECT_NEAR(s.duration_s, 0.39, 0.01);
  EXPECT_NEAR(s.rpm, 600, 15);
  EXPECT_FALSE(s.evidence.contradiction) << s.evidence.message;
  EXPECT_EQ(s.evidence.timing_model, VelodyneModel::VLP16);
  EXPECT_EQ(s.gps_fixes, 57u);
  ASSERT_TRUE(s.first_gps.has_value());
  const PositionPacket& g = *s.first_gps;
  // $GPRMC,081802.00,A,3649.7478558,N,00224.4542928,W,0.034,212.5,210116,...: Almeria, Spain, 21 Jan 2016.
  EXPECT_TRUE(g.fix_valid);
  EXPECT_TRUE(g.checksum_ok);
  EXPECT_NEAR(g.latitude_deg, 36.0 + 49.7478558 / 60, 1e-9);
  EXPECT_NEAR(g.longitude_deg, -(2.0 + 24.4542928 / 60), 1e-9);
  EXPECT_NEAR(g.speed_knots, 0.034, 1e-9);
  EXPECT_NEAR(g.course_deg, 212.5, 1e-9);
  EXPECT_EQ(g.day, 21);
  EXPECT_EQ(g.month, 1);
  EXPECT_EQ(g.year, 2016);
  EXPECT_EQ(g.utc_hour, 8);
  EXPECT_EQ(g.utc_minute, 18);
  EXPECT_EQ(g.pps_status_text, "locked");
  // The GPS clock and the sensor-clock stamps agree: 08:18:02 UTC on the day of the capture.
  const std::time_t t = std::time_t(s.first_stamp_ns / 1000000000);
  std::tm utc{};
  gmtime_r(&t, &utc);
  EXPECT_EQ(utc.tm_year + 1900, 2016);
  EXPECT_EQ(utc.tm_mon + 1, 1);
  EXPECT_EQ(utc.tm_mday, 21);
  EXPECT_EQ(utc.tm_hour, 8);
  EXPECT_EQ(utc.tm_min, 18);
  EXPECT_NEAR(utc.tm_sec, g.utc_second, 1.0);
  EXPECT_LT(std::abs(s.sensor_clock_offset_s), 1.0);
}

TEST(PcapReaderReal, MrptVlp16ScansAreRotations) {
  PcapLidarReader reader(kMrptVlp16);
  std::vector<LidarScan> scans;
  LidarScan scan;
  while (reader.nextScan(scan)) scans.push_back(scan);
  ASSERT_EQ(scans.size(), 4u);
  ASSERT_EQ(reader.gpsRecords().size(), 57u);
  std::uint64_t points = 0;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const LidarScan& sc = scans[i];
    EXPECT_EQ(sc.index, i);
    EXPECT_EQ(sc.sensor, "VLP-16");
    ASSERT_FALSE(sc.points.empty());
    points += sc.points.size();
    std::uint16_t max_ring = 0;
    for (std::size_t k = 0; k < sc.points.size(); ++k) {
      const LidarPoint& p = sc.points[k];
      max_ring = std::max(max_ring, p.ring);
      ASSERT_GT(p.range_m, 0.f);
      ASSERT_LT(p.range_m, 131.f);
      if (k) {
        ASSERT_LE(sc.points[k - 1].stamp_ns, p.stamp_ns);
      }
      ASSERT_GE(p.stamp_ns, sc.stamp_ns);
      ASSERT_LE(p.stamp_ns, sc.end_stamp_ns);
    }
    EXPECT_EQ(max_ring, 15);
    if (i > 0) {
      EXPECT_LT(scans[i - 1].end_stamp_ns, sc.stamp_ns);
      // Full rotations at about 600 rpm: 0.1 s of sensor time and about 18,000+ returns.
      EXPECT_NEAR((sc.end_stamp_ns - sc.stamp_ns) * 1e-9, 0.1, 0.005);
      EXPECT_LT(sc.points.front().azimuth_deg, 1.0f);
    }
  }
  // The first one starts mid-rotation.
  EXPECT_GT(scans[0].points.front().azimuth_deg, 100.f);
  EXPECT_LT(points, reader.stats().points) << "the tail after the last wrap is not part of a closed scan";
  // GPS records arrive in time order and inside the capture.
  for (std::size_t i = 1; i < reader.gpsRecords().size(); ++i)
    EXPECT_LE(reader.gpsRecords()[i - 1].stamp_ns, reader.gpsRecords()[i].stamp_ns);
  EXPECT_NEAR(reader.gpsRecords().front().stamp_ns * 1e-9, reader.stats().first_stamp_ns * 1e-9, 0.5);
}

TEST(PcapReaderReal, MrptHdl32) {
  const PcapSummary s = summarizePcap(kMrptHdl32);
  EXPECT_EQ(s.sensor, "HDL-32E");
  EXPECT_EQ(s.return_mode, "strongest");
  EXPECT_EQ(s.data_packets, 500u);
  EXPECT_EQ(s.position_packets, 0u);
  EXPECT_EQ(s.malformed_packets, 0u);
  EXPECT_EQ(s.scans, 3u);
  EXPECT_NEAR(s.rpm, 543, 15);
  EXPECT_FALSE(s.evidence.contradiction) << s.evidence.message;
  EXPECT_EQ(s.evidence.timing_model, VelodyneModel::HDL32E);
  EXPECT_EQ(s.gps_fixes, 0u);
  PcapLidarReader reader(kMrptHdl32);
  LidarScan scan;
  int n = 0;
  while (reader.nextScan(scan)) {
    ++n;
    std::uint16_t max_ring = 0;
    for (const auto& p : scan.points) max_ring = std::max(max_ring, p.ring);
    EXPECT_EQ(max_ring, 31);
  }
  EXPECT_EQ(n, 3);
}

TEST(PcapReaderReal, RustlidarMislabelledIsReportedAndCanBeForced) {
  const PcapSummary s = summarizePcap(kRustlidar);
  EXPECT_EQ(s.data_packets, 84u);
  EXPECT_EQ(s.position_packets, 16u) << "wrong IPv4 total length must be tolerated\n" << joined(s.warnings);
  EXPECT_EQ(s.malformed_packets, 0u) << joined(s.warnings);
  EXPECT_TRUE(s.evidence.contradiction);
  EXPECT_EQ(s.evidence.factory_model, VelodyneModel::HDL32E);
  EXPECT_EQ(s.evidence.timing_model, VelodyneModel::VLP16);
  EXPECT_TRUE(anyContains(s.warnings, "factory byte 0x21 says HDL-32E")) << joined(s.warnings);
  EXPECT_TRUE(anyContains(s.warnings, "--model VLP-16")) << joined(s.warnings);
  EXPECT_TRUE(anyContains(s.warnings, "IPv4 total length")) << joined(s.warnings);

  PcapReadOptions forced;
  forced.force_model = VelodyneModel::VLP16;
  const PcapSummary f = summarizePcap(kRustlidar, forced);
  EXPECT_EQ(f.sensor, "VLP-16");
  EXPECT_EQ(f.data_packets, 84u);
  EXPECT_NEAR(f.rpm, 600, 15);
  EXPECT_FALSE(anyContains(f.warnings, "--model")) << joined(f.warnings);
  EXPECT_TRUE(anyContains(f.warnings, "forced to VLP-16")) << joined(f.warnings);
  EXPECT_EQ(f.scans, 1u);

  PcapLidarReader reader(kRustlidar, forced);
  LidarScan scan;
  ASSERT_TRUE(reader.nextScan(scan));
  EXPECT_EQ(scan.sensor, "VLP-16");
  std::uint16_t max_ring = 0;
  for (const auto& p : scan.points) max_ring = std::max(max_ring, p.ring);
  EXPECT_EQ(max_ring, 15);
  // As VLP-16, a firing block of 16 lasers spans one sequence: a full scan would be ~0.1 s at 600 rpm.
  EXPECT_FALSE(reader.nextScan(scan));
}

TEST(PcapWriterAndReader, RoundTripEqualsDirectDecode) {
  TempDir tmp;
  const std::string path = tmp.file("roundtrip.pcap");
  const std::int64_t t0 = 1700000000LL * 1000000000LL + 250'000'000;  // 22:13:20.25 UTC
  const std::uint32_t toh0 = std::uint32_t(((t0 / 1000) % 3600000000LL));
  const auto packets = vlp16Stream(200, 90.0, toh0);  // 200 x 4.8 deg = 960 deg from 90 deg
  {
    PcapWriter w(path);
    for (std::size_t i = 0; i < packets.size(); ++i) {
      const std::int64_t cap = t0 + std::llround(i * 1327104.0) + 150'000;  // 150 us network latency
      w.writeUdp(packets[i].data(), packets[i].size(), cap, 2368, 2368);
      if (i % 20 == 0) {
        const auto pos = makePositionPacket(std::uint32_t(toh0 + i * 1327), 2,
                                            nmeaWithChecksum("GPRMC,221320.25,A,5950.000,N,01045.000,E,1.0,90.0,141123,,") + "\r\n");
        w.writeUdp(pos.data(), pos.size(), cap + 10, 8308, 8308);
      }
      if (i % 50 == 0) {
        const std::vector<std::uint8_t> dns(40, 7);
        w.writeUdp(dns.data(), dns.size(), cap + 20, 5353, 53);
      }
    }
    EXPECT_EQ(w.packetsWritten(), 200u + 10u + 4u);
  }
  const PcapSummary s = summarizePcap(path);
  EXPECT_EQ(s.data_packets, 200u);
  EXPECT_EQ(s.position_packets, 10u);
  EXPECT_EQ(s.foreign_packets, 4u);
  EXPECT_EQ(s.malformed_packets, 0u);
  EXPECT_EQ(s.gps_fixes, 10u);
  EXPECT_EQ(s.scans, 2u);  // wraps at 360 and 720 deg; the piece up to 1050 deg is not closed
  EXPECT_EQ(s.points, 200u * 12u * 31u);  // channel 0 never returns
  EXPECT_EQ(s.first_stamp_ns, t0 / 1000 * 1000);  // microsecond top-of-hour
  EXPECT_TRUE(s.warnings.empty()) << joined(s.warnings);

  // Points equal the direct decode of the same packets (stamps from top-of-hour + firing offsets).
  ScanAssembler direct;
  const std::int64_t hour = t0 / 3600000000000LL * 3600000000000LL;
  for (const auto& p : packets) {
    const std::uint32_t toh = p[1200] | (p[1201] << 8) | (p[1202] << 16) | (std::uint32_t(p[1203]) << 24);
    direct.addPacket(p.data(), p.size(), hour + std::int64_t(toh) * 1000);
  }
  PcapLidarReader reader(path);
  LidarScan a, b;
  int n = 0;
  while (reader.nextScan(a)) {
    ASSERT_TRUE(direct.takeScan(b));
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t k = 0; k < a.points.size(); ++k) {
      ASSERT_EQ(a.points[k].stamp_ns, b.points[k].stamp_ns);
      ASSERT_EQ(a.points[k].range_m, b.points[k].range_m);
      ASSERT_EQ(a.points[k].ring, b.points[k].ring);
    }
    ++n;
  }
  EXPECT_EQ(n, 2);
  ASSERT_EQ(reader.gpsRecords().size(), 10u);
  EXPECT_NEAR(reader.gpsRecords()[0].packet.latitude_deg, 59.8333333, 1e-6);
}

TEST(PcapWriterAndReader, TopOfHourRolloverKeepsTimeContinuous) {
  TempDir tmp;
  const std::string path = tmp.file("rollover.pcap");
  // Start 0.1 s before a full hour; the sensor counter wraps from 3599.9xx s to 0.
  const std::int64_t hour = 1700002800LL * 1000000000LL;  // a multiple of 3600 s
  ASSERT_EQ(hour % 3600000000000LL, 0);
  const std::int64_t t0 = hour - 100'000'000;
  const auto packets = vlp16Stream(160, 0.5, std::uint32_t(3600000000LL - 100000));
  {
    PcapWriter w(path);
    for (std::size_t i = 0; i < packets.size(); ++i)
      w.writeUdp(packets[i].data(), packets[i].size(), t0 + std::llround(i * 1327104.0), 2368, 2368);
  }
  PcapLidarReader reader(path);
  LidarScan scan;
  std::vector<LidarScan> scans;
  while (reader.nextScan(scan)) scans.push_back(scan);
  ASSERT_EQ(scans.size(), 2u);
  const PcapStats& st = reader.stats();
  EXPECT_EQ(st.first_stamp_ns, t0);
  EXPECT_NEAR((st.last_stamp_ns - st.first_stamp_ns) * 1e-9, 159 * 1327.104e-6, 2e-6);
  for (const auto& sc : scans)
    for (std::size_t k = 1; k < sc.points.size(); ++k) ASSERT_LE(sc.points[k - 1].stamp_ns, sc.points[k].stamp_ns);
  EXPECT_LT(scans[0].end_stamp_ns, scans[1].stamp_ns);
  EXPECT_GT(scans[1].end_stamp_ns, hour);
}

TEST(PcapLinkTypes, LinuxCookedSllSll2AndVlan) {
  TempDir tmp;
  const auto packets = vlp16Stream(90, 10.0, 1000000);  // 1.4 turns: one wrap
  auto write = [&](const std::string& name, std::uint32_t linktype, auto header) {
    std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>> frames;
    for (std::size_t i = 0; i < packets.size(); ++i) {
      std::vector<std::uint8_t> f = header();
      const auto ip = ipUdp(packets[i], 2368);
      f.insert(f.end(), ip.begin(), ip.end());
      frames.emplace_back(1'000'000'000LL + std::int64_t(i) * 1327104, f);
    }
    const std::string p = tmp.file(name);
    writeRawPcap(p, linktype, frames);
    return p;
  };
  const auto sll = write("sll.pcap", 113, [] {
    return std::vector<std::uint8_t>{0, 0, 0, 1, 0, 6, 0x60, 0x76, 0x88, 0, 0, 1, 0, 0, 0x08, 0x00};
  });
  const auto sll2 = write("sll2.pcap", 276, [] {
    return std::vector<std::uint8_t>{0x08, 0x00, 0, 0, 0, 0, 0, 2, 0, 1, 0, 6, 0x60, 0x76, 0x88, 0, 0, 1, 0, 0};
  });
  const auto vlan = write("vlan.pcap", 1, [] {
    return std::vector<std::uint8_t>{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x60, 0x76, 0x88, 0, 0, 1,
                                     0x81, 0x00, 0x00, 0x05, 0x08, 0x00};
  });
  const auto raw = write("raw.pcap", 101, [] { return std::vector<std::uint8_t>{}; });
  for (const auto& p : {sll, sll2, vlan, raw}) {
    const PcapSummary s = summarizePcap(p);
    EXPECT_EQ(s.data_packets, 90u) << p;
    EXPECT_EQ(s.scans, 1u) << p;
    EXPECT_EQ(s.malformed_packets, 0u) << p << "\n" << joined(s.warnings);
  }
  EXPECT_EQ(summarizePcap(sll).link_type, "LINUX_SLL");
  EXPECT_EQ(summarizePcap(sll2).link_type, "LINUX_SLL2");

  // Nanosecond-resolution pcap (magic a1b23c4d): capture times keep their nanoseconds.
  auto bytes = readFileBytes(vlan);
  bytes[0] = 0x4D, bytes[1] = 0x3C, bytes[2] = 0xB2, bytes[3] = 0xA1;
  const std::uint32_t frac_ns = 123456789;  // first record: 1.123456789 s, impossible in microseconds
  for (int i = 0; i < 4; ++i) bytes[28 + i] = std::uint8_t(frac_ns >> (8 * i));
  const std::string ns = tmp.file("ns.pcap");
  writeFileBytes(ns, bytes);
  PcapReadOptions capture;
  capture.anchor_to_capture_clock = true;
  const PcapSummary n = summarizePcap(ns, capture);
  EXPECT_EQ(n.data_packets, 90u);
  EXPECT_EQ(n.first_stamp_ns, 1'123'456'789LL);
}

TEST(PcapBadInput, MalformedPacketsAreCountedWithTheirPlace) {
  TempDir tmp;
  const std::string path = tmp.file("damaged.pcap");
  auto packets = vlp16Stream(30, 0.0, 0);
  {
    PcapWriter w(path);
    for (std::size_t i = 0; i < packets.size(); ++i) {
      auto p = packets[i];
      if (i == 7) p[500] = 0x00;           // block 5 flag broken
      if (i == 12) p.resize(1000);         // short payload
      w.writeUdp(p.data(), p.size(), 1'000'000'000LL + std::int64_t(i) * 1327104, 2368, 2368);
    }
    const auto short_pos = makePositionPacket(0, 0, "");
    w.writeUdp(short_pos.data(), 300, 2'000'000'000LL, 8308, 8308);
  }
  const PcapSummary s = summarizePcap(path);
  EXPECT_EQ(s.data_packets, 28u);
  EXPECT_EQ(s.malformed_packets, 3u);
  EXPECT_EQ(s.position_packets, 0u);
  // Records are numbered from 1 in the order of the file; classic pcap: 24-byte header, 16 + 1248 per record.
  EXPECT_TRUE(anyContains(s.warnings, "packet 8 (file offset " + std::to_string(24 + 7 * (16 + 1248)) + "): data packet: block 5"))
      << joined(s.warnings);
  EXPECT_TRUE(anyContains(s.warnings, "packet 13 ")) << joined(s.warnings);
  EXPECT_TRUE(anyContains(s.warnings, "1000 bytes, expected 1206")) << joined(s.warnings);
  EXPECT_TRUE(anyContains(s.warnings, "position packet payload is 300 bytes")) << joined(s.warnings);
}

TEST(PcapBadInput, TruncatedFileKeepsWhatWasReadAndSaysWhere) {
  TempDir tmp;
  auto bytes = readFileBytes(kMrptVlp16);
  ASSERT_GT(bytes.size(), 200000u) << "cannot read " << kMrptVlp16;
  bytes.resize(200000);
  const std::string path = tmp.file("truncated.pcap");
  writeFileBytes(path, bytes);
  const PcapSummary s = summarizePcap(path);
  EXPECT_GT(s.data_packets, 100u);
  EXPECT_LT(s.data_packets, 293u);
  EXPECT_EQ(s.malformed_packets, 1u);
  EXPECT_TRUE(anyContains(s.warnings, "truncated")) << joined(s.warnings);
  EXPECT_TRUE(anyContains(s.warnings, "file offset")) << joined(s.warnings);

  // Cut inside the 24-byte file header: not a pcap at all.
  bytes.resize(10);
  writeFileBytes(path, bytes);
  expectInputError([&] { summarizePcap(path); }, {path});
}

TEST(PcapBadInput, EmptyRandomMissingAndForeign) {
  TempDir tmp;
  const std::string empty = tmp.file("empty.pcap");
  writeFileBytes(empty, {});
  expectInputError([&] { PcapLidarReader r(empty); }, {empty, "empty"});
  expectInputError([&] { summarizePcap(empty); }, {empty, "empty"});

  const std::string random = tmp.file("random.pcap");
  std::mt19937 rng(7);
  std::vector<std::uint8_t> noise(5000);
  for (auto& b : noise) b = std::uint8_t(rng());
  writeFileBytes(random, noise);
  expectInputError([&] { summarizePcap(random); }, {random, "not a readable pcap"});

  const std::string missing = tmp.file("does_not_exist.pcap");
  expectInputError([&] { summarizePcap(missing); }, {missing, "cannot open"});
  expectInputError([&] { summarizePcap(fs::temp_directory_path().string()); }, {"directory"});

  // Foreign UDP traffic only (DNS and NTP): a valid pcap, but nothing Velodyne in it.
  const std::string foreign = tmp.file("foreign.pcap");
  {
    PcapWriter w(foreign);
    std::vector<std::uint8_t> dns(60, 1), ntp(48, 2);
    for (int i = 0; i < 25; ++i) {
      w.writeUdp(dns.data(), dns.size(), 1'000'000'000LL + i * 1000000, 40000 + i, 53);
      if (i % 5 == 0) w.writeUdp(ntp.data(), ntp.size(), 1'000'000'000LL + i * 1000000 + 7, 123, 123);
    }
  }
  PcapLidarReader reader(foreign);
  LidarScan scan;
  EXPECT_FALSE(reader.nextScan(scan));
  EXPECT_EQ(reader.stats().foreign_packets, 30u);
  EXPECT_EQ(reader.stats().data_packets, 0u);
  expectInputError([&] { summarizePcap(foreign); }, {foreign, "no Velodyne data packets", "port 2368", "53 x25"});
}

TEST(PcapOptions, OtherPortsAndMemoryStream) {
  TempDir tmp;
  const std::string path = tmp.file("ports.pcap");
  const auto packets = vlp16Stream(20, 0.0, 0);
  {
    PcapWriter w(path);
    for (std::size_t i = 0; i < packets.size(); ++i)
      w.writeUdp(packets[i].data(), packets[i].size(), std::int64_t(i) * 1327104 + 5'000'000'000LL, 2369, 2369);
  }
  expectInputError([&] { summarizePcap(path); }, {"2369 x20"});
  PcapReadOptions o;
  o.data_port = 2369;
  EXPECT_EQ(summarizePcap(path, o).data_packets, 20u);

  // The same bytes through an in-memory stream (what the fuzz target uses).
  auto bytes = readFileBytes(path);
  std::FILE* mem = fmemopen(bytes.data(), bytes.size(), "rb");
  ASSERT_NE(mem, nullptr);
  PcapLidarReader r(mem, "memory", o);
  r.readToEnd();
  EXPECT_EQ(r.stats().data_packets, 20u);
}

TEST(PcapOptions, AnchorToCaptureClockForFreeRunningSensors) {
  PcapReadOptions o;
  o.anchor_to_capture_clock = true;
  o.force_model = VelodyneModel::VLP16;
  const PcapSummary s = summarizePcap(kRustlidar, o);
  // The first data packet was captured at 1415644617.383637 s.
  EXPECT_EQ(s.first_stamp_ns, 1415644617383637000LL);
  EXPECT_EQ(s.sensor_clock_offset_s, 0.0);
  const PcapSummary sensor_clock = summarizePcap(kRustlidar);
  EXPECT_GT(std::abs(sensor_clock.sensor_clock_offset_s), 60.0);
  EXPECT_TRUE(anyContains(sensor_clock.warnings, "sensor clock differs")) << joined(sensor_clock.warnings);
  EXPECT_NEAR(s.duration_s, sensor_clock.duration_s, 1e-9);
}

// Firmware that leaves the product byte empty: the model comes from the packet timing, and says so.
TEST(PcapOptions, ModelInferredFromTimingWhenTheFactoryByteNamesNone) {
  TempDir tmp;
  auto bytes = readFileBytes(kRustlidar);
  ASSERT_GT(bytes.size(), 1000u) << "cannot read " << kRustlidar;
  // Blank the product byte of every data packet (classic pcap, Ethernet, 1206-byte payloads).
  int patched = 0;
  for (std::size_t off = 24; off + 16 <= bytes.size();) {
    const std::uint32_t incl = bytes[off + 8] | (bytes[off + 9] << 8) | (bytes[off + 10] << 16) | (std::uint32_t(bytes[off + 11]) << 24);
    if (incl == 42 + 1206) {
      bytes[off + 16 + 42 + 1205] = 0x00;
      ++patched;
    }
    off += 16 + incl;
  }
  ASSERT_EQ(patched, 84);
  const std::string path = tmp.file("no_product_byte.pcap");
  writeFileBytes(path, bytes);
  const PcapSummary s = summarizePcap(path);
  EXPECT_EQ(s.sensor, "VLP-16");
  EXPECT_EQ(s.data_packets, 84u);
  EXPECT_EQ(s.malformed_packets, 0u) << joined(s.warnings);
  EXPECT_EQ(s.scans, 1u);
  EXPECT_EQ(s.points, summarizePcap(kRustlidar, [] {
                        PcapReadOptions o;
                        o.force_model = VelodyneModel::VLP16;
                        return o;
                      }()).points);
  EXPECT_TRUE(anyContains(s.warnings, "factory byte 0x00 names no model; the packet timing fits VLP-16")) << joined(s.warnings);

  // Too few packets to judge the timing: they are reported, not guessed.
  const auto few = vlp16Stream(3, 0.0, 0);
  const std::string short_path = tmp.file("three_unknown.pcap");
  {
    PcapWriter w(short_path);
    for (std::size_t i = 0; i < few.size(); ++i) {
      auto p = few[i];
      p[1205] = 0x00;
      w.writeUdp(p.data(), p.size(), 1'000'000'000LL + std::int64_t(i) * 1327104, 2368, 2368);
    }
  }
  expectInputError([&] { summarizePcap(short_path); }, {"no Velodyne data packets", "3 malformed", "unknown product id 0x00"});
}
