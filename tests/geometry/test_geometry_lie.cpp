// SO(3)/SE(3): exp/log round trips (including angles near 0 and near pi), Jacobians against central
// differences, adjoint identities, interpolation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "thermomap/geometry/se3.h"

using namespace thermomap;

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix4d hat6(const Vec6& xi) {
  Eigen::Matrix4d X = Eigen::Matrix4d::Zero();
  X.block<3, 3>(0, 0) = hat(xi.head<3>());
  X.block<3, 1>(0, 3) = xi.tail<3>();
  return X;
}

std::vector<Vec3> testRotationVectors() {
  std::vector<Vec3> out;
  const Vec3 axis = Vec3(0.3, -0.5, 0.8).normalized();
  for (double a : {0.0, 1e-12, 1e-8, 1e-5, 1e-3, 0.0099, 0.0101, 0.049, 0.051, 0.3, 1.0, 2.0, 3.0, kPi - 1e-3,
                   kPi - 1e-6, kPi - 1e-9})
    out.push_back(a * axis);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.7, 1.7);
  for (int i = 0; i < 20; ++i) out.push_back(Vec3(u(rng), u(rng), u(rng)));
  return out;
}

std::vector<Vec6> testTwists() {
  std::vector<Vec6> out;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (const Vec3& w : testRotationVectors()) {
    Vec6 xi;
    xi << w, Vec3(u(rng), u(rng), u(rng));
    out.push_back(xi);
  }
  return out;
}

template <typename M1, typename M2>
double maxAbsDiff(const M1& a, const M2& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

}  // namespace

TEST(SO3, HatVee) {
  const Vec3 w(0.2, -1.5, 3.0), p(4.0, 5.0, -6.0);
  EXPECT_LT(maxAbsDiff(hat(w) * p, w.cross(p)), 1e-15);
  EXPECT_LT(maxAbsDiff(vee(hat(w)), w), 1e-15);
  EXPECT_LT(maxAbsDiff(hat(w).transpose(), -hat(w)), 1e-15);
}

TEST(SO3, ExpMatchesAngleAxisAndMatrixExponential) {
  for (const Vec3& w : testRotationVectors()) {
    const Mat3 R = SO3::exp(w).matrix();
    const Mat3 Rexp = hat(w).exp();
    EXPECT_LT(maxAbsDiff(R, Rexp), 1e-13) << w.transpose();
    EXPECT_LT(maxAbsDiff(R * R.transpose(), Mat3::Identity()), 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  }
}

TEST(SO3, ExpLogRoundTrip) {
  for (const Vec3& w : testRotationVectors()) {
    const Vec3 back = SO3::exp(w).log();
    // Relative precision: the rotation vector comes back to ~1e-15 of its size, also for tiny angles.
    EXPECT_LT(maxAbsDiff(back, w), 1e-12 * std::max(1.0, w.norm()) + 1e-15 * w.norm()) << w.transpose();
    if (w.norm() > 0 && w.norm() < 1e-6) {
      EXPECT_LT((back - w).norm() / w.norm(), 1e-12);
    }
  }
}

TEST(SO3, LogNearPiFromMatrix) {
  // Rotation matrices (not quaternions) near pi: the trace formula loses the axis there; the
  // quaternion route must not.
  const Vec3 axis = Vec3(-0.2, 0.9, 0.4).normalized();
  for (double a : {kPi - 1e-4, kPi - 1e-7, kPi - 1e-10, kPi}) {
    const Mat3 R = Eigen::AngleAxisd(a, axis).toRotationMatrix();
    const Vec3 w = SO3(R).log();
    EXPECT_NEAR(w.norm(), a, 1e-9) << a;
    // At exactly pi, +axis and -axis are the same rotation.
    EXPECT_NEAR(std::abs(w.normalized().dot(axis)), 1.0, 1e-9) << a;
    EXPECT_LT(maxAbsDiff(SO3::exp(w).matrix(), R), 1e-12) << a;
  }
  // log always returns an angle in [0, pi].
  const Vec3 w = SO3::exp((kPi + 0.5) * axis).log();
  EXPECT_NEAR(w.norm(), kPi - 0.5, 1e-12);
  EXPECT_NEAR(w.normalized().dot(axis), -1.0, 1e-12);
}

TEST(SO3, RPY) {
  const double roll = 0.3, pitch = -0.7, yaw = 2.1;
  const Mat3 expected = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                         Eigen::AngleAxisd(roll, Vec3::UnitX()))
                            .toRotationMatrix();
  const SO3 R = SO3::fromRPY(roll, pitch, yaw);
  EXPECT_LT(maxAbsDiff(R.matrix(), expected), 1e-15);
  const Vec3 rpy = R.toRPY();
  EXPECT_NEAR(rpy.x(), roll, 1e-12);
  EXPECT_NEAR(rpy.y(), pitch, 1e-12);
  EXPECT_NEAR(rpy.z(), yaw, 1e-12);
  // Gimbal lock: angles are not unique, the rotation must still be.
  const SO3 L = SO3::fromRPY(0.4, kPi / 2, -0.3);
  const Vec3 l = L.toRPY();
  EXPECT_LT(maxAbsDiff(SO3::fromRPY(l.x(), l.y(), l.z()).matrix(), L.matrix()), 1e-7);
}

