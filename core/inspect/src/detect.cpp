// Detection on one surface raster: robust background of the surface itself, regions by threshold and
// half-peak, per-region statistics.
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "band_split.h"
#include "thermomap/inspect/anomaly.h"

namespace thermomap::inspect {

const char* surfaceClassName(SurfaceClass c) {
  switch (c) {
    case SurfaceClass::Floor: return "floor";
    case SurfaceClass::Ceiling: return "ceiling";
    default: return "wall";
  }
}

SurfaceClass surfaceClassOf(const Vec3& n, const Vec3& up) {
  if (n.dot(up) > 0.7) return SurfaceClass::Floor;
  if (n.dot(up) < -0.7) return SurfaceClass::Ceiling;
  return SurfaceClass::Wall;
}

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kBlockM = 0.25;  // background blocks
constexpr int kEdgeBlocks = 2;    // a block without a background of its own takes a fitted one this near

float medianOf(std::vector<float>& v) {
  if (v.empty()) return kNaN;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  float hi = v[m];
  if (v.size() % 2) return hi;
  const float lo = *std::max_element(v.begin(), v.begin() + m);
  return 0.5f * (lo + hi);
}

// Background per cell: median of the 0.25 m block medians within the radius, cells in `excluded` left out.
std::vector<float> background(const SurfaceGrid& g, const std::vector<std::uint8_t>& excluded, double radius_m) {
  const int B = std::max(1, int(std::lround(kBlockM / g.cell_m)));
  const int bw = (g.width + B - 1) / B, bh = (g.height + B - 1) / B;
  std::vector<float> block(std::size_t(bw) * bh, kNaN);
  std::vector<std::uint8_t> observed(block.size(), 0);  // a cell of the block has a temperature
  std::vector<float> tmp;
  const int min_count = std::max(2, B * B / 4);
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx) {
      tmp.clear();
      for (int j = by * B; j < std::min(g.height, (by + 1) * B); ++j)
        for (int i = bx * B; i < std::min(g.width, (bx + 1) * B); ++i) {
          const std::size_t k = g.index(i, j);
          if (std::isfinite(g.temp_k[k]) && !excluded[k]) tmp.push_back(g.temp_k[k]);
          observed[std::size_t(by) * bw + bx] |= std::isfinite(g.temp_k[k]);
        }
      if (int(tmp.size()) >= min_count) block[std::size_t(by) * bw + bx] = medianOf(tmp);
    }
  // At each block: a plane fitted to the block medians within the radius (least squares, then again without
  // the blocks off it by more than 3 robust sigmas), taken at the block. A plane, not a median, so a gradient
  // (warm air under a ceiling, a facade in the sun) gives no bias at a surface's border.
  const double rb = radius_m / (B * g.cell_m);
  const int r = std::max(1, int(std::ceil(rb)));
  std::vector<float> bg_block(block.size(), kNaN), bg_edge(block.size(), kNaN);
  std::vector<Eigen::Vector3f> fit(block.size(), Eigen::Vector3f::Constant(kNaN));
  struct Sample {
    double x, y, t;
  };
  std::vector<Sample> nb;
  std::vector<double> res;
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx) {
      nb.clear();
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          if (dx * dx + dy * dy > rb * rb) continue;
          const int x = bx + dx, y = by + dy;
          if (x < 0 || y < 0 || x >= bw || y >= bh) continue;
          const float b = block[std::size_t(y) * bw + x];
          if (std::isfinite(b)) nb.push_back({double(dx), double(dy), double(b)});
        }
      if (nb.size() < 6) continue;
      // Start from the median (robust), then twice: drop the blocks off the current plane, fit the rest.
      tmp.clear();
      for (const auto& s2 : nb) tmp.push_back(float(s2.t));
      Eigen::Vector3d coef(medianOf(tmp), 0.0, 0.0);
      for (int pass = 0; pass < 2; ++pass) {
        res.clear();
        for (const auto& s2 : nb) res.push_back(std::abs(s2.t - coef.dot(Eigen::Vector3d(1.0, s2.x, s2.y))));
        std::vector<double> sorted = res;
        std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
        const double cut = std::max(0.05, 3.0 * 1.4826 * sorted[sorted.size() / 2]);
        Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
        Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
        int used = 0;
        for (std::size_t i = 0; i < nb.size(); ++i) {
          if (res[i] > cut) continue;
          const Eigen::Vector3d f(1.0, nb[i].x, nb[i].y);
          A += f * f.transpose();
          rhs += f * nb[i].t;
          ++used;
        }
        if (used < 6) break;
        A.diagonal() += Eigen::Vector3d(0, 1e-3, 1e-3) * double(used);
        coef = A.ldlt().solve(rhs);
      }
      bg_block[std::size_t(by) * bw + bx] = float(coef[0]);
      fit[std::size_t(by) * bw + bx] = coef.cast<float>();
    }
  // A block at a surface's edge with too few blocks around it (the wall ends at a floor's or an arch's piece,
  // or the regions left out took them) takes the plane of the nearest block fitted, up to kEdgeBlocks away,
  // evaluated at it: else a patch at the edge of its piece loses its cells there (the horseshoe's T6: seed 2's
  // map needed one block, seed 1's by the new default tracker two, on a narrow strip piece).
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx) {
      const std::size_t b = std::size_t(by) * bw + bx;
      if (std::isfinite(bg_block[b]) || !observed[b]) continue;
      int best = -1, best_d2 = 1 << 30;
      for (int dy = -kEdgeBlocks; dy <= kEdgeBlocks; ++dy)
        for (int dx = -kEdgeBlocks; dx <= kEdgeBlocks; ++dx) {
          const int x = bx + dx, y = by + dy;
          if (x < 0 || y < 0 || x >= bw || y >= bh || dx * dx + dy * dy >= best_d2) continue;
          if (!std::isfinite(fit[std::size_t(y) * bw + x][0])) continue;
          best = y * bw + x;
          best_d2 = dx * dx + dy * dy;
        }
      if (best < 0) continue;
      const Eigen::Vector3f& c = fit[std::size_t(best)];
      bg_edge[b] = c[0] + c[1] * float(bx - best % bw) + c[2] * float(by - best / bw);
    }
  for (std::size_t b = 0; b < bg_block.size(); ++b)
    if (std::isfinite(bg_edge[b])) bg_block[b] = bg_edge[b];
  std::vector<float> bg(g.temp_k.size(), kNaN);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) bg[g.index(i, j)] = bg_block[std::size_t(j / B) * bw + i / B];
  return bg;
}

