// ROS1 bags written by python3-rosbag (tests/io/make_test_bag.py, an independent writer) and read back:
// Image (mono16 both byte orders, 16UC1, mono8), PointCloud2 and velodyne_msgs/VelodyneScan.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "test_session_util.h"
#include "thermomap/io/rosbag_reader.h"

using namespace thermomap;
using thermomap::testutil::errorOf;
namespace fs = std::filesystem;

namespace {

const std::string kPcap = testutil::sharedData("velodyne/mrpt_vlp16_gps.pcap");
constexpr std::int64_t kT0 = 1700000000LL * 1000000000LL;

int thermalValue(int k, int x, int y) { return 1000 + 1000 * k + 17 * x + 301 * y + (k == 1 && x == 0 && y == 0 ? 60000 : 0); }

// The bag is written once per test program run.
class RosbagTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new testutil::TempDir("rosbag");
    bag_ = *tmp_ / "test.bag";
    const std::string cmd = std::string(THERMOMAP_SYSTEM_PYTHON3) + " " + THERMOMAP_SOURCE_DIR +
                            "/tests/io/make_test_bag.py " + bag_ + " " + kPcap;
    ASSERT_TRUE(fs::exists(kPcap)) << kPcap;
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    ASSERT_TRUE(fs::exists(bag_));
  }
  static void TearDownTestSuite() {
    delete tmp_;
    tmp_ = nullptr;
  }
  static std::vector<RosbagMessage> readAll(RosbagReader& r) {
    std::vector<RosbagMessage> out;
    RosbagMessage m;
    while (r.next(m)) out.push_back(m);
    return out;
  }
  static testutil::TempDir* tmp_;
  static std::string bag_;
};
testutil::TempDir* RosbagTest::tmp_ = nullptr;
std::string RosbagTest::bag_;

}  // namespace

TEST_F(RosbagTest, TopicsAndGuessedStreams) {
  RosbagReader r(bag_);
  const auto topics = r.topics();
  ASSERT_EQ(topics.size(), 4u);
  std::map<std::string, RosbagTopicInfo> by;
  for (const auto& t : topics) by[t.topic] = t;
  EXPECT_EQ(by["/thermal/image_raw"].datatype, "sensor_msgs/Image");
  EXPECT_EQ(by["/thermal/image_raw"].messages, 3u);
  EXPECT_EQ(by["/aux/mono8"].messages, 2u);
  EXPECT_EQ(by["/velodyne_points"].datatype, "sensor_msgs/PointCloud2");
  EXPECT_EQ(by["/velodyne_packets"].datatype, "velodyne_msgs/VelodyneScan");
  EXPECT_EQ(by["/velodyne_packets"].md5sum, "50804fc9533a0e579e6322c04ae70566");  // velodyne_msgs' own md5
  EXPECT_EQ(by["/velodyne_packets"].messages, 5u);  // 3 good, 2 bad
  // Guessed: the 16-bit Image topic over the 8-bit one; raw Velodyne packets over a PointCloud2.
  EXPECT_EQ(r.thermalTopic(), "/thermal/image_raw");
  EXPECT_EQ(r.lidarTopic(), "/velodyne_packets");
  EXPECT_TRUE(by["/thermal/image_raw"].selected);
  EXPECT_FALSE(by["/aux/mono8"].selected);
}

TEST_F(RosbagTest, ThermalFramesExact) {
  RosbagOptions o;
  o.read_lidar = false;
  RosbagReader r(bag_, o);
  const auto msgs = readAll(r);
  ASSERT_EQ(msgs.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const RosbagMessage& m = msgs[std::size_t(k)];
    ASSERT_EQ(m.kind, RosbagMessage::Kind::Thermal);
    EXPECT_EQ(m.topic, "/thermal/image_raw");
    const ThermalFrame& f = m.thermal;
    EXPECT_EQ(f.stamp_ns, kT0 + k * 100000000LL);
    EXPECT_EQ(f.index, std::uint64_t(k));
    ASSERT_EQ(f.width, 7);
    ASSERT_EQ(f.height, 5);
    for (int y = 0; y < 5; ++y)
      for (int x = 0; x < 7; ++x) ASSERT_EQ(int(f.at(x, y)), thermalValue(k, x, y)) << k << " " << x << " " << y;
  }
  EXPECT_EQ(msgs[1].thermal.at(0, 0), 62000);  // a value above 0x8000 in a little-endian mono16 frame
  EXPECT_EQ(r.counts().thermal_frames, 3u);
  EXPECT_EQ(r.counts().lidar_scans, 0u);
}

