// Detection across the pieces of a curved surface. The surfaces stage cuts a tunnel's arch or a round facade
// into near-planar pieces of about plane_angle_deg each; an anomaly on the crease between two of them would be
// two halves, and a narrow piece has too few blocks for a background of its own. So each piece is inspected
// with its adjacent pieces' cells resampled into its plane around it, and each region reported once, by the
// piece holding most of it.
#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "thermomap/inspect/anomaly.h"

namespace thermomap::inspect {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kMaxOffsetM = 0.2;  // borrowed cells lie within this of the piece's plane

struct Box {
  Vec3 lo = Vec3::Constant(1e30), hi = Vec3::Constant(-1e30);
  bool overlaps(const Box& o, double pad) const {
    return (lo.array() - pad <= o.hi.array()).all() && (o.lo.array() <= hi.array() + pad).all();
  }
};

Box boxOf(const SurfaceGrid& g) {
  Box b;
  for (int cj : {0, g.height})
    for (int ci : {0, g.width}) {
      const Vec3 x = g.origin + (ci * g.u + cj * g.v) * g.cell_m;
      b.lo = b.lo.cwiseMin(x);
      b.hi = b.hi.cwiseMax(x);
    }
  return b;
}

std::int64_t cellKey(const Vec3& x, double cell) {
  const auto q = [&](double c) { return std::int64_t(std::floor(c / cell)) + (1 << 20); };
  return (q(x.x()) << 42) | (q(x.y()) << 21) | q(x.z());
}

}  // namespace

SurfaceGrid withAdjacentPieces(const std::vector<SurfaceGrid>& grids, std::size_t which, const InspectParams& p,
                               double reach_m) {
  const SurfaceGrid& g = grids[which];
  const double cos_max = std::cos(std::min(89.0, 2.0 * p.plane_angle_deg) * M_PI / 180.0);
  const Box own = boxOf(g);
  std::vector<std::size_t> near;
  for (std::size_t h = 0; h < grids.size(); ++h)
    if (h != which && grids[h].normal.dot(g.normal) >= cos_max && grids[h].cell_m == g.cell_m &&
        own.overlaps(boxOf(grids[h]), reach_m))
      near.push_back(h);
  if (near.empty()) return g;

  const int R = int(std::ceil(reach_m / g.cell_m));
  SurfaceGrid e;
  e.id = g.id;
  e.u = g.u;
  e.v = g.v;
  e.normal = g.normal;
  e.up = g.up;
  e.cell_m = g.cell_m;
  e.closing_radius_m = g.closing_radius_m;
  e.width = g.width + 2 * R;
  e.height = g.height + 2 * R;
  e.origin = g.origin - (g.u + g.v) * (R * g.cell_m);
  const std::size_t n = std::size_t(e.width) * e.height;
  e.temp_k.assign(n, kNaN);
  e.views.assign(n, 0);
  e.borrowed_xyz.assign(n, Vec3::Zero());
  e.borrowed_from.assign(n, 0);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      const std::size_t k = e.index(i + R, j + R);
      e.temp_k[k] = g.temp_k[g.index(i, j)];
      if (!g.views.empty()) e.views[k] = g.views[g.index(i, j)];
    }
  // Each borrowed cell goes to the cell under it in this plane, where this piece has no temperature; of two
  // landing on one cell, the one nearer the plane.
  std::vector<float> offset(n, std::numeric_limits<float>::infinity());
  for (std::size_t h : near) {
    const SurfaceGrid& o = grids[h];
    for (int j = 0; j < o.height; ++j)
      for (int i = 0; i < o.width; ++i) {
        const std::size_t src = o.index(i, j);
        if (!std::isfinite(o.temp_k[src])) continue;
        const Vec3 x = o.cellCenter(i, j);
        const Vec3 q = x - e.origin;
        const double off = std::abs(q.dot(e.normal));
        if (off > kMaxOffsetM) continue;
        const int ti = int(std::floor(q.dot(e.u) / e.cell_m)), tj = int(std::floor(q.dot(e.v) / e.cell_m));
        if (ti < 0 || tj < 0 || ti >= e.width || tj >= e.height) continue;
        const std::size_t k = e.index(ti, tj);
        if (e.borrowed_from[k] == 0 && std::isfinite(e.temp_k[k])) continue;  // this piece's own
        if (off >= offset[k]) continue;
        offset[k] = float(off);
        e.temp_k[k] = o.temp_k[src];
        e.views[k] = o.views.empty() ? 0 : o.views[src];
        e.borrowed_xyz[k] = x;
        e.borrowed_from[k] = o.id;
      }
  }
  return e;
}