// 8-connected components of cells where keep(k); returns the lists.
template <class Keep>
std::vector<std::vector<std::size_t>> components(const SurfaceGrid& g, Keep keep) {
  std::vector<std::uint8_t> seen(g.temp_k.size(), 0);
  std::vector<std::vector<std::size_t>> out;
  std::vector<std::size_t> stack;
  for (std::size_t s = 0; s < seen.size(); ++s) {
    if (seen[s] || !keep(s)) continue;
    std::vector<std::size_t> comp;
    stack.assign(1, s);
    seen[s] = 1;
    while (!stack.empty()) {
      const std::size_t k = stack.back();
      stack.pop_back();
      comp.push_back(k);
      const int i = int(k % g.width), j = int(k / g.width);
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int x = i + di, y = j + dj;
          if ((!di && !dj) || x < 0 || y < 0 || x >= g.width || y >= g.height) continue;
          const std::size_t n = g.index(x, y);
          if (!seen[n] && keep(n)) {
            seen[n] = 1;
            stack.push_back(n);
          }
        }
    }
    out.push_back(std::move(comp));
  }
  return out;
}

// Regions of one sign: cells at least half the threshold, with a seed at the threshold.
std::vector<std::vector<std::size_t>> regionsOf(const SurfaceGrid& g, const std::vector<float>& d, double delta,
                                                 float sign) {
  auto comps = components(g, [&](std::size_t k) { return std::isfinite(d[k]) && sign * d[k] >= 0.5 * delta; });
  std::vector<std::vector<std::size_t>> out;
  for (auto& c : comps) {
    bool seed = false;
    for (std::size_t k : c) seed |= sign * d[k] >= delta;
    if (seed) out.push_back(std::move(c));
  }
  return out;
}

