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
namespace {

using mapping_detail::parallelRanges;
using mapping_detail::parallelSort;
using mapping_detail::workerCount;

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

float frameSharpness(const ThermalFrame& f, const Radiometry& r) {
  if (f.empty() || f.width < 3 || f.height < 3) return 0.f;
  double sum = 0;
  std::size_t n = 0;
  for (int y = 1; y + 1 < f.height; y += 2)
    for (int x = 1; x + 1 < f.width; x += 2) {
      const int gx = int(f.at(x + 1, y)) - int(f.at(x - 1, y));
      const int gy = int(f.at(x, y + 1)) - int(f.at(x, y - 1));
      sum += std::abs(gx) + std::abs(gy);
      ++n;
    }
  const double k = r.kelvinPerCountAt(f.counts[f.counts.size() / 2]);
  return float(sum / double(std::max<std::size_t>(1, n)) * k);
}

}  // namespace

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

MapBuilder::MapBuilder(const PinholeRadTan& camera, const Radiometry& radiometry, const MapParams& params)
    : impl_(std::make_unique<Impl>()) {
  impl_->camera = camera;
  impl_->radiometry = radiometry;
  impl_->params = params;
}
MapBuilder::MapBuilder(const RigCalibration& calib, const MapParams& params)
    : MapBuilder(calib.camera, calib.radiometry, params) {
  impl_->ray_origin_cam = calib.T_cam_lidar.translation().cast<float>();
}
MapBuilder::~MapBuilder() = default;
MapBuilder::MapBuilder(MapBuilder&&) noexcept = default;
MapBuilder& MapBuilder::operator=(MapBuilder&&) noexcept = default;

void MapBuilder::addKeyframe(const KeyframeData& kf) { addKeyframe(KeyframeData(kf)); }
void MapBuilder::addKeyframe(KeyframeData&& kf) {
  Keyframe k;
  k.id = kf.id;
  k.stamp_ns = kf.stamp_ns;
  k.T_world_cam = kf.T_world_cam;
  k.frame = std::move(kf.frame);
  k.points_cam = std::move(kf.points_cam);
  impl_->add(std::move(k));
}
void MapBuilder::updatePoses(const std::vector<std::pair<std::int64_t, SE3>>& poses) {
  impl_->invalidate();
  for (const auto& [id, T] : poses) {
    auto it = impl_->by_id.find(id);
    if (it != impl_->by_id.end()) impl_->keyframes[it->second].T_world_cam = T;
  }
}
std::size_t MapBuilder::keyframeCount() const { return impl_->keyframes.size(); }
std::vector<TimedPose> MapBuilder::keyframePoses() const {
  std::vector<TimedPose> out;
  for (const auto& k : impl_->keyframes) out.push_back({k.stamp_ns, k.T_world_cam});
  return out;
}
const MapParams& MapBuilder::params() const { return impl_->params; }
void MapBuilder::setParams(const MapParams& p) {
  impl_->invalidate();
  impl_->params = p;
}
std::vector<MapBuilder::KeyframeView> MapBuilder::keyframeViews() const {
  std::vector<KeyframeView> out;
  out.reserve(impl_->keyframes.size());
  for (const auto& k : impl_->keyframes) out.push_back({k.id, &k.T_world_cam, &k.frame, &k.points_cam, k.sharpness});
  return out;
}
const PinholeRadTan& MapBuilder::camera() const { return impl_->camera; }
const Radiometry& MapBuilder::radiometry() const { return impl_->radiometry; }
Eigen::Vector3f MapBuilder::rayOriginCam() const { return impl_->ray_origin_cam; }
MapBuilder::Geometry MapBuilder::geometry() const { return *impl_->sharedGeometry(); }
std::shared_ptr<const MapBuilder::Geometry> MapBuilder::sharedGeometry() const { return impl_->sharedGeometry(); }
std::shared_ptr<const MapBuilder::Fused> MapBuilder::fused(const ProgressFn& progress) const {
  return impl_->fused(progress);
}

