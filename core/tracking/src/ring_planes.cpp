#include "thermomap/tracking/ring_planes.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace thermomap {

namespace {

// Deterministic sample sequence (splitmix64): the same sweep gives the same planes on every run.
struct SampleSequence {
  std::uint64_t s;
  explicit SampleSequence(std::uint64_t seed) : s(seed) {}
  std::size_t next(std::size_t n) {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return std::size_t((z ^ (z >> 31)) % std::uint64_t(n));
  }
};

}  // namespace

std::vector<LargePlane> extractFloorCeiling(const CameraPoints& points, const Eigen::Vector3d& up_in,
                                            const Eigen::Vector3d& origin, const RingPlaneParams& P,
                                            std::vector<int>* labels) {
  std::vector<LargePlane> out;
  if (labels) labels->assign(points.size(), -1);
  const double up_len = up_in.norm();
  if (!(up_len > 0) || points.empty()) return out;
  const Eigen::Vector3d up = up_in / up_len;
  const double cos_tilt = std::cos(P.max_tilt_deg * M_PI / 180.0);
  const std::size_t min_inliers = std::size_t(std::max(P.min_inliers, 3));
  // Columns along the up axis (a dense grid over +-max_range_m): a floor is the lowest surface of its column, a
  // ceiling the highest. Only points near their column's extreme are candidates, so a horizontal slice through
  // two walls (a line on each, as many points as a corridor's floor rings) cannot pass for a floor.
  const Eigen::Vector3d e1 = (std::abs(up.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(up).normalized();
  const Eigen::Vector3d e2 = up.cross(e1);
  const double cell = std::max(P.column_m, 0.05);
  const int side = int(std::ceil(P.max_range_m / cell)), width = 2 * side + 1;
  std::vector<float> extreme(std::size_t(width) * std::size_t(width));
  std::vector<std::uint32_t> cand, sub, all;
  std::vector<int> column(points.size(), -1);
  std::vector<float> height(points.size(), 0.f);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = points[i].cast<double>() - origin;
    const double h = up.dot(p), u = e1.dot(p), v = e2.dot(p);
    if (u * u + v * v > P.max_range_m * P.max_range_m) continue;
    const int cu = std::clamp(int(std::floor(u / cell)) + side, 0, width - 1);
    const int cv = std::clamp(int(std::floor(v / cell)) + side, 0, width - 1);
    column[i] = cu * width + cv;
    height[i] = float(h);
  }
  for (const LargePlane::Kind kind : {LargePlane::Floor, LargePlane::Ceiling}) {
    const float sign = kind == LargePlane::Floor ? 1.f : -1.f;  // floor: lowest; ceiling: highest
    std::fill(extreme.begin(), extreme.end(), 1e30f);
    all.clear();
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (column[i] < 0 || !(sign * height[i] < -P.min_height_m)) continue;
      all.push_back(std::uint32_t(i));
      float& e = extreme[std::size_t(column[i])];
      e = std::min(e, sign * height[i]);
    }
    cand.clear();
    for (const std::uint32_t i : all)
      if (sign * height[i] <= extreme[std::size_t(column[i])] + P.column_band_m) cand.push_back(i);
    if (cand.size() < min_inliers) continue;
    const std::size_t step = std::max<std::size_t>(1, cand.size() / std::size_t(std::max(P.max_candidates, 1)));
    sub.clear();
    for (std::size_t k = 0; k < cand.size(); k += step) sub.push_back(cand[k]);
    auto pt = [&](std::uint32_t i) { return Eigen::Vector3d(points[i].cast<double>()); };
    SampleSequence seq(0x5EEDull + std::uint64_t(kind));
    Eigen::Vector3d best_n = up, best_c = Eigen::Vector3d::Zero();
    std::size_t best_count = 0;
    for (int it = 0; it < P.iterations; ++it) {
      const Eigen::Vector3d a = pt(sub[seq.next(sub.size())]), b = pt(sub[seq.next(sub.size())]),
                            c = pt(sub[seq.next(sub.size())]);
      Eigen::Vector3d n = (b - a).cross(c - a);
      const double len = n.norm();
      if (len < 1e-6) continue;
      n /= len;
      if (std::abs(n.dot(up)) < cos_tilt) continue;
      std::size_t count = 0;
      for (const std::uint32_t s : sub) count += std::abs(n.dot(pt(s) - a)) <= P.inlier_m;
      if (count > best_count) {
        best_count = count;
        best_n = n;
        best_c = a;
      }
    }
    if (best_count * step < min_inliers) continue;
    // Least-squares refit on the inliers of all candidates, the gate shrinking to 3 rms.
    LargePlane pl;
    pl.kind = kind;
    Eigen::Vector3d n = best_n, c = best_c;
    double gate = P.inlier_m;
    bool ok = false;
    for (int round = 0; round < 3; ++round) {
      Eigen::Vector3d s = Eigen::Vector3d::Zero();
      Eigen::Matrix3d ss = Eigen::Matrix3d::Zero();
      std::size_t m = 0;
      for (const std::uint32_t i : cand) {
        const Eigen::Vector3d p = pt(i);
        if (std::abs(n.dot(p - c)) > gate) continue;
        s += p;
        ss += p * p.transpose();
        ++m;
      }
      ok = m >= min_inliers;
      if (!ok) break;
      const Eigen::Vector3d mean = s / double(m);
      const Eigen::Matrix3d C = ss / double(m) - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
      const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);  // ascending
      n = es.eigenvectors().col(0).normalized();
      c = mean;
      pl.inliers = int(m);
      pl.rms_m = std::sqrt(ev(0));
      pl.extent_m = std::sqrt(ev(1));
      gate = std::min(P.inlier_m, std::max(3.0 * pl.rms_m, 0.015));
    }
    if (!ok || std::abs(n.dot(up)) < cos_tilt || pl.extent_m < P.min_extent_m || pl.rms_m > P.max_rms_m) continue;
    if (n.dot(origin - c) < 0) n = -n;  // towards the LiDAR
    // Nothing is seen through a floor: points well beyond the plane (a slope, steps, a slice that is not the
    // lowest surface) mean it is not one plane.
    std::size_t beyond = 0;
    for (const std::uint32_t i : all) beyond += n.dot(pt(i) - c) < -P.beyond_m;
    if (double(beyond) > P.max_beyond_ratio * double(pl.inliers)) continue;
    pl.normal = n;
    pl.centre = c;
    // The inliers of the final plane (what `labels` names).
    pl.inliers = 0;
    for (const std::uint32_t i : cand)
      if (std::abs(n.dot(pt(i) - c)) <= gate) {
        ++pl.inliers;
        if (labels) (*labels)[i] = int(out.size());
      }
    out.push_back(pl);
  }
  return out;
}

void appendPlaneQueryPoints(const CameraPoints& points, const SE3& T_cam_lidar, const RingPlaneParams& params,
                            int per_plane, std::vector<Eigen::Vector3d>& q, std::vector<Eigen::Vector3d>& normals,
                            std::vector<int>& kinds) {
  std::vector<int> labels;
  const std::vector<LargePlane> planes = extractFloorCeiling(points, T_cam_lidar.rotation() * Eigen::Vector3d::UnitZ(),
                                                             T_cam_lidar.translation(), params, &labels);
  const std::size_t want = std::size_t(std::max(per_plane, 1));
  for (std::size_t k = 0; k < planes.size(); ++k) {
    const std::size_t step = std::max<std::size_t>(1, std::size_t(planes[k].inliers) / want);
    std::size_t c = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (labels[i] != int(k) || c++ % step != 0) continue;
      q.push_back(points[i].cast<double>());
      normals.push_back(planes[k].normal);
      kinds.push_back(int(planes[k].kind));
    }
  }
}

LargePlane transformPlane(const LargePlane& plane, const SE3& T) {
  LargePlane out = plane;
  out.normal = T.rotation() * plane.normal;
  out.centre = T * plane.centre;
  return out;
}

}  // namespace thermomap