// Regions of one sign less than `gap` cells apart are one: a patch crossed by a thin element that does not
// take its contrast (a lining's segment joint, a steel rib, a pipe in front) reads as two pieces, and a crew
// sees one anomaly with a line across it.
constexpr int kJoinGapCells = 2;

// The regions' cells labelled, and a union-find over the regions (the joins below).
struct RegionUnion {
  std::vector<int> label, parent;
  RegionUnion(const SurfaceGrid& g, const std::vector<std::vector<std::size_t>>& subs)
      : label(g.temp_k.size(), -1), parent(subs.size()) {
    for (std::size_t r = 0; r < subs.size(); ++r) {
      parent[r] = int(r);
      for (std::size_t k : subs[r]) label[k] = int(r);
    }
  }
  int root(int x) {
    while (parent[std::size_t(x)] != x) x = parent[std::size_t(x)] = parent[std::size_t(parent[std::size_t(x)])];
    return x;
  }
  void unite(int a, int b) { parent[std::size_t(root(a))] = root(b); }
  // The joined regions; slot[r]: the joined region that region r is in.
  std::vector<std::vector<std::size_t>> joined(const std::vector<std::vector<std::size_t>>& subs,
                                               std::vector<int>& slot) {
    std::vector<std::vector<std::size_t>> out;
    std::vector<int> top_slot(subs.size(), -1);
    slot.assign(subs.size(), -1);
    for (std::size_t r = 0; r < subs.size(); ++r) {
      const int top = root(int(r));
      if (top_slot[std::size_t(top)] < 0) {
        top_slot[std::size_t(top)] = int(out.size());
        out.emplace_back();
      }
      slot[r] = top_slot[std::size_t(top)];
      auto& dst = out[std::size_t(slot[r])];
      dst.insert(dst.end(), subs[r].begin(), subs[r].end());
    }
    return out;
  }
};

std::vector<std::vector<std::size_t>> joinAcrossThinGaps(const SurfaceGrid& g,
                                                         std::vector<std::vector<std::size_t>> subs, int gap) {
  if (subs.size() < 2) return subs;
  RegionUnion u(g, subs);
  const int reach = gap + 1;
  for (std::size_t r = 0; r < subs.size(); ++r)
    for (std::size_t k : subs[r]) {
      const int i = int(k % g.width), j = int(k / g.width);
      for (int y = std::max(0, j - reach); y <= std::min(g.height - 1, j + reach); ++y)
        for (int x = std::max(0, i - reach); x <= std::min(g.width - 1, i + reach); ++x) {
          const int o = u.label[g.index(x, y)];
          if (o >= 0 && o != int(r)) u.unite(o, int(r));
        }
    }
  std::vector<int> slot;
  return u.joined(subs, slot);
}

// Regions of one sign separated only by cells without a temperature, up to bridge_cells (0.5 m), are one, and
// those cells count as the region's: on a far facade the closing makes the band between two LiDAR rings
// surface, but some of its rows get no temperature from the keyframes (the campus's F2 at 13-35 m: rows of
// cells between the two middle rings), and the patch read as two strips.
constexpr int kBridgeCells = 10;

struct Bridged {
  std::vector<std::vector<std::size_t>> regions, unobserved;  // per region: its cells, the cells bridged
};