MapBuilder::Geometry MapBuilder::Impl::geometry() const {
  const MapParams& p = params;
  // 1. World points through the keyframes' current poses, tagged with their keyframe.
  // Counted per keyframe first, so the keyframes fill their own slices in parallel (same order as serially).
  const float rmin2 = float(p.min_range_m * p.min_range_m), rmax2 = float(p.max_range_m * p.max_range_m);
  auto inRange = [&](const Eigen::Vector3f& pc) {
    const float r2 = pc.squaredNorm();
    return r2 >= rmin2 && r2 <= rmax2;
  };
  const std::size_t nkf = keyframes.size();
  std::vector<std::size_t> offset(nkf + 1, 0);
  parallelRanges(nkf, p.threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t ki = b; ki < e; ++ki)
      offset[ki + 1] = std::size_t(std::count_if(keyframes[ki].points_cam.begin(), keyframes[ki].points_cam.end(), inRange));
  }, 2);
  for (std::size_t ki = 0; ki < nkf; ++ki) offset[ki + 1] += offset[ki];
  std::vector<Eigen::Vector3f> world(offset[nkf]);
  std::vector<std::int32_t> anchor(offset[nkf]);
  parallelRanges(nkf, p.threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t ki = b; ki < e; ++ki) {
      const Keyframe& k = keyframes[ki];
      const Eigen::Matrix3f R = k.T_world_cam.rotation().cast<float>();
      const Eigen::Vector3f t = k.T_world_cam.translation().cast<float>();
      std::size_t o = offset[ki];
      for (const auto& pc : k.points_cam) {
        if (!inRange(pc)) continue;
        world[o] = transformed(R, t, pc);
        anchor[o++] = std::int32_t(ki);
      }
    }
  }, 2);

  // 2. Voxel filter: centroid per voxel, anchored to the keyframe that contributed most to it.
  Geometry g;
  if (p.voxel_m > 0) {
    CellIndex vox;
    vox.build(world, float(p.voxel_m), p.threads);
    const std::size_t nv = vox.keys.size();
    g.xyz.resize(nv);
    g.anchor.resize(nv);
    g.support.resize(nv);
    parallelRanges(nv, p.threads, [&](std::size_t c_begin, std::size_t c_end) {
    for (std::size_t c = c_begin; c < c_end; ++c) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      std::int32_t best = -1, run_kf = -1;
      int best_n = 0, run_n = 0;
      for (std::uint32_t j = vox.start[c]; j < vox.start[c + 1]; ++j) {
        const std::uint32_t i = vox.items[j];
        sum += world[i].cast<double>();
        // items keep index order within a cell, so equal anchors are contiguous
        if (anchor[i] == run_kf) {
          ++run_n;
        } else {
          run_kf = anchor[i];
          run_n = 1;
        }
        if (run_n > best_n) {
          best_n = run_n;
          best = run_kf;
        }
      }
      const std::uint32_t n = vox.start[c + 1] - vox.start[c];
      g.xyz[c] = (sum / double(n)).cast<float>();
      g.anchor[c] = best;
      g.support[c] = std::uint16_t(std::min<std::uint32_t>(n, 65535));
    }
    });
  } else {
    g.xyz = std::move(world);
    g.anchor = std::move(anchor);
    g.support.assign(g.xyz.size(), 1);
  }

  // 3. PCA normals, planarity and local spacing from a neighbourhood grid.
  const std::size_t n = g.xyz.size();
  g.normals.assign(n, Eigen::Vector3f(0, 0, 1));
  g.spacing_m.assign(n, float(std::max(p.voxel_m, 0.02)));
  g.planarity.assign(n, 0.f);
  g.inward.assign(n, Eigen::Vector3f::Zero());
  g.on_plane = g.xyz;
  const float cell = float(std::max(2.0 * p.voxel_m, 0.08));
  const float radius = 1.5f * cell, radius2 = radius * radius;
  CellIndex grid;
  grid.build(g.xyz, cell, p.threads);
  // Per grid cell: the neighbour candidates of its 27 cells gathered once, then each of its points.
  // The cells are visited in key order, and the keys are x << 42 | y << 21 | z: the three cells (x + dx, y + dy,
  // z - 1 .. z + 1) of one neighbour column are the keys between two bounds that only grow from one cell to the
  // next, so each of the 9 columns is a cursor moving forward through the sorted keys (a hash lookup per cell and
  // offset was half of this loop's time; the same cells in the same order: dx, dy, then dz ascending).
  parallelRanges(grid.keys.size(), p.threads, [&](std::size_t c_begin, std::size_t c_end) {
  std::vector<Eigen::Vector3f> nb;
  const std::vector<std::uint64_t>& keys = grid.keys;
  auto append = [&](std::size_t c) {
    for (std::uint32_t j = grid.start[c]; j < grid.start[c + 1]; ++j) nb.push_back(g.xyz[grid.items[j]]);
  };
  std::size_t cursor[9];
  bool cursor_set = false;
  for (std::size_t cc = c_begin; cc < c_end; ++cc) {
    nb.clear();
    const std::uint64_t k = keys[cc];
    const auto field = [](std::uint64_t v) { return v & 0x1fffff; };
    if (field(k >> 42) == 0 || field(k >> 42) == 0x1fffff || field(k >> 21) == 0 || field(k >> 21) == 0x1fffff ||
        field(k) == 0 || field(k) == 0x1fffff) {
      // A cell at the edge of the key space (its neighbours' keys wrap): each neighbour searched for.
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const std::uint64_t s = shiftKey(k, dx, dy, dz);
            const auto it = std::lower_bound(keys.begin(), keys.end(), s);
            if (it != keys.end() && *it == s) append(std::size_t(it - keys.begin()));
          }
    } else {
      int col = 0;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy, ++col) {
          const std::uint64_t lo = shiftKey(k, dx, dy, -1), hi = lo + 2;
          std::size_t& c = cursor[col];
          if (!cursor_set) c = std::size_t(std::lower_bound(keys.begin(), keys.end(), lo) - keys.begin());
          while (c < keys.size() && keys[c] < lo) ++c;
          for (std::size_t e = c; e < keys.size() && keys[e] <= hi; ++e) append(e);
        }
      cursor_set = true;
    }
  for (std::uint32_t jj = grid.start[cc]; jj < grid.start[cc + 1]; ++jj) {
    const std::size_t i = grid.items[jj];
    const Eigen::Vector3f& c = g.xyz[i];
    // The sums of d and d d^T over the neighbours within the radius, the covariance's six distinct entries only
    // (each the same sum of the same products as the full outer product's: the same doubles).
    double sx = 0, sy = 0, sz = 0, cxx = 0, cxy = 0, cxz = 0, cyy = 0, cyz = 0, czz = 0;
    int m = 0;
    for (const Eigen::Vector3f& q : nb) {
      const Eigen::Vector3f d = q - c;
      if (d.squaredNorm() > radius2) continue;
      const double x = d.x(), y = d.y(), z = d.z();
      sx += x;
      sy += y;
      sz += z;
      cxx += x * x;
      cxy += x * y;
      cxz += x * z;
      cyy += y * y;
      cyz += y * z;
      czz += z * z;
      ++m;
    }
    Eigen::Vector3d mean(sx, sy, sz);
    Eigen::Matrix3d cov;
    cov << cxx, cxy, cxz, cxy, cyy, cyz, cxz, cyz, czz;
    if (m >= 3) {
      mean /= m;
      cov = cov / m - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(cov);
      const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);  // ascending
      g.normals[i] = es.eigenvectors().col(0).cast<float>();
      // The neighbourhood's centroid far off the point: the point lies on the surface's boundary.
      if (mean.norm() > 0.25 * radius) g.inward[i] = mean.normalized().cast<float>();
      // Projection onto the local plane through the neighbourhood centroid (denoised position).
      const Eigen::Vector3d nd = es.eigenvectors().col(0);
      if (ev[1] > 4.0 * ev[0]) g.on_plane[i] = (c.cast<double>() + nd * nd.dot(mean)).cast<float>();
      g.planarity[i] = ev[2] > 0 ? float((ev[1] - ev[0]) / ev[2]) : 0.f;
      // Points on a surface patch of area pi r^2: spacing ~ sqrt(area / count).
      const double spacing = std::sqrt(M_PI * radius2 / m);
      g.spacing_m[i] = float(std::clamp(spacing, 0.7 * p.voxel_m, p.max_splat_m));
    } else {
      g.spacing_m[i] = float(p.max_splat_m);
    }
    if (g.anchor[i] >= 0) {
      const Eigen::Vector3f cam = keyframes[std::size_t(g.anchor[i])].T_world_cam.translation().cast<float>();
      if (g.normals[i].dot(cam - c) < 0) g.normals[i] = -g.normals[i];
    }
  }
  }
  });
  return g;
}

