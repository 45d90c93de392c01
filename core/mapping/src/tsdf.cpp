#include "thermomap/mapping/tsdf.h"

// Marching-cubes edge and triangle tables (Bourke's, as PCL ships them; corner order below is PCL's).
#include <pcl/surface/marching_cubes.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <thread>
#include <unordered_map>

#include "thermomap/io/types.h"
#include "tsdf_fill.h"
#include "tsdf_internal.h"
#include "tsdf_volume.h"

namespace thermomap {
namespace {

using detail::Block;
using detail::floorDiv;
using detail::kB;
using detail::kBlockVoxels;
using detail::Mesh3;
using detail::packKey;
using detail::Volume;

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Map normals by voxel cell (the builder's geometry), for the point-to-plane distance of each sweep point.
// Where the map's own neighbourhood (two voxels) is not a plane - a lone LiDAR ring on a floor or a ceiling
// seen at grazing incidence is a line, whose PCA normal may point anywhere across it - a coarse plane fit
// over the map points within ~1.5 coarse cells (the neighbouring rings and keyframes) is used, when it is a
// plane and the point lies on it.
class NormalLookup {
 public:
  NormalLookup(const MapBuilder::Geometry& g, float cell, float min_planarity, float coarse_cell)
      : g_(g), inv_(1.f / cell), min_planarity_(min_planarity), coarse_inv_(coarse_cell > 0 ? 1.f / coarse_cell : 0.f),
        coarse_tol_(0.25f * coarse_cell) {
    map_.reserve(g.xyz.size() * 2);
    for (std::size_t i = 0; i < g.xyz.size(); ++i) map_.emplace(key(g.xyz[i]), std::uint32_t(i));
    if (coarse_inv_ > 0) buildCoarse();
  }
  // Unit normal of the map near p, or false (no plane there).
  bool at(const Eigen::Vector3f& p, Eigen::Vector3f& n, bool allow_coarse = true) const {
    auto it = map_.find(key(p));
    if (it == map_.end()) {
      float best = 1e30f;
      const int x = int(std::floor(p.x() * inv_)), y = int(std::floor(p.y() * inv_)), z = int(std::floor(p.z() * inv_));
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            auto jt = map_.find(packKey(x + dx, y + dy, z + dz));
            if (jt == map_.end()) continue;
            const float d = (g_.xyz[jt->second] - p).squaredNorm();
            if (d < best) {
              best = d;
              it = jt;
            }
          }
      if (it == map_.end()) return false;
    }
    n = g_.normals[it->second];
    if (n.squaredNorm() > 0.5f && g_.planarity[it->second] >= min_planarity_) return true;
    return allow_coarse && coarse(p, n);
  }

 private:
  struct Plane {
    Eigen::Vector3f n, c;
  };
  bool coarse(const Eigen::Vector3f& p, Eigen::Vector3f& n) const {
    if (coarse_inv_ <= 0) return false;
    auto it = planes_.find(coarseKey(p));
    if (it == planes_.end() || std::abs(it->second.n.dot(p - it->second.c)) > coarse_tol_) return false;
    n = it->second.n;
    return true;
  }
  void buildCoarse() {
    struct Sum {
      Eigen::Vector3d s = Eigen::Vector3d::Zero();
      Eigen::Matrix3d ss = Eigen::Matrix3d::Zero();
      std::size_t n = 0;
    };
    std::unordered_map<std::uint64_t, Sum> cells;
    for (const Eigen::Vector3f& q : g_.xyz) {
      Sum& c = cells[coarseKey(q)];
      const Eigen::Vector3d d = q.cast<double>();
      c.s += d;
      c.ss += d * d.transpose();
      ++c.n;
    }
    planes_.reserve(cells.size());
    for (const auto& [k, own] : cells) {
      const int x = int(std::int64_t(k >> 42 & 0x1fffff) - (1 << 20)), y = int(std::int64_t(k >> 21 & 0x1fffff) - (1 << 20)),
                z = int(std::int64_t(k & 0x1fffff) - (1 << 20));
      Sum t;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            auto jt = cells.find(packKey(x + dx, y + dy, z + dz));
            if (jt == cells.end()) continue;
            t.s += jt->second.s, t.ss += jt->second.ss, t.n += jt->second.n;
          }
      if (t.n < 12) continue;
      const Eigen::Vector3d mean = t.s / double(t.n);
      const Eigen::Matrix3d cov = t.ss / double(t.n) - mean * mean.transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
      const Eigen::Vector3d ev = es.eigenvalues();
      if (!(ev[2] > 0) || (ev[1] - ev[0]) / ev[2] < double(min_planarity_)) continue;
      planes_.emplace(k, Plane{es.eigenvectors().col(0).cast<float>().normalized(), mean.cast<float>()});
    }
  }
  std::uint64_t key(const Eigen::Vector3f& p) const {
    return packKey(int(std::floor(p.x() * inv_)), int(std::floor(p.y() * inv_)), int(std::floor(p.z() * inv_)));
  }
  std::uint64_t coarseKey(const Eigen::Vector3f& p) const {
    return packKey(int(std::floor(p.x() * coarse_inv_)), int(std::floor(p.y() * coarse_inv_)),
                   int(std::floor(p.z() * coarse_inv_)));
  }
  const MapBuilder::Geometry& g_;
  float inv_, min_planarity_, coarse_inv_, coarse_tol_;
  std::unordered_map<std::uint64_t, std::uint32_t> map_;
  std::unordered_map<std::uint64_t, Plane> planes_;
};

struct SweepPoint {
  Eigen::Vector3f p;
  int count;
};

// The sweep in world coordinates, averaged per cell. The cell grows with range like the footprint (a voxel up
// to where the footprint is one, then 2, 4, 8 voxels): far points are fewer splats of the same footprint.
std::vector<SweepPoint> filteredSweep(const MapBuilder::KeyframeView& kf, const Eigen::Vector3f& origin_cam,
                                      const TsdfParams& p) {
  const Eigen::Matrix3f R = kf.T_world_cam->rotation().cast<float>();
  const Eigen::Vector3f t = kf.T_world_cam->translation().cast<float>();
  const float voxel = float(p.voxel_m), tan_splat = float(std::tan(p.splat_angle_deg * M_PI / 180.0));
  std::unordered_map<std::uint64_t, std::uint32_t> cell[4];
  std::vector<SweepPoint> out;
  for (auto& c : cell) c.reserve(kf.points_cam->size() / 4);
  for (const Eigen::Vector3f& pc : *kf.points_cam) {
    const float r = (pc - origin_cam).norm();
    if (!(r >= p.min_range_m && r <= p.max_range_m)) continue;
    const float rho = std::min(r * tan_splat, float(p.max_splat_m));
    const int level = std::clamp(int(std::floor(std::log2(std::max(1.f, rho / voxel)))), 0, 3);
    const float inv = 1.f / (voxel * float(1 << level));
    const Eigen::Vector3f pw = R * pc + t;
    const std::uint64_t k =
        packKey(int(std::floor(pw.x() * inv)), int(std::floor(pw.y() * inv)), int(std::floor(pw.z() * inv)));
    auto [it, fresh] = cell[level].emplace(k, std::uint32_t(out.size()));
    if (fresh) out.push_back({pw, 1});
    else {
      out[it->second].p += pw;
      ++out[it->second].count;
    }
  }
  for (auto& s : out) s.p /= float(s.count);
  return out;
}

struct Integrator {
  const TsdfParams& p;
  const NormalLookup& normals;
  Volume& vol;
  std::size_t points = 0, skipped = 0;

