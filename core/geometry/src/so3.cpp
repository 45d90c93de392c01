#include "thermomap/geometry/so3.h"

#include <cmath>

namespace thermomap {

namespace {
// Below this angle the closed forms lose digits to cancellation; their Taylor series (to theta^6)
// are exact to double precision there.
constexpr double kSmallAngle = 1e-2;
}  // namespace

Mat3 hat(const Vec3& w) {
  Mat3 W;
  W << 0, -w.z(), w.y(),  //
      w.z(), 0, -w.x(),   //
      -w.y(), w.x(), 0;
  return W;
}

Vec3 vee(const Mat3& W) { return Vec3(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1)) * 0.5; }

SO3 SO3::exp(const Vec3& w) {
  const double theta2 = w.squaredNorm();
  const double theta = std::sqrt(theta2);
  double real, imag_factor;  // q = [cos(theta/2), sin(theta/2)/theta * w]
  if (theta < kSmallAngle) {
    const double t4 = theta2 * theta2;
    real = 1.0 - theta2 / 8.0 + t4 / 384.0 - t4 * theta2 / 46080.0;
    imag_factor = 0.5 - theta2 / 48.0 + t4 / 3840.0 - t4 * theta2 / 645120.0;
  } else {
    real = std::cos(0.5 * theta);
    imag_factor = std::sin(0.5 * theta) / theta;
  }
  return SO3(Eigen::Quaterniond(real, imag_factor * w.x(), imag_factor * w.y(), imag_factor * w.z()));
}

Vec3 SO3::log() const {
  // Work on the hemisphere w >= 0 so the angle is in [0, pi]; atan2 stays accurate near 0 and near pi,
  // unlike acos(w) or the matrix trace formula.
  Eigen::Quaterniond q = q_;
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Vec3 v = q.vec();
  const double n = v.norm();
  const double w = q.w();
  double factor;  // rotation vector = factor * v
  if (n < kSmallAngle * 0.5 * w) {
    // angle = 2 atan(n / w): factor = 2/w (1 - n^2/(3 w^2) + n^4/(5 w^4) - ...)
    const double r2 = (n * n) / (w * w);
    factor = 2.0 / w * (1.0 - r2 / 3.0 + r2 * r2 / 5.0 - r2 * r2 * r2 / 7.0);
  } else {
    factor = 2.0 * std::atan2(n, w) / n;
  }
  return factor * v;
}

SO3 SO3::fromRPY(double roll, double pitch, double yaw) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                               Eigen::AngleAxisd(roll, Vec3::UnitX());
  return SO3(q);
}

Vec3 SO3::toRPY() const {
  const Mat3 R = matrix();
  // R = Rz(yaw) Ry(pitch) Rx(roll): R20 = -sin(pitch), R21 = cos(pitch) sin(roll), R22 = cos(pitch) cos(roll),
  // R10 = cos(pitch) sin(yaw), R00 = cos(pitch) cos(yaw).
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  double roll, yaw;
  if (std::hypot(R(0, 0), R(1, 0)) < 1e-12) {
    // Gimbal lock: only roll -/+ yaw is defined; report yaw = 0.
    yaw = 0.0;
    roll = std::atan2(-R(1, 2), R(1, 1));
  } else {
    roll = std::atan2(R(2, 1), R(2, 2));
    yaw = std::atan2(R(1, 0), R(0, 0));
  }
  return Vec3(roll, pitch, yaw);
}

Mat3 SO3::rightJacobian(const Vec3& w) {
  // Jr = I - (1 - cos t)/t^2 W + (t - sin t)/t^3 W^2
  const double t2 = w.squaredNorm();
  const double t = std::sqrt(t2);
  double a, b;
  if (t < kSmallAngle) {
    const double t4 = t2 * t2;
    a = 0.5 - t2 / 24.0 + t4 / 720.0 - t4 * t2 / 40320.0;
    b = 1.0 / 6.0 - t2 / 120.0 + t4 / 5040.0 - t4 * t2 / 362880.0;
  } else {
    const double sh = std::sin(0.5 * t);
    a = 2.0 * sh * sh / t2;  // (1 - cos t) / t^2 without the cancellation of 1 - cos
    b = (t - std::sin(t)) / (t2 * t);
  }
  const Mat3 W = hat(w);
  return Mat3::Identity() - a * W + b * W * W;
}

Mat3 SO3::rightJacobianInverse(const Vec3& w) {
  // Jr^-1 = I + 1/2 W + (1/t^2 - (1 + cos t)/(2 t sin t)) W^2 (singular at t = 2 pi, never reached
  // for angles from log(), which are <= pi).
  const double t2 = w.squaredNorm();
  const double t = std::sqrt(t2);
  double c;
  if (t < kSmallAngle) {
    const double t4 = t2 * t2;
    c = 1.0 / 12.0 + t2 / 720.0 + t4 / 30240.0 + t4 * t2 / 1209600.0;
  } else {
    // (1 + cos t) / sin t = cot(t/2): the half-angle form stays exact near t = pi, where
    // 1 + cos t and sin t both vanish.
    c = 1.0 / t2 - std::cos(0.5 * t) / (2.0 * t * std::sin(0.5 * t));
  }
  const Mat3 W = hat(w);
  return Mat3::Identity() + 0.5 * W + c * W * W;
}

}  // namespace thermomap
