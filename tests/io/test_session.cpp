// Session format v1: write -> read round trip (frames, stamps, calibration, real LiDAR packets, ground
// truth), the staging folder of an unfinished writer, and bad input with errors naming file and field.
#include <gtest/gtest.h>
#include <png.h>

#include <filesystem>
#include <regex>

#include "test_session_util.h"
#include "thermomap/io/pcap_reader.h"
#include "thermomap/io/session.h"
#include "thermomap/io/thermal_image.h"

using namespace thermomap;
using thermomap::testutil::errorOf;
using testutil::TempDir;
namespace fs = std::filesystem;

namespace {

constexpr int kW = 32, kH = 24;
const std::string kPcap = testutil::sharedData("velodyne/mrpt_vlp16_gps.pcap");

SessionInfo sampleInfo() {
  SessionInfo s;
  s.name = "unit";
  s.thermal_model = "FLIR A65";
  s.lidar_model = "VLP-16";
  s.width = kW;
  s.height = kH;
  s.thermal_rate_hz = 30;
  s.lidar_rate_hz = 10;
  return s;
}

RigCalibration sampleCalib() {
  RigCalibration c;
  c.camera.width = kW;
  c.camera.height = kH;
  c.camera.fx = c.camera.fy = 40;
  c.camera.cx = 15.5;
  c.camera.cy = 11.5;
  c.camera.k1 = -0.2;
  c.radiometry.kelvin_per_count = 0.04;
  c.T_cam_lidar = SE3::fromXYZRPY(0.1, 0, -0.05, -M_PI / 2, 0, -M_PI / 2);
  c.time_offset_s = 0.004;
  return c;
}

ThermalFrame frame(std::uint64_t index, std::int64_t stamp_ns) {
  ThermalFrame f;
  f.index = index;
  f.stamp_ns = stamp_ns;
  f.width = kW;
  f.height = kH;
  for (int i = 0; i < kW * kH; ++i) f.counts.push_back(std::uint16_t(7000 + index * 31 + i));
  return f;
}

void write8bitPng(const std::string& path, int w, int h) {
  std::FILE* fp = std::fopen(path.c_str(), "wb");
  ASSERT_NE(fp, nullptr);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, fp);
  png_set_IHDR(png, info, w, h, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE,
               PNG_FILTER_TYPE_BASE);
  png_write_info(png, info);
  std::vector<png_byte> row(std::size_t(w), 100);
  for (int y = 0; y < h; ++y) png_write_row(png, row.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(fp);
}

// Writes a complete session with 5 frames, every packet of the MRPT VLP-16 pcap and a ground truth.
void writeSample(const std::string& dir, std::vector<testutil::UdpPacket>* packets_out = nullptr) {
  SessionWriter w(dir, sampleInfo(), sampleCalib());
  const std::int64_t t0 = 1'600'000'000'000'000'000LL;
  for (int k = 0; k < 5; ++k) w.addFrame(frame(std::uint64_t(k * 2), t0 + k * 33'333'333LL));
  const auto packets = testutil::readUdpPackets(kPcap);
  for (const auto& p : packets) w.addLidarPacket(p.payload.data(), p.payload.size(), p.stamp_ns, p.dst_port);
  w.setGroundTruth({{1600000000.0, 1, 2, 3, 0, 0, 0, 1}, {1600000000.1, 1.5, 2, 3, 0, 0, 0.6, 0.8}});
  w.addTextFile("notes/readme.txt", "hello\n");
  w.finish();
  if (packets_out) *packets_out = packets;
}

}  // namespace

