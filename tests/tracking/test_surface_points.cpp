// surfacePoints: the scan-to-map fallback keeps a sweep's returns on surfaces and drops a cloud's spurious near
// returns (random ranges beam to beam), near the sensor and farther out.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "thermomap/tracking/surface_points.h"

using namespace thermomap;

namespace {

// A VLP-16-like sweep (16 rings, -15..15 deg, 0.2 deg steps) inside a box room 6 x 6 x 3 m (sensor at its centre,
// 1.5 m up); with probability `clutter` a return is replaced by one at a random range in [0.5, 3] m (steam);
// `noise_m`: Gaussian range noise of the surface returns (a VLP-16's and the simulator's: 2 cm).
struct Sweep {
  LidarScan scan;
  CameraPoints points;
  std::vector<bool> spurious;
};

Sweep makeSweep(double clutter, std::uint32_t seed, double noise_m = 0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1), near(0.5, 3.0);
  std::normal_distribution<double> noise(0, 1);
  Sweep s;
  for (int ring = 0; ring < 16; ++ring) {
    const double el = (-15.0 + 2.0 * ring) * M_PI / 180.0;
    for (int b = 0; b < 1800; ++b) {
      const double az = (b + 0.5) * 0.2 * M_PI / 180.0;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      // Distance to the box walls (|x|, |y| = 3), floor (z = -1.5) and ceiling (z = 1.5).
      double t = 1e9;
      for (int a = 0; a < 3; ++a) {
        const double lim = a < 2 ? 3.0 : 1.5;
        if (std::abs(d[a]) > 1e-9) t = std::min(t, lim / std::abs(d[a]));
      }
      const bool fake = u(rng) < clutter;
      if (fake) t = near(rng);
      else t += noise_m * noise(rng);
      const Eigen::Vector3d p = t * d;
      LidarPoint lp;
      lp.x = float(p.x()), lp.y = float(p.y()), lp.z = float(p.z());
      lp.range_m = float(t);
      lp.azimuth_deg = float((b + 0.5) * 0.2);
      lp.ring = std::uint16_t(ring);
      s.scan.points.push_back(lp);
      s.points.push_back(p.cast<float>());
      s.spurious.push_back(fake);
    }
  }
  return s;
}

// Fractions of the surface and of the spurious returns that surfacePoints keeps.
void keptFractions(const Sweep& s, double& surface, double& spurious, const JointParams& P = JointParams{}) {
  const CameraPoints kept = surfacePoints(s.scan, s.points, P);
  // Kept points are a subsequence of the sweep's, in order.
  std::size_t j = 0, ns = 0, nf = 0, ks = 0, kf = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const bool k = j < kept.size() && kept[j] == s.points[i];
    if (k) ++j;
    (s.spurious[i] ? nf : ns) += 1;
    if (k) (s.spurious[i] ? kf : ks) += 1;
  }
  ASSERT_EQ(j, kept.size());
  surface = ns ? double(ks) / double(ns) : 0;
  spurious = nf ? double(kf) / double(nf) : 0;
}

}  // namespace

TEST(SurfacePoints, KeepsTheRoomAndDropsTheCloudsNearReturns) {
  double surface = 0, spurious = 0;
  keptFractions(makeSweep(0.0, 1), surface, spurious);
  EXPECT_GT(surface, 0.9);  // walls, floor and ceiling, without steam
  keptFractions(makeSweep(0.15, 2), surface, spurious);
  std::printf("steam 15 %%: kept %.3f of the surface returns, %.3f of the spurious ones\n", surface, spurious);
  EXPECT_GT(surface, 0.6);   // a spurious neighbour breaks some surface points' continuity
  EXPECT_LT(spurious, 0.05);
}

// With 2 cm of range noise, a point's ring-to-ring normals (neighbours 7-10 mm apart along the ring at 2-3 m) rarely
// agree: the near test by normals keeps a small share of the room's returns, the test by continuity along the ring
// (surface_near_continuity) nearly all, and it still drops the cloud's (docs/tracking-joint-2.md, session 14: a
// corridor's LiDAR-carried frames kept 16 % of their near returns).
TEST(SurfacePoints, NearContinuityKeepsNoisyWallsAndDropsTheCloud) {
  JointParams cont;
  cont.surface_near_continuity = true;
  double by_normals = 0, by_continuity = 0, spurious = 0;
  keptFractions(makeSweep(0.0, 5, 0.02), by_normals, spurious);
  keptFractions(makeSweep(0.0, 5, 0.02), by_continuity, spurious, cont);
  std::printf("2 cm noise: kept %.3f of the room by normals, %.3f by continuity\n", by_normals, by_continuity);
  EXPECT_LT(by_normals, 0.5);
  EXPECT_GT(by_continuity, 0.9);
  keptFractions(makeSweep(0.15, 6, 0.02), by_continuity, spurious, cont);
  std::printf("2 cm noise, steam 15 %%: kept %.3f of the surface returns, %.3f of the spurious ones\n", by_continuity,
              spurious);
  EXPECT_GT(by_continuity, 0.6);
  EXPECT_LT(spurious, 0.05);
}

TEST(SurfacePoints, AllPointsWhenTheyDoNotMatchTheScan) {
  Sweep s = makeSweep(0.0, 3);
  s.points.pop_back();
  EXPECT_EQ(surfacePoints(s.scan, s.points, JointParams{}).size(), s.points.size());
}

// A cloud without rings (a depth camera's points, a LiDAR driver that gives none) has no ring neighbours to test:
// all of it is kept, not dropped as discontinuous (the tracker test's synthetic room had lost most of its points).
TEST(SurfacePoints, AllPointsOfACloudWithoutRings) {
  Sweep s = makeSweep(0.0, 4);
  for (auto& lp : s.scan.points) lp.ring = 0;
  EXPECT_EQ(surfacePoints(s.scan, s.points, JointParams{}).size(), s.points.size());
}
