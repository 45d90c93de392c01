#pragma once
// SE(3) on Eigen. Tangent ordering follows the paper: xi = [w, v] (rotation first, then translation),
// T = exp(xi) with exp([w, v]) = [exp(w), Jl(w) v; 0, 1]. Perturbations are applied on the left,
// T' = exp(dxi) * T, as in the paper's eq. (Tnm).
#include "thermomap/geometry/so3.h"

namespace thermomap {

class SE3 {
 public:
  SE3() : t_(Vec3::Zero()) {}
  SE3(const SO3& R, const Vec3& t) : R_(R), t_(t) {}
  explicit SE3(const Eigen::Matrix4d& T) : R_(Mat3(T.block<3, 3>(0, 0))), t_(T.block<3, 1>(0, 3)) {}

  static SE3 exp(const Vec6& xi);
  Vec6 log() const;
  // x, y, z in metres; roll, pitch, yaw in radians (R = Rz Ry Rx).
  static SE3 fromXYZRPY(double x, double y, double z, double roll, double pitch, double yaw);

  const SO3& so3() const { return R_; }
  Mat3 rotation() const { return R_.matrix(); }
  const Vec3& translation() const { return t_; }
  Vec3& translation() { return t_; }
  Eigen::Matrix4d matrix() const;
  Eigen::Matrix<double, 3, 4> matrix3x4() const { return matrix().topRows<3>(); }

  SE3 inverse() const;
  SE3 operator*(const SE3& o) const { return SE3(R_ * o.R_, R_ * o.t_ + t_); }
  Vec3 operator*(const Vec3& p) const { return R_ * p + t_; }
  // Ad_T such that T exp(xi) T^-1 = exp(Ad_T xi), in [w, v] ordering.
  Mat6 adjoint() const;

  // Jacobians in [w, v] ordering: exp(xi + d) ~= exp(xi) exp(Jr d) ~= exp(Jl d) exp(xi).
  static Mat6 rightJacobian(const Vec6& xi);
  static Mat6 leftJacobian(const Vec6& xi) { return rightJacobian(-xi); }
  static Mat6 rightJacobianInverse(const Vec6& xi) { return rightJacobian(xi).inverse(); }
  static Mat6 leftJacobianInverse(const Vec6& xi) { return leftJacobian(xi).inverse(); }

  // Geodesic interpolation: a * exp(s * log(a^-1 b)), s in [0, 1].
  static SE3 interpolate(const SE3& a, const SE3& b, double s);

 private:
  SO3 R_;
  Vec3 t_;
};

}  // namespace thermomap