Bridged joinAcrossUnobserved(const SurfaceGrid& g, std::vector<std::vector<std::size_t>> subs, int bridge_cells) {
  RegionUnion u(g, subs);
  std::vector<std::pair<int, std::size_t>> runs;  // region, a bridged cell
  for (std::size_t r = 0; r < subs.size(); ++r)
    for (std::size_t k : subs[r]) {
      const int i = int(k % g.width), j = int(k / g.width);
      for (const auto& [di, dj] : {std::pair{1, 0}, std::pair{0, 1}}) {
        int t = 1;
        for (; t <= bridge_cells + 1; ++t) {
          const int x = i + t * di, y = j + t * dj;
          if (x >= g.width || y >= g.height) break;
          const std::size_t c = g.index(x, y);
          if (u.label[c] >= 0 || std::isfinite(g.temp_k[c])) break;
        }
        const int x = i + t * di, y = j + t * dj;
        if (t < 2 || t > bridge_cells + 1 || x >= g.width || y >= g.height) continue;
        const int o = u.label[g.index(x, y)];
        if (o < 0) continue;
        u.unite(o, int(r));
        for (int s = 1; s < t; ++s) runs.emplace_back(int(r), g.index(i + s * di, j + s * dj));
      }
    }
  Bridged out;
  std::vector<int> slot;
  out.regions = u.joined(subs, slot);
  out.unobserved.resize(out.regions.size());
  for (const auto& [r, c] : runs) out.unobserved[std::size_t(slot[std::size_t(r)])].push_back(c);
  return out;
}

// Regions of one sign on both sides of a thin element of the other sign, up to kElementCells (0.3 m: a 0.15 m
// element and its blurred rims, which neither region holds past its half peak) across a
// row or a column, are one, and the element's cells count as the region's: a warm cable run across a cold patch
// on a tunnel's ceiling (seed 3's S5, 1 x 0.6 m, -3 K, cut in two by a +2.5 K line 3 cells wide), as the joins
// above take a joint without contrast. The element needs a cell of the other sign beyond the threshold (a real
// element, not the background's noise); the cells between may be anything with a temperature (its blurred rims).
constexpr int kElementCells = 6;

Bridged joinAcrossOppositeElement(const SurfaceGrid& g, Bridged in, const std::vector<float>& d, float sign,
                                  double delta) {
  if (in.regions.size() < 2) return in;
  RegionUnion u(g, in.regions);
  std::vector<std::pair<int, std::size_t>> runs;  // region, a cell of the element
  for (std::size_t r = 0; r < in.regions.size(); ++r)
    for (std::size_t k : in.regions[r]) {
      const int i = int(k % g.width), j = int(k / g.width);
      for (const auto& [di, dj] : {std::pair{1, 0}, std::pair{0, 1}}) {
        int t = 1;
        bool strong = false;
        for (; t <= kElementCells + 1; ++t) {
          const int x = i + t * di, y = j + t * dj;
          if (x >= g.width || y >= g.height) break;
          const std::size_t c = g.index(x, y);
          if (u.label[c] >= 0 || !std::isfinite(d[c])) break;
          strong |= sign * d[c] <= -delta;
        }
        const int x = i + t * di, y = j + t * dj;
        if (!strong || t < 2 || t > kElementCells + 1 || x >= g.width || y >= g.height) continue;
        const int o = u.label[g.index(x, y)];
        if (o < 0 || o == int(r)) continue;
        u.unite(o, int(r));
        for (int s2 = 1; s2 < t; ++s2) runs.emplace_back(int(r), g.index(i + s2 * di, j + s2 * dj));
      }
    }
  Bridged out;
  std::vector<int> slot;
  out.regions = u.joined(in.regions, slot);
  out.unobserved.resize(out.regions.size());
  for (std::size_t r = 0; r < in.unobserved.size(); ++r) {
    auto& dst = out.unobserved[std::size_t(slot[r])];
    dst.insert(dst.end(), in.unobserved[r].begin(), in.unobserved[r].end());
  }
  for (const auto& [r, c] : runs) out.unobserved[std::size_t(slot[std::size_t(r)])].push_back(c);
  return out;
}

// A region along its surface's edge, no thicker than `reach` cells from it: every cell is within `reach` steps
// (4-connected, inside the region) of a cell next to one without a temperature that is not the region's own
// (in[] == 3 marks its holes and bridged cells, 2 its cells). At a roof line or a building's corner against the
// sky the edge's pixels mix the facade with the sky (-2..-40 C), a thin cold line 1-2 cells deep; a patch on a
// surface is thicker than that or has cells away from the edge.
constexpr int kEdgeDepthCells = 3;