TEST(SO3, RightAndLeftJacobiansMatchNumeric) {
  const double h = 1e-6;
  for (const Vec3& w : testRotationVectors()) {
    if (w.norm() > 3.0) continue;  // numeric log wraps near pi
    const SO3 R = SO3::exp(w);
    Mat3 Jr_num, Jl_num;
    for (int i = 0; i < 3; ++i) {
      const Vec3 d = Vec3::Unit(i) * h;
      const SO3 Rp = SO3::exp(w + d), Rm = SO3::exp(w - d);
      Jr_num.col(i) = ((R.inverse() * Rp).log() - (R.inverse() * Rm).log()) / (2 * h);
      Jl_num.col(i) = ((Rp * R.inverse()).log() - (Rm * R.inverse()).log()) / (2 * h);
    }
    EXPECT_LT(maxAbsDiff(SO3::rightJacobian(w), Jr_num), 1e-8) << w.transpose();
    EXPECT_LT(maxAbsDiff(SO3::leftJacobian(w), Jl_num), 1e-8) << w.transpose();
  }
}

TEST(SO3, JacobianInversesAreClosedFormInverses) {
  for (const Vec3& w : testRotationVectors()) {
    EXPECT_LT(maxAbsDiff(SO3::rightJacobian(w) * SO3::rightJacobianInverse(w), Mat3::Identity()), 1e-11)
        << w.transpose();
    EXPECT_LT(maxAbsDiff(SO3::leftJacobian(w) * SO3::leftJacobianInverse(w), Mat3::Identity()), 1e-11)
        << w.transpose();
  }
}

TEST(SE3, ExpMatchesMatrixExponential) {
  for (const Vec6& xi : testTwists()) {
    const Eigen::Matrix4d T = SE3::exp(xi).matrix();
    EXPECT_LT(maxAbsDiff(T, Eigen::Matrix4d(hat6(xi).exp())), 1e-12) << xi.transpose();
  }
}

TEST(SE3, ExpLogRoundTrip) {
  for (const Vec6& xi : testTwists()) {
    const Vec6 back = SE3::exp(xi).log();
    EXPECT_LT(maxAbsDiff(back, xi), 1e-9) << xi.transpose();
  }
  // Pure translation and identity.
  Vec6 t;
  t << 0, 0, 0, 1.5, -2.0, 0.25;
  EXPECT_LT(maxAbsDiff(SE3::exp(t).translation(), t.tail<3>()), 1e-15);
  EXPECT_LT(SE3().log().norm(), 1e-15);
}

