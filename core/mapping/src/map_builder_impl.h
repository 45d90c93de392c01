// MapBuilder's internals, shared by map_builder.cpp (keyframes, geometry, the public calls) and
// map_builder_assign.cpp (the temperatures of the points). Not installed.
#pragma once

#include "thermomap/mapping/map_builder.h"

#include "parallel.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <thread>
#include <unordered_map>

namespace thermomap {
namespace mapping_detail {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

inline std::uint64_t cellKey(const Eigen::Vector3f& p, float inv) {
  const auto q = [inv](float v) { return std::uint64_t(std::int64_t(std::floor(v * inv)) + (1 << 20)) & 0x1fffff; };
  return q(p.x()) << 42 | q(p.y()) << 21 | q(p.z());
}
inline std::uint64_t shiftKey(std::uint64_t k, int dx, int dy, int dz) {
  const std::int64_t x = std::int64_t(k >> 42 & 0x1fffff) + dx, y = std::int64_t(k >> 21 & 0x1fffff) + dy,
                     z = std::int64_t(k & 0x1fffff) + dz;
  return std::uint64_t(x & 0x1fffff) << 42 | std::uint64_t(y & 0x1fffff) << 21 | std::uint64_t(z & 0x1fffff);
}
inline Eigen::Vector3f keyCentre(std::uint64_t k, float size) {
  const auto c = [size](std::uint64_t q) { return (float(std::int64_t(q) - (1 << 20)) + 0.5f) * size; };
  return {c(k >> 42 & 0x1fffff), c(k >> 21 & 0x1fffff), c(k & 0x1fffff)};
}

// R * p + t written out (Eigen does not inline it in the hot loops); the sums in Eigen's order, so bit-identical.
inline Eigen::Vector3f transformed(const Eigen::Matrix3f& R, const Eigen::Vector3f& t, const Eigen::Vector3f& p) {
  return {R(0, 0) * p.x() + (R(0, 1) * p.y() + R(0, 2) * p.z()) + t.x(),
          R(1, 0) * p.x() + (R(1, 1) * p.y() + R(1, 2) * p.z()) + t.y(),
          R(2, 0) * p.x() + (R(2, 1) * p.y() + R(2, 2) * p.z()) + t.z()};
}

// Points bucketed by cell: sorted keys and CSR offsets.
struct CellIndex {
  float size = 1.f;
  std::vector<std::uint64_t> keys;     // unique cells
  std::vector<std::uint32_t> start;    // keys.size() + 1
  std::vector<std::uint32_t> items;    // point indices grouped by cell

  void build(const std::vector<Eigen::Vector3f>& pts, float cell, int threads) {
    size = cell;
    const float inv = 1.f / cell;
    std::vector<std::pair<std::uint64_t, std::uint32_t>> kv(pts.size());
    parallelRanges(pts.size(), threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) kv[i] = {cellKey(pts[i], inv), std::uint32_t(i)};
    });
    parallelSort(kv, threads);
    keys.clear();
    start.clear();
    items.resize(kv.size());
    for (std::size_t i = 0; i < kv.size(); ++i) {
      if (i == 0 || kv[i].first != kv[i - 1].first) {
        keys.push_back(kv[i].first);
        start.push_back(std::uint32_t(i));
      }
      items[i] = kv[i].second;
    }
    start.push_back(std::uint32_t(kv.size()));
  }
};

struct Keyframe {
  std::int64_t id = 0;
  std::int64_t stamp_ns = 0;
  SE3 T_world_cam;
  ThermalFrame frame;
  std::vector<Eigen::Vector3f> points_cam;
  float sharpness = 0.f;  // mean |gradient| in kelvin per pixel
};

// Mean |gradient| of the frame in kelvin per pixel (every second pixel).
float frameSharpness(const ThermalFrame& f, const Radiometry& r);

}  // namespace mapping_detail

using namespace mapping_detail;

struct MapBuilder::Impl {
  PinholeRadTan camera;
  Radiometry radiometry;
  MapParams params;
  Eigen::Vector3f ray_origin_cam = Eigen::Vector3f::Zero();
  std::vector<Keyframe> keyframes;
  std::unordered_map<std::int64_t, std::size_t> by_id;

  void add(Keyframe&& kf) {
    if (!kf.frame.empty() && (kf.frame.width != camera.width || kf.frame.height != camera.height))
      throw InputError("MapBuilder: keyframe " + std::to_string(kf.id) + " frame is " + std::to_string(kf.frame.width) +
                       "x" + std::to_string(kf.frame.height) + ", calibration says " + std::to_string(camera.width) +
                       "x" + std::to_string(camera.height));
    kf.sharpness = frameSharpness(kf.frame, radiometry);
    invalidate();
    auto it = by_id.find(kf.id);
    if (it != by_id.end()) {
      keyframes[it->second] = std::move(kf);
    } else {
      by_id[kf.id] = keyframes.size();
      keyframes.push_back(std::move(kf));
    }
  }

  // Geometry and fused temperatures of the map, computed on first use and kept until keyframes, poses or
  // parameters change, so a cloud, a mesh and the store's map points made from one builder share the work.
  mutable std::mutex cache_mutex;
  mutable std::shared_ptr<const Geometry> geometry_cache;
  mutable std::shared_ptr<const Fused> fused_cache;
  void invalidate() {
    std::lock_guard<std::mutex> lock(cache_mutex);
    geometry_cache.reset();
    fused_cache.reset();
  }
  std::shared_ptr<const Geometry> sharedGeometry() const {
    std::lock_guard<std::mutex> lock(cache_mutex);
    if (!geometry_cache) geometry_cache = std::make_shared<const Geometry>(geometry());
    return geometry_cache;
  }
  std::shared_ptr<const Fused> fused(const ProgressFn& progress) const {
    {
      std::lock_guard<std::mutex> lock(cache_mutex);
      if (fused_cache) {
        if (progress) progress(1.0);
        return fused_cache;
      }
    }
    auto g = sharedGeometry();
    auto f = std::make_shared<Fused>();
    f->geometry = g;
    f->temperatures = assign(g->xyz, g->normals, &g->spacing_m, &g->inward, *g, progress);
    std::lock_guard<std::mutex> lock(cache_mutex);
    fused_cache = f;
    return fused_cache;
  }

  Geometry geometry() const;
  PointTemperatures assign(const std::vector<Eigen::Vector3f>& q, const std::vector<Eigen::Vector3f>& qn,
                           const std::vector<float>* q_spacing, const std::vector<Eigen::Vector3f>* q_inward,
                           const Geometry& occ, const ProgressFn& progress) const;
};

}  // namespace thermomap