  void integrate(const std::vector<SweepPoint>& sweep, const Eigen::Vector3f& o) {
    const float voxel = vol.voxel();
    const float tan_splat = float(std::tan(p.splat_angle_deg * M_PI / 180.0));
    for (const SweepPoint& sp : sweep) {
      const Eigen::Vector3f d = sp.p - o;
      const float r = d.norm();
      Eigen::Vector3f n;
      // Without a map normal (a point the map filtered out) the plane is unknown: a disk across the ray would
      // stand as a fin on a floor seen at grazing incidence, so the point is left out.
      if (!normals.at(sp.p, n, r <= float(p.coarse_normal_range_m))) {
        ++skipped;
        continue;
      }
      if (n.dot(d) > 0) n = -n;  // towards the sensor: positive distance in front of the surface
      const float trunc = std::max(float(p.truncation_voxels) * voxel, float(3.0 * p.range_noise_m) + float(p.truncation_per_m) * r);
      const float rho = std::clamp(r * tan_splat, 0.5f * voxel, float(p.max_splat_m));
      // At grazing incidence consecutive rings land far apart along the ray's direction in the surface (floors
      // and ceilings a VLP-16 sees at 15 deg): the disk becomes a half-ellipse stretched by 1 / cos(incidence) towards
      // the sensor.
      const Eigen::Vector3f u = d / r;
      const float cosi = std::max(0.25f, std::abs(n.dot(u)));
      Eigen::Vector3f along = u - n.dot(u) * n;
      along = along.norm() > 1e-6f ? Eigen::Vector3f(along.normalized()) : Eigen::Vector3f::Zero();
      const float stretch = std::min(1.f / cosi, float(p.max_stretch));
      const float rho_along = std::min(rho * stretch, float(p.max_splat_m) * float(p.max_stretch));
      const Eigen::Vector3f across = along.squaredNorm() > 0 ? Eigen::Vector3f(n.cross(along))
                                                             : Eigen::Vector3f(n.unitOrthogonal());
      const Eigen::Vector3f a = along.squaredNorm() > 0 ? along : Eigen::Vector3f(across.cross(n));
      const float w0 = 1.f / (1.f + (r / float(p.weight_range_m)) * (r / float(p.weight_range_m)));
      const float inv_rho2 = 1.f / (rho * rho), inv_along2 = 1.f / (rho_along * rho_along);
      // Every voxel of the footprint exactly once: columns along the normal's dominant axis k over the
      // footprint's extent in the other two axes; in each column the band |n . (c - p)| <= trunc is an
      // interval of at most 2 * trunc * sqrt(3) (|n_k| >= 1 / sqrt(3)).
      int k = 0;
      for (int j = 1; j < 3; ++j)
        if (std::abs(n[j]) > std::abs(n[k])) k = j;
      const int i0 = (k + 1) % 3, i1 = (k + 2) % 3;
      auto extent = [&](int axis, int& lo, int& hi) {
        const float from = -a[axis] * rho_along, to = a[axis] * rho;  // ta in [-rho_along, rho]
        const float span_b = std::abs(across[axis]) * rho + std::abs(n[axis]) * trunc;
        lo = int(std::ceil((sp.p[axis] + std::min(from, to) - span_b) / voxel - 0.5f));
        hi = int(std::floor((sp.p[axis] + std::max(from, to) + span_b) / voxel - 0.5f));
      };
      int lo0, hi0, lo1, hi1;
      extent(i0, lo0, hi0);
      extent(i1, lo1, hi1);
      const float inv_nk = 1.f / n[k];
      int c[3];
      for (c[i0] = lo0; c[i0] <= hi0; ++c[i0])
        for (c[i1] = lo1; c[i1] <= hi1; ++c[i1]) {
          const float rest = n[i0] * ((float(c[i0]) + 0.5f) * voxel - sp.p[i0]) +
                             n[i1] * ((float(c[i1]) + 0.5f) * voxel - sp.p[i1]);
          const float za = sp.p[k] + (-trunc - rest) * inv_nk, zb = sp.p[k] + (trunc - rest) * inv_nk;
          const int klo = int(std::ceil(std::min(za, zb) / voxel - 0.5f)),
                    khi = int(std::floor(std::max(za, zb) / voxel - 0.5f));
          for (c[k] = klo; c[k] <= khi; ++c[k]) {
            const Eigen::Vector3f v((float(c[0]) + 0.5f) * voxel - sp.p.x(), (float(c[1]) + 0.5f) * voxel - sp.p.y(),
                                    (float(c[2]) + 0.5f) * voxel - sp.p.z());
            const float s = n.dot(v);
            if (std::abs(s) > trunc) continue;
            const float ta = a.dot(v);
            const float tb2 = std::max(0.f, v.squaredNorm() - s * s - ta * ta);
            // Stretched towards the sensor only: beyond the hit the surface may end (a wall meets the ceiling).
            const float e = ta * ta * (ta < 0 ? inv_along2 : inv_rho2) + tb2 * inv_rho2;  // 1 on the ellipse
            if (e > 1.f) continue;
            // Lateral taper; behind the surface the evidence fades (thin walls seen from one side).
            float w = w0 * (1.f - 0.5f * e);
            if (s < 0) w *= 1.f + s / trunc * 0.5f;
            vol.add(c[0], c[1], c[2], w * s, w);
          }
        }
      ++points;
    }
  }
};

struct CarveUpdate {
  std::uint32_t block;
  std::uint16_t slot;
  float w, wsdf;
};

// Walks every stride-th ray from the sensor to just before its hit and lists the voxels it crosses that the
// volume holds as inside (negative): each gets a free-space sample. A ray never carves within the band of its
// own surface (at grazing incidence it runs close to it for long). Read-only on the volume, so sweeps carve
// in parallel; the updates are applied afterwards in keyframe order. The signs come out as when rays are
// applied one by one (a voxel a ray flipped to positive only gets more positive).
void carveRays(const Volume& vol, const std::vector<SweepPoint>& sweep, const Eigen::Vector3f& o,
               const TsdfParams& p, const NormalLookup& normals, std::vector<CarveUpdate>& out) {
  if (p.carve_stride <= 0) return;
  const float voxel = vol.voxel(), block_m = voxel * float(kB);
  for (std::size_t i = 0; i < sweep.size(); i += std::size_t(p.carve_stride)) {
    const Eigen::Vector3f d = sweep[i].p - o;
    const float r = d.norm();
    const Eigen::Vector3f u = d / r;
    const float trunc = std::max(float(p.truncation_voxels) * voxel, float(3.0 * p.range_noise_m) + float(p.truncation_per_m) * r);
    const float stop = r - trunc - voxel;
    Eigen::Vector3f n;
    if (!normals.at(sweep[i].p, n, r <= float(p.coarse_normal_range_m))) n = -u;
    if (n.dot(u) > 0) n = -n;
    const float w = 1.f / (1.f + (r / float(p.weight_range_m)) * (r / float(p.weight_range_m)));
    int last[3] = {INT32_MIN, 0, 0};
    for (float t = float(p.min_range_m); t < stop; t += 0.5f * voxel) {
      const Eigen::Vector3f q = o + t * u;
      const int x = vol.toVoxel(q.x()), y = vol.toVoxel(q.y()), z = vol.toVoxel(q.z());
      if (x == last[0] && y == last[1] && z == last[2]) continue;
      last[0] = x, last[1] = y, last[2] = z;
      const int bx = floorDiv(x), by = floorDiv(y), bz = floorDiv(z);
      const std::int64_t bi = vol.indexOf(bx, by, bz);
      if (bi < 0) {
        // Empty block: jump to where the ray leaves it.
        float exit = stop;
        const int b[3] = {bx, by, bz};
        for (int k = 0; k < 3; ++k)
          if (std::abs(u[k]) > 1e-6f) {
            const float face = (float(b[k]) + (u[k] > 0 ? 1.f : 0.f)) * block_m;
            exit = std::min(exit, t + (face - q[k]) / u[k]);
          }
        t = std::max(t, exit - 0.49f * voxel);  // the loop's step takes it just past the face
        continue;
      }
      if (n.dot(q - sweep[i].p) < trunc + voxel) continue;
      const int s = Volume::slot(x, y, z, bx, by, bz);
      const Block& blk = vol.blockAt(std::size_t(bi));
      if (blk.w[std::size_t(s)] > 0 && blk.wsdf[std::size_t(s)] < 0)
        out.push_back({std::uint32_t(bi), std::uint16_t(s), w, w * trunc});
    }
  }
}

// PCL's corner order and edges (see pcl/surface/impl/marching_cubes.hpp).
constexpr int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}, {0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}};
constexpr int kEdge[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

// One block's cubes: triangles as indices into the block's own list of edge vertices (key = lower corner and
// axis of the voxel edge), in order of first use.
struct BlockTriangles {
  std::vector<std::uint64_t> keys;
  std::vector<Eigen::Vector3f> pos;
  std::vector<std::uint32_t> tri;
  std::size_t observed = 0;
};

void blockCubes(const Volume& vol, std::size_t bi, float min_weight, BlockTriangles& out) {
  std::unordered_map<std::uint64_t, std::uint32_t> local;
  const float voxel = vol.voxel();
  const auto& bc = vol.coords(bi);
  const Block& blk = vol.blockAt(bi);
  for (int s = 0; s < kBlockVoxels; ++s) out.observed += blk.w[std::size_t(s)] >= min_weight;
  for (int lx = 0; lx < kB; ++lx)
    for (int ly = 0; ly < kB; ++ly)
      for (int lz = 0; lz < kB; ++lz) {
        const int s0 = (lx * kB + ly) * kB + lz;
        if (blk.w[std::size_t(s0)] < min_weight) continue;
        const int x = bc[0] * kB + lx, y = bc[1] * kB + ly, z = bc[2] * kB + lz;
        float val[8];
        bool ok = true;
        for (int c = 0; c < 8 && ok; ++c) {
          float sdf = 0, w = 0;
          const int cx = x + kCorner[c][0], cy = y + kCorner[c][1], cz = z + kCorner[c][2];
          if (lx + kCorner[c][0] < kB && ly + kCorner[c][1] < kB && lz + kCorner[c][2] < kB) {
            const int sc = ((lx + kCorner[c][0]) * kB + ly + kCorner[c][1]) * kB + lz + kCorner[c][2];
            w = blk.w[std::size_t(sc)];
            if (w > 0) sdf = blk.wsdf[std::size_t(sc)] / w;
          } else {
            vol.get(cx, cy, cz, sdf, w);
          }
          ok = w >= min_weight;
          val[c] = sdf;
        }
        if (!ok) continue;
        int cube = 0;
        for (int c = 0; c < 8; ++c)
          if (val[c] < 0) cube |= 1 << c;
        if (pcl::edgeTable[cube] == 0) continue;
        std::uint32_t vid[12];
        for (int e = 0; e < 12; ++e) {
          if (!(pcl::edgeTable[cube] & (1 << e))) continue;
          int a = kEdge[e][0], b = kEdge[e][1];
          if (kCorner[a][0] + kCorner[a][1] + kCorner[a][2] > kCorner[b][0] + kCorner[b][1] + kCorner[b][2])
            std::swap(a, b);
          const int ax = x + kCorner[a][0], ay = y + kCorner[a][1], az = z + kCorner[a][2];
          const int axis = kCorner[b][0] != kCorner[a][0] ? 0 : kCorner[b][1] != kCorner[a][1] ? 1 : 2;
          const std::uint64_t key = packKey(ax, ay, az) << 2 | std::uint64_t(axis);
          auto [it, fresh] = local.emplace(key, std::uint32_t(out.keys.size()));
          if (fresh) {
            const float t = val[a] / (val[a] - val[b]);
            Eigen::Vector3f pa((float(ax) + 0.5f) * voxel, (float(ay) + 0.5f) * voxel, (float(az) + 0.5f) * voxel);
            pa[axis] += std::clamp(t, 0.f, 1.f) * voxel;
            out.keys.push_back(key);
            out.pos.push_back(pa);
          }
          vid[e] = it->second;
        }
        // Orientation: normals point up the distance gradient (towards the sensors).
        Eigen::Vector3f g = Eigen::Vector3f::Zero();
        for (int c = 0; c < 8; ++c)
          for (int k = 0; k < 3; ++k) g[k] += (kCorner[c][k] ? 1.f : -1.f) * val[c];
        for (int k = 0; pcl::triTable[cube][k] != -1; k += 3) {
          std::uint32_t t[3] = {vid[pcl::triTable[cube][k]], vid[pcl::triTable[cube][k + 1]], vid[pcl::triTable[cube][k + 2]]};
          if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
          const Eigen::Vector3f fn = (out.pos[t[1]] - out.pos[t[0]]).cross(out.pos[t[2]] - out.pos[t[0]]);
          if (fn.squaredNorm() < 1e-14f) continue;
          if (fn.dot(g) < 0) std::swap(t[1], t[2]);
          out.tri.insert(out.tri.end(), {t[0], t[1], t[2]});
        }
      }
}

// Blocks in parallel (read-only), then their edge vertices merged in block order: vertex ids in order of first
// use, as one pass over the blocks would give them, whatever the number of workers.
Mesh3 marchingCubes(const Volume& vol, float min_weight, std::size_t& observed, int workers) {
  const std::size_t nb = vol.blockCount();
  std::vector<BlockTriangles> parts(nb);
  std::atomic<std::size_t> next{0};
  auto run = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < nb;) blockCubes(vol, i, min_weight, parts[i]);
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(run);
  run();
  for (auto& t : pool) t.join();
  Mesh3 m;
  std::size_t keys = 0, tris = 0;
  for (const auto& part : parts) keys += part.keys.size(), tris += part.tri.size() / 3;
  std::unordered_map<std::uint64_t, int> edge_vertex;
  edge_vertex.reserve(keys);
  m.v.reserve(keys);
  m.f.reserve(tris);
  observed = 0;
  std::vector<int> id;
  for (auto& part : parts) {
    observed += part.observed;
    id.resize(part.keys.size());
    for (std::size_t k = 0; k < part.keys.size(); ++k) {
      auto [it, fresh] = edge_vertex.emplace(part.keys[k], int(m.v.size()));
      if (fresh) m.v.push_back(part.pos[k]);
      id[k] = it->second;
    }
    for (std::size_t t = 0; t + 2 < part.tri.size(); t += 3)
      m.f.emplace_back(id[part.tri[t]], id[part.tri[t + 1]], id[part.tri[t + 2]]);
    part = BlockTriangles();
  }
  return m;
}