TEST(Session, WriteThenRead) {
  ASSERT_TRUE(fs::exists(kPcap)) << kPcap;
  TempDir tmp("session");
  const std::string dir = tmp / "rec";
  std::vector<testutil::UdpPacket> packets;
  writeSample(dir, &packets);
  ASSERT_EQ(packets.size(), 293u + 57u);
  EXPECT_TRUE(fs::is_directory(dir));
  EXPECT_FALSE(fs::exists(dir + ".partial"));
  EXPECT_TRUE(fs::is_regular_file(dir + "/session.yaml"));
  EXPECT_TRUE(fs::is_regular_file(dir + "/calibration.yaml"));
  EXPECT_TRUE(fs::is_regular_file(dir + "/thermal/frames.csv"));
  EXPECT_TRUE(fs::is_regular_file(dir + "/lidar.pcap"));
  EXPECT_EQ(testutil::readText(dir + "/notes/readme.txt"), "hello\n");

  SessionReader r(dir);
  EXPECT_EQ(r.info().format_version, 1);
  EXPECT_EQ(r.info().name, "unit");
  EXPECT_EQ(r.info().thermal_model, "FLIR A65");
  EXPECT_EQ(r.info().lidar_model, "VLP-16");
  EXPECT_EQ(r.info().width, kW);
  EXPECT_EQ(r.info().height, kH);
  EXPECT_DOUBLE_EQ(r.info().thermal_rate_hz, 30);
  EXPECT_DOUBLE_EQ(r.info().lidar_rate_hz, 10);
  EXPECT_EQ(r.info().lidar_port, 2368);
  ASSERT_EQ(r.frames().size(), 5u);
  const std::int64_t t0 = 1'600'000'000'000'000'000LL;
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(r.frames()[k].index, k * 2);
    EXPECT_EQ(r.frames()[k].stamp_ns, t0 + std::int64_t(k) * 33'333'333LL);
    const ThermalFrame f = r.readFrame(k);
    const ThermalFrame expected = frame(k * 2, t0 + std::int64_t(k) * 33'333'333LL);
    EXPECT_EQ(f.counts, expected.counts);
    EXPECT_EQ(f.stamp_ns, expected.stamp_ns);
    EXPECT_EQ(f.index, expected.index);
  }
  const RigCalibration c = r.calibration(), e = sampleCalib();
  EXPECT_DOUBLE_EQ(c.camera.fx, e.camera.fx);
  EXPECT_DOUBLE_EQ(c.camera.k1, e.camera.k1);
  EXPECT_DOUBLE_EQ(c.time_offset_s, e.time_offset_s);
  EXPECT_LT((c.T_cam_lidar.matrix() - e.T_cam_lidar.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_TRUE(r.hasGroundTruth());
  const auto gt = r.groundTruth();
  ASSERT_EQ(gt.size(), 2u);
  EXPECT_DOUBLE_EQ(gt[1].stamp_s, 1600000000.1);
  EXPECT_DOUBLE_EQ(gt[1].tx, 1.5);
  EXPECT_DOUBLE_EQ(gt[1].qz, 0.6);
  EXPECT_DOUBLE_EQ(gt[1].qw, 0.8);

  // The packets went into lidar.pcap as recorded: payloads, ports and capture times.
  const auto back = testutil::readUdpPackets(r.lidarPcapPath());
  ASSERT_EQ(back.size(), packets.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].payload, packets[i].payload) << i;
    EXPECT_EQ(back[i].dst_port, packets[i].dst_port) << i;
    EXPECT_EQ(back[i].stamp_ns, packets[i].stamp_ns) << i;
  }
  // And the pcap reader sees the same recording as in the original file.
  const PcapSummary orig = summarizePcap(kPcap), copy = summarizePcap(r.lidarPcapPath());
  EXPECT_EQ(copy.data_packets, 293u);
  EXPECT_EQ(copy.position_packets, 57u);
  EXPECT_EQ(copy.scans, orig.scans);
  EXPECT_EQ(copy.points, orig.points);
  EXPECT_EQ(copy.sensor, "VLP-16");

  // session.yaml carries the counts for a human reader.
  const std::string yaml = testutil::readText(dir + "/session.yaml");
  EXPECT_NE(yaml.find("format: thermomap-session"), std::string::npos);
  EXPECT_NE(yaml.find("frames: 5"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("data_packets: 293"), std::string::npos) << yaml;
}

