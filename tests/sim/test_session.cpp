// Whole sessions: every built-in scene generates and reads back; same seed gives identical bytes.
#include <gtest/gtest.h>

#include <dirent.h>
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "thermomap/io/pcap_reader.h"
#include "thermomap/io/rosbag_reader.h"
#include "thermomap/io/session.h"
#include "thermomap/sim/session_sim.h"

using namespace thermomap;
using namespace thermomap::sim;

namespace {

std::string tmpDir(const std::string& name) {
  const std::string d = std::string(::testing::TempDir()) + "/" + name;
  std::system(("rm -rf '" + d + "' '" + d + ".partial'").c_str());
  return d;
}

void listFiles(const std::string& root, const std::string& rel, std::map<std::string, std::string>& out) {
  DIR* d = ::opendir((root + "/" + rel).c_str());
  if (!d) return;
  while (dirent* e = ::readdir(d)) {
    const std::string n = e->d_name;
    if (n == "." || n == "..") continue;
    const std::string r = rel.empty() ? n : rel + "/" + n;
    struct stat st;
    ::stat((root + "/" + r).c_str(), &st);
    if (S_ISDIR(st.st_mode)) {
      listFiles(root, r, out);
    } else {
      std::ifstream f(root + "/" + r, std::ios::binary);
      std::stringstream ss;
      ss << f.rdbuf();
      out[r] = ss.str();
    }
  }
  ::closedir(d);
}

SimResult simulate(const std::string& scene, const std::string& out, std::uint64_t seed, double duration,
                   const std::string& profile = "day") {
  SimOptions o;
  o.scene = scene;
  o.fast = true;
  o.duration_s = duration;
  o.seed = seed;
  o.profile = profile;
  return simulateSession(o, out);
}

// First thermal stamp minus one LiDAR packet: no LiDAR point can be older.
std::int64_t ref_start(const SessionReader& s) { return s.frames().front().stamp_ns - 2000000; }

}  // namespace

TEST(SimSession, SameSeedGivesIdenticalBytes) {
  const std::string a = tmpDir("sim_det_a"), b = tmpDir("sim_det_b"), c = tmpDir("sim_det_c");
  simulate("building-corridor", a, 7, 1.0);
  simulate("building-corridor", b, 7, 1.0);
  simulate("building-corridor", c, 8, 1.0);
  std::map<std::string, std::string> fa, fb, fc;
  listFiles(a, "", fa);
  listFiles(b, "", fb);
  listFiles(c, "", fc);
  ASSERT_GT(fa.size(), 30u);
  ASSERT_EQ(fa.size(), fb.size());
  for (const auto& [name, bytes] : fa) {
    ASSERT_TRUE(fb.count(name)) << name;
    EXPECT_TRUE(bytes == fb[name]) << name << " differs between two runs with the same seed";
  }
  EXPECT_TRUE(fa.count("lidar.pcap") && fa.count("groundtruth.tum") && fa.count("groundtruth_lidar.tum") &&
              fa.count("calibration.yaml"));
  // Another seed: other noise, so other frame bytes.
  std::size_t differ = 0;
  for (const auto& [name, bytes] : fa)
    if (fc.count(name) && fc[name] != bytes) ++differ;
  EXPECT_GT(differ, 10u);
}

class EveryScene : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryScene, GeneratesAReadableSessionWithGroundTruth) {
  const std::string scene = GetParam();
  for (const std::string profile : {"day", "night"}) {
    const std::string dir = tmpDir("sim_scene_" + scene + "_" + profile);
    const SimResult r = simulate(scene, dir, 1, 0.5, profile);
    EXPECT_EQ(r.frames, 15u);
    SessionReader reader(dir);
    ASSERT_EQ(reader.frames().size(), 15u);
    EXPECT_EQ(reader.info().width, 320);
    const ThermalFrame f = reader.readFrame(3);
    ASSERT_EQ(f.counts.size(), 320u * 256u);
    // Not a flat image: the scene has structure.
    const auto mm = std::minmax_element(f.counts.begin(), f.counts.end());
    EXPECT_GT(*mm.second - *mm.first, 10) << scene << " " << profile;
    ASSERT_TRUE(reader.hasGroundTruth());
    const auto gt = reader.groundTruth();
    ASSERT_EQ(gt.size(), 15u);
    EXPECT_NEAR(gt[3].stamp_s, reader.frames()[3].stamp_ns * 1e-9, 1e-6);
    EXPECT_TRUE(reader.calibration().has_nominal);
    const PcapSummary p = summarizePcap(reader.lidarPcapPath());
    EXPECT_EQ(p.sensor, "VLP-16");
    EXPECT_EQ(p.malformed_packets, 0u);
    EXPECT_GT(p.data_packets, 370u);  // 0.5 s at 754 packets/s
    EXPECT_GT(p.points, 50000u);
    // LiDAR and thermal on one clock.
    EXPECT_LT(std::abs(p.first_stamp_ns - reader.frames()[0].stamp_ns), 2000000);
    std::system(("rm -rf '" + dir + "'").c_str());
  }
}