// Closes gaps the LiDAR did not reach between observed parts of one plane (tsdf_fill.h), except where a ray
// crosses the filled surface (an opening the sensor looked through): every run that passes within a splat
// footprint (max_splat_m) of a voxel that a ray (every carve_stride-th, at least every 4th) crosses on the
// inside, as space carving would, is dropped whole, and with it every run connected to it through filled
// voxels (the part of an opening no ray reached belongs to the same opening).
// Two passes: a pass's filled voxels bound the next pass's runs (a strip of floor the first pass left open
// between filled rows, along the other axis; a third pass added nothing on the tunnel).
void fillGaps(Volume& vol, const std::vector<MapBuilder::KeyframeView>& kfs, const Eigen::Vector3f& origin_cam,
              const TsdfParams& p, const NormalLookup& normals, int workers, TsdfReport& rep) {
  detail::GapParams gp;
  gp.min_weight = float(p.min_weight);
  gp.max_gap_m = float(p.fill_gap_m);
  gp.band_m = float(p.truncation_voxels * p.voxel_m);
  TsdfParams cp = p;
  cp.carve_stride = std::clamp(p.carve_stride, 1, 4);
  std::vector<std::vector<SweepPoint>> sweeps(kfs.size());  // filtered once, for both passes (~16 B a point)
  for (int pass = 0; pass < 2; ++pass) {
    const std::vector<detail::GapRun> runs = detail::findGapRuns(vol, gp);
    rep.fill_runs += runs.size();
    if (runs.empty()) return;
    Volume fill(vol.voxel());
    detail::addGapRuns(runs, {}, fill);
    std::vector<std::vector<CarveUpdate>> hits(kfs.size());
    std::atomic<std::size_t> next{0};
    auto work = [&] {
      for (std::size_t i; (i = next.fetch_add(1)) < kfs.size();) {
        const Eigen::Vector3f o = (*kfs[i].T_world_cam * origin_cam.cast<double>()).cast<float>();
        if (pass == 0) sweeps[i] = filteredSweep(kfs[i], origin_cam, cp);
        carveRays(fill, sweeps[i], o, cp, normals, hits[i]);
      }
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < workers; ++w) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    std::vector<std::array<int, 3>> crossed;
    for (const auto& list : hits)
      for (const CarveUpdate& c : list) {
        const auto& bc = fill.coords(c.block);
        crossed.push_back({bc[0] * kB + c.slot / (kB * kB), bc[1] * kB + c.slot / kB % kB, bc[2] * kB + c.slot % kB});
      }
    const int cell = std::max(1, int(std::lround(p.max_splat_m / p.voxel_m)));
    std::vector<char> keep = detail::runsNotCrossed(runs, crossed, cell);
    detail::rejectConnected(runs, fill, keep);
    rep.fill_runs_crossed += std::size_t(std::count(keep.begin(), keep.end(), 0));
    Volume kept(vol.voxel());
    detail::addGapRuns(runs, keep, kept);
    const std::size_t n = detail::applyFill(kept, float(p.min_weight), vol);
    rep.filled_voxels += n;
    if (n == 0) return;
  }
}

}  // namespace