namespace {

// The share of a region's cells that belong to piece `o` and that `o`'s own inspection could judge (they had a
// background there): a borrowed cell's world position is `o`'s cell centre, so it indexes o's raster.
double judgedShare(const Anomaly& a, const SurfaceGrid& o, const std::vector<std::uint8_t>& judged) {
  std::size_t of_o = 0, seen = 0;
  for (const Vec3& x : a.cells) {
    const Vec3 q = x - o.origin;
    const int i = int(std::floor(q.dot(o.u) / o.cell_m)), j = int(std::floor(q.dot(o.v) / o.cell_m));
    if (i < 0 || j < 0 || i >= o.width || j >= o.height || (o.cellCenter(i, j) - x).squaredNorm() > 1e-8) continue;
    ++of_o;
    seen += judged[o.index(i, j)];
  }
  return of_o ? double(seen) / double(of_o) : 1.0;
}

}  // namespace

std::vector<Anomaly> detectOnGrids(const std::vector<SurfaceGrid>& grids, const InspectParams& p) {
  // A region is reported by the piece holding most of its cells. Found on another piece's raster (`orphans`),
  // it is kept when that piece could not judge most of those cells (no background there) and nothing kept
  // covers it: a narrow or sparsely sampled piece (a floor the tracking laid as two layers 9 cm apart, each
  // with part of the cells) has no background of its own, and the region would be lost between the two.
  std::vector<Anomaly> all, orphans;
  std::vector<std::vector<std::uint8_t>> judged(grids.size());  // per piece, over its own raster
  std::unordered_map<int, std::size_t> by_id;
  for (std::size_t gi = 0; gi < grids.size(); ++gi) {
    by_id[grids[gi].id] = gi;
    const SurfaceGrid e = withAdjacentPieces(grids, gi, p, p.background_radius_m);
    std::vector<std::uint8_t> ej;
    for (Anomaly& a : detectOnGrid(e, p, &ej)) (a.surface_id == e.id ? all : orphans).push_back(std::move(a));
    const SurfaceGrid& g = grids[gi];
    const int R = (e.width - g.width) / 2;
    judged[gi].assign(g.temp_k.size(), 0);
    for (int j = 0; j < g.height; ++j)
      for (int i = 0; i < g.width; ++i) judged[gi][g.index(i, j)] = ej[e.index(i + R, j + R)];
  }
  // Two pieces may each see a region split evenly between them as their own: keep the larger of two regions
  // of one sign sharing cells.
  const auto bySize = [](const std::vector<Anomaly>& v) {
    std::vector<std::size_t> order(v.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return v[a].cells.size() > v[b].cells.size(); });
    return order;
  };
  std::unordered_map<std::int64_t, std::pair<bool, int>> taken;  // cell -> (hot, surface id) of a kept anomaly
  const auto shared = [&](const Anomaly& a, bool any_piece) {
    std::size_t n = 0;
    for (const Vec3& c : a.cells) {
      const auto it = taken.find(cellKey(c, a.cell_m));
      n += it != taken.end() && it->second.first == a.hot && (any_piece || it->second.second != a.surface_id);
    }
    return n;
  };
  std::vector<std::uint8_t> keep(all.size(), 0);
  for (std::size_t idx : bySize(all)) {
    const Anomaly& a = all[idx];
    if (4 * shared(a, false) > a.cells.size()) continue;
    keep[idx] = 1;
    for (const Vec3& c : a.cells) taken.emplace(cellKey(c, a.cell_m), std::pair{a.hot, a.surface_id});
  }
  std::vector<Anomaly> out;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (keep[i]) out.push_back(std::move(all[i]));
  for (std::size_t idx : bySize(orphans)) {
    Anomaly& a = orphans[idx];
    const std::size_t o = by_id.at(a.surface_id);
    if (judgedShare(a, grids[o], judged[o]) >= 0.5 || shared(a, true) > 0) continue;
    for (const Vec3& c : a.cells) taken.emplace(cellKey(c, a.cell_m), std::pair{a.hot, a.surface_id});
    out.push_back(std::move(a));
  }
  return out;
}

}  // namespace thermomap::inspect
