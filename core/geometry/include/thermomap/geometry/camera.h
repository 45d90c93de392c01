#pragma once
// Pinhole camera with radial-tangential (OpenCV "plumb bob") distortion k1 k2 p1 p2 k3.
#include <Eigen/Core>
#include <optional>
#include <vector>

namespace thermomap {

struct PinholeRadTan {
  int width = 640;
  int height = 512;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;

  bool hasDistortion() const { return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 || k3 != 0; }
  // Normalised image coordinates (x/z, y/z) -> distorted normalised coordinates.
  Eigen::Vector2d distort(const Eigen::Vector2d& xn) const;
  // d distort / d xn (2x2), analytic.
  Eigen::Matrix2d distortJacobian(const Eigen::Vector2d& xn) const;
  // Inverse of distort by damped Gauss-Newton iteration (to ~1e-12 in normalised coordinates for
  // lens distortion that is invertible in the field of view).
  Eigen::Vector2d undistort(const Eigen::Vector2d& xd) const;
  // 3D point in the camera frame (z forward) -> pixel. Empty when z <= min_depth.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p, double min_depth = 1e-6) const;
  // Pixel -> unit-depth ray (x, y, 1) in the camera frame (distortion removed).
  Eigen::Vector3d unproject(const Eigen::Vector2d& uv) const;
  // d pixel / d point (2x3), distortion included. p.z must be > 0.
  Eigen::Matrix<double, 2, 3> projectJacobian(const Eigen::Vector3d& p) const;
  bool inImage(const Eigen::Vector2d& uv, double border = 0) const {
    return uv.x() >= border && uv.y() >= border && uv.x() <= width - 1 - border && uv.y() <= height - 1 - border;
  }
  // Undistortion look-up maps: for each pixel of the ideal (undistorted) pinhole image with the same
  // fx fy cx cy, the sub-pixel position to sample in the distorted image. Row-major, width*height.
  void undistortMaps(std::vector<float>& map_x, std::vector<float>& map_y) const;
  // The same camera with distortion removed (what an undistorted image is seen through).
  PinholeRadTan undistorted() const {
    PinholeRadTan c = *this;
    c.k1 = c.k2 = c.p1 = c.p2 = c.k3 = 0;
    return c;
  }
  // Scaled intrinsics for pyramid level `level` (image halved `level` times, 2x2 mean: pixel centres move).
  PinholeRadTan atLevel(int level) const;
};

}  // namespace thermomap