TEST_F(RosbagTest, Mono8ByOption) {
  RosbagOptions o;
  o.thermal_topic = "/aux/mono8";
  o.read_lidar = false;
  RosbagReader r(bag_, o);
  const auto msgs = readAll(r);
  ASSERT_EQ(msgs.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    const ThermalFrame& f = msgs[std::size_t(k)].thermal;
    EXPECT_EQ(f.stamp_ns, kT0 + 50000000LL + k * 100000000LL);
    ASSERT_EQ(f.width, 4);
    ASSERT_EQ(f.height, 3);
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 4; ++x) EXPECT_EQ(int(f.at(x, y)), 10 * k + x + 4 * y);
  }
}

TEST_F(RosbagTest, PointCloud2ByOption) {
  RosbagOptions o;
  o.read_thermal = false;
  o.lidar_topic = "/velodyne_points";
  RosbagReader r(bag_, o);
  const auto msgs = readAll(r);
  ASSERT_EQ(msgs.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    const LidarScan& s = msgs[std::size_t(k)].lidar;
    ASSERT_EQ(msgs[std::size_t(k)].kind, RosbagMessage::Kind::Lidar);
    const std::int64_t header = kT0 + 20000000LL + k * 100000000LL;
    ASSERT_EQ(s.points.size(), k == 0 ? 4u : 3u);  // the NaN point of cloud 1 is dropped
    EXPECT_EQ(s.stamp_ns, header);
    EXPECT_EQ(s.end_stamp_ns, header + (k == 0 ? 3000000 : 2000000));
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const LidarPoint& p = s.points[i];
      EXPECT_FLOAT_EQ(p.x, 1.0f + float(i) + float(k));
      EXPECT_FLOAT_EQ(p.y, -0.5f * float(i));
      EXPECT_FLOAT_EQ(p.z, 0.25f * float(i));
      EXPECT_FLOAT_EQ(p.intensity, 10.0f * float(i) + float(k));
      EXPECT_EQ(p.ring, i);
      EXPECT_EQ(p.stamp_ns, header + std::int64_t(i) * 1000000);
      EXPECT_FLOAT_EQ(p.range_m, std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z));
      if (i > 0) {
        EXPECT_GT(p.azimuth_deg, 0.f);  // y < 0 is to the right: clockwise, small positive azimuth
      }
    }
  }
  EXPECT_EQ(r.counts().lidar_points, 7u);
  EXPECT_EQ(r.counts().sensor, "PointCloud2 (4 rings)");
}

