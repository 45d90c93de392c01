#include "thermomap/tracking/lidar_icp.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace thermomap {

namespace {

struct Plane {
  Eigen::Vector3d centre;
  Eigen::Vector3d normal;
};

struct VoxelKeyHash {
  std::size_t operator()(std::int64_t k) const { return std::size_t(k * 0x9E3779B97F4A7C15ull); }
};

std::int64_t voxelKey(const Eigen::Vector3d& p, double inv) {
  const std::int64_t x = std::int64_t(std::floor(p.x() * inv)) & 0x1FFFFF;
  const std::int64_t y = std::int64_t(std::floor(p.y() * inv)) & 0x1FFFFF;
  const std::int64_t z = std::int64_t(std::floor(p.z() * inv)) & 0x1FFFFF;
  return (x << 42) | (y << 21) | z;
}

struct Grid {
  double inv = 1;
  std::unordered_map<std::int64_t, Plane, VoxelKeyHash> planes;

  void build(const CameraPoints& pts, double voxel, const LidarIcpParams& P) {
    inv = 1.0 / voxel;
    struct Acc {
      Eigen::Vector3d s = Eigen::Vector3d::Zero();
      Eigen::Matrix3d ss = Eigen::Matrix3d::Zero();
      int n = 0;
    };
    std::unordered_map<std::int64_t, Acc, VoxelKeyHash> acc;
    acc.reserve(pts.size() / 4 + 16);
    for (const auto& pf : pts) {
      const Eigen::Vector3d p = pf.cast<double>();
      const double r = p.norm();
      if (r < P.min_range_m || r > P.max_range_m) continue;
      Acc& a = acc[voxelKey(p, inv)];
      a.s += p;
      a.ss += p * p.transpose();
      ++a.n;
    }
    planes.reserve(acc.size());
    for (const auto& [key, a] : acc) {
      if (a.n < P.min_points_per_voxel) continue;
      const Eigen::Vector3d m = a.s / a.n;
      const Eigen::Matrix3d C = a.ss / a.n - m * m.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
      const Eigen::Vector3d ev = es.eigenvalues();  // ascending
      // A plane needs 2-D extent (one ring crossing a voxel is a line: any plane through it fits) and little
      // thickness (a voxel straddling a corner holds two surfaces).
      const double spread = voxel * P.min_spread_rel, thick = P.max_thickness_m;
      if (!(ev(1) > spread * spread) || ev(0) > thick * thick || ev(0) > P.max_planarity * ev(1)) continue;
      planes.emplace(key, Plane{m, es.eigenvectors().col(0)});
    }
  }

  const Plane* find(const Eigen::Vector3d& p) const {
    auto it = planes.find(voxelKey(p, inv));
    return it == planes.end() ? nullptr : &it->second;
  }
  // The plane of p's voxel if its normal is compatible with n (|cos| >= min_cos); else the closest compatible
  // one among the six face neighbours (a surface lying near a voxel boundary splits between two voxels).
  const Plane* findCompatible(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double min_cos) const {
    const Plane* own = find(p);
    if (own && std::abs(own->normal.dot(n)) >= min_cos) return own;
    const double h = 1.0 / inv;
    const Plane* best = nullptr;
    double best_d = 1e30;
    for (int a = 0; a < 3; ++a)
      for (int sgn = -1; sgn <= 1; sgn += 2) {
        Eigen::Vector3d q = p;
        q[a] += sgn * h;
        const Plane* pl = find(q);
        if (!pl || std::abs(pl->normal.dot(n)) < min_cos) continue;
        const double d = std::abs(pl->normal.dot(p - pl->centre));
        if (d < best_d) {
          best_d = d;
          best = pl;
        }
      }
    return best;
  }
};

}  // namespace

struct LidarPlaneMap::Impl {
  Grid fine, coarse;
};

LidarPlaneMap::LidarPlaneMap(const CameraPoints& points, const LidarIcpParams& params) : impl_(std::make_unique<Impl>()) {
  impl_->fine.build(points, params.fine_voxel_m, params);
  impl_->coarse.build(points, params.coarse_voxel_m, params);
}
LidarPlaneMap::~LidarPlaneMap() = default;

std::size_t LidarPlaneMap::planes() const { return impl_->fine.planes.size() + impl_->coarse.planes.size(); }

bool LidarPlaneMap::match(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double min_cos, Eigen::Vector3d& centre,
                          Eigen::Vector3d& normal) const {
  const Plane* pl = impl_->fine.findCompatible(p, n, min_cos);
  if (!pl) pl = impl_->coarse.findCompatible(p, n, min_cos);
  if (!pl) return false;
  centre = pl->centre;
  normal = pl->normal;
  return true;
}