PointTemperatures MapBuilder::Impl::assign(const std::vector<Eigen::Vector3f>& q, const std::vector<Eigen::Vector3f>& qn,
                                           const std::vector<float>* q_spacing,
                                           const std::vector<Eigen::Vector3f>* q_inward, const Geometry& occ,
                                           const ProgressFn& progress) const {
  const MapParams& p = params;
  const std::size_t nq = q.size();
  PointTemperatures out;
  out.temp_k.assign(nq, kNaN);
  out.views.assign(nq, 0);
  if (keyframes.empty() || nq == 0) return out;

  // Sharpness relative to the median keyframe: motion-blurred frames count less.
  std::vector<float> sharp_w(keyframes.size(), 1.f);
  if (p.weight_sharpness) {
    std::vector<float> s;
    for (const auto& k : keyframes)
      if (!k.frame.empty()) s.push_back(k.sharpness);
    if (!s.empty()) {
      std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
      const float med = std::max(1e-6f, s[s.size() / 2]);
      for (std::size_t k = 0; k < keyframes.size(); ++k) {
        const float r = std::clamp(keyframes[k].sharpness / med, 0.1f, 1.f);
        sharp_w[k] = r * r;
      }
    }
  }

  // Coarse cells for culling per view.
  const float coarse = 4.f;
  CellIndex qcells, ocells;
  qcells.build(q, coarse, p.threads);
  ocells.build(occ.xyz, coarse, p.threads);

  const int D = std::max(1, p.zbuffer_downsample);
  const int zw = (camera.width + D - 1) / D, zh = (camera.height + D - 1) / D;
  const float cos_max = float(std::cos(p.max_incidence_deg * M_PI / 180.0));
  const float view_r = float(p.view_max_range_m);
  const float cell_radius = coarse * 0.87f;
  const float cell_reach = view_r + cell_radius;
  const float fx = float(camera.fx);
  const double rmax2 = std::pow(0.5 * camera.width, 2) + std::pow(0.5 * camera.height, 2);
  const bool distorted = camera.hasDistortion();

  // The field of view: bounds of the normalised coordinates (x/z, y/z) of the image border and the largest
  // angle of a pixel ray from the optical axis. Points outside are not projected at all (cheaper, and a
  // polynomial distortion model can fold points far outside the field of view back into the image).
  float nx_lo = kInf, nx_hi = -kInf, ny_lo = kInf, ny_hi = -kInf, half_fov = 0.f;
  {
    auto border = [&](double u, double v) {
      const Eigen::Vector3d r = camera.unproject(Eigen::Vector2d(u, v));
      nx_lo = std::min(nx_lo, float(r.x()));
      nx_hi = std::max(nx_hi, float(r.x()));
      ny_lo = std::min(ny_lo, float(r.y()));
      ny_hi = std::max(ny_hi, float(r.y()));
      half_fov = std::max(half_fov, float(std::atan(std::hypot(r.x(), r.y()))));
    };
    const double W = camera.width - 1.0, H = camera.height - 1.0;
    for (int k = 0; k <= 32; ++k) {
      const double f = k / 32.0;
      border(f * W, 0);
      border(f * W, H);
      border(0, f * H);
      border(W, f * H);
    }
  }
  // Margins: query points need only be near the image (the exact border test follows); occluders splat up to
  // 12 z-buffer cells, so they may lie a little further outside.
  const float q_margin = 0.02f, o_margin = 0.05f + 12.f * float(D) / fx;
  const float cone = half_fov + o_margin;

  auto project = [&](const Eigen::Vector3f& pc, float& u, float& v) {
    const double x = double(pc.x()) / pc.z(), y = double(pc.y()) / pc.z();
    if (!distorted) {
      u = float(camera.fx * x + camera.cx);
      v = float(camera.fy * y + camera.cy);
      return true;
    }
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (camera.k1 + r2 * (camera.k2 + r2 * camera.k3));
    const double xd = x * radial + 2.0 * camera.p1 * x * y + camera.p2 * (r2 + 2.0 * x * x);
    const double yd = y * radial + camera.p1 * (r2 + 2.0 * y * y) + 2.0 * camera.p2 * x * y;
    u = float(camera.fx * xd + camera.cx);
    v = float(camera.fy * yd + camera.cy);
    return true;
  };
  auto inView = [&](const Eigen::Vector3f& pc, float margin) {
    const float x = pc.x() / pc.z(), y = pc.y() / pc.z();
    return x >= nx_lo - margin && x <= nx_hi + margin && y >= ny_lo - margin && y <= ny_hi + margin;
  };

  // One view's samples: point index, temperature, weight (negative: the sample sits on a silhouette).
  // Pass 1 and the outlier pass use the same samples, so each view is rendered once.
  struct Sample {
    std::uint32_t i;
    float temp_k;
    float w;
  };
  struct Scratch {
    std::vector<float> zbuf;
    std::vector<std::uint32_t> cand_q, cand_o;
  };
  std::vector<std::vector<Sample>> samples(keyframes.size());

  auto viewSamples = [&](std::size_t ki, Scratch& sc, std::vector<Sample>& outs) {
    const Keyframe& kf = keyframes[ki];
    if (kf.frame.empty()) return;
    const SE3 T_cw = kf.T_world_cam.inverse();
    const Eigen::Matrix3f R = T_cw.rotation().cast<float>();
    const Eigen::Vector3f t = T_cw.translation().cast<float>();
    const Eigen::Vector3f C = kf.T_world_cam.translation().cast<float>();
    const Eigen::Vector3f fwd = kf.T_world_cam.rotation().col(2).cast<float>();
    // Pose a little earlier (from the previous keyframe): a microbolometer's lag smears the scene along the
    // image motion, so a sample whose recent image path crosses a silhouette is a mixed one.
    bool have_past = false;
    Eigen::Matrix3f R_past;
    Eigen::Vector3f t_past;
    if (p.smear_s > 0 && ki > 0) {
      const Keyframe& prev = keyframes[ki - 1];
      const double gap = double(kf.stamp_ns - prev.stamp_ns) * 1e-9;
      if (gap > 1e-3 && gap < 2.0) {
        const double s_past = std::max(0.0, 1.0 - p.smear_s / gap);
        const SE3 T_past_cw = SE3::interpolate(prev.T_world_cam, kf.T_world_cam, s_past).inverse();
        R_past = T_past_cw.rotation().cast<float>();
        t_past = T_past_cw.translation().cast<float>();
        have_past = true;
      }
    }
    // Cells within reach whose bounding sphere meets the viewing cone.
    auto cull = [&](const CellIndex& cells, std::vector<std::uint32_t>& cand) {
      cand.clear();
      for (std::size_t c = 0; c < cells.keys.size(); ++c) {
        const Eigen::Vector3f d = keyCentre(cells.keys[c], cells.size) - C;
        const float dist2 = d.squaredNorm();
        if (dist2 > cell_reach * cell_reach) continue;
        const float dist = std::sqrt(dist2);
        if (dist > cell_radius) {
          const float angle = std::acos(std::clamp(d.dot(fwd) / dist, -1.f, 1.f));
          if (angle > cone + std::asin(cell_radius / dist)) continue;
        }
        cand.insert(cand.end(), cells.items.begin() + cells.start[c], cells.items.begin() + cells.start[c + 1]);
      }
    };
    cull(qcells, sc.cand_q);
    if (sc.cand_q.empty()) return;
    cull(ocells, sc.cand_o);

    // Z-buffer of the occluders, each splatted by its local spacing.
    std::vector<float>& zbuf = sc.zbuf;
    zbuf.assign(std::size_t(zw) * zh, kInf);
    for (std::uint32_t i : sc.cand_o) {
      const Eigen::Vector3f pc = transformed(R, t, occ.xyz[i]);
      if (pc.z() < float(p.min_range_m) * 0.5f || !inView(pc, o_margin)) continue;
      float u, v;
      if (!project(pc, u, v)) continue;
      const float r = std::clamp(occ.spacing_m[i] * fx / (pc.z() * D), 0.5f, 12.f);
      const float zu = u / D, zv = v / D;
      const int x0 = std::max(0, int(std::floor(zu - r + 0.5f))), x1 = std::min(zw - 1, int(std::floor(zu + r - 0.5f)));
      const int y0 = std::max(0, int(std::floor(zv - r + 0.5f))), y1 = std::min(zh - 1, int(std::floor(zv + r - 0.5f)));
      for (int y = y0; y <= y1; ++y) {
        float* row = &zbuf[std::size_t(y) * zw];
        for (int x = x0; x <= x1; ++x) row[x] = std::min(row[x], pc.z());
      }
    }

    const float border = float(p.image_border_px);
    const float W = float(camera.width), H = float(camera.height);
    for (std::uint32_t i : sc.cand_q) {
      const Eigen::Vector3f pc = transformed(R, t, q[i]);
      const float z = pc.z();
      if (z < float(p.min_range_m) || !inView(pc, q_margin)) continue;
      const float dist = pc.norm();
      if (dist > view_r) continue;
      float u, v;
      if (!project(pc, u, v)) continue;
      if (u < border || v < border || u > W - 1 - border || v > H - 1 - border) continue;
      float cosi = 1.f;
      if (!qn.empty()) {
        const Eigen::Vector3f nc = R * qn[i];
        cosi = std::abs(nc.dot(pc)) / dist;
        if (cosi < cos_max) continue;
      }
      const float spacing = q_spacing ? (*q_spacing)[i] : float(p.voxel_m);
      const float tan_i = std::min(3.f, std::sqrt(std::max(0.f, 1.f - cosi * cosi)) / std::max(cosi, 1e-3f));
      const float tol = float(p.occlusion_tolerance_m) + 0.02f * z + spacing * tan_i;
      const int zx = std::min(zw - 1, int(u / D)), zy = std::min(zh - 1, int(v / D));
      const float zmin = zbuf[std::size_t(zy) * zw + zx];
      if (z > zmin + tol) continue;  // hidden behind a nearer surface
      // Mixed pixels at silhouettes: a much nearer or much farther surface right next to the sample.
      const float jump = 2.f * tol + std::max(0.3f, 0.1f * z);
      // A sample at a silhouette is moved a few pixels away from the discontinuity, onto the same surface,
      // so edges stay sharp instead of mixing both sides; if that is impossible it is down-weighted.
      bool silhouette = false;
      float dir_x = 0, dir_y = 0;
      // Probe beyond this point's own splat: splats overhang the true silhouette by up to their radius.
      const int probe = std::clamp(int(spacing * fx / (z * D) + 2.5f), 2, 10);
      for (int k = 0; k < 8; ++k) {
        static const int ox[8] = {-1, 1, 0, 0, -1, 1, -1, 1}, oy[8] = {0, 0, -1, 1, -1, -1, 1, 1};
        const int x = zx + probe * ox[k], y = zy + probe * oy[k];
        if (x < 0 || y < 0 || x >= zw || y >= zh) continue;
        const float zn = zbuf[std::size_t(y) * zw + x];
        // An empty cell is a gap between LiDAR rings as often as sky: only finite depths count.
        if (zn < z - jump || (zn > z + jump && zn < kInf)) {
          silhouette = true;
          dir_x += float(ox[k]);
          dir_y += float(oy[k]);
        }
      }
      if (!silhouette && have_past) {
        const Eigen::Vector3f pp = R_past * q[i] + t_past;
        float up, vp;
        if (pp.z() > 0 && project(pp, up, vp)) {
          const float du = up - u, dv = vp - v;
          const float len = std::sqrt(du * du + dv * dv);
          if (len > 1.f) {
            // Walk the smear path (plus this point's probe margin) in z-buffer cells.
            const float reach = (len + float(probe * D)) / len;
            const int steps = std::min(16, int(len * reach / D) + 1);
            for (int k = 1; k <= steps && !silhouette; ++k) {
              const float f = reach * float(k) / float(steps);
              const int x = int((u + f * du) / D), y = int((v + f * dv) / D);
              if (x < 0 || y < 0 || x >= zw || y >= zh) break;
              const float zn = zbuf[std::size_t(y) * zw + x];
              if (zn < z - jump || zn > z + jump) silhouette = true;  // includes empty (sky) cells
            }
          }
        }
      }
      float edge_weight = 1.f;
      if (!silhouette && q_inward && (*q_inward)[i].squaredNorm() > 0) {
        // Edge of a surface (nothing behind it in the map, e.g. against the sky): sample a few pixels
        // inside the surface, where the pixel does not mix in what lies beyond the edge.
        const Eigen::Vector3f pin = R * (q[i] + 0.05f * (*q_inward)[i]) + t;
        float ui, vi;
        if (pin.z() > 0 && project(pin, ui, vi)) {
          const float du = ui - u, dv = vi - v, len = std::sqrt(du * du + dv * dv);
          // Only at a real edge (nothing, or something much farther, just outside): a boundary in the map
          // next to a surface of another material (a car body below its windows) is not one.
          bool open_outside = false;
          if (len > 1e-3f) {
            const float out_px = float(probe * D);
            const int ox = int((u - out_px * du / len) / D), oy = int((v - out_px * dv / len) / D);
            if (ox >= 0 && oy >= 0 && ox < zw && oy < zh) {
              const float zo = zbuf[std::size_t(oy) * zw + ox];
              open_outside = zo == kInf || zo > z + jump;
            }
          }
          if (open_outside) {
            const float su = u + 3.f * du / len, sv = v + 3.f * dv / len;
            if (su >= border && sv >= border && su <= W - 1 - border && sv <= H - 1 - border) {
              u = su;
              v = sv;
              edge_weight = 0.5f;
            }
          }
        }
      }
      if (silhouette) {
        edge_weight = float(p.silhouette_weight);
        const float len = std::sqrt(dir_x * dir_x + dir_y * dir_y);
        if (len > 0) {
          const float su = u - 3.f * dir_x / len, sv = v - 3.f * dir_y / len;
          if (su >= border && sv >= border && su <= W - 1 - border && sv <= H - 1 - border) {
            const int sx = std::min(zw - 1, int(su / D)), sy = std::min(zh - 1, int(sv / D));
            const float zs = zbuf[std::size_t(sy) * zw + sx];
            if (std::abs(zs - z) <= tol + 0.05f * z) {
              u = su;
              v = sv;
              edge_weight = 0.3f;
            }
          }
        }
      }
      // Bilinear sample of the raw counts, then kelvin.
      const int x0 = int(u), y0 = int(v);
      const float ax = u - x0, ay = v - y0;
      const std::uint16_t* c = kf.frame.counts.data() + std::size_t(y0) * kf.frame.width + x0;
      const float counts = (1 - ay) * ((1 - ax) * c[0] + ax * c[1]) +
                           ay * ((1 - ax) * c[kf.frame.width] + ax * c[kf.frame.width + 1]);
      const double apparent = radiometry.countsToKelvin(double(counts));
      const float temp = float(p.object.active() ? p.object.objectKelvin(apparent) : apparent);
      if (!std::isfinite(temp)) continue;
      double w = cosi / (1.0 + std::pow(dist / p.distance_scale_m, 2)) * sharp_w[ki];
      if (p.weight_vignetting) {
        const double du = u - camera.cx, dv = v - camera.cy;
        w *= 1.0 - 0.6 * std::min(1.0, (du * du + dv * dv) / rmax2);
      }
      w *= edge_weight;
      outs.push_back({i, temp, silhouette ? -float(w) : float(w)});
    }
  };

  // Views in parallel (each worker its own z-buffer); the samples are merged in keyframe order below, so the
  // result does not depend on the number of threads.
  const std::size_t nk = keyframes.size();
  const int workers = workerCount(p.threads, nk);
  std::atomic<std::size_t> next{0}, done{0};
  auto work = [&](bool report) {
    Scratch sc;
    for (std::size_t ki; (ki = next.fetch_add(1)) < nk;) {
      viewSamples(ki, sc, samples[ki]);
      const std::size_t d = done.fetch_add(1) + 1;
      if (report && progress) progress(0.9 * double(d) / double(nk));
    }
  };
  {
    std::vector<std::thread> pool;
    for (int w = 1; w < workers; ++w) pool.emplace_back(work, false);
    work(true);
    for (auto& th : pool) th.join();
  }

  // Fusion: weighted mean; then (outlier pass) the same samples again without those far from that mean.
  std::vector<double> sw(nq), swt(nq), sw_clean(nq);
  std::vector<std::uint16_t> views(nq);
  std::vector<float> mean1;
  const int passes = p.outlier_k > 0 ? 2 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    std::fill(sw.begin(), sw.end(), 0.0);
    std::fill(swt.begin(), swt.end(), 0.0);
    std::fill(sw_clean.begin(), sw_clean.end(), 0.0);
    std::fill(views.begin(), views.end(), std::uint16_t(0));
    for (const auto& view : samples)
      for (const Sample& s : view) {
        if (pass == 1) {
          const float m = mean1[s.i];
          if (std::isfinite(m) && std::abs(s.temp_k - m) > float(p.outlier_k)) continue;
        }
        const bool silhouette = std::signbit(s.w);
        const double w = std::abs(double(s.w));
        if (!silhouette) sw_clean[s.i] += w;
        sw[s.i] += w;
        swt[s.i] += w * s.temp_k;
        if (views[s.i] < 65535) ++views[s.i];
      }
    if (pass == 0 && passes == 2) {
      mean1.assign(nq, kNaN);
      for (std::size_t i = 0; i < nq; ++i)
        if (sw[i] > 0) mean1[i] = float(swt[i] / sw[i]);
    }
  }
  for (std::size_t i = 0; i < nq; ++i) {
    // Seen only across silhouettes (thin or distant objects whose every sample mixes in what is behind):
    // no reliable temperature.
    if (p.require_clean_view && sw_clean[i] <= 0) sw[i] = 0;
    if (views[i] < p.min_views) sw[i] = 0;
    if (sw[i] > 0) {
      out.temp_k[i] = float(swt[i] / sw[i]);
      out.views[i] = views[i];
    } else {  // no view, or views that disagree with each other by more than outlier_k: no reliable value
      out.temp_k[i] = kNaN;
      out.views[i] = 0;
    }
  }
  if (progress) progress(1.0);
  return out;
}

