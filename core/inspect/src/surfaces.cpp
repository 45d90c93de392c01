// The map's surfaces: near-planar pieces grown over 0.25 m voxels of the map geometry, each rasterised in its
// own plane, closed over the gaps between LiDAR rings, and given temperatures from the keyframes.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <unordered_map>

#include "thermomap/inspect/anomaly.h"
#include "thermomap/inspect/surface_closing.h"
#include "thermomap/mapping/map_builder.h"

namespace thermomap::inspect {

namespace {

constexpr double kVoxelM = 0.25;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

struct Voxel {
  std::int64_t key = 0;
  std::uint32_t begin = 0, end = 0;  // into the sorted point order
  Vec3 centroid = Vec3::Zero(), normal = Vec3::Zero();
  bool usable = false;
  int segment = -1;
};

std::int64_t voxelKey(int x, int y, int z) {
  return (std::int64_t(x + (1 << 20)) << 42) | (std::int64_t(y + (1 << 20)) << 21) | std::int64_t(z + (1 << 20));
}

// Points some keyframe camera had in its view cone within the range, tested per 4 m cell of the map (a cell
// partly in view counts whole; the cells' temperatures decide later). Much cheaper than fusing the map.
std::vector<std::uint8_t> inSomeView(const MapBuilder& builder, const MapBuilder::Geometry& geo, double range_m) {
  const double cell = 4.0;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells;
  for (std::uint32_t i = 0; i < geo.xyz.size(); ++i) {
    const Eigen::Vector3f& x = geo.xyz[i];
    cells[voxelKey(int(std::floor(x.x() / cell)), int(std::floor(x.y() / cell)), int(std::floor(x.z() / cell)))].push_back(i);
  }
  const PinholeRadTan& K = builder.camera();
  const double half_fov = std::atan(std::hypot(0.5 * K.width / K.fx, 0.5 * K.height / K.fy));
  const double rc = 0.87 * cell;
  std::vector<std::uint8_t> seen(geo.xyz.size(), 0);
  const auto views = builder.keyframeViews();
  for (const auto& [key, pts] : cells) {
    Vec3 q = Vec3::Zero();
    for (std::uint32_t i : pts) q += geo.xyz[i].cast<double>();
    q /= double(pts.size());
    for (const auto& v : views) {
      const Vec3 c = v.T_world_cam->translation();
      const Vec3 d = q - c;
      const double dist = d.norm();
      if (dist > range_m + rc) continue;
      const Vec3 axis = v.T_world_cam->rotation().col(2);
      const double ang = std::acos(std::clamp(d.dot(axis) / std::max(dist, 1e-9), -1.0, 1.0));
      if (dist > rc && ang > half_fov + std::asin(std::min(1.0, rc / dist))) continue;
      for (std::uint32_t i : pts) seen[i] = 1;
      break;
    }
  }
  return seen;
}

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Vec3 mapUpDirection(const MapBuilder& builder) {
  Vec3 up = Vec3::Zero();
  for (const auto& kv : builder.keyframeViews()) up -= kv.T_world_cam->rotation().col(1);
  return up.norm() > 1e-9 ? Vec3(up.normalized()) : Vec3(Vec3::UnitZ());
}

std::vector<SurfaceGrid> buildSurfaceGrids(const MapBuilder& builder, const InspectParams& p, InspectReport* report,
                                           const InspectProgress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  InspectReport local;
  InspectReport& rep = report ? *report : local;
  // Occupancy from the points a camera had in view (surfaces no camera saw are not inspected).
  const auto geometry = builder.sharedGeometry();
  const MapBuilder::Geometry& geo = *geometry;
  if (progress) progress(0.3);
  const std::vector<std::uint8_t> viewed = inSomeView(builder, geo, p.view_range_m);
  rep.map_points = geo.xyz.size();

  // Voxels of the points with a temperature and a flat neighbourhood.
  std::vector<std::pair<std::int64_t, std::uint32_t>> order;
  order.reserve(geo.xyz.size());
  for (std::size_t i = 0; i < geo.xyz.size(); ++i) {
    if (!viewed[i] || geo.planarity[i] < 0.5f || !geo.normals[i].allFinite()) continue;
    const Eigen::Vector3f& x = geo.xyz[i];
    order.emplace_back(voxelKey(int(std::floor(x.x() / kVoxelM)), int(std::floor(x.y() / kVoxelM)),
                                int(std::floor(x.z() / kVoxelM))),
                       std::uint32_t(i));
  }
  // Sorted in two halves on two threads, then merged: the entries are unique (point index), so the order is
  // the one a single std::sort gives.
  const auto mid = order.begin() + std::ptrdiff_t(order.size() / 2);
  if (p.threads != 1 && std::thread::hardware_concurrency() > 1 && order.size() > 100000) {
    std::thread lower([&] { std::sort(order.begin(), mid); });
    std::sort(mid, order.end());
    lower.join();
    std::inplace_merge(order.begin(), mid, order.end());
  } else {
    std::sort(order.begin(), order.end());
  }
  std::vector<Voxel> vox;
  std::unordered_map<std::int64_t, std::uint32_t> index;
  for (std::size_t a = 0; a < order.size();) {
    std::size_t b = a;
    Voxel v;
    v.key = order[a].first;
    while (b < order.size() && order[b].first == v.key) {
      v.centroid += geo.xyz[order[b].second].cast<double>();
      v.normal += geo.normals[order[b].second].cast<double>();
      ++b;
    }
    const double n = double(b - a);
    v.begin = std::uint32_t(a);
    v.end = std::uint32_t(b);
    v.centroid /= n;
    v.usable = n >= 3 && v.normal.norm() >= 0.8 * n;  // consistent normals: not an edge or a corner
    v.normal.normalize();
    index.emplace(v.key, std::uint32_t(vox.size()));
    vox.push_back(v);
    a = b;
  }

  // The closing radius grows with the range (surface_closing.h): from the nearest keyframe.
  std::vector<Vec3> cams;
  for (const auto& kv : builder.keyframeViews()) cams.push_back(kv.T_world_cam->translation());
  auto nearestCam = [&](const Vec3& x) {
    std::size_t best = 0;
    double r2 = 1e30;
    for (std::size_t c = 0; c < cams.size(); ++c)
      if ((x - cams[c]).squaredNorm() < r2) r2 = (x - cams[best = c]).squaredNorm();
    return best;
  };
  auto closingRadiusAt = [&](const Vec3& x) {
    if (p.ring_spacing_deg <= 0 || cams.empty()) return p.fill_gap_m;
    return ringGapRadiusM((x - cams[nearestCam(x)]).norm(), p);
  };
  const Vec3 up = mapUpDirection(builder);
  // Region growing over voxels against the piece's running plane; biggest voxels first (deterministic).
  std::vector<std::uint32_t> seeds(vox.size());
  for (std::uint32_t i = 0; i < seeds.size(); ++i) seeds[i] = i;
  std::stable_sort(seeds.begin(), seeds.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return vox[a].end - vox[a].begin > vox[b].end - vox[b].begin; });
  const double cos_max = std::cos(p.plane_angle_deg * M_PI / 180.0);
  struct Piece {
    std::vector<std::uint32_t> voxels;
    Vec3 point, normal;
  };
  std::vector<Piece> pieces;
  std::vector<std::uint32_t> queue;
  for (std::uint32_t s : seeds) {
    if (!vox[s].usable || vox[s].segment >= 0) continue;
    const int id = int(pieces.size());
    Piece piece;
    Vec3 psum = Vec3::Zero(), nsum = Vec3::Zero();
    double wsum = 0;
    Vec3 P = vox[s].centroid, N = vox[s].normal;
    queue.assign(1, s);
    vox[s].segment = id;
    for (std::size_t qi = 0; qi < queue.size(); ++qi) {
      const Voxel& v = vox[queue[qi]];
      piece.voxels.push_back(queue[qi]);
      const double w = double(v.end - v.begin);
      psum += v.centroid * w;
      nsum += v.normal * w;
      wsum += w;
      if ((piece.voxels.size() & (piece.voxels.size() - 1)) == 0) {  // refit at powers of two
        P = psum / wsum;
        N = nsum.normalized();
      }
      const int x = int((v.key >> 42) & 0x1FFFFF) - (1 << 20), y = int((v.key >> 21) & 0x1FFFFF) - (1 << 20),
                z = int(v.key & 0x1FFFFF) - (1 << 20);
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const auto it = index.find(voxelKey(x + dx, y + dy, z + dz));
            if (it == index.end()) continue;
            Voxel& nb = vox[it->second];
            if (!nb.usable || nb.segment >= 0) continue;
            if (std::abs(nb.normal.dot(N)) < cos_max) continue;
            if (std::abs((nb.centroid - P).dot(N)) > 1.5 * p.plane_distance_m) continue;
            nb.segment = id;
            queue.push_back(it->second);
          }
      // Far from the path the rings are farther apart than a voxel: look across the gap, in the plane, up
      // (rings on a wall) and away from the sensor (rings on the ground), for the next ring's voxels.
      const std::size_t nc = cams.empty() ? 0 : nearestCam(v.centroid);
      const double gap_r = p.ring_spacing_deg > 0 && !cams.empty()
                               ? ringGapRadiusM((v.centroid - cams[nc]).norm(), p) : p.fill_gap_m;
      if (gap_r > p.fill_gap_m) {
        const int reach = int(std::ceil(2.0 * gap_r / kVoxelM));
        const Vec3 across[2] = {up, (v.centroid - cams[nc]).normalized()};
        for (Vec3 dir : across) {
          dir -= N * N.dot(dir);
          if (dir.norm() < 0.3) continue;
          dir.normalize();
          for (double sgn : {1.0, -1.0})
            for (int t = 2; t <= reach; ++t) {
              const Vec3 q = v.centroid + dir * (sgn * t * kVoxelM);
              const auto it = index.find(voxelKey(int(std::floor(q.x() / kVoxelM)), int(std::floor(q.y() / kVoxelM)),
                                                  int(std::floor(q.z() / kVoxelM))));
              if (it == index.end()) continue;
              Voxel& nb = vox[it->second];
              if (nb.usable && nb.segment < 0 && std::abs(nb.normal.dot(N)) >= cos_max &&
                  std::abs((nb.centroid - P).dot(N)) <= 1.5 * p.plane_distance_m) {
                nb.segment = id;
                queue.push_back(it->second);
              }
              break;  // the gap ends at the first voxel
            }
        }
      }
    }
    piece.point = psum / wsum;
    piece.normal = nsum.normalized();
    if (piece.voxels.size() * kVoxelM * kVoxelM >= 0.5 * p.min_surface_m2) pieces.push_back(std::move(piece));
    else
      for (std::uint32_t k : piece.voxels) vox[k].segment = -2;  // too small, not a seed again
  }
  rep.segment_s = seconds(t0);

