#include "thermomap/geometry/se3.h"

#include <cmath>

namespace thermomap {

namespace {

// The off-diagonal block Q(w, v) of the SE(3) left Jacobian (Barfoot, State Estimation for Robotics,
// eq. 7.86), written for [w, v] ordering: Jl = [Jl(w), 0; Q(w, v), Jl(w)].
Mat3 leftJacobianQ(const Vec3& w, const Vec3& v) {
  const double t2 = w.squaredNorm();
  const double t = std::sqrt(t2);
  double a, b, c;
  if (t < 0.05) {
    const double t4 = t2 * t2;
    a = 1.0 / 6.0 - t2 / 120.0 + t4 / 5040.0 - t4 * t2 / 362880.0;
    b = 1.0 / 24.0 - t2 / 720.0 + t4 / 40320.0 - t4 * t2 / 3628800.0;
    c = 1.0 / 120.0 - t2 / 2520.0 + t4 / 120960.0 - t4 * t2 / 9979200.0;
  } else {
    const double s = std::sin(t), co = std::cos(t);
    a = (t - s) / (t2 * t);
    b = (t2 + 2.0 * co - 2.0) / (2.0 * t2 * t2);
    c = (2.0 * t - 3.0 * s + t * co) / (2.0 * t2 * t2 * t);
  }
  const Mat3 W = hat(w);
  const Mat3 V = hat(v);
  const Mat3 WV = W * V;
  const Mat3 VW = V * W;
  const Mat3 WVW = WV * W;
  return 0.5 * V + a * (WV + VW + WVW) + b * (W * WV + VW * W - 3.0 * WVW) + c * (WVW * W + W * WVW);
}

}  // namespace

SE3 SE3::exp(const Vec6& xi) {
  const Vec3 w = xi.head<3>();
  const Vec3 v = xi.tail<3>();
  return SE3(SO3::exp(w), SO3::leftJacobian(w) * v);
}

Vec6 SE3::log() const {
  const Vec3 w = R_.log();
  Vec6 xi;
  xi.head<3>() = w;
  xi.tail<3>() = SO3::leftJacobianInverse(w) * t_;
  return xi;
}

SE3 SE3::fromXYZRPY(double x, double y, double z, double roll, double pitch, double yaw) {
  return SE3(SO3::fromRPY(roll, pitch, yaw), Vec3(x, y, z));
}

Eigen::Matrix4d SE3::matrix() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 3>(0, 0) = R_.matrix();
  T.block<3, 1>(0, 3) = t_;
  return T;
}

SE3 SE3::inverse() const {
  const SO3 Ri = R_.inverse();
  return SE3(Ri, -(Ri * t_));
}

Mat6 SE3::adjoint() const {
  // T exp([w, v]) T^-1 = exp([R w, R v + t x (R w)])
  const Mat3 R = R_.matrix();
  Mat6 A = Mat6::Zero();
  A.block<3, 3>(0, 0) = R;
  A.block<3, 3>(3, 0) = hat(t_) * R;
  A.block<3, 3>(3, 3) = R;
  return A;
}

Mat6 SE3::rightJacobian(const Vec6& xi) {
  // Jr(xi) = Jl(-xi)
  const Vec3 w = -xi.head<3>();
  const Vec3 v = -xi.tail<3>();
  const Mat3 J = SO3::leftJacobian(w);
  Mat6 out = Mat6::Zero();
  out.block<3, 3>(0, 0) = J;
  out.block<3, 3>(3, 0) = leftJacobianQ(w, v);
  out.block<3, 3>(3, 3) = J;
  return out;
}

SE3 SE3::interpolate(const SE3& a, const SE3& b, double s) {
  const Vec6 d = (a.inverse() * b).log();
  return a * SE3::exp(s * d);
}

}  // namespace thermomap