TEST(Session, TumRoundTrip) {
  TempDir tmp("tum");
  std::vector<TumPose> poses;
  for (int i = 0; i < 10; ++i) {
    const double a = 0.1 * i;
    poses.push_back({1700000000.0 + 0.05 * i, 0.1 * i, -0.2 * i, 1.0 / 3.0, 0, 0, std::sin(a / 2), std::cos(a / 2)});
  }
  writeTum(tmp / "t.tum", poses);
  const auto back = readTum(tmp / "t.tum");
  ASSERT_EQ(back.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_NEAR(back[i].stamp_s, poses[i].stamp_s, 1e-9);
    EXPECT_DOUBLE_EQ(back[i].tx, poses[i].tx);
    EXPECT_DOUBLE_EQ(back[i].tz, poses[i].tz);
    EXPECT_NEAR(back[i].qz, poses[i].qz, 1e-15);
    EXPECT_NEAR(back[i].qw, poses[i].qw, 1e-15);
  }
  testutil::writeText(tmp / "bad.tum", "# comment\n1 2 3 4 0 0 0 1\n2 2 3 x 0 0 0 1\n");
  const std::string msg = errorOf([&] { readTum(tmp / "bad.tum"); });
  EXPECT_NE(msg.find("bad.tum: line 3"), std::string::npos) << msg;
  testutil::writeText(tmp / "short.tum", "1 2 3 4 0 0 1\n");
  EXPECT_NE(errorOf([&] { readTum(tmp / "short.tum"); }).find("expected 8 numbers"), std::string::npos);
}

TEST(Session, UnfinishedWriterLeavesNoCompleteLookingFolder) {
  TempDir tmp("partial");
  const std::string dir = tmp / "rec";
  {
    SessionWriter w(dir, sampleInfo(), sampleCalib());
    w.addFrame(frame(0, 100));
    w.addFrame(frame(1, 200));
    const auto packets = testutil::readUdpPackets(kPcap, 10);
    for (const auto& p : packets) w.addLidarPacket(p.payload.data(), p.payload.size(), p.stamp_ns, p.dst_port);
    EXPECT_EQ(w.stagingDir(), dir + ".partial");
    // destroyed without finish(): e.g. an exception or a crash mid-recording
  }
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_TRUE(fs::is_directory(dir + ".partial"));
  EXPECT_FALSE(fs::exists(dir + ".partial/session.yaml"));
  const std::string msg = errorOf([&] { SessionReader r(dir); });
  EXPECT_NE(msg.find("does not exist"), std::string::npos) << msg;
  const std::string partial = errorOf([&] { SessionReader r(dir + ".partial"); });
  EXPECT_NE(partial.find("session.yaml"), std::string::npos) << partial;
  EXPECT_NE(partial.find("missing"), std::string::npos) << partial;

  // A new writer to the same target starts over and succeeds.
  writeSample(dir);
  EXPECT_FALSE(fs::exists(dir + ".partial"));
  EXPECT_EQ(SessionReader(dir).frames().size(), 5u);
  // And refuses to overwrite the finished session.
  EXPECT_NE(errorOf([&] { SessionWriter w(dir, sampleInfo(), sampleCalib()); }).find("already exists"),
            std::string::npos);
}

TEST(Session, WriterRejectsBadFrames) {
  TempDir tmp("wbad");
  SessionWriter w(tmp / "rec", sampleInfo(), sampleCalib());
  w.addFrame(frame(0, 1000));
  EXPECT_NE(errorOf([&] { w.addFrame(frame(1, 1000)); }).find("not after"), std::string::npos);
  EXPECT_NE(errorOf([&] { w.addFrame(frame(0, 2000)); }).find("index"), std::string::npos);
  ThermalFrame small = frame(5, 5000);
  small.width = 8;
  small.counts.resize(8 * kH);
  EXPECT_NE(errorOf([&] { w.addFrame(small); }).find("8x24"), std::string::npos);
  RigCalibration wrong = sampleCalib();
  wrong.camera.width = 640;
  EXPECT_NE(errorOf([&] { SessionWriter x(tmp / "rec2", sampleInfo(), wrong); }).find("640"), std::string::npos);
}

class BrokenSession : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = tmp / "rec";
    writeSample(dir);
    session_yaml = testutil::readText(dir + "/session.yaml");
    frames_csv = testutil::readText(dir + "/thermal/frames.csv");
  }
  std::string open() {
    return errorOf([&] { SessionReader r(dir); });
  }
  void setYaml(const std::string& from_regex, const std::string& to) {
    testutil::writeText(dir + "/session.yaml", std::regex_replace(session_yaml, std::regex(from_regex), to));
  }
  TempDir tmp{"broken"};
  std::string dir, session_yaml, frames_csv;
};

