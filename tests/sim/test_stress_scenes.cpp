// Scenes that stress one sensor (issue 19): each scene's stated failure, shown on the simulator's own output,
// and determinism (same seed, same bytes).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "thermomap/sim/session_sim.h"
#include "thermomap/sim/thermal_camera.h"

using namespace thermomap;
using namespace thermomap::sim;

namespace {

SimSetup setupFor(const std::string& scene, const std::string& yaml = "", bool fast = true) {
  SimOptions o;
  o.scene = scene;
  o.fast = fast;
  o.config_yaml = yaml;
  return loadSimSetup(o);
}

std::string tmpDir(const std::string& name) {
  const std::string d = std::string(::testing::TempDir()) + "/" + name;
  std::system(("rm -rf '" + d + "' '" + d + ".partial'").c_str());
  return d;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The point-to-plane information of one sweep at a static pose: H = sum J^T J with J = [n^T, ((p - o) x n)^T]
// (translation first), the normals the true surface normals (the best any ICP can estimate). Returns the
// information left for a translation along `axis` once the other five degrees of freedom are free (the Schur
// complement), per return.
struct SweepInfo {
  double along = 0, across = 0;  // marginal information along the axis / along the lateral direction
  std::size_t returns = 0;
};
SweepInfo pointToPlaneInfo(const SimSetup& s, const SE3& T_world_lidar, const Vec3& axis, const Vec3& lateral) {
  Vlp16Sim lidar(s.scene, s.lidar, 5);
  std::vector<LidarPacket> packets;
  std::vector<SimLidarReturn> truth;
  lidar.fire(0.0, 0.1, [&](double) { return T_world_lidar; }, packets, &truth);
  const Vec3 o = T_world_lidar.translation();
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  for (const auto& r : truth) {
    const RayHit h = s.scene.intersect(o, r.point_world - o, 0.0);
    if (!h.hit) continue;
    Eigen::Matrix<double, 6, 1> J;
    J.head<3>() = h.normal_world;
    J.tail<3>() = (h.point_world - o).cross(h.normal_world);
    H += J * J.transpose();
  }
  auto marginal = [&](const Vec3& d) {
    // Change of basis so the first coordinate is the translation along d.
    Eigen::Matrix<double, 6, 6> B = Eigen::Matrix<double, 6, 6>::Identity();
    Mat3 R;
    R.col(0) = d.normalized();
    R.col(1) = (std::abs(R.col(0).z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX()).cross(R.col(0)).normalized();
    R.col(2) = R.col(0).cross(R.col(1));
    B.topLeftCorner<3, 3>() = R;
    const Eigen::Matrix<double, 6, 6> G = B.transpose() * H * B;
    const Eigen::Matrix<double, 5, 5> Hrr = G.bottomRightCorner<5, 5>();
    return G(0, 0) - (G.block<1, 5>(0, 1) * Hrr.ldlt().solve(G.block<5, 1>(1, 0)))(0, 0);
  };
  SweepInfo out;
  out.returns = truth.size();
  out.along = marginal(axis) / double(truth.size());
  out.across = marginal(lateral) / double(truth.size());
  return out;
}

// Sum of squared forward differences of an image (K^2), the energy a photometric tracker works on.
double gradientEnergy(const std::vector<float>& img, int w, int h) {
  double e = 0;
  for (int v = 0; v + 1 < h; ++v)
    for (int u = 0; u + 1 < w; ++u) {
      const double gx = img[std::size_t(v) * w + u + 1] - img[std::size_t(v) * w + u];
      const double gy = img[std::size_t(v + 1) * w + u] - img[std::size_t(v) * w + u];
      e += gx * gx + gy * gy;
    }
  return e;
}

std::vector<float> cleanKelvin(const SimSetup& s, const SE3& T_world_cam) {
  ThermalCameraConfig c = s.camera;
  c.disableArtefacts();
  ThermalCameraSim cam(s.scene, c, 1);
  return cam.renderKelvin([&](double) { return T_world_cam; }, 1.0);
}

std::vector<SimLidarReturn> sweep(const SimSetup& s, const SE3& T_world_lidar) {
  Vlp16Sim lidar(s.scene, s.lidar, 5);
  std::vector<LidarPacket> packets;
  std::vector<SimLidarReturn> truth;
  lidar.fire(0.0, 0.1, [&](double) { return T_world_lidar; }, packets, &truth);
  return truth;
}

}  // namespace

// tunnel-long: between its niches and cross-passages a sweep carries next to no point-to-plane information
// along the bore (a LiDAR-only ICP slides), while across the bore it is well determined; the 70 m horseshoe
// tunnel's steel arches every 1.5 m pin the same direction down.
TEST(StressScenes, TunnelLongIsDegenerateAlongItsAxisForPointToPlane) {
  for (const std::string lining : {"segmental", "smooth"}) {
    const SimSetup s = setupFor("tunnel-long", lining == "smooth" ? "geometry: [{type: lined_tunnel, lining: smooth, wall: lining, "
                                                                    "deck: asphalt, end: face, lamp: lamp, niche: niche, door: door}]\n"
                                                                  : "");
    // Half way between a niche (375 m) and a cross-passage (500 m), and a few metres from a lamp.
    SE3 T = s.T_world_lidar(0.0);
    T = SE3(T.so3(), Vec3(437.0, T.translation().y(), T.translation().z()));
    const SweepInfo tl = pointToPlaneInfo(s, T, Vec3::UnitX(), Vec3::UnitY());
    EXPECT_GT(tl.returns, 15000u) << lining;
    EXPECT_GT(tl.across, 0.05) << lining;
    EXPECT_LT(tl.along, 1e-3 * tl.across) << lining << ": along " << tl.along << " across " << tl.across;
    std::printf("tunnel-long %s: %zu returns, information per return along %.3g, across %.3g\n", lining.c_str(), tl.returns,
                tl.along, tl.across);
  }
  const SimSetup h = setupFor("tunnel-horseshoe");
  const SweepInfo hs = pointToPlaneInfo(h, h.T_world_lidar(20.0), Vec3::UnitX(), Vec3::UnitY());
  EXPECT_GT(hs.along, 2e-2 * hs.across) << "along " << hs.along << " across " << hs.across;
  std::printf("tunnel-horseshoe: %zu returns, information per return along %.3g, across %.3g\n", hs.returns, hs.along,
              hs.across);
}

// The bore really is 1 km of the same section: the drive covers 1 km and the scene's lining is 1.2 km.
TEST(StressScenes, TunnelLongDrivesOneKilometreAtVehicleSpeed) {
  const SimSetup s = setupFor("tunnel-long", "", false);
  const double L = s.trajectory.pathLengthM();
  EXPECT_NEAR(L, 1000.0, 1.0);
  double v_min = 1e9, v_max = 0;
  for (double t = 0; t < s.duration_s; t += 0.5) {
    const double v = (s.T_world_cam(t + 0.5).translation() - s.T_world_cam(t).translation()).norm() / 0.5;
    if (s.T_world_cam(t + 0.5).translation().x() < 1099) {
      v_min = std::min(v_min, v);
      v_max = std::max(v_max, v);
    }
  }
  EXPECT_GT(v_min, 8.0);   // 30 km/h
  EXPECT_LT(v_max, 17.0);  // 60 km/h
  EXPECT_GT(s.T_world_cam(s.duration_s).translation().x(), 1080.0);
}

class StressScene : public ::testing::TestWithParam<std::string> {};

TEST_P(StressScene, SameSeedGivesIdenticalBytes) {
  const std::string a = tmpDir("stress_det_a"), b = tmpDir("stress_det_b");
  for (const auto& d : {a, b}) {
    SimOptions o;
    o.scene = GetParam();
    o.fast = true;
    o.duration_s = 0.4;
    o.seed = 11;
    simulateSession(o, d);
  }
  for (const std::string f : {"lidar.pcap", "groundtruth.tum", "groundtruth_lidar.tum", "calibration.yaml",
                              "anomalies_truth.yaml", "thermal/frames.csv", "thermal/00000005.png"}) {
    const std::string x = slurp(a + "/" + f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_TRUE(x == slurp(b + "/" + f)) << f << " differs between two runs with the same seed";
  }
  std::system(("rm -rf '" + a + "' '" + b + "'").c_str());
}

INSTANTIATE_TEST_SUITE_P(BuiltIn, StressScene, ::testing::Values("tunnel-long", "tunnel-blackout", "building-stairs"), [](const auto& info) {
  std::string n = info.param;
  for (auto& ch : n)
    if (ch == '-') ch = '_';
  return n;
});

// tunnel-blackout's steam: inside the cloud (every path through it longer than fade_m) the image keeps
// 1 - contrast_loss of its contrast, so its gradient energy falls to (1 - contrast_loss)^2, and the LiDAR keeps
// 1 - return_loss of its returns, spurious * kept of them near returns from inside the cloud.
TEST(StressScenes, SteamLowersGradientEnergyAndLidarReturnsByTheConfiguredAmounts) {
  const SimSetup steam = setupFor("tunnel-blackout");
  const SimSetup clear = setupFor("tunnel-blackout", "obscurants: []\n");
  ASSERT_EQ(steam.scene.obscurants().size(), 1u);
  const Obscurant& ob = steam.scene.obscurants()[0];
  EXPECT_DOUBLE_EQ(ob.contrast_loss, 0.7);
  EXPECT_DOUBLE_EQ(ob.return_loss, 0.5);
  EXPECT_DOUBLE_EQ(ob.spurious, 0.15);
  // In the middle of the cloud (14..26 m), looking along the tunnel.
  const double t_mid = 16.4;  // x ~ 20 m at 1.2 m/s from 1.5 m
  const SE3 Tc = steam.T_world_cam(t_mid);
  ASSERT_GT(Tc.translation().x(), 18.0);
  ASSERT_LT(Tc.translation().x(), 22.0);
  const int w = steam.camera.intrinsics.width, h = steam.camera.intrinsics.height;
  const double e_clear = gradientEnergy(cleanKelvin(clear, Tc), w, h);
  const double e_steam = gradientEnergy(cleanKelvin(steam, Tc), w, h);
  ASSERT_GT(e_clear, 0);
  const double want = (1 - ob.contrast_loss) * (1 - ob.contrast_loss);
  EXPECT_NEAR(e_steam / e_clear, want, 0.05 * want) << "gradient energy ratio";

  const SE3 Tl = steam.T_world_lidar(t_mid);
  const auto r_clear = sweep(clear, Tl), r_steam = sweep(steam, Tl);
  ASSERT_GT(r_clear.size(), 20000u);
  const double kept = double(r_steam.size()) / double(r_clear.size());
  EXPECT_NEAR(kept, 1 - ob.return_loss, 0.02) << r_steam.size() << " of " << r_clear.size();
  std::size_t near = 0, near_clear = 0;
  for (const auto& r : r_steam) near += r.material == -1;
  for (const auto& r : r_clear) near_clear += r.range_m < 1.0;
  EXPECT_NEAR(double(near) / double(r_steam.size()), ob.spurious, 0.02);
  for (const auto& r : r_steam)
    if (r.material == -1) {
      EXPECT_LT(r.range_m, 3.2);
    }
  EXPECT_EQ(near_clear, 0u);  // without the steam nothing is that close
}

// tunnel-blackout's NUC storm: frames freeze at each of the five listed shutter events (0.5 s each) and
// nowhere else; the plain bulkhead at the end leaves a thermal camera next to no gradient.
TEST(StressScenes, NucStormAndIsothermalWall) {
  const SimSetup s = setupFor("tunnel-blackout", "", false);
  ASSERT_EQ(s.camera.nuc_times_s.size(), 5u);
  ThermalCameraSim cam(s.scene, s.camera, 1);
  int frozen = 0, frozen_in_storm = 0;
  for (int k = 0; k < int(s.duration_s * s.camera.rate_hz); ++k) {
    const double t = k / s.camera.rate_hz;
    if (cam.frozenAt(t)) {
      ++frozen;
      frozen_in_storm += t >= 30.0 && t < 34.8;
    }
  }
  EXPECT_EQ(frozen, 75);  // 5 events x 0.5 s x 30 Hz
  EXPECT_EQ(frozen_in_storm, 75);

  const SimSetup& f = s;
  const int w = f.camera.intrinsics.width, h = f.camera.intrinsics.height;
  const SE3 end = f.T_world_cam(f.duration_s);
  EXPECT_LT(58.0 - end.translation().x(), 0.6);  // at close range
  const double e_wall = gradientEnergy(cleanKelvin(f, end), w, h);
  const double e_tunnel = gradientEnergy(cleanKelvin(f, f.T_world_cam(5.0)), w, h);
  EXPECT_LT(e_wall, 0.01 * e_tunnel) << e_wall << " vs " << e_tunnel;
}

// building-stairs: the hand-held camera climbs 3.04 m over the ramp and the stairs and pitches with the slope
// (looking up the 1:12 ramp by ~2.9 deg and up the 31 deg flight by ~18 deg at pitch_follows_slope 0.6).
TEST(StressScenes, StairsClimbWithTheWalkersPitch) {
  const SimSetup s = setupFor("building-stairs", "", false);
  const double z0 = s.T_world_cam(0).translation().z(), z1 = s.T_world_cam(s.duration_s).translation().z();
  EXPECT_NEAR(z1 - z0, 3.04, 0.05);
  double min_pitch = 0, flat_pitch = 1e9;
  for (double t = 0; t < s.duration_s; t += 0.1) {
    // Camera z axis (optical axis) elevation: positive looks up.
    const Vec3 fwd = s.T_world_cam(t).rotation().col(2);
    const double elev = std::asin(fwd.z()) * 180 / M_PI;
    min_pitch = std::min(min_pitch, -elev);
    if (t < 2.5) flat_pitch = std::min(flat_pitch, std::abs(elev));
  }
  EXPECT_LT(min_pitch, -12.0);  // looks up the stairs
  EXPECT_LT(flat_pitch, 1.5);   // level on the flat
}