bool edgeStrip(const SurfaceGrid& g, const std::vector<std::size_t>& sub, const std::vector<std::uint8_t>& in,
               int reach) {
  if (reach <= 0 || sub.empty()) return false;
  // Beyond the edge: kEdgeDepthCells cells without a temperature in a row, past the region's own holes (an
  // isolated cell without one inside a patch, a sparse view's gap, is not an edge).
  auto outside = [&](int x, int y, int dx, int dy) {
    while (x >= 0 && y >= 0 && x < g.width && y < g.height && in[g.index(x, y)] == 3) x += dx, y += dy;
    for (int t = 0; t < kEdgeDepthCells; ++t, x += dx, y += dy) {
      if (x < 0 || y < 0 || x >= g.width || y >= g.height) return true;
      const std::size_t h = g.index(x, y);
      if (std::isfinite(g.temp_k[h]) || in[h] == 2 || in[h] == 3) return false;
    }
    return true;
  };
  std::vector<std::pair<std::size_t, std::size_t>> pos(sub.size());  // cell, its slot in sub
  for (std::size_t s = 0; s < sub.size(); ++s) pos[s] = {sub[s], s};
  std::sort(pos.begin(), pos.end());
  auto slot = [&](std::size_t k) -> long {
    const auto it = std::lower_bound(pos.begin(), pos.end(), std::pair{k, std::size_t(0)});
    return it != pos.end() && it->first == k ? long(it->second) : -1;
  };
  std::vector<int> dist(sub.size(), -1);
  std::vector<std::size_t> queue;
  for (std::size_t s = 0; s < sub.size(); ++s) {
    const int i = int(sub[s] % g.width), j = int(sub[s] / g.width);
    if (outside(i - 1, j, -1, 0) || outside(i + 1, j, 1, 0) || outside(i, j - 1, 0, -1) || outside(i, j + 1, 0, 1)) {
      dist[s] = 0;
      queue.push_back(s);
    }
  }
  if (queue.empty()) return false;
  for (std::size_t qi = 0; qi < queue.size(); ++qi) {
    const std::size_t s = queue[qi];
    if (dist[s] >= reach) continue;
    const int i = int(sub[s] % g.width), j = int(sub[s] / g.width);
    for (const auto& [di, dj] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
      const int x = i + di, y = j + dj;
      if (x < 0 || y < 0 || x >= g.width || y >= g.height) continue;
      const long t = slot(g.index(x, y));
      if (t < 0 || dist[std::size_t(t)] >= 0) continue;
      dist[std::size_t(t)] = dist[s] + 1;
      queue.push_back(std::size_t(t));
    }
  }
  return std::all_of(dist.begin(), dist.end(), [](int d) { return d >= 0; });
}

// The piece holding most of a region's cells (the raster's own, or one it borrowed cells from).
int majorityPiece(const SurfaceGrid& g, const std::vector<std::size_t>& sub) {
  if (g.borrowed_from.empty()) return g.id;
  std::vector<std::pair<int, int>> count;  // piece id, cells
  for (std::size_t k : sub) {
    const int id = g.borrowed_from[k] != 0 ? g.borrowed_from[k] : g.id;
    auto it = std::find_if(count.begin(), count.end(), [&](const auto& c) { return c.first == id; });
    if (it == count.end()) count.emplace_back(id, 1);
    else ++it->second;
  }
  auto best = count.begin();
  for (auto it = count.begin(); it != count.end(); ++it)
    if (it->second > best->second || (it->second == best->second && it->first == g.id)) best = it;
  return best->first;
}

}  // namespace