LidarIcpResult alignToPlanes(const LidarPlaneMap& target, const CameraPoints& source, const SE3& initial,
                             const LidarIcpParams& P) {
  LidarIcpResult res;
  res.T_target_source = initial;
  // Evenly subsampled query points within range that lie on a plane of their own sweep (with its normal): a
  // point is only matched to a target plane of compatible orientation, so near corners and junctions, where a
  // voxel of one sweep holds one surface and the same voxel of the other sweep another, nothing is mismatched.
  Grid own;
  own.build(source, P.fine_voxel_m, P);
  std::vector<Eigen::Vector3d> q, qn;
  {
    std::size_t in_range = 0;
    for (const auto& p : source) {
      const double r = p.norm();
      if (r >= P.min_range_m && r <= P.max_range_m) ++in_range;
    }
    const std::size_t step = std::max<std::size_t>(1, in_range / std::size_t(std::max(P.max_query_points, 1)));
    q.reserve(in_range / step + 1);
    std::size_t k = 0;
    for (const auto& p : source) {
      const double r = p.norm();
      if (r < P.min_range_m || r > P.max_range_m) continue;
      if (k++ % step != 0) continue;
      const Eigen::Vector3d pd = p.cast<double>();
      const Plane* pl = own.find(pd);
      if (!pl) continue;
      q.push_back(pd);
      qn.push_back(pl->normal);
    }
  }
  res.used = int(q.size());
  if (q.size() < 30) return res;

  SE3 T = initial;
  Mat6 H = Mat6::Zero();
  int matched = 0;
  double sum_r2 = 0;
  for (int it = 0; it < P.max_iterations; ++it) {
    ++res.iterations;
    const double frac = P.max_iterations > 1 ? double(it) / double(P.max_iterations - 1) : 1.0;
    const double gate = P.max_distance_m + (P.final_distance_m - P.max_distance_m) * std::min(1.0, 2.0 * frac);
    const Eigen::Matrix3d R = T.rotation();
    const Eigen::Vector3d t = T.translation();
    H.setZero();
    Vec6 g = Vec6::Zero();
    matched = 0;
    sum_r2 = 0;
    for (std::size_t i = 0; i < q.size(); ++i) {
      const Eigen::Vector3d y = R * q[i] + t;
      Eigen::Vector3d c, n;
      if (!target.match(y, R * qn[i], P.min_normal_cos, c, n)) continue;
      const double r = n.dot(y - c);
      if (std::abs(r) > gate) continue;
      // Tukey biweight with the gate as its cut-off.
      const double u = r / gate;
      const double w = (1 - u * u) * (1 - u * u);
      Vec6 J;
      J.head<3>() = y.cross(n);
      J.tail<3>() = n;
      H.noalias() += w * J * J.transpose();
      g.noalias() += w * J * r;
      ++matched;
      sum_r2 += r * r;
    }
    if (matched < 30) return res;
    // A weak pull towards the initial pose (a fraction of the mean information per direction): directions the
    // planes do not constrain (a corridor's axis, a view with only floor and far wall) stay where the
    // prediction put them instead of sliding; constrained ones are unaffected.
    const double lambda = P.initial_pull * H.trace() / 6.0;
    Mat6 Hd = H;
    for (int d = 0; d < 6; ++d) Hd(d, d) += lambda + 1e-6 * (1.0 + H(d, d));
    const Vec6 gd = g + lambda * (T * initial.inverse()).log();
    const Vec6 eps = -Hd.ldlt().solve(gd);
    if (!eps.allFinite()) return res;
    T = SE3::exp(eps) * T;
    if (eps.norm() < P.convergence_eps && it >= 2) break;
  }
  res.ok = true;
  res.T_target_source = T;
  res.matched = matched;
  res.rms_m = std::sqrt(sum_r2 / std::max(matched, 1));
  res.information = H / (P.noise_m * P.noise_m);
  // Weakest translational direction (marginal of the translation block).
  Eigen::FullPivLU<Mat6> lu(res.information);
  if (lu.isInvertible()) {
    const Eigen::Matrix3d Ct = lu.inverse().bottomRightCorner<3, 3>();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(Ct);
    res.min_eigen_sd_m = std::sqrt(std::max(es.eigenvalues()(2), 0.0));
  } else {
    res.min_eigen_sd_m = 1e9;
  }
  return res;
}

}  // namespace thermomap
