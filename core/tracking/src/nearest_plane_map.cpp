#include "thermomap/tracking/nearest_plane_map.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace thermomap {

namespace {

std::int64_t key3(std::int64_t x, std::int64_t y, std::int64_t z) {
  return ((x & 0x1FFFFF) << 42) | ((y & 0x1FFFFF) << 21) | (z & 0x1FFFFF);
}

std::int64_t keyOf(const Eigen::Vector3f& p, float inv) {
  return key3(std::int64_t(std::floor(p.x() * inv)), std::int64_t(std::floor(p.y() * inv)),
              std::int64_t(std::floor(p.z() * inv)));
}

}  // namespace

void NearestPlaneMap::Grid::build(const std::vector<Eigen::Vector3f>& pts, float cell_m) {
  cell = cell_m;
  inv = 1.f / cell_m;
  std::vector<std::int64_t> keys(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) keys[i] = keyOf(pts[i], inv);
  order.resize(pts.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return keys[a] < keys[b]; });
  ranges.clear();
  ranges.reserve(pts.size() / 4 + 16);
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i + 1;
    while (j < order.size() && keys[order[j]] == keys[order[i]]) ++j;
    ranges.emplace(keys[order[i]], std::make_pair(std::uint32_t(i), std::uint32_t(j)));
    i = j;
  }
}

template <class F>
void NearestPlaneMap::Grid::near(const Eigen::Vector3f& p, F&& f) const {
  // The 2x2x2 block of cells whose centre is nearest p: it contains the ball of radius cell / 2 about p.
  std::int64_t lo[3];
  for (int a = 0; a < 3; ++a) lo[a] = std::int64_t(std::floor(p[a] * inv - 0.5f));
  for (std::int64_t x = lo[0]; x <= lo[0] + 1; ++x)
    for (std::int64_t y = lo[1]; y <= lo[1] + 1; ++y)
      for (std::int64_t z = lo[2]; z <= lo[2] + 1; ++z) {
        auto it = ranges.find(key3(x, y, z));
        if (it == ranges.end()) continue;
        for (std::uint32_t k = it->second.first; k < it->second.second; ++k) f(order[k]);
      }
}

NearestPlaneMap::NearestPlaneMap(const CameraPoints& points, const NearestMapParams& params) : P_(params) {
  // Centroid per voxel (as Open3D's voxel_down_sample).
  std::vector<Eigen::Vector3f> down;
  {
    const float inv = float(1.0 / std::max(P_.voxel_m, 1e-3));
    std::unordered_map<std::int64_t, std::uint32_t> slot;
    slot.reserve(points.size() / 2 + 16);
    std::vector<Eigen::Vector3f> sum;
    std::vector<int> count;
    for (const auto& p : points) {
      if (!p.allFinite()) continue;
      auto [it, fresh] = slot.emplace(keyOf(p, inv), std::uint32_t(sum.size()));
      if (fresh) {
        sum.push_back(p);
        count.push_back(1);
      } else {
        sum[it->second] += p;
        ++count[it->second];
      }
    }
    down.resize(sum.size());
    for (std::size_t i = 0; i < sum.size(); ++i) down[i] = sum[i] / float(count[i]);
  }
  // Normals from the nearest neighbours within the normal radius.
  Grid wide;
  const float rn = float(P_.normal_radius_m);
  wide.build(down, 2 * rn);
  const std::size_t k_max = std::size_t(std::max(P_.normal_max_nn, 3));
  std::vector<std::pair<float, std::uint32_t>> cand;
  pts_.reserve(down.size());
  nrm_.reserve(down.size());
  for (const auto& p : down) {
    cand.clear();
    wide.near(p, [&](std::uint32_t j) {
      const float d2 = (down[j] - p).squaredNorm();
      if (d2 <= rn * rn) cand.emplace_back(d2, j);
    });
    if (cand.size() < 3) continue;
    if (cand.size() > k_max) {
      std::nth_element(cand.begin(), cand.begin() + std::ptrdiff_t(k_max), cand.end());
      cand.resize(k_max);
    }
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& c : cand) m += down[c.second].cast<double>();
    m /= double(cand.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const auto& c : cand) {
      const Eigen::Vector3d d = down[c.second].cast<double>() - m;
      C += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    const Eigen::Vector3d n = es.eigenvectors().col(0);
    if (!n.allFinite()) continue;
    pts_.push_back(p);
    nrm_.push_back(n.cast<float>());
  }
  grid_.build(pts_, float(2 * P_.radius_m));
}

bool NearestPlaneMap::match(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double min_cos,
                            Eigen::Vector3d& centre, Eigen::Vector3d& normal) const {
  const Eigen::Vector3f pf = p.cast<float>();
  float best = float(P_.radius_m * P_.radius_m);
  std::int64_t bi = -1;
  grid_.near(pf, [&](std::uint32_t j) {
    const float d2 = (pts_[j] - pf).squaredNorm();
    if (d2 < best) {
      best = d2;
      bi = j;
    }
  });
  if (bi < 0) return false;
  const Eigen::Vector3d nm = nrm_[std::size_t(bi)].cast<double>();
  if (n.squaredNorm() > 0 && std::abs(nm.dot(n)) < min_cos) return false;
  centre = pts_[std::size_t(bi)].cast<double>();
  normal = nm;
  return true;
}

}  // namespace thermomap