TEST_F(BrokenSession, MissingFieldInSessionYaml) {
  setYaml("\n    width: 32", "");
  const std::string msg = open();
  EXPECT_NE(msg.find("session.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("streams.thermal.width: missing"), std::string::npos) << msg;
  setYaml("\nversion: 1", "");
  EXPECT_NE(open().find("session.yaml: version: missing"), std::string::npos) << open();
  setYaml("format: thermomap-session", "format: something-else");
  EXPECT_NE(open().find("format"), std::string::npos);
  setYaml("version: 1", "version: 2");
  EXPECT_NE(open().find("unsupported version 2"), std::string::npos) << open();
  setYaml("port: 2368", "port: many");
  EXPECT_NE(open().find("streams.lidar.port: expected an integer"), std::string::npos) << open();
  setYaml("\n  lidar:(.|\n)*?calibration", "\ncalibration");
  EXPECT_NE(open().find("streams.lidar: missing"), std::string::npos) << open();
}

TEST_F(BrokenSession, MissingFrameFile) {
  fs::remove(dir + "/thermal/00000004.png");
  const std::string msg = open();
  EXPECT_NE(msg.find("00000004.png"), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing"), std::string::npos) << msg;
  EXPECT_NE(msg.find("frames.csv: line 4"), std::string::npos) << msg;
}

TEST_F(BrokenSession, BadFramesCsvRow) {
  testutil::writeText(dir + "/thermal/frames.csv",
                      std::regex_replace(frames_csv, std::regex("\n4,([0-9]+),"), "\n4;$1;"));
  std::string msg = open();
  EXPECT_NE(msg.find("frames.csv: line 4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("3 comma-separated fields"), std::string::npos) << msg;
  testutil::writeText(dir + "/thermal/frames.csv", std::regex_replace(frames_csv, std::regex("\n6,"), "\nsix,"));
  msg = open();
  EXPECT_NE(msg.find("frames.csv: line 5: index"), std::string::npos) << msg;
  testutil::writeText(dir + "/thermal/frames.csv", "idx,t,f\n" + frames_csv.substr(frames_csv.find('\n') + 1));
  EXPECT_NE(open().find("header"), std::string::npos) << open();
  fs::remove(dir + "/thermal/frames.csv");
  EXPECT_NE(open().find("frames.csv"), std::string::npos);
}

TEST_F(BrokenSession, NonMonotonicStamps) {
  // Give frame 3 (line 4) an older stamp than frame 2.
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(frames_csv);
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 6u);
  lines[3] = "4,1599999999000000000,00000004.png";
  std::string csv;
  for (const auto& l : lines) csv += l + "\n";
  testutil::writeText(dir + "/thermal/frames.csv", csv);
  const std::string msg = open();
  EXPECT_NE(msg.find("frames.csv: line 4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("stamp_ns"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
}

TEST_F(BrokenSession, EightBitFramePng) {
  // Replace a frame by an 8-bit PNG (what an image viewer's "save as" would do).
  write8bitPng(dir + "/thermal/00000002.png", kW, kH);
  SessionReader r(dir);  // opening only checks presence; reading the frame checks the pixels
  const std::string msg = errorOf([&] { r.readFrame(1); });
  EXPECT_NE(msg.find("00000002.png"), std::string::npos) << msg;
  EXPECT_NE(msg.find("bit depth 8"), std::string::npos) << msg;
  // A 16-bit frame of the wrong size is caught too.
  ThermalFrame big = frame(4, 0);
  big.width = kW + 1;
  big.counts.resize(std::size_t(kW + 1) * kH);
  writeThermalPng(dir + "/thermal/00000004.png", big);
  EXPECT_NE(errorOf([&] { r.readFrame(2); }).find("33x24"), std::string::npos);
}

TEST_F(BrokenSession, CalibrationAndPcapProblems) {
  fs::remove(dir + "/lidar.pcap");
  EXPECT_NE(open().find("lidar.pcap: missing"), std::string::npos) << open();
  const std::string calib = testutil::readText(dir + "/calibration.yaml");
  testutil::writeText(dir + "/calibration.yaml", std::regex_replace(calib, std::regex("\n  fx: [^\n]*"), ""));
  const std::string msg = open();
  EXPECT_NE(msg.find("calibration.yaml: camera.fx: missing"), std::string::npos) << msg;
  fs::remove(dir + "/calibration.yaml");
  EXPECT_NE(open().find("calibration.yaml: missing"), std::string::npos) << open();
}