void validate(const TsdfParams& p) {
  auto bad = [](const char* name, double v, const char* expected) {
    throw InputError(std::string("TSDF mesh: parameter ") + name + " = " + std::to_string(v) + ": expected " + expected);
  };
  if (!(p.voxel_m >= 0.005 && p.voxel_m <= 2.0)) bad("mesh.tsdf_voxel_m", p.voxel_m, "a voxel size in [0.005, 2] m");
  if (!(p.truncation_voxels >= 1.0)) bad("mesh.tsdf_truncation_voxels", p.truncation_voxels, ">= 1");
  if (!(p.min_range_m >= 0 && p.max_range_m > p.min_range_m)) bad("max_range_m", p.max_range_m, "> min_range_m");
  if (!(p.min_weight > 0)) bad("mesh.tsdf_min_weight", p.min_weight, "> 0");
  if (!(p.splat_angle_deg >= 0 && p.splat_angle_deg < 30)) bad("splat_angle_deg", p.splat_angle_deg, "in [0, 30)");
  if (!(p.weight_range_m > 0)) bad("weight_range_m", p.weight_range_m, "> 0");
}

ThermoMesh buildTsdfMesh(const MapBuilder& builder, const TsdfParams& p, const ProgressFn& progress,
                         TsdfReport* report) {
  validate(p);
  auto tick = [&](double f) {
    if (progress) progress(f);
  };
  TsdfReport rep;
  const auto t0 = std::chrono::steady_clock::now();
  const auto geometry = builder.sharedGeometry();
  const NormalLookup normals(*geometry, float(std::max(builder.params().voxel_m, 0.01)), float(p.min_planarity),
                             float(p.coarse_normal_m));
  rep.geometry_s = secondsSince(t0);
  tick(0.1);
  const std::vector<MapBuilder::KeyframeView> kfs = builder.keyframeViews();
  rep.keyframes = kfs.size();
  const Eigen::Vector3f origin_cam = builder.rayOriginCam();

  int workers = p.threads > 0 ? p.threads : int(std::thread::hardware_concurrency());
  workers = std::clamp(workers, 1, 16);
  workers = int(std::min<std::size_t>(std::size_t(workers), std::max<std::size_t>(1, kfs.size())));
  std::vector<Volume> vols;
  for (int w = 0; w < workers; ++w) vols.emplace_back(float(p.voxel_m));
  std::vector<std::size_t> points(std::size_t(workers), 0);
  std::atomic<std::size_t> done{0};
  auto work = [&](int w) {
    Integrator in{p, normals, vols[std::size_t(w)], 0, 0};
    for (std::size_t i = std::size_t(w); i < kfs.size(); i += std::size_t(workers)) {
      const Eigen::Vector3f o = (*kfs[i].T_world_cam * origin_cam.cast<double>()).cast<float>();
      in.integrate(filteredSweep(kfs[i], origin_cam, p), o);
      const std::size_t d = done.fetch_add(1) + 1;
      if (w == 0) tick(0.1 + 0.5 * double(d) / double(kfs.size()));
    }
    points[std::size_t(w)] = in.points;
  };
  {
    std::vector<std::thread> pool;
    for (int w = 1; w < workers; ++w) pool.emplace_back(work, w);
    work(0);
    for (auto& t : pool) t.join();
  }
  rep.sweeps_s = secondsSince(t0) - rep.geometry_s;
  Volume& vol = vols[0];
  for (std::size_t w = 1; w < vols.size(); ++w) vol.merge(vols[w]);
  const auto t_carve = std::chrono::steady_clock::now();
  for (std::size_t n : points) rep.points += n;
  // Carving after all sweeps are in: a ray then also clears surfaces integrated from other keyframes.
  if (p.carve_stride > 0) {
    std::vector<std::vector<CarveUpdate>> updates(kfs.size());
    std::atomic<std::size_t> next{0}, carved{0};
    auto carve_work = [&](int w) {
      for (std::size_t i; (i = next.fetch_add(1)) < kfs.size();) {
        const Eigen::Vector3f o = (*kfs[i].T_world_cam * origin_cam.cast<double>()).cast<float>();
        carveRays(vol, filteredSweep(kfs[i], origin_cam, p), o, p, normals, updates[i]);
        const std::size_t d = carved.fetch_add(1) + 1;
        if (w == 0) tick(0.6 + 0.2 * double(d) / double(kfs.size()));
      }
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < workers; ++w) pool.emplace_back(carve_work, w);
    carve_work(0);
    for (auto& t : pool) t.join();
    for (const auto& list : updates) {
      for (const CarveUpdate& c : list) {
        Block& b = vol.blockAt(c.block);
        b.wsdf[c.slot] += c.wsdf;
        b.w[c.slot] += c.w;
      }
      rep.carved_voxel_updates += list.size();
    }
  }
  rep.carve_s = secondsSince(t_carve);
  if (p.fill_gap_m > 0) {
    const auto t_fill = std::chrono::steady_clock::now();
    fillGaps(vol, kfs, origin_cam, p, normals, workers, rep);
    rep.fill_s = secondsSince(t_fill);
  }
  rep.blocks = vol.blockCount();
  rep.volume_bytes = vol.bytes();
  rep.integrate_s = secondsSince(t0);

  const auto t1 = std::chrono::steady_clock::now();
  Mesh3 m = marchingCubes(vol, float(p.min_weight), rep.observed_voxels, workers);
  rep.triangles_marching = m.f.size();
  vols.clear();
  const std::size_t before = m.f.size();
  detail::dropSmallPieces(m, p.min_component_triangles);
  rep.triangles_small_pieces = before - m.f.size();
  rep.extract_s = secondsSince(t1);
  tick(0.9);

  const auto t2 = std::chrono::steady_clock::now();
  rep.decimated = p.decimate_max_error_m > 0 && m.f.size() <= p.decimate_max_triangles;
  if (rep.decimated) detail::decimate(m, p.decimate_max_error_m, workers);
  if (p.max_edge_m > 0) detail::splitLongEdges(m, p.max_edge_m);
  rep.decimate_s = secondsSince(t2);

  ThermoMesh out;
  out.vertices = std::move(m.v);
  out.triangles = std::move(m.f);
  detail::vertexNormals(out);
  rep.vertices = out.vertexCount();
  rep.triangles = out.triangleCount();
  if (report) *report = rep;
  tick(1.0);
  return out;
}

}  // namespace thermomap