TEST(SE3, GroupOperations) {
  const SE3 a = SE3::fromXYZRPY(1, 2, 3, 0.1, -0.2, 0.3);
  const SE3 b = SE3::fromXYZRPY(-0.5, 0.4, 2.0, 1.0, 0.5, -2.0);
  EXPECT_LT(maxAbsDiff((a * b).matrix(), a.matrix() * b.matrix()), 1e-14);
  EXPECT_LT(maxAbsDiff((a * a.inverse()).matrix(), Eigen::Matrix4d::Identity()), 1e-14);
  const Vec3 p(0.3, -4, 9);
  EXPECT_LT(maxAbsDiff(a * p, (a.matrix() * p.homogeneous()).head<3>()), 1e-14);
  EXPECT_LT(maxAbsDiff(SE3(a.matrix()).matrix(), a.matrix()), 1e-14);
  EXPECT_LT(maxAbsDiff(a.translation(), Vec3(1, 2, 3)), 0.0 + 1e-15);
}

TEST(SE3, AdjointIdentity) {
  const std::vector<SE3> poses = {SE3::fromXYZRPY(1, 2, 3, 0.1, -0.2, 0.3),
                                  SE3::fromXYZRPY(-5, 0.4, 2.0, 2.5, 0.5, -2.0), SE3()};
  for (const SE3& T : poses) {
    for (const Vec6& xi : testTwists()) {
      if (xi.head<3>().norm() > 3.0) continue;
      const SE3 lhs = T * SE3::exp(xi) * T.inverse();
      const SE3 rhs = SE3::exp(T.adjoint() * xi);
      EXPECT_LT(maxAbsDiff(lhs.matrix(), rhs.matrix()), 1e-11);
      // The same identity at the Lie algebra level: T hat(xi) T^-1 = hat(Ad xi).
      EXPECT_LT(maxAbsDiff(T.matrix() * hat6(xi) * T.inverse().matrix(), hat6(T.adjoint() * xi)), 1e-12);
    }
    EXPECT_LT(maxAbsDiff(T.inverse().adjoint(), Mat6(T.adjoint().inverse())), 1e-12);
  }
  const SE3 a = poses[0], b = poses[1];
  EXPECT_LT(maxAbsDiff((a * b).adjoint(), a.adjoint() * b.adjoint()), 1e-12);
}

TEST(SE3, JacobiansMatchNumeric) {
  const double h = 1e-6;
  for (const Vec6& xi : testTwists()) {
    if (xi.head<3>().norm() > 3.0) continue;
    const SE3 T = SE3::exp(xi);
    Mat6 Jr_num, Jl_num;
    for (int i = 0; i < 6; ++i) {
      const Vec6 d = Vec6::Unit(i) * h;
      const SE3 Tp = SE3::exp(xi + d), Tm = SE3::exp(xi - d);
      Jr_num.col(i) = ((T.inverse() * Tp).log() - (T.inverse() * Tm).log()) / (2 * h);
      Jl_num.col(i) = ((Tp * T.inverse()).log() - (Tm * T.inverse()).log()) / (2 * h);
    }
    EXPECT_LT(maxAbsDiff(SE3::rightJacobian(xi), Jr_num), 1e-7) << xi.transpose();
    EXPECT_LT(maxAbsDiff(SE3::leftJacobian(xi), Jl_num), 1e-7) << xi.transpose();
    EXPECT_LT(maxAbsDiff(SE3::rightJacobian(xi) * SE3::rightJacobianInverse(xi), Mat6::Identity()), 1e-10);
    EXPECT_LT(maxAbsDiff(SE3::leftJacobian(xi) * SE3::leftJacobianInverse(xi), Mat6::Identity()), 1e-10);
  }
}

