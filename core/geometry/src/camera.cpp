#include "thermomap/geometry/camera.h"

#include <cmath>

namespace thermomap {

Eigen::Vector2d PinholeRadTan::distort(const Eigen::Vector2d& xn) const {
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return Eigen::Vector2d(x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
                         y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y);
}

Eigen::Matrix2d PinholeRadTan::distortJacobian(const Eigen::Vector2d& xn) const {
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double dradial_dr2 = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
  // d r2 / dx = 2x, d r2 / dy = 2y
  Eigen::Matrix2d J;
  J(0, 0) = radial + 2.0 * x * x * dradial_dr2 + 2.0 * p1 * y + 6.0 * p2 * x;
  J(0, 1) = 2.0 * x * y * dradial_dr2 + 2.0 * p1 * x + 2.0 * p2 * y;
  J(1, 0) = 2.0 * x * y * dradial_dr2 + 2.0 * p1 * x + 2.0 * p2 * y;
  J(1, 1) = radial + 2.0 * y * y * dradial_dr2 + 6.0 * p1 * y + 2.0 * p2 * x;
  return J;
}

Eigen::Vector2d PinholeRadTan::undistort(const Eigen::Vector2d& xd) const {
  if (!hasDistortion()) return xd;
  // Gauss-Newton on distort(xn) = xd starting at xn = xd; a step that increases the residual is halved
  // (strong barrel distortion far off-axis otherwise overshoots).
  Eigen::Vector2d xn = xd;
  Eigen::Vector2d r = distort(xn) - xd;
  double err = r.squaredNorm();
  for (int it = 0; it < 50 && err > 1e-26; ++it) {
    const Eigen::Matrix2d J = distortJacobian(xn);
    const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
    Eigen::Vector2d step;
    if (std::abs(det) > 1e-12) {
      step = Eigen::Vector2d(J(1, 1) * r.x() - J(0, 1) * r.y(), -J(1, 0) * r.x() + J(0, 0) * r.y()) / det;
    } else {
      step = r;  // fixed-point step where the Jacobian degenerates
    }
    double scale = 1.0;
    bool improved = false;
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector2d cand = xn - scale * step;
      const Eigen::Vector2d rc = distort(cand) - xd;
      const double ec = rc.squaredNorm();
      if (ec < err) {
        xn = cand;
        r = rc;
        err = ec;
        improved = true;
        break;
      }
      scale *= 0.5;
    }
    if (!improved) break;
  }
  return xn;
}

std::optional<Eigen::Vector2d> PinholeRadTan::project(const Eigen::Vector3d& p, double min_depth) const {
  if (!(p.z() > min_depth)) return std::nullopt;
  const Eigen::Vector2d xd = distort(Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()));
  return Eigen::Vector2d(fx * xd.x() + cx, fy * xd.y() + cy);
}

Eigen::Vector3d PinholeRadTan::unproject(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d xn = undistort(Eigen::Vector2d((uv.x() - cx) / fx, (uv.y() - cy) / fy));
  return Eigen::Vector3d(xn.x(), xn.y(), 1.0);
}

Eigen::Matrix<double, 2, 3> PinholeRadTan::projectJacobian(const Eigen::Vector3d& p) const {
  const double iz = 1.0 / p.z();
  const Eigen::Vector2d xn(p.x() * iz, p.y() * iz);
  Eigen::Matrix<double, 2, 3> dxn_dp;
  dxn_dp << iz, 0, -xn.x() * iz,  //
      0, iz, -xn.y() * iz;
  Eigen::Matrix2d dxd_dxn = distortJacobian(xn);
  dxd_dxn.row(0) *= fx;
  dxd_dxn.row(1) *= fy;
  return dxd_dxn * dxn_dp;
}

void PinholeRadTan::undistortMaps(std::vector<float>& map_x, std::vector<float>& map_y) const {
  const std::size_t n = std::size_t(width) * std::size_t(height);
  map_x.resize(n);
  map_y.resize(n);
  const double ifx = 1.0 / fx, ify = 1.0 / fy;
  for (int v = 0; v < height; ++v) {
    const double yn = (v - cy) * ify;
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector2d xd = distort(Eigen::Vector2d((u - cx) * ifx, yn));
      const std::size_t i = std::size_t(v) * width + u;
      map_x[i] = float(fx * xd.x() + cx);
      map_y[i] = float(fy * xd.y() + cy);
    }
  }
}

PinholeRadTan PinholeRadTan::atLevel(int level) const {
  PinholeRadTan c = *this;
  for (int l = 0; l < level; ++l) {
    // A level-l pixel centre i covers level-(l-1) pixels 2i and 2i+1, whose centre is 2i + 0.5:
    // u_{l} = (u_{l-1} - 0.5) / 2, so cx' = (cx + 0.5) / 2 - 0.5 in the "pixel centre at integer" convention.
    c.fx *= 0.5;
    c.fy *= 0.5;
    c.cx = (c.cx + 0.5) * 0.5 - 0.5;
    c.cy = (c.cy + 0.5) * 0.5 - 0.5;
    c.width /= 2;
    c.height /= 2;
  }
  return c;
}

}  // namespace thermomap
