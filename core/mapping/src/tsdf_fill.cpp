#include "tsdf_fill.h"

#include <Eigen/Core>

#include <algorithm>
#include <map>
#include <unordered_set>

namespace thermomap::detail {
namespace {

bool observed(const Volume& vol, int x, int y, int z, float min_weight, float& sdf) {
  float w = 0;
  return vol.get(x, y, z, sdf, w) && w >= min_weight;
}

// Unit gradient of the signed distance at an observed voxel (central differences, one-sided where a
// neighbour is unobserved); false where an axis has no observed neighbour.
bool gradient(const Volume& vol, const int c[3], float sdf, float min_weight, Eigen::Vector3f& n) {
  for (int k = 0; k < 3; ++k) {
    int lo[3] = {c[0], c[1], c[2]}, hi[3] = {c[0], c[1], c[2]};
    --lo[k], ++hi[k];
    float a = 0, b = 0;
    const bool ha = observed(vol, lo[0], lo[1], lo[2], min_weight, a), hb = observed(vol, hi[0], hi[1], hi[2], min_weight, b);
    if (ha && hb) n[k] = 0.5f * (b - a);
    else if (hb) n[k] = b - sdf;
    else if (ha) n[k] = sdf - a;
    else return false;
  }
  const float len = n.norm();
  if (!(len > 1e-6f)) return false;
  n /= len;
  return true;
}

// The normal at a run's end, taken kInward voxels into the observed part when it is observed that far (the
// last observed voxels before a gap hold few samples: their differences are noisy).
constexpr int kInward = 2;
bool endNormal(const Volume& vol, const int c[3], int axis, int dir, float sdf, float min_weight, Eigen::Vector3f& n) {
  int q[3] = {c[0], c[1], c[2]};
  float s = sdf;
  for (int k = 1; k <= kInward; ++k) {
    int r[3] = {q[0], q[1], q[2]};
    r[axis] += dir;
    float v = 0;
    if (!observed(vol, r[0], r[1], r[2], min_weight, v)) break;
    q[0] = r[0], q[1] = r[1], q[2] = r[2];
    s = v;
  }
  return gradient(vol, q, s, min_weight, n);
}

}  // namespace

std::vector<GapRun> findGapRuns(const Volume& vol, const GapParams& p) {
  std::vector<GapRun> runs;
  const float voxel = vol.voxel();
  const int max_len = int(std::floor(p.max_gap_m / voxel));
  for (int axis = 0; axis < 3; ++axis) {
    const int o1 = (axis + 1) % 3, o2 = (axis + 2) % 3;
    // Columns of blocks along the axis, in order.
    std::map<std::pair<int, int>, std::vector<std::pair<int, std::size_t>>> columns;
    for (std::size_t i = 0; i < vol.blockCount(); ++i) {
      const auto& bc = vol.coords(i);
      columns[{bc[std::size_t(o1)], bc[std::size_t(o2)]}].push_back({bc[std::size_t(axis)], i});
    }
    for (auto& [key, col] : columns) {
      std::sort(col.begin(), col.end());
      for (int u = 0; u < kB; ++u)
        for (int v = 0; v < kB; ++v) {
          bool have_last = false;
          int last = 0;
          float last_sdf = 0;
          for (const auto& [ba, bi] : col) {
            const Block& blk = vol.blockAt(bi);
            for (int i = 0; i < kB; ++i) {
              int l[3];
              l[axis] = i, l[o1] = u, l[o2] = v;
              const std::size_t s = std::size_t((l[0] * kB + l[1]) * kB + l[2]);
              if (blk.w[s] < p.min_weight) continue;
              const float sdf = blk.wsdf[s] / blk.w[s];
              const int at = ba * kB + i;
              const int gap = at - last - 1;
              if (have_last && gap >= 1 && gap <= max_len && std::abs(sdf) < p.band_m && std::abs(last_sdf) < p.band_m) {
                int c0[3], c1[3];
                c0[axis] = last, c1[axis] = at;
                c0[o1] = c1[o1] = key.first * kB + u;
                c0[o2] = c1[o2] = key.second * kB + v;
                Eigen::Vector3f n0, n1;
                const bool g0 = endNormal(vol, c0, axis, -1, last_sdf, p.min_weight, n0),
                           g1 = endNormal(vol, c1, axis, 1, sdf, p.min_weight, n1);
                if (g0 && g1 &&
                    std::abs(n0[axis]) < p.max_cos_axis && std::abs(n1[axis]) < p.max_cos_axis &&
                    n0.dot(n1) > p.min_cos_normals) {
                  const float d = float(gap + 1) * voxel;  // from end to end along the axis
                  // The distance's slope from end to end is what each end's normal says it is: one plane.
                  const float slope = (sdf - last_sdf) / d;
                  if (std::abs(slope - n0[axis]) < p.max_slope_error && std::abs(slope - n1[axis]) < p.max_slope_error) {
                    GapRun r;
                    r.line[0] = c0[0], r.line[1] = c0[1], r.line[2] = c0[2];
                    r.line[axis] = last + 1;
                    r.axis = std::uint8_t(axis);
                    r.length = std::uint16_t(gap);
                    r.sdf0 = last_sdf, r.sdf1 = sdf;
                    runs.push_back(r);
                  }
                }
              }
              have_last = true;
              last = at;
              last_sdf = sdf;
            }
          }
        }
    }
  }
  return runs;
}

namespace {
template <class F>
void forEachVoxel(const GapRun& r, F&& f) {
  int c[3] = {r.line[0], r.line[1], r.line[2]};
  for (int i = 0; i < int(r.length); ++i, ++c[r.axis]) {
    const float t = float(i + 1) / float(r.length + 1);
    f(c, (1 - t) * r.sdf0 + t * r.sdf1);
  }
}
}  // namespace

void addGapRuns(const std::vector<GapRun>& runs, const std::vector<char>& keep, Volume& fill) {
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!keep.empty() && !keep[i]) continue;
    forEachVoxel(runs[i], [&](const int c[3], float sdf) { fill.add(c[0], c[1], c[2], sdf, 1.f); });
  }
}

