// LiDAR point-to-plane alignment and the fixed-pattern estimate, on synthetic data with known answers.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>

#include "thermomap/tracking/fixed_pattern.h"
#include "thermomap/tracking/lidar_icp.h"

using namespace thermomap;

namespace {

// Rings of a 16-beam LiDAR at `origin` inside an axis-aligned corridor junction: walls at y = +-1.1, floor
// z = -1.5, ceiling z = 1.2, an end wall at x = 12 and a side opening (no wall at y = +1.1 for 4 < x < 6, a
// wall at y = 3 behind it). Points are in the sensor frame (x forward).
CameraPoints scanRoom(const Eigen::Vector3d& origin, double yaw, std::mt19937& rng, double noise) {
  std::normal_distribution<double> n(0, noise);
  CameraPoints out;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int ring = 0; ring < 16; ++ring) {
    const double el = (-15.0 + 2.0 * ring) * M_PI / 180.0;
    for (int k = 0; k < 900; ++k) {
      const double az = k * 2 * M_PI / 900;
      const Eigen::Vector3d d = R * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double best = 1e9;
      auto hit = [&](int axis, double plane, auto inside) {
        if (std::abs(d[axis]) < 1e-9) return;
        const double t = (plane - origin[axis]) / d[axis];
        if (t <= 0.1 || t >= best) return;
        const Eigen::Vector3d p = origin + t * d;
        if (inside(p)) best = t;
      };
      auto any = [](const Eigen::Vector3d&) { return true; };
      hit(1, -1.1, any);
      hit(1, 1.1, [](const Eigen::Vector3d& p) { return p.x() < 4 || p.x() > 6; });
      hit(1, 3.0, [](const Eigen::Vector3d& p) { return p.x() >= 4 && p.x() <= 6; });
      hit(0, 4.0, [](const Eigen::Vector3d& p) { return p.y() > 1.1; });
      hit(0, 6.0, [](const Eigen::Vector3d& p) { return p.y() > 1.1; });
      hit(2, -1.5, any);
      hit(2, 1.2, any);
      hit(0, 12.0, any);
      hit(0, -8.0, any);
      if (best > 1e8) continue;
      const Eigen::Vector3d p = R.transpose() * ((origin + best * d) - origin) + d.transpose().normalized().transpose() * 0;
      const Eigen::Vector3d pn = p + p.normalized() * n(rng);
      out.push_back(pn.cast<float>());
    }
  }
  return out;
}

}  // namespace

TEST(LidarIcp, RecoversKnownMotionInACorridor) {
  std::mt19937 rng(3);
  const Eigen::Vector3d o1(0, 0, 0), o2(0.45, -0.08, 0.02);
  const double yaw1 = 0, yaw2 = 3.0 * M_PI / 180;
  const CameraPoints target = scanRoom(o1, yaw1, rng, 0.01);
  const CameraPoints source = scanRoom(o2, yaw2, rng, 0.01);
  // T_target_source: source-frame point -> target frame.
  const SE3 truth(SO3::exp(Vec3(0, 0, yaw2 - yaw1)), o2 - o1);
  LidarIcpParams P;
  LidarPlaneMap planes(target, P);
  ASSERT_GT(planes.planes(), 50u);
  const LidarIcpResult r = alignToPlanes(planes, source, SE3(), P);
  ASSERT_TRUE(r.ok);
  const SE3 err = truth.inverse() * r.T_target_source;
  // A VLP-16 in a corridor sees the floor and ceiling only as single rings (lines, no planes): height is the
  // weakly observed direction. The result must say so through its information matrix, and be exact in the rest.
  const Mat6 C = r.information.inverse();
  const double sd_x = std::sqrt(C(3, 3)), sd_y = std::sqrt(C(4, 4)), sd_z = std::sqrt(C(5, 5));
  EXPECT_LT(std::abs(err.translation().x()), 0.01) << err.log().transpose();
  EXPECT_LT(std::abs(err.translation().y()), 0.01) << err.log().transpose();
  EXPECT_LT(std::abs(err.so3().log().z()) * 180 / M_PI, 0.1);  // yaw
  EXPECT_GT(sd_z, 3 * std::max(sd_x, sd_y)) << sd_x << " " << sd_y << " " << sd_z;
  EXPECT_GT(r.matched, r.used / 2);
}

TEST(LidarIcp, TooFewPointsIsNotOk) {
  CameraPoints few(10, Eigen::Vector3f(1, 2, 3));
  LidarIcpParams P;
  LidarPlaneMap planes(few, P);
  EXPECT_FALSE(alignToPlanes(planes, few, SE3(), P).ok);
}

TEST(FixedPattern, LearnsTheSensorPatternFromAMovingScene) {
  const int W = 96, H = 80;
  std::mt19937 rng(5);
  std::normal_distribution<float> n(0, 1);
  std::vector<float> fpn(std::size_t(W) * H);
  for (auto& v : fpn) v = 2.0f * n(rng);
  FixedPatternParams P;
  P.enabled = true;
  P.warmup_updates = 5;
  FixedPatternEstimator est(P);
  std::vector<float> img(fpn.size());
  for (int f = 0; f < 200; ++f) {
    // A textured scene that moves 3 px per frame, plus the fixed pattern, plus temporal noise.
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const double u = x + 3.0 * f;
        const float scene = float(8000 + 40 * std::sin(u * 0.3) * std::cos(y * 0.21) + 25 * ((int(u) / 7 + y / 9) % 2));
        img[std::size_t(y) * W + x] = scene + fpn[std::size_t(y) * W + x] + n(rng);
      }
    est.update(img.data(), W, H);
  }
  ASSERT_TRUE(est.ready());
  // Correlation of the estimate with the true (high-passed) pattern away from the border.
  double sxy = 0, sxx = 0, syy = 0;
  for (int y = 3; y < H - 3; ++y)
    for (int x = 3; x < W - 3; ++x) {
      const double a = est.estimate()[std::size_t(y) * W + x], b = fpn[std::size_t(y) * W + x];
      sxy += a * b;
      sxx += a * a;
      syy += b * b;
    }
  EXPECT_GT(sxy / std::sqrt(sxx * syy), 0.85);
  // Applying it removes most of the pattern from a flat frame.
  std::vector<float> flat(fpn.size());
  for (std::size_t i = 0; i < flat.size(); ++i) flat[i] = 8000 + fpn[i];
  est.apply(flat.data(), W, H);
  double before = 0, after = 0;
  for (int y = 3; y < H - 3; ++y)
    for (int x = 3; x < W - 3; ++x) {
      const std::size_t i = std::size_t(y) * W + x;
      before += double(fpn[i]) * fpn[i];
      const double m = flat[i] - 8000;
      after += m * m;
    }
  EXPECT_LT(after, 0.3 * before);
}
