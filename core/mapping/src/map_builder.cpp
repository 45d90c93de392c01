#include "map_builder_impl.h"

namespace thermomap {
namespace mapping_detail {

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


}  // namespace mapping_detail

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