std::vector<char> runsNotCrossed(const std::vector<GapRun>& runs, const std::vector<std::array<int, 3>>& crossed,
                                 int cell_voxels) {
  const auto cellKey = [cell_voxels](int x, int y, int z) {
    auto f = [cell_voxels](int v) { return v >= 0 ? v / cell_voxels : -((-v + cell_voxels - 1) / cell_voxels); };
    return packKey(f(x), f(y), f(z));
  };
  std::unordered_set<std::uint64_t> near;
  for (const auto& c : crossed)
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          near.insert(cellKey(c[0] + dx * cell_voxels, c[1] + dy * cell_voxels, c[2] + dz * cell_voxels));
  std::vector<char> keep(runs.size(), 1);
  if (near.empty()) return keep;
  for (std::size_t i = 0; i < runs.size(); ++i)
    forEachVoxel(runs[i], [&](const int c[3], float) {
      if (keep[i] && near.count(cellKey(c[0], c[1], c[2]))) keep[i] = 0;
    });
  return keep;
}

void rejectConnected(const std::vector<GapRun>& runs, const Volume& fill, std::vector<char>& keep) {
  std::vector<std::vector<char>> seen(fill.blockCount());
  std::vector<std::array<int, 3>> queue;
  auto visit = [&](int x, int y, int z) {
    const int bx = floorDiv(x), by = floorDiv(y), bz = floorDiv(z);
    const std::int64_t bi = fill.indexOf(bx, by, bz);
    if (bi < 0) return;
    const int s = Volume::slot(x, y, z, bx, by, bz);
    if (fill.blockAt(std::size_t(bi)).w[std::size_t(s)] <= 0) return;
    auto& mark = seen[std::size_t(bi)];
    if (mark.empty()) mark.assign(kBlockVoxels, 0);
    if (mark[std::size_t(s)]) return;
    mark[std::size_t(s)] = 1;
    queue.push_back({x, y, z});
  };
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (!keep[i]) forEachVoxel(runs[i], [&](const int c[3], float) { visit(c[0], c[1], c[2]); });
  while (!queue.empty()) {
    const std::array<int, 3> c = queue.back();
    queue.pop_back();
    for (int k = 0; k < 3; ++k)
      for (int d : {-1, 1}) {
        std::array<int, 3> q = c;
        q[std::size_t(k)] += d;
        visit(q[0], q[1], q[2]);
      }
  }
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (keep[i])
      forEachVoxel(runs[i], [&](const int c[3], float) {
        const int bx = floorDiv(c[0]), by = floorDiv(c[1]), bz = floorDiv(c[2]);
        const std::int64_t bi = fill.indexOf(bx, by, bz);
        if (bi >= 0 && !seen[std::size_t(bi)].empty() && seen[std::size_t(bi)][std::size_t(Volume::slot(c[0], c[1], c[2], bx, by, bz))])
          keep[i] = 0;
      });
}

std::size_t applyFill(const Volume& fill, float min_weight, Volume& vol) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < fill.blockCount(); ++i) {
    const auto& bc = fill.coords(i);
    const Block& f = fill.blockAt(i);
    Block* b = nullptr;
    for (int s = 0; s < kBlockVoxels; ++s) {
      if (f.w[std::size_t(s)] <= 0) continue;
      if (!b) b = vol.block(bc[0], bc[1], bc[2], true);
      if (b->w[std::size_t(s)] >= min_weight) continue;
      b->wsdf[std::size_t(s)] = f.wsdf[std::size_t(s)] / f.w[std::size_t(s)] * min_weight;
      b->w[std::size_t(s)] = min_weight;
      ++n;
    }
  }
  return n;
}

}  // namespace thermomap::detail