ThermoCloud MapBuilder::build(const ProgressFn& progress) const {
  const auto f = impl_->fused(progress);
  ThermoCloud cloud;
  cloud.xyz = f->geometry->xyz;
  cloud.temp_k = f->temperatures.temp_k;
  cloud.views = f->temperatures.views;
  return cloud;
}

std::vector<AnchoredPoints> MapBuilder::buildAnchored(const ProgressFn& progress) const {
  const auto f = impl_->fused(progress);
  const Geometry& g = *f->geometry;
  const PointTemperatures& t = f->temperatures;
  std::vector<AnchoredPoints> out(impl_->keyframes.size());
  std::vector<SE3> T_cw;
  for (std::size_t k = 0; k < impl_->keyframes.size(); ++k) {
    out[k].keyframe_id = impl_->keyframes[k].id;
    T_cw.push_back(impl_->keyframes[k].T_world_cam.inverse());
  }
  for (std::size_t i = 0; i < g.xyz.size(); ++i) {
    const std::int32_t a = g.anchor[i];
    if (a < 0) continue;
    AnchoredPoints& ap = out[std::size_t(a)];
    ap.xyz_cam.push_back((T_cw[std::size_t(a)] * g.xyz[i].cast<double>()).cast<float>());
    ap.temp_k.push_back(t.temp_k[i]);
    ap.views.push_back(t.views[i]);
  }
  return out;
}

