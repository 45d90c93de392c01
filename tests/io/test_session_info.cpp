// `info` for sessions and bags (app/cli/info_session.cpp), checked on a session holding the real MRPT
// VLP-16 packets and on the python3-rosbag test bag.
#include <gtest/gtest.h>

#include <cstdlib>

#include "../../app/cli/info_session.h"
#include "test_session_util.h"
#include "thermomap/io/pcap_reader.h"
#include "thermomap/io/session.h"

using namespace thermomap;

TEST(SessionInfo, DescribesSessionWithRealPackets) {
  testutil::TempDir tmp("info");
  const std::string dir = tmp / "rec";
  SessionInfo info;
  info.width = 16;
  info.height = 8;
  RigCalibration calib;
  calib.camera.width = 16;
  calib.camera.height = 8;
  calib.camera.fx = calib.camera.fy = 20;
  {
    SessionWriter w(dir, info, calib);
    for (int k = 0; k < 3; ++k) {
      ThermalFrame f;
      f.index = std::uint64_t(k);
      f.width = 16;
      f.height = 8;
      f.counts.assign(16 * 8, std::uint16_t(8000 + k));
      f.stamp_ns = 1'600'000'000'000'000'000LL + k * 100'000'000LL;
      w.addFrame(f);
    }
    const auto packets = testutil::readUdpPackets(testutil::sharedData("velodyne/mrpt_vlp16_gps.pcap"));
    ASSERT_EQ(packets.size(), 350u);
    for (const auto& p : packets) w.addLidarPacket(p.payload.data(), p.payload.size(), p.stamp_ns, p.dst_port);
    w.finish();
  }
  const nlohmann::json j = cli::describeSession(dir);
  EXPECT_EQ(j["kind"], "session");
  EXPECT_EQ(j["sensor"], "VLP-16");
  EXPECT_EQ(j["return_mode"], "strongest");
  EXPECT_EQ(j["data_packets"], 293);
  EXPECT_EQ(j["position_packets"], 57);
  EXPECT_EQ(j["malformed_packets"], 0);
  EXPECT_EQ(j["scans"], 4);
  // Same figures as the pcap reader gives for the original recording.
  const PcapSummary orig = summarizePcap(testutil::sharedData("velodyne/mrpt_vlp16_gps.pcap"));
  EXPECT_EQ(j["points"].get<std::uint64_t>(), orig.points);
  EXPECT_EQ(j["gps_fixes"].get<std::uint64_t>(), orig.gps_fixes);
  EXPECT_GT(j["gps_fixes"].get<long>(), 0);
  EXPECT_EQ(j["thermal_frames"], 3);
  EXPECT_GT(j["duration_s"].get<double>(), 0.2);
  for (const char* k : {"kind", "sensor", "return_mode", "data_packets", "position_packets", "malformed_packets",
                        "scans", "points", "duration_s", "thermal_frames", "gps_fixes"})
    EXPECT_TRUE(j.contains(k)) << k;

  // A broken session is an InputError naming the file.
  std::filesystem::remove(dir + "/session.yaml");
  try {
    cli::describeSession(dir);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("session.yaml"), std::string::npos);
  }
}

TEST(SessionInfo, DescribesRosbag) {
  testutil::TempDir tmp("infobag");
  const std::string bag = tmp / "t.bag";
  const std::string cmd = std::string(THERMOMAP_SYSTEM_PYTHON3) + " " + THERMOMAP_SOURCE_DIR +
                          "/tests/io/make_test_bag.py " + bag + " " +
                          testutil::sharedData("velodyne/mrpt_vlp16_gps.pcap");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const nlohmann::json j = cli::describeRosbag(bag);
  EXPECT_EQ(j["kind"], "rosbag");
  EXPECT_EQ(j["sensor"], "VLP-16");
  EXPECT_EQ(j["return_mode"], "strongest");
  EXPECT_EQ(j["data_packets"], 120);  // well-formed packets, as for a pcap
  EXPECT_EQ(j["position_packets"], 0);
  EXPECT_EQ(j["malformed_packets"], 1);
  EXPECT_EQ(j["skipped_messages"], 1);
  EXPECT_EQ(j["thermal_frames"], 3);
  EXPECT_EQ(j["thermal_topic"], "/thermal/image_raw");
  EXPECT_EQ(j["lidar_topic"], "/velodyne_packets");
  EXPECT_GE(j["scans"].get<int>(), 1);
  EXPECT_GT(j["points"].get<long>(), 10000);
  EXPECT_GT(j["duration_s"].get<double>(), 0.0);
  EXPECT_EQ(j["topics"].size(), 4u);
}
