// Scenes that stress one sensor (issue 19): each scene's stated failure, shown on the simulator's own output,
// and determinism (same seed, same bytes).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "thermomap/sim/session_sim.h"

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

TEST(StressScenes, TunnelLongSameSeedGivesIdenticalBytes) {
  const std::string a = tmpDir("stress_det_a"), b = tmpDir("stress_det_b");
  for (const auto& d : {a, b}) {
    SimOptions o;
    o.scene = "tunnel-long";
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
