// The LiDAR-carried frames' sweep-only solve (solveGeometry against a NearestPlaneMap, as Tracker's
// alignGeometryOnly runs it) at a standstill in a tall hall: the walls are near and dense, the floor and ceiling
// are seen only far behind, at grazing angles (building-stairs' upper floor, docs/tracking-joint-2.md, session 15).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "thermomap/tracking/joint_alignment.h"
#include "thermomap/tracking/nearest_plane_map.h"

using namespace thermomap;

namespace {

// The hall in the sensor's frame (z up): the end wall 4 m ahead (x), the side walls 2.5 m away (y), the floor
// 1.6 m below and the ceiling 2.86 m above, and 30 m of hall behind.
constexpr double kMin[3] = {-30.0, -2.5, -1.6}, kMax[3] = {4.0, 2.5, 2.86};

// A VLP-16-like sweep (16 rings, -15..15 deg, 0.2 deg steps) from the sensor at `origin`, with Gaussian range noise.
CameraPoints sweep(const Vec3& origin, std::uint32_t seed, double noise_m = 0.02) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0, 1);
  CameraPoints out;
  for (int ring = 0; ring < 16; ++ring) {
    const double el = (-15.0 + 2.0 * ring) * M_PI / 180.0;
    for (int b = 0; b < 1800; ++b) {
      const double az = (b + 0.5) * 0.2 * M_PI / 180.0;
      const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double t = 1e9;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12) continue;
        const double ta = ((d[a] > 0 ? kMax[a] : kMin[a]) - origin[a]) / d[a];
        if (ta > 0) t = std::min(t, ta);
      }
      t += noise_m * n01(rng);
      out.push_back((t * d).cast<float>());
    }
  }
  return out;
}

// The carried frame's solve as alignGeometryOnly sets it up: the map of 15 sweeps taken where the rig stands
// (the truth: identity), the query sweep from there too, the prediction and the motion prior's centre `pred_up_m`
// above the truth (a motion model that extrapolated an earlier correction), the prior 0.5 m/s and 30 deg/s over a
// 30 Hz frame. Returns the solved height's error (m).
double carriedHeightError(double pred_up_m, double wide_m) {
  JointParams P;
  CameraPoints map_points;
  for (std::uint32_t s = 0; s < 15; ++s) {
    const CameraPoints one = sweep(Vec3::Zero(), 100 + s);
    map_points.insert(map_points.end(), one.begin(), one.end());
  }
  const NearestPlaneMap map(map_points, P.nearest);
  std::vector<Eigen::Vector3d> q, n;
  sweepQueryPointsNearest(sweep(Vec3::Zero(), 7), P, 0.5, 100.0, q, n);
  GeometricTerm geo(map, q, n, P);
  const double dt = 1.0 / 30, sw = 30.0 * M_PI / 180.0 * dt, sv = 0.5 * dt;
  Mat6 motion = Mat6::Zero();
  for (int k = 0; k < 3; ++k) {
    motion(k, k) = 1.0 / (sw * sw);
    motion(k + 3, k + 3) = 1.0 / (sv * sv);
  }
  // X is T_cur_map: the rig `pred_up_m` higher is X = exp(-up) (a point's coordinates drop by as much).
  Vec6 e = Vec6::Zero();
  e(5) = -pred_up_m;
  const SE3 X_pred = SE3::exp(e);
  const GeometrySolve gs = solveGeometryCarried(geo, X_pred, X_pred, motion, P.icp_iterations, 1e-3, wide_m);
  EXPECT_TRUE(gs.ok);
  return -gs.X.translation().z();
}

}  // namespace

TEST(CarriedSolve, WideFirstPassBringsTheHeightBackFromAnOffPrediction) {
  const double wide = JointParams{}.geometry_only_wide_m;  // the default first pass
  ASSERT_GT(wide, 0.0);
  // With the prediction on the truth, or a few centimetres off, both solves find the height.
  for (const double off : {0.0, 0.05}) {
    EXPECT_LT(std::abs(carriedHeightError(off, 0.0)), 0.01);
    EXPECT_LT(std::abs(carriedHeightError(off, wide)), 0.01);
  }
  for (const double off : {0.12, -0.12, 0.15}) {
    const double narrow_err = carriedHeightError(off, 0.0), wide_err = carriedHeightError(off, wide);
    std::printf("prediction %+.2f m off in height: solved %+.3f m off with the scale's cut-off alone, %+.3f m with "
                "the %.2f m first pass\n", off, narrow_err, wide_err, wide);
    // The scale (the walls' centimetre residuals) cuts the far floor and ceiling off once the prediction is more
    // than ~10 cm off in height: the sweep no longer measures it and the height stays at the prediction.
    EXPECT_GT(std::abs(narrow_err), 0.5 * std::abs(off));
    // The wide first pass keeps them, and the height comes back.
    EXPECT_LT(std::abs(wide_err), 0.02);
  }
}