TEST_F(RosbagTest, VelodyneScanDecodedLikeThePcap) {
  // Reference: the same 120 packets fed straight to the shared ScanAssembler.
  auto packets = testutil::readUdpPackets(kPcap);
  std::vector<testutil::UdpPacket> data;
  for (auto& p : packets)
    if (p.dst_port == 2368 && p.payload.size() == 1206 && data.size() < 120) data.push_back(p);
  ASSERT_EQ(data.size(), 120u);
  ScanAssembler ref;
  std::vector<LidarScan> expected;
  for (const auto& p : data) {
    ASSERT_TRUE(ref.addPacket(p.payload.data(), p.payload.size(), p.stamp_ns).ok);
    LidarScan s;
    while (ref.takeScan(s)) expected.push_back(s);
  }
  ASSERT_GE(expected.size(), 1u);

  RosbagOptions o;
  o.read_thermal = false;
  RosbagReader r(bag_, o);
  EXPECT_EQ(r.lidarTopic(), "/velodyne_packets");
  const auto msgs = readAll(r);
  ASSERT_EQ(msgs.size(), expected.size());
  for (std::size_t i = 0; i < msgs.size(); ++i) {
    const LidarScan& a = msgs[i].lidar;
    const LidarScan& b = expected[i];
    EXPECT_EQ(a.sensor, "VLP-16");
    EXPECT_EQ(a.stamp_ns, b.stamp_ns);
    EXPECT_EQ(a.end_stamp_ns, b.end_stamp_ns);
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t j = 0; j < a.points.size(); j += 97) {
      EXPECT_EQ(a.points[j].x, b.points[j].x);
      EXPECT_EQ(a.points[j].ring, b.points[j].ring);
      EXPECT_EQ(a.points[j].stamp_ns, b.points[j].stamp_ns);
      EXPECT_EQ(a.points[j].intensity, b.points[j].intensity);
    }
  }
  // The two bad messages: an all-zero packet counted malformed, an inconsistent message skipped; neither fatal.
  EXPECT_EQ(r.counts().velodyne_packets, 121u);
  EXPECT_EQ(r.counts().malformed_packets, 1u);
  EXPECT_EQ(r.counts().skipped_messages, 1u);
  ASSERT_EQ(r.warnings().size(), 2u);
  EXPECT_NE(r.warnings()[0].find("packet 0"), std::string::npos) << r.warnings()[0];
  EXPECT_NE(r.warnings()[1].find("says 2 packets"), std::string::npos) << r.warnings()[1];
  EXPECT_NE(r.warnings()[1].find("test.bag"), std::string::npos) << r.warnings()[1];
  EXPECT_EQ(r.counts().sensor, "VLP-16");
  EXPECT_EQ(r.counts().return_mode, "strongest");
}

TEST_F(RosbagTest, AllStreamsInTimeOrder) {
  RosbagReader r(bag_);
  const auto msgs = readAll(r);
  std::size_t thermal = 0, lidar = 0;
  for (std::size_t i = 0; i < msgs.size(); ++i) {
    (msgs[i].kind == RosbagMessage::Kind::Thermal ? thermal : lidar)++;
    if (i > 0) {
      EXPECT_LE(msgs[i - 1].bag_time_ns, msgs[i].bag_time_ns);
    }
  }
  EXPECT_EQ(thermal, 3u);
  EXPECT_GE(lidar, 1u);
  EXPECT_GT(r.endTimeS(), r.startTimeS());
}

TEST_F(RosbagTest, BadInputIsInputError) {
  RosbagOptions o;
  o.thermal_topic = "/nope";
  std::string msg = errorOf([&] { RosbagReader r(bag_, o); });
  EXPECT_NE(msg.find("test.bag"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/nope"), std::string::npos) << msg;
  o.thermal_topic = "/velodyne_points";  // wrong type for a thermal stream
  msg = errorOf([&] { RosbagReader r(bag_, o); });
  EXPECT_NE(msg.find("sensor_msgs/PointCloud2"), std::string::npos) << msg;

  testutil::TempDir tmp("rosbagbad");
  testutil::writeText(tmp / "empty.bag", "");
  EXPECT_NE(errorOf([&] { RosbagReader r(tmp / "empty.bag"); }).find("empty.bag"), std::string::npos);
  testutil::writeText(tmp / "text.bag", "#ROSBAG V2.0\nthis is not a bag at all");
  msg = errorOf([&] { RosbagReader r(tmp / "text.bag"); });
  EXPECT_NE(msg.find("text.bag"), std::string::npos) << msg;
  const std::string real = testutil::readText(bag_);
  testutil::writeText(tmp / "cut.bag", real.substr(0, real.size() / 2));
  msg = errorOf([&] {
    RosbagReader r(tmp / "cut.bag");
    RosbagMessage m;
    while (r.next(m)) {
    }
  });
  EXPECT_NE(msg.find("cut.bag"), std::string::npos) << msg;
  EXPECT_NE(errorOf([&] { RosbagReader r(tmp / "absent.bag"); }).find("absent.bag"), std::string::npos);
}
