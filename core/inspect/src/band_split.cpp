#include "band_split.h"

#include <algorithm>

namespace thermomap::inspect {

namespace {

constexpr double kBandCoverage = 0.4;  // a band column holds a cell in this share of the region's rows
constexpr double kMinBandLengthM = 1.0, kMaxBandWidthM = 0.5, kMinBandAspect = 3.0;
constexpr double kSideShare = 0.5;  // the columns beside the band hold at most this share of its rows
constexpr double kPartShare = 0.5;  // a part split off spans at most this share of the band's length

// One axis: `along(k)` is the cell's line along the band, `across(k)` its position across it.
template <class Along, class Across>
std::vector<std::vector<std::size_t>> splitAlong(const SurfaceGrid& g, const std::vector<std::size_t>& region,
                                                 double min_area_m2, Along along, Across across) {
  int a0 = 1 << 30, a1 = -1, c0 = 1 << 30, c1 = -1;
  for (std::size_t k : region) {
    a0 = std::min(a0, along(k));
    a1 = std::max(a1, along(k));
    c0 = std::min(c0, across(k));
    c1 = std::max(c1, across(k));
  }
  const int lines = a1 - a0 + 1, cols = c1 - c0 + 1;
  if (lines * g.cell_m < kMinBandLengthM) return {};
  std::vector<int> count(std::size_t(cols), 0);
  for (std::size_t k : region) ++count[std::size_t(across(k) - c0)];
  // The run of band columns holding the most cells.
  int best_lo = -1, best_hi = -1, best_n = 0;
  for (int c = 0; c < cols;) {
    if (count[std::size_t(c)] < kBandCoverage * lines) {
      ++c;
      continue;
    }
    int e = c, n = 0;
    while (e < cols && count[std::size_t(e)] >= kBandCoverage * lines) n += count[std::size_t(e++)];
    if (n > best_n) best_lo = c, best_hi = e - 1, best_n = n;
    c = e;
  }
  const int width = best_hi - best_lo + 1;
  if (best_lo < 0 || width * g.cell_m > kMaxBandWidthM || lines < kMinBandAspect * width) return {};
  // Its sides are sharp: the columns beside it are at most half as long (a patch's own columns are not a band).
  for (int c : {best_lo - 1, best_hi + 1})
    if (c >= 0 && c < cols && count[std::size_t(c)] > kSideShare * lines) return {};
  // The rest, as 8-connected parts on a raster of the region's box.
  std::vector<int> label(std::size_t(lines) * cols, -2);  // -2 not in the rest, -1 unlabelled
  std::vector<std::size_t> cell_at(label.size(), 0);
  for (std::size_t k : region) {
    const int c = across(k) - c0;
    if (c >= best_lo && c <= best_hi) continue;
    const std::size_t b = std::size_t(along(k) - a0) * cols + c;
    label[b] = -1;
    cell_at[b] = k;
  }
  std::vector<std::vector<std::size_t>> parts;
  std::vector<std::size_t> stack;
  for (std::size_t s = 0; s < label.size(); ++s) {
    if (label[s] != -1) continue;
    const int id = int(parts.size());
    parts.emplace_back();
    stack.assign(1, s);
    label[s] = id;
    while (!stack.empty()) {
      const std::size_t b = stack.back();
      stack.pop_back();
      parts.back().push_back(cell_at[b]);
      const int l = int(b / cols), c = int(b % cols);
      for (int dl = -1; dl <= 1; ++dl)
        for (int dc = -1; dc <= 1; ++dc) {
          const int L = l + dl, C = c + dc;
          if (L < 0 || C < 0 || L >= lines || C >= cols) continue;
          const std::size_t n = std::size_t(L) * cols + C;
          if (label[n] == -1) {
            label[n] = id;
            stack.push_back(n);
          }
        }
    }
  }
  // A band that crosses a patch (parts on both of its sides over the same lines) is a thin element in front of
  // one anomaly, as the joins take it (a lining's joint, a rib across a wet patch): not split.
  std::vector<int> side_lo(parts.size(), 0), side_hi(parts.size(), 0), p_lo(parts.size(), 1 << 30), p_hi(parts.size(), -1);
  for (std::size_t q = 0; q < parts.size(); ++q)
    for (std::size_t k : parts[q]) {
      (across(k) - c0 < best_lo ? side_lo : side_hi)[q] = 1;
      p_lo[q] = std::min(p_lo[q], along(k));
      p_hi[q] = std::max(p_hi[q], along(k));
    }
  const double cell_area = g.cell_m * g.cell_m;
  for (std::size_t q = 0; q < parts.size(); ++q)
    for (std::size_t r = 0; r < parts.size(); ++r)
      if (side_lo[q] && side_hi[r] && parts[q].size() * cell_area >= min_area_m2 &&
          parts[r].size() * cell_area >= min_area_m2 && p_lo[q] <= p_hi[r] && p_lo[r] <= p_hi[q])
        return {};
  std::vector<std::vector<std::size_t>> out(1);
  for (std::size_t k : region) {
    const int c = across(k) - c0;
    if (c >= best_lo && c <= best_hi) out[0].push_back(k);
  }
  for (auto& part : parts) {
    int p0 = 1 << 30, p1 = -1;
    for (std::size_t k : part) p0 = std::min(p0, along(k)), p1 = std::max(p1, along(k));
    if (part.size() * cell_area >= min_area_m2 && p1 - p0 + 1 <= kPartShare * lines) out.push_back(std::move(part));
    else out[0].insert(out[0].end(), part.begin(), part.end());
  }
  // One patch beside the band. Two or more (the top and bottom bars of a warm window frame beside one of its
  // sides, a comb of patches) are a shape of their own: not split.
  if (out.size() != 2) return {};
  return out;
}

}  // namespace

std::vector<std::vector<std::size_t>> splitOffBand(const SurfaceGrid& g, const std::vector<std::size_t>& region,
                                                   double min_area_m2) {
  const int w = g.width;
  auto col = [w](std::size_t k) { return int(k % std::size_t(w)); };
  auto row = [w](std::size_t k) { return int(k / std::size_t(w)); };
  auto out = splitAlong(g, region, min_area_m2, row, col);  // a band along v (an arch up a tunnel's wall)
  if (out.empty()) out = splitAlong(g, region, min_area_m2, col, row);  // along u
  if (out.empty()) out.push_back(region);
  return out;
}

}  // namespace thermomap::inspect