// Threshold-agnostic reference: J_l = sum_n ad^n / (n+1)!, J_r = sum_n (-ad)^n / (n+1)!, with
// ad = [W 0; V W] in [w, v] ordering. Converges fast for |xi| < pi; exercises both sides of every
// small-angle switch in the closed forms.
TEST(SE3, JacobiansMatchPowerSeriesOverAnglesSweep) {
  std::mt19937 rng(21);
  std::normal_distribution<double> n01;
  for (int k = 0; k <= 80; ++k) {
    const double angle = 1e-6 * std::pow((kPi - 1e-6) / 1e-6, k / 80.0);
    const Vec3 w = Vec3(n01(rng), n01(rng), n01(rng)).normalized() * angle;
    const Vec3 v(n01(rng), n01(rng), n01(rng));
    Vec6 xi;
    xi << w, v;
    Mat6 ad = Mat6::Zero();
    ad.block<3, 3>(0, 0) = hat(w);
    ad.block<3, 3>(3, 0) = hat(v);
    ad.block<3, 3>(3, 3) = hat(w);
    Mat6 Jl = Mat6::Zero(), Jr = Mat6::Zero(), termL = Mat6::Identity(), termR = Mat6::Identity();
    Mat3 jl = Mat3::Zero(), jl_term = Mat3::Identity();
    for (int i = 0; i < 60; ++i) {
      Jl += termL;
      Jr += termR;
      jl += jl_term;
      termL = termL * ad / double(i + 2);
      termR = -termR * ad / double(i + 2);
      jl_term = jl_term * hat(w) / double(i + 2);
    }
    EXPECT_LT(maxAbsDiff(SE3::leftJacobian(xi), Jl), 1e-13) << "angle " << angle;
    EXPECT_LT(maxAbsDiff(SE3::rightJacobian(xi), Jr), 1e-13) << "angle " << angle;
    EXPECT_LT(maxAbsDiff(SO3::leftJacobian(w), jl), 1e-14) << "angle " << angle;
    EXPECT_LT(maxAbsDiff(SO3::leftJacobianInverse(w) * jl, Mat3::Identity()), 1e-13) << "angle " << angle;
    EXPECT_LT(maxAbsDiff(SE3::exp(xi).matrix(), Eigen::Matrix4d(hat6(xi).exp())), 1e-13) << "angle " << angle;
    EXPECT_LT(maxAbsDiff(SE3::exp(xi).log(), xi), 1e-12) << "angle " << angle;
  }
}

TEST(SE3, LeftPerturbationFirstOrder) {
  // exp(xi + d) ~= exp(Jl d) exp(xi): the second-order remainder shrinks 4x when d halves.
  Vec6 xi;
  xi << 0.4, -0.9, 1.3, 2.0, -1.0, 0.5;
  Vec6 d;
  d << 1, -2, 0.5, 3, 1, -1;
  double prev = 0;
  for (double s : {1e-2, 5e-3}) {
    const SE3 exact = SE3::exp(xi + s * d);
    const SE3 approx = SE3::exp(SE3::leftJacobian(xi) * (s * d)) * SE3::exp(xi);
    const double err = (exact.inverse() * approx).log().norm();
    if (prev > 0) {
      EXPECT_NEAR(prev / err, 4.0, 0.2);
    }
    prev = err;
  }
}

TEST(SE3, InterpolateEndpointsAndMidpoint) {
  const SE3 a = SE3::fromXYZRPY(1, 2, 3, 0.1, -0.2, 0.3);
  const SE3 b = SE3::fromXYZRPY(-2, 0.4, 5.0, 1.0, 0.5, -1.0);
  EXPECT_LT(maxAbsDiff(SE3::interpolate(a, b, 0.0).matrix(), a.matrix()), 1e-14);
  EXPECT_LT(maxAbsDiff(SE3::interpolate(a, b, 1.0).matrix(), b.matrix()), 1e-12);
  const SE3 m = SE3::interpolate(a, b, 0.5);
  // The midpoint splits the geodesic in two equal relative motions.
  EXPECT_LT(maxAbsDiff((a.inverse() * m).matrix(), (m.inverse() * b).matrix()), 1e-12);
  EXPECT_NEAR((a.inverse() * m).log().norm(), 0.5 * (a.inverse() * b).log().norm(), 1e-12);
  // Pure translation: the midpoint is the average position; pure rotation about z: half the angle.
  const SE3 ta(SO3(), Vec3(0, 0, 0)), tb(SO3(), Vec3(2, -4, 6));
  EXPECT_LT(maxAbsDiff(SE3::interpolate(ta, tb, 0.5).translation(), Vec3(1, -2, 3)), 1e-14);
  const SE3 rb(SO3::exp(Vec3(0, 0, 1.2)), Vec3::Zero());
  EXPECT_LT(maxAbsDiff(SE3::interpolate(SE3(), rb, 0.5).so3().log(), Vec3(0, 0, 0.6)), 1e-14);
}
