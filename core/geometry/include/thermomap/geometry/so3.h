#pragma once
// SO(3) on Eigen: rotation matrices with exp/log, hat/vee and the left/right Jacobians that
// direct tracking and the pose graph need. Tangent vectors are rotation vectors (axis * angle).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace thermomap {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

Mat3 hat(const Vec3& w);
Vec3 vee(const Mat3& W);

class SO3 {
 public:
  SO3() : q_(Eigen::Quaterniond::Identity()) {}
  explicit SO3(const Eigen::Quaterniond& q) : q_(q.normalized()) {}
  explicit SO3(const Mat3& R) : q_(Eigen::Quaterniond(R).normalized()) {}

  static SO3 exp(const Vec3& w);
  Vec3 log() const;
  static SO3 fromRPY(double roll, double pitch, double yaw);  // R = Rz(yaw) Ry(pitch) Rx(roll)
  Vec3 toRPY() const;                                         // inverse of fromRPY, radians

  Mat3 matrix() const { return q_.toRotationMatrix(); }
  const Eigen::Quaterniond& quaternion() const { return q_; }
  SO3 inverse() const { return SO3(q_.conjugate()); }
  SO3 operator*(const SO3& o) const { return SO3(q_ * o.q_); }
  Vec3 operator*(const Vec3& p) const { return q_ * p; }
  Mat3 adjoint() const { return matrix(); }

  // Jr(w): exp(w + dw) ~= exp(w) exp(Jr(w) dw);  Jl(w): exp(w + dw) ~= exp(Jl(w) dw) exp(w).
  static Mat3 rightJacobian(const Vec3& w);
  static Mat3 rightJacobianInverse(const Vec3& w);
  static Mat3 leftJacobian(const Vec3& w) { return rightJacobian(-w); }
  static Mat3 leftJacobianInverse(const Vec3& w) { return rightJacobianInverse(-w); }

 private:
  Eigen::Quaterniond q_;
};

}  // namespace thermomap
