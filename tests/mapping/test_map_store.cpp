#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "thermomap/mapping/map_store.h"

using namespace thermomap;
namespace fs = std::filesystem;

namespace {

fs::path tmpDir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("tm_mapping_store_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

KeyframeData makeKeyframe(std::int64_t id, int w = 64, int h = 48) {
  KeyframeData kf;
  kf.id = id;
  kf.stamp_ns = 1'000'000'000LL * id + 17;
  kf.T_world_cam = SE3::fromXYZRPY(0.5 * id, 0.1, -0.2 * id, 0.01 * id, -0.02, 0.03 * id);
  kf.frame.width = w;
  kf.frame.height = h;
  kf.frame.index = std::uint64_t(3 * id);
  kf.frame.stamp_ns = kf.stamp_ns;
  for (int i = 0; i < w * h; ++i) kf.frame.counts.push_back(std::uint16_t((7000 + 13 * i + 977 * id) & 0x3fff));
  for (int i = 0; i < 100 + id; ++i) kf.points_cam.emplace_back(0.01f * i, -0.02f * i, 2.f + 0.1f * id);
  return kf;
}

}  // namespace

TEST(MapStore, RoundTripsEveryTable) {
  const std::string path = MapStore::pathIn((tmpDir("roundtrip") / "result").string());
  RigCalibration calib;
  calib.camera.fx = 700.5;
  calib.camera.fy = 701.25;
  calib.camera.cx = 320.1;
  calib.camera.cy = 255.9;
  calib.camera.k1 = -0.12;
  calib.radiometry.kelvin_per_count = 0.04;
  calib.radiometry.offset_k = 0.5;
  calib.T_cam_lidar = SE3::fromXYZRPY(0.01, -0.1, 0.02, 0.001, 0.002, 0.003);
  calib.time_offset_s = 0.0125;
  {
    MapStore s = MapStore::create(path);
    s.setSession("/data/sessions/corridor");
    s.setCalibration(calib);
    s.setParameters({{"voxel_m", "0.05"}, {"window", "7"}});
    for (int id = 1; id <= 4; ++id) s.writeKeyframe(makeKeyframe(id));
    s.writeLoopEdge({4, 1, SE3::fromXYZRPY(1, 2, 3, 0.1, 0.2, 0.3), 2.5});
    AnchoredPoints ap;
    ap.keyframe_id = 2;
    ap.xyz_cam = {{1, 2, 3}, {4, 5, 6}};
    ap.temp_k = {290.f, std::numeric_limits<float>::quiet_NaN()};
    ap.views = {3, 0};
    s.writeMapPoints(ap);
    s.writeTrajectory({{10, SE3()}, {20, SE3::fromXYZRPY(1, 0, 0, 0, 0, 0)}});
    s.updateKeyframePoses({{3, SE3::fromXYZRPY(9, 9, 9, 0, 0, 0)}});
  }
  MapStore s = MapStore::open(path);
  EXPECT_EQ(s.session(), "/data/sessions/corridor");
  ASSERT_TRUE(s.calibration());
  const RigCalibration c = *s.calibration();
  EXPECT_DOUBLE_EQ(c.camera.fx, 700.5);
  EXPECT_DOUBLE_EQ(c.camera.k1, -0.12);
  EXPECT_DOUBLE_EQ(c.radiometry.offset_k, 0.5);
  EXPECT_DOUBLE_EQ(c.time_offset_s, 0.0125);
  EXPECT_LT((c.T_cam_lidar.matrix() - calib.T_cam_lidar.matrix()).norm(), 1e-12);
  EXPECT_EQ(s.parameter("voxel_m").value_or(""), "0.05");
  EXPECT_EQ(s.parameters().size(), 2u);
  EXPECT_EQ(s.keyframeCount(), 4u);
  EXPECT_EQ(s.keyframeIds(), (std::vector<std::int64_t>{1, 2, 3, 4}));
  for (int id = 1; id <= 4; ++id) {
    const KeyframeData want = makeKeyframe(id), got = s.readKeyframe(id);
    EXPECT_EQ(got.stamp_ns, want.stamp_ns);
    EXPECT_EQ(got.frame.counts, want.frame.counts);  // lossless 16-bit
    EXPECT_EQ(got.frame.width, want.frame.width);
    EXPECT_EQ(got.frame.index, want.frame.index);
    ASSERT_EQ(got.points_cam.size(), want.points_cam.size());
    EXPECT_EQ(got.points_cam.back(), want.points_cam.back());
    if (id != 3) {
      EXPECT_LT((got.T_world_cam.matrix() - want.T_world_cam.matrix()).norm(), 1e-12);
    }
  }
  EXPECT_NEAR(s.readKeyframe(3, false).T_world_cam.translation().x(), 9.0, 1e-12);
  EXPECT_TRUE(s.readKeyframe(3, false).frame.counts.empty());
  ASSERT_EQ(s.loopEdges().size(), 1u);
  EXPECT_EQ(s.loopEdges()[0].from_id, 4);
  EXPECT_DOUBLE_EQ(s.loopEdges()[0].weight, 2.5);
  const auto mp = s.mapPoints();
  ASSERT_EQ(mp.size(), 1u);
  EXPECT_EQ(mp[0].keyframe_id, 2);
  EXPECT_EQ(mp[0].views, (std::vector<std::uint16_t>{3, 0}));
  EXPECT_TRUE(std::isnan(mp[0].temp_k[1]));
  EXPECT_EQ(s.trajectory().size(), 2u);
  EXPECT_EQ(s.keyframePoses().size(), 4u);
  EXPECT_THROW(s.readKeyframe(99), InputError);
  // The batch read (frames decoded on worker threads) gives what the single reads give, in the ids' order.
  const std::vector<std::int64_t> ids{4, 1, 3, 2};
  const std::vector<KeyframeData> batch = s.readKeyframes(ids, true, 3);
  ASSERT_EQ(batch.size(), ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const KeyframeData one = s.readKeyframe(ids[k]);
    EXPECT_EQ(batch[k].id, ids[k]);
    EXPECT_EQ(batch[k].frame.counts, one.frame.counts);
    EXPECT_EQ(batch[k].points_cam, one.points_cam);
    EXPECT_EQ(batch[k].T_world_cam.matrix(), one.T_world_cam.matrix());
  }
  EXPECT_TRUE(s.readKeyframes({2}, false, 2)[0].frame.counts.empty());
  try {
    s.readKeyframes({1, 99}, true, 2);
    FAIL() << "an absent id must throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("keyframe 99"), std::string::npos) << e.what();
  }
}

TEST(MapStore, RejectsFilesThatAreNotStores) {
  const fs::path d = tmpDir("bad");
  EXPECT_THROW(MapStore::open((d / "missing.tmdb").string()), InputError);
  std::ofstream(d / "text.tmdb") << "this is not sqlite\n";
  EXPECT_THROW(MapStore::open((d / "text.tmdb").string()), InputError);
  try {
    MapStore::open((d / "text.tmdb").string());
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("text.tmdb"), std::string::npos);
  }
}