INSTANTIATE_TEST_SUITE_P(BuiltIn, EveryScene,
                         ::testing::Values("tunnel-horseshoe", "tunnel-square", "tunnel-long", "tunnel-blackout", "building-corridor", "building-stairs", "campus-loop",
                                           "calibration-board"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (auto& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

TEST(SimSession, CalibrationBoardIsSeenByBothSensors) {
  SimOptions o;
  o.scene = "calibration-board";
  o.fast = true;
  const SimSetup s = loadSimSetup(o);
  ThermalCameraConfig c = s.camera;
  c.disableArtefacts();
  ThermalCameraSim cam(s.scene, c, 1);
  const int copper = s.scene.materialId("copper"), substrate = s.scene.materialId("substrate");
  int views_with_board = 0;
  for (double t = 0.5; t < 20; t += 2.5) {
    const ThermalTruth tr = cam.renderTruth(s.T_world_cam(t), t);
    std::size_t cu = 0, sub = 0;
    double tcu = 0, tsub = 0;
    for (std::size_t i = 0; i < tr.material.size(); ++i) {
      if (tr.material[i] == copper) ++cu, tcu += tr.temp_k[i];
      if (tr.material[i] == substrate) ++sub, tsub += tr.temp_k[i];
    }
    if (cu > 200 && sub > 200) {
      ++views_with_board;
      EXPECT_GT(tcu / cu, tsub / sub + 2.0);  // copper squares warmer
    }
  }
  EXPECT_GE(views_with_board, 6);
  Vlp16Sim lidar(s.scene, s.lidar, 1);
  std::vector<LidarPacket> pk;
  std::vector<SimLidarReturn> truth;
  lidar.fire(0.3, 0.4, [&](double t) { return s.T_world_lidar(t); }, pk, &truth);
  std::size_t on_board = 0;
  std::map<int, int> rings;
  for (const auto& r : truth)
    if (r.object == 0) ++on_board, ++rings[r.ring];
  EXPECT_GT(on_board, 100u);
  EXPECT_GE(rings.size(), 4u);
}

TEST(SimSession, BadFormatAndBadOverridesAreInputErrors) {
  SimOptions o;
  o.scene = "tunnel-square";
  o.fast = true;
  o.format = "mp4";
  EXPECT_THROW(simulateSession(o, tmpDir("sim_bad")), InputError);
  o.format = "session";
  o.config_yaml = "camera: {width: -3}\n";
  EXPECT_THROW(simulateSession(o, tmpDir("sim_bad")), InputError);
}

TEST(SimSession, BagFormatReadsBackThroughTheRosbagReader) {
  const std::string dir = tmpDir("sim_bag");
  std::system(("mkdir -p '" + dir + "'").c_str());
  const std::string bag = dir + "/corridor.bag";
  SimOptions o;
  o.scene = "building-corridor";
  o.fast = true;
  o.duration_s = 0.5;
  o.format = "bag";
  const SimResult r = simulateSession(o, bag);
  EXPECT_EQ(r.frames, 15u);
  RosbagReader reader(bag);
  EXPECT_EQ(reader.thermalTopic(), "/thermal/image_raw");
  EXPECT_EQ(reader.lidarTopic(), "/velodyne_packets");
  RosbagMessage m;
  std::size_t frames = 0, points = 0;
  // The same frames as the session writer would store (same seed, same renderer).
  const std::string sdir = tmpDir("sim_bag_session");
  o.format = "session";
  simulateSession(o, sdir);
  SessionReader session(sdir);
  while (reader.next(m)) {
    if (m.kind == RosbagMessage::Kind::Thermal) {
      ASSERT_LT(frames, session.frames().size());
      const ThermalFrame ref = session.readFrame(frames);
      EXPECT_EQ(m.thermal.counts, ref.counts);
      EXPECT_EQ(m.thermal.stamp_ns, ref.stamp_ns);
      ++frames;
    } else {
      points += m.lidar.points.size();
      for (const auto& p : m.lidar.points) {
        ASSERT_GE(p.stamp_ns, ref_start(session));
      }
    }
  }
  EXPECT_EQ(frames, 15u);
  EXPECT_GT(points, 50000u);
  EXPECT_EQ(reader.counts().malformed_packets, 0u);
  EXPECT_EQ(reader.counts().sensor, "VLP-16");
  EXPECT_TRUE(std::ifstream(bag + ".groundtruth.tum").good());
  EXPECT_TRUE(std::ifstream(bag + ".calibration.yaml").good());
  // Deterministic too.
  const std::string bag2 = dir + "/again.bag";
  o.format = "bag";
  simulateSession(o, bag2);
  std::ifstream a(bag, std::ios::binary), b(bag2, std::ios::binary);
  std::stringstream sa, sb;
  sa << a.rdbuf();
  sb << b.rdbuf();
  EXPECT_TRUE(sa.str() == sb.str());
}
