#include "thermomap/tracking/depth_sampler.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace thermomap {

CameraPoints lidarToCamera(const LidarScan& scan, const SE3& T_cam_lidar, const Vec6& velocity_body,
                           std::int64_t image_stamp_ns, std::int64_t lidar_offset_ns,
                           const DepthSamplingParams& params) {
  CameraPoints out;
  out.reserve(scan.points.size() / 4);
  const Eigen::Matrix3f R = T_cam_lidar.rotation().cast<float>();
  const Eigen::Vector3f t = T_cam_lidar.translation().cast<float>();
  const bool deskew = velocity_body.squaredNorm() > 0;
  const double bin = std::max(params.deskew_bin_s, 1e-6);
  // Cache of exp(dt * v) per time bin: a sweep spans ~0.1 s, i.e. a few hundred bins.
  std::unordered_map<long, std::pair<Eigen::Matrix3f, Eigen::Vector3f>> cache;
  const float min_z = float(params.min_depth_m) * 0.5f;
  for (const LidarPoint& lp : scan.points) {
    Eigen::Vector3f p = R * Eigen::Vector3f(lp.x, lp.y, lp.z) + t;
    if (deskew) {
      const double dt = double(lp.stamp_ns - lidar_offset_ns - image_stamp_ns) * 1e-9;
      const long key = long(std::lround(dt / bin));
      auto it = cache.find(key);
      if (it == cache.end()) {
        const SE3 T = SE3::exp(velocity_body * (double(key) * bin));
        it = cache.emplace(key, std::make_pair(Eigen::Matrix3f(T.rotation().cast<float>()),
                                               Eigen::Vector3f(T.translation().cast<float>())))
                 .first;
      }
      p = it->second.first * p + it->second.second;
    }
    if (p.z() > min_z) out.push_back(p);
  }
  return out;
}

CameraPoints selectDepthPoints(const CameraPoints& points, const PinholeRadTan& camera, const ImageF& gx,
                               const ImageF& gy, const DepthSamplingParams& params, DepthSamplingStats* stats) {
  DepthSamplingStats st;
  st.input = points.size();
  const int W = camera.width, H = camera.height;
  const int zc = std::max(1, params.zbuffer_cell_px);
  const int zw = (W + zc - 1) / zc, zh = (H + zc - 1) / zc;
  std::vector<float> zbuf(std::size_t(zw) * zh, std::numeric_limits<float>::infinity());

  struct Cand {
    Eigen::Vector3f p;
    float u, v;
  };
  std::vector<Cand> cands;
  cands.reserve(points.size());
  const double border = params.border_px;
  for (const auto& p : points) {
    if (p.z() < params.min_depth_m || p.z() > params.max_depth_m) continue;
    ++st.in_front;
    const auto uv = camera.project(p.cast<double>(), params.min_depth_m);
    if (!uv || !camera.inImage(*uv, border)) continue;
    ++st.in_image;
    Cand c{p, float(uv->x()), float(uv->y())};
    const int cx = std::min(zw - 1, int(c.u) / zc), cy = std::min(zh - 1, int(c.v) / zc);
    float& z = zbuf[std::size_t(cy) * zw + cx];
    z = std::min(z, p.z());
    cands.push_back(c);
  }

  // Gradient-sorted candidates, hidden ones removed, then the strongest per grid cell.
  const int gc = std::max(1, params.grid_cell_px);
  const int gw = (W + gc - 1) / gc, gh = (H + gc - 1) / gc;
  std::vector<int> best(std::size_t(gw) * gh, -1);
  std::vector<float> best_g(std::size_t(gw) * gh, 0.f);
  std::vector<unsigned char> coherent_cell(std::size_t(gw) * gh, 0);
  for (std::size_t i = 0; i < cands.size(); ++i) {
    const Cand& c = cands[i];
    const int cx = std::min(zw - 1, int(c.u) / zc), cy = std::min(zh - 1, int(c.v) / zc);
    float nearest = std::numeric_limits<float>::infinity(), farthest = 0.f;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = cx + dx, y = cy + dy;
        if (x < 0 || y < 0 || x >= zw || y >= zh) continue;
        const float zz = zbuf[std::size_t(y) * zw + x];
        nearest = std::min(nearest, zz);
        if (std::isfinite(zz)) farthest = std::max(farthest, zz);
      }
    if (params.silhouette_rel >= 0 &&
        farthest > c.p.z() * (1.0 + params.silhouette_rel) + params.silhouette_abs_m) {
      ++st.occluded;
      continue;
    }
    if (c.p.z() > nearest * (1.0 + params.occlusion_rel) + params.occlusion_abs_m) {
      ++st.occluded;
      continue;
    }
    const int ix = int(c.u + 0.5f), iy = int(c.v + 0.5f);
    // Gradient magnitude summed over a 3x3 neighbourhood: the pattern sees the neighbourhood, not one pixel.
    float g = 0, sx = 0, sy = 0;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const float a = gx.at(ix + dx, iy + dy), b = gy.at(ix + dx, iy + dy);
        g += std::sqrt(a * a + b * b);
        sx += a;
        sy += b;
      }
    const float g_coherent = std::sqrt(sx * sx + sy * sy) / 9.f;
    g = params.coherent_gradient ? g_coherent : g / 9.f;
    const std::size_t cell = std::size_t(std::min(gh - 1, iy / gc)) * gw + std::min(gw - 1, ix / gc);
    if (g_coherent >= params.min_gradient) coherent_cell[cell] = 1;
    if (g < params.min_gradient) continue;
    if (g > best_g[cell]) {
      best_g[cell] = g;
      best[cell] = int(i);
    }
  }
  std::vector<std::pair<float, int>> chosen;
  for (std::size_t c = 0; c < best.size(); ++c)
    if (best[c] >= 0) chosen.emplace_back(best_g[c], best[c]);
  std::sort(chosen.begin(), chosen.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  if (int(chosen.size()) > params.max_points) chosen.resize(std::size_t(params.max_points));
  CameraPoints out;
  out.reserve(chosen.size());
  for (const auto& c : chosen) out.push_back(cands[std::size_t(c.second)].p);
  st.selected = out.size();
  st.coherent = std::min<std::size_t>(std::size_t(std::count(coherent_cell.begin(), coherent_cell.end(), 1)),
                                      std::size_t(std::max(params.max_points, 0)));
  if (stats) *stats = st;
  return out;
}

}  // namespace thermomap