std::vector<Anomaly> detectOnGrid(const SurfaceGrid& g, const InspectParams& p, std::vector<std::uint8_t>* judged) {
  std::vector<Anomaly> out;
  if (g.width <= 0 || g.height <= 0 || g.temp_k.size() != std::size_t(g.width) * g.height) return out;
  const double delta = p.delta_k;
  std::vector<std::uint8_t> excluded(g.temp_k.size(), 0);
  auto deltas = [&](const std::vector<float>& bg) {
    std::vector<float> d(g.temp_k.size(), kNaN);
    for (std::size_t k = 0; k < d.size(); ++k)
      if (std::isfinite(g.temp_k[k]) && std::isfinite(bg[k])) d[k] = g.temp_k[k] - bg[k];
    return d;
  };
  // Pass 1: regions against a background that includes them; pass 2 leaves them (dilated by a block) out.
  std::vector<float> bg = background(g, excluded, p.background_radius_m);
  std::vector<float> d = deltas(bg);
  const int B = std::max(1, int(std::lround(kBlockM / g.cell_m)));
  bool any = false;
  for (float sign : {1.f, -1.f})
    for (const auto& c : regionsOf(g, d, delta, sign))
      for (std::size_t k : c) {
        any = true;
        const int i = int(k % g.width), j = int(k / g.width);
        for (int y = std::max(0, j - B); y <= std::min(g.height - 1, j + B); ++y)
          for (int x = std::max(0, i - B); x <= std::min(g.width - 1, i + B); ++x) excluded[g.index(x, y)] = 1;
      }
  if (any) {
    bg = background(g, excluded, p.background_radius_m);
    d = deltas(bg);
  }
  if (judged) {
    judged->assign(d.size(), 0);
    for (std::size_t k = 0; k < d.size(); ++k) (*judged)[k] = std::isfinite(d[k]);
  }
  const double cell_area = g.cell_m * g.cell_m;
  std::vector<float> vals;
  for (float sign : {1.f, -1.f}) {
    std::vector<std::vector<std::size_t>> subs;
    for (const auto& comp : regionsOf(g, d, delta, sign)) {
      // The region ends at half its own peak (the 90th percentile of its contrast).
      vals.clear();
      for (std::size_t k : comp) vals.push_back(sign * d[k]);
      const std::size_t q = std::min(vals.size() - 1, std::size_t(0.9 * vals.size()));
      std::nth_element(vals.begin(), vals.begin() + q, vals.end());
      const double thr = std::max(0.5 * delta, 0.5 * double(vals[q]));
      std::vector<std::uint8_t> in(g.temp_k.size(), 0);
      for (std::size_t k : comp)
        if (sign * d[k] >= thr) in[k] = 1;
      for (auto& sub : components(g, [&](std::size_t k) { return in[k] != 0; })) {
        double peak = 0;
        for (std::size_t k : sub) peak = std::max(peak, double(sign * d[k]));
        if (peak >= delta) subs.push_back(std::move(sub));
      }
    }
    // Near the path a gap without temperatures is something in front (a lamp's housing, a cable tray), not a
    // band between rings: there a warm lamp would be joined to a cable across the whole ceiling.
    Bridged bridged = joinAcrossOppositeElement(
        g,
        joinAcrossUnobserved(g, joinAcrossThinGaps(g, std::move(subs), kJoinGapCells),
                             g.closing_radius_m > p.fill_gap_m ? kBridgeCells : 0),
        d, sign, delta);
    subs.clear();
    std::vector<std::vector<std::size_t>> unobserved;
    for (std::size_t si = 0; si < bridged.regions.size(); ++si) {
      auto parts = splitOffBand(g, bridged.regions[si], p.min_area_m2, d, sign);
      for (std::size_t pi = 0; pi < parts.size(); ++pi) {
        subs.push_back(std::move(parts[pi]));
        unobserved.push_back(pi == 0 ? std::move(bridged.unobserved[si]) : std::vector<std::size_t>{});
      }
    }
    bridged.unobserved = std::move(unobserved);
    std::vector<std::uint8_t> in(g.temp_k.size(), 0);
    for (const auto& sub : subs)
      for (std::size_t k : sub) in[k] = 1;
    {
      for (std::size_t si = 0; si < subs.size(); ++si) {
        const auto& sub = subs[si];
        double peak = 0;
        for (std::size_t k : sub) peak = std::max(peak, double(sign * d[k]));
        // Cells without a temperature inside the region (no view reached them) count as the region's.
        std::size_t holes = 0;
        for (std::size_t k : sub) in[k] = 2;
        for (std::size_t k : sub) {
          const int i = int(k % g.width), j = int(k / g.width);
          for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
              const int x = i + di, y = j + dj;
              if (x < 0 || y < 0 || x >= g.width || y >= g.height) continue;
              const std::size_t h = g.index(x, y);
              if (in[h] || std::isfinite(g.temp_k[h])) continue;
              int around = 0;
              for (int ej = -1; ej <= 1; ++ej)
                for (int ei = -1; ei <= 1; ++ei) {
                  const int X = x + ei, Y = y + ej;
                  around += (ei || ej) && X >= 0 && Y >= 0 && X < g.width && Y < g.height && in[g.index(X, Y)] == 2;
                }
              if (around >= 5) {
                in[h] = 3;
                ++holes;
              }
            }
        }
        for (std::size_t h : bridged.unobserved[si])
          if (!in[h]) {
            in[h] = 3;
            ++holes;
          }
        const bool edge = edgeStrip(g, sub, in, int(std::floor(p.edge_strip_m / g.cell_m + 1e-6)));
        for (std::size_t k : sub) in[k] = 1;
        if (edge) continue;
        Anomaly a;
        a.hot = sign > 0;
        a.area_m2 = (sub.size() + holes) * cell_area;
        if (a.area_m2 < p.min_area_m2 || a.area_m2 > p.max_area_m2) continue;
        a.surface_id = majorityPiece(g, sub);
        a.normal = g.normal;
        a.surface = surfaceClassOf(g.normal, g.up);
        a.axis_u = g.u;
        a.axis_v = g.v;
        a.cell_m = g.cell_m;
        a.delta_peak_k = sign * peak;
        double sd = 0, st = 0, sb = 0;
        a.temp_min_k = 1e30;
        a.temp_max_k = -1e30;
        int imin = g.width, imax = -1, jmin = g.height, jmax = -1;
        Vec3 c = Vec3::Zero();
        std::vector<int> views;
        a.extent_lo = Vec3::Constant(1e30);
        a.extent_hi = Vec3::Constant(-1e30);
        for (std::size_t k : sub) {
          const int i = int(k % g.width), j = int(k / g.width);
          const Vec3 x = g.cellCenter(i, j);
          a.cells.push_back(x);
          c += x;
          a.extent_lo = a.extent_lo.cwiseMin(x);
          a.extent_hi = a.extent_hi.cwiseMax(x);
          imin = std::min(imin, i);
          imax = std::max(imax, i);
          jmin = std::min(jmin, j);
          jmax = std::max(jmax, j);
          sd += d[k];
          st += g.temp_k[k];
          sb += bg[k];
          a.temp_min_k = std::min(a.temp_min_k, double(g.temp_k[k]));
          a.temp_max_k = std::max(a.temp_max_k, double(g.temp_k[k]));
          if (!g.views.empty()) views.push_back(g.views[k]);
        }
        const double n = double(sub.size());
        a.centroid = c / n;
        const Vec3 half = ((g.u.cwiseAbs() + g.v.cwiseAbs()) * (0.5 * g.cell_m));
        a.extent_lo -= half;
        a.extent_hi += half;
        a.length_m = (imax - imin + 1) * g.cell_m;
        a.width_m = (jmax - jmin + 1) * g.cell_m;
        a.delta_mean_k = sd / n;
        a.temp_mean_k = st / n;
        a.background_k = sb / n;
        if (!views.empty()) {
          std::nth_element(views.begin(), views.begin() + views.size() / 2, views.end());
          a.views = views[views.size() / 2];
        }
        out.push_back(std::move(a));
      }
    }
  }
  return out;
}

}  // namespace thermomap::inspect