// A writer killed with SIGKILL in the middle of a run leaves a store that opens and holds every keyframe
// whose write had returned (and at most the one in flight).
TEST(MapStore, SurvivesAKilledWriter) {
  const std::string path = MapStore::pathIn(tmpDir("killed").string());
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(fds[0]);
    MapStore s = MapStore::create(path);
    s.setSession("killed-run");
    for (int id = 1; id < 100000; ++id) {
      s.writeKeyframe(makeKeyframe(id, 320, 256));
      const char b = 1;
      if (::write(fds[1], &b, 1) != 1) ::_exit(2);
    }
    ::_exit(0);
  }
  ::close(fds[1]);
  int acknowledged = 0;
  char b;
  while (acknowledged < 25 && ::read(fds[0], &b, 1) == 1) ++acknowledged;
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  while (::read(fds[0], &b, 1) == 1) ++acknowledged;  // writes acknowledged before the kill landed
  ::close(fds[0]);
  ASSERT_GE(acknowledged, 25);

  MapStore s = MapStore::open(path);
  const std::size_t n = s.keyframeCount();
  EXPECT_GE(n, std::size_t(acknowledged));
  EXPECT_LE(n, std::size_t(acknowledged) + 1);
  EXPECT_EQ(s.session(), "killed-run");
  for (std::int64_t id : s.keyframeIds()) {
    const KeyframeData kf = s.readKeyframe(id);
    EXPECT_EQ(kf.frame.counts, makeKeyframe(id, 320, 256).frame.counts) << id;
  }
}