  // Rasters: the piece's points in its plane, closed over the gaps between LiDAR rings.
  std::vector<SurfaceGrid> grids;
  std::vector<Eigen::Vector3f> samples, normals;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> sample_cell;  // grid, cell
  const double cell = p.cell_m;
  constexpr int kRangeBlock = 8;  // cells per side of a block sharing one closing radius
  for (const Piece& piece : pieces) {
    SurfaceGrid g;
    g.cell_m = cell;
    g.normal = piece.normal;
    g.up = up;
    // u horizontal along a wall; on floors and ceilings any direction in the plane.
    const Vec3 h = up.cross(g.normal);
    const Vec3 any = std::abs(g.normal.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    g.u = h.norm() > 0.3 ? h.normalized() : (any - g.normal * g.normal.dot(any)).normalized();
    g.v = g.normal.cross(g.u).normalized();
    double s0 = 1e30, s1 = -1e30, t0v = 1e30, t1 = -1e30;
    std::vector<Eigen::Vector2d> st;
    std::vector<float> st_h;  // each point's offset along the normal
    for (std::uint32_t vi : piece.voxels)
      for (std::uint32_t k = vox[vi].begin; k < vox[vi].end; ++k) {
        const Vec3 x = geo.xyz[order[k].second].cast<double>() - piece.point;
        if (std::abs(x.dot(g.normal)) > p.plane_distance_m) continue;
        st.emplace_back(x.dot(g.u), x.dot(g.v));
        st_h.push_back(float(x.dot(g.normal)));
        s0 = std::min(s0, st.back().x());
        s1 = std::max(s1, st.back().x());
        t0v = std::min(t0v, st.back().y());
        t1 = std::max(t1, st.back().y());
      }
    if (st.size() < 10) continue;
    double max_gap_m = p.fill_gap_m;
    for (std::uint32_t vi : piece.voxels) max_gap_m = std::max(max_gap_m, closingRadiusAt(vox[vi].centroid));
    const double pad = max_gap_m + cell;
    g.width = int(std::ceil((s1 - s0 + 2 * pad) / cell));
    g.height = int(std::ceil((t1 - t0v + 2 * pad) / cell));
    if (double(g.width) * g.height > 3e7) continue;  // a runaway piece; not a surface to inspect
    g.origin = piece.point + g.u * (s0 - pad) + g.v * (t0v - pad);
    std::vector<std::uint8_t> occ(std::size_t(g.width) * g.height, 0);
    std::vector<std::pair<std::size_t, float>> cell_h;  // a point's cell, its offset along the normal
    cell_h.reserve(st.size());
    for (std::size_t q = 0; q < st.size(); ++q) {
      const int i = std::clamp(int((st[q].x() - s0 + pad) / cell), 0, g.width - 1);
      const int j = std::clamp(int((st[q].y() - t0v + pad) / cell), 0, g.height - 1);
      occ[g.index(i, j)] = 1;
      cell_h.emplace_back(g.index(i, j), st_h[q]);
    }
    // Closing: dilate by the gap radius, then erode by it (one radius per block of cells).
    const int bw = (g.width + kRangeBlock - 1) / kRangeBlock, bh = (g.height + kRangeBlock - 1) / kRangeBlock;
    std::vector<double> radius(std::size_t(bw) * bh);
    for (int bj = 0; bj < bh; ++bj)
      for (int bi = 0; bi < bw; ++bi)
        radius[std::size_t(bj) * bw + bi] =
            closingRadiusAt(g.origin + (g.u * (bi + 0.5) + g.v * (bj + 0.5)) * (kRangeBlock * cell)) / cell;
    closeSurfaceRaster(occ, g.width, g.height, radius, kRangeBlock);
    std::size_t n_in = 0;
    for (std::uint8_t o : occ) n_in += o;
    if (n_in * cell * cell < p.min_surface_m2) continue;
    g.id = int(grids.size()) + 1;
    g.closing_radius_m = max_gap_m;
    g.temp_k.assign(occ.size(), kNaN);
    g.views.assign(occ.size(), 0);
    // Within 0.25 m of the piece's edge a cell is sampled on the map's surface where the plane lies 2 cm or more in
    // front of it (samplingOffsets): at a crease the plane leans towards the other surface.
    const std::vector<float> off = samplingOffsets(g.width, g.height, cell_h, occ, 5, 0.02f);
    for (int j = 0; j < g.height; ++j)
      for (int i = 0; i < g.width; ++i)
        if (occ[g.index(i, j)]) {
          samples.push_back((g.cellCenter(i, j) + g.normal * double(off[g.index(i, j)])).cast<float>());
          normals.push_back(g.normal.cast<float>());
          sample_cell.emplace_back(std::uint32_t(grids.size()), std::uint32_t(g.index(i, j)));
        }
    rep.surface_area_m2 += n_in * cell * cell;
    grids.push_back(std::move(g));
  }
  rep.surfaces = grids.size();
  rep.cells = samples.size();
  rep.segment_s = seconds(t0);

  const auto t1 = std::chrono::steady_clock::now();
  const PointTemperatures pt = builder.temperaturesAt(samples, normals, [&](double f) {
    if (progress) progress(0.35 + 0.6 * f);
  });
  for (std::size_t k = 0; k < samples.size(); ++k) {
    SurfaceGrid& g = grids[sample_cell[k].first];
    const std::uint32_t c = sample_cell[k].second;
    g.temp_k[c] = pt.temp_k[k];
    g.views[c] = pt.views[k];
    if (std::isfinite(pt.temp_k[k])) ++rep.cells_with_temperature;
  }
  rep.observed_area_m2 = rep.cells_with_temperature * cell * cell;
  rep.sample_s = seconds(t1);
  return grids;
}

}  // namespace thermomap::inspect