PointTemperatures MapBuilder::temperaturesAt(const std::vector<Eigen::Vector3f>& points_world,
                                             const std::vector<Eigen::Vector3f>& normals_world,
                                             const ProgressFn& progress) const {
  const auto g = impl_->sharedGeometry();
  return impl_->assign(points_world, normals_world, nullptr, nullptr, *g, progress);
}

MapBuilder mapBuilderFromStore(const MapStore& store, const MapParams& params, const ProgressFn& progress) {
  const auto calib = store.calibration();
  if (!calib) throw InputError(store.path() + ": the map store holds no calibration");
  MapBuilder b(*calib, params);
  const auto ids = store.keyframeIds();
  // In batches: the frames of a batch are decoded in parallel, and the progress moves per batch.
  const std::size_t batch = 32;
  for (std::size_t i = 0; i < ids.size(); i += batch) {
    const std::vector<std::int64_t> part(ids.begin() + std::ptrdiff_t(i),
                                         ids.begin() + std::ptrdiff_t(std::min(ids.size(), i + batch)));
    for (KeyframeData& kf : store.readKeyframes(part, true, params.threads)) b.addKeyframe(std::move(kf));
    if (progress) progress(double(i + part.size()) / double(ids.size()));
  }
  return b;
}

}  // namespace thermomap
