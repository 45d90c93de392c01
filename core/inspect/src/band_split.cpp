#include "band_split.h"

#include <algorithm>
#include <cstdint>

namespace thermomap::inspect {

namespace {

constexpr double kBandCoverage = 0.4;  // a band column holds a cell in this share of the region's rows
constexpr double kMinBandLengthM = 1.0, kMaxBandWidthM = 0.5, kMinBandAspect = 3.0;
constexpr double kSideShare = 0.5;  // the columns beside the band hold at most this share of its rows
constexpr double kPartShare = 0.5;  // a part split off spans at most this share of the band's length
constexpr double kCoreCoverage = 0.8;  // the band's core: its columns holding a cell in this share of the lines
constexpr double kCutContrast = 0.85;  // the band beyond a patch it crosses reads under this x the patch's contrast
constexpr double kCrossShare = 0.5;  // a part on either side of a crossing band: at least this x the minimum area

float medianOf(std::vector<float>& v) {
  if (v.empty()) return 0.f;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The patch a band crosses, then the band beyond its lines as 8-connected pieces (above and below it).
std::vector<std::vector<std::size_t>> cutAtLines(const SurfaceGrid& g, std::vector<std::size_t> patch,
                                                 const std::vector<std::size_t>& beyond) {
  std::vector<std::vector<std::size_t>> out;
  out.push_back(std::move(patch));
  std::vector<std::uint8_t> in(g.temp_k.size(), 0);
  for (std::size_t k : beyond) in[k] = 1;
  std::vector<std::size_t> stack;
  for (std::size_t s0 : beyond) {
    if (in[s0] != 1) continue;
    out.emplace_back();
    stack.assign(1, s0);
    in[s0] = 2;
    while (!stack.empty()) {
      const std::size_t k = stack.back();
      stack.pop_back();
      out.back().push_back(k);
      const int i = int(k % std::size_t(g.width)), j = int(k / std::size_t(g.width));
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int x = i + di, y = j + dj;
          if (x < 0 || y < 0 || x >= g.width || y >= g.height) continue;
          const std::size_t n = g.index(x, y);
          if (in[n] == 1) {
            in[n] = 2;
            stack.push_back(n);
          }
        }
    }
  }
  return out;
}

// One axis: `along(k)` is the cell's line along the band, `across(k)` its position across it; `contrast(k)` the
// cell's contrast in the region's sign (sign x dT).
template <class Along, class Across, class Contrast>
std::vector<std::vector<std::size_t>> splitAlong(const SurfaceGrid& g, const std::vector<std::size_t>& region,
                                                 double min_area_m2, Along along, Across across, Contrast contrast) {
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
  // A band that crosses a patch (parts on both of its sides over the same lines: a rib, an arch or a lining's
  // joint in front of a wet patch) is a thin element in front of one anomaly, as the joins take it; the patch is
  // the region over the lines of those parts, the band inside them included, and the band beyond them its own
  // region (an arch running up the whole wall is not part of the patch it crosses: seed 3's T2, 0.7 m2, came out
  // at 1.06 m2 with 0.7 m of the arch, or at 0.29 m2 split from it). A side part counts from half the minimum
  // area: at 69 deg incidence the arch hides the wall right behind it and a patch's part there is a few columns.
  std::vector<int> side_lo(parts.size(), 0), side_hi(parts.size(), 0), p_lo(parts.size(), 1 << 30), p_hi(parts.size(), -1);
  for (std::size_t q = 0; q < parts.size(); ++q)
    for (std::size_t k : parts[q]) {
      (across(k) - c0 < best_lo ? side_lo : side_hi)[q] = 1;
      p_lo[q] = std::min(p_lo[q], along(k));
      p_hi[q] = std::max(p_hi[q], along(k));
    }
  const double cell_area = g.cell_m * g.cell_m;
  const double cross_min_m2 = kCrossShare * min_area_m2;
  int cross_lo = 1 << 30, cross_hi = -1;
  for (std::size_t q = 0; q < parts.size(); ++q)
    for (std::size_t r = 0; r < parts.size(); ++r)
      if (side_lo[q] && side_hi[r] && parts[q].size() * cell_area >= cross_min_m2 &&
          parts[r].size() * cell_area >= cross_min_m2 && p_lo[q] <= p_hi[r] && p_lo[r] <= p_hi[q]) {
        cross_lo = std::min({cross_lo, p_lo[q], p_lo[r]});
        cross_hi = std::max({cross_hi, p_hi[q], p_hi[r]});
      }
  // Or a part with, over its lines, as many cells beyond the band's core (its columns holding a cell in 80 % of
  // the lines) on the other side: a band's ragged column at the 40 % bar takes the patch's far side into the band
  // (seed 3's S4, 0.35 x 0.3 m across a 0.1 m rib, tracked: its right side was 2 columns, one of them in the band).
  int core_lo = best_lo, core_hi = best_hi;
  while (core_lo < core_hi && count[std::size_t(core_lo)] < kCoreCoverage * lines) ++core_lo;
  while (core_hi > core_lo && count[std::size_t(core_hi)] < kCoreCoverage * lines) --core_hi;
  for (std::size_t q = 0; q < parts.size(); ++q) {
    if (parts[q].size() * cell_area < cross_min_m2 || (side_lo[q] && side_hi[q])) continue;
    std::size_t other = 0;
    for (std::size_t k : region) {
      const int c = across(k) - c0;
      other += along(k) >= p_lo[q] && along(k) <= p_hi[q] && (side_lo[q] ? c > core_hi : c < core_lo);
    }
    if (other * cell_area >= cross_min_m2) {
      cross_lo = std::min(cross_lo, p_lo[q]);
      cross_hi = std::max(cross_hi, p_hi[q]);
    }
  }
  if (cross_hi >= 0) {
    std::vector<std::vector<std::size_t>> out(1);
    std::vector<std::size_t> beyond;
    for (std::size_t k : region) (along(k) >= cross_lo && along(k) <= cross_hi ? out[0] : beyond).push_back(k);
    // Only a patch stronger than the band beyond it is cut from it: of about the same contrast (a warm blob
    // reaching along a facade, a window's panes) they are one shape, and two halves would be two alarms.
    std::vector<float> patch_c, beyond_c;
    for (std::size_t k : out.front()) {
      const int c = across(k) - c0;
      if (c < best_lo || c > best_hi) patch_c.push_back(contrast(k));
    }
    for (std::size_t k : beyond) beyond_c.push_back(contrast(k));
    if (!beyond.empty() && medianOf(beyond_c) < kCutContrast * medianOf(patch_c))
      return cutAtLines(g, std::move(out[0]), beyond);
    // Else as before the cut: a patch with parts of the minimum area on both sides stays one region with the
    // band (the count below), one part beside a band is split off.
  }
  // A part beside the band under the minimum area takes back the band's cells in its lines that read nearer its
  // contrast than the band's (grown from the part): the patch's columns under the band's soft edge. Seed 3's T4
  // (0.3 x 0.35 m beside an arch, tracked) kept 13 cells of its own beside the band and stayed in it (0.54 m2);
  // its cells under the band's edge read -1.3..-1.5 K against the band's -1.0..-1.2. A part of the minimum area
  // on its own keeps its cells only: through a band 0.3 K weaker than it, the noise would lead the growth across.
  std::vector<std::uint8_t> kind(std::size_t(lines) * cols, 0);  // 1 band, 2 rest, 3 taken back
  std::vector<float> band_c;
  for (std::size_t k : region) {
    const int c = across(k) - c0;
    const bool in_band = c >= best_lo && c <= best_hi;
    const std::size_t b = std::size_t(along(k) - a0) * cols + c;
    kind[b] = in_band ? 1 : 2;
    cell_at[b] = k;
    if (in_band) band_c.push_back(contrast(k));
  }
  const float band_med = medianOf(band_c);
  std::vector<std::vector<std::size_t>> out(1);
  std::vector<float> vals;
  for (auto& part : parts) {
    int p0 = 1 << 30, p1 = -1;
    for (std::size_t k : part) p0 = std::min(p0, along(k)), p1 = std::max(p1, along(k));
    if (part.size() * cell_area < cross_min_m2 || p1 - p0 + 1 > kPartShare * lines) continue;
    vals.clear();
    for (std::size_t k : part) vals.push_back(contrast(k));
    const float part_med = medianOf(vals);
    std::vector<std::size_t> back;
    if (part_med > band_med && part.size() * cell_area < min_area_m2) {
      const float thr = 0.5f * (part_med + band_med);
      stack = part;
      while (!stack.empty()) {
        const std::size_t k = stack.back();
        stack.pop_back();
        const int l = along(k) - a0, c = across(k) - c0;
        for (int dl = -1; dl <= 1; ++dl)
          for (int dc = -1; dc <= 1; ++dc) {
            const int L = l + dl, C = c + dc;
            if (L < 0 || C < 0 || L >= lines || C >= cols || L + a0 < p0 || L + a0 > p1) continue;
            const std::size_t b = std::size_t(L) * cols + C;
            if (kind[b] != 1 || contrast(cell_at[b]) < thr) continue;
            kind[b] = 3;
            back.push_back(cell_at[b]);
            stack.push_back(cell_at[b]);
          }
      }
    }
    if ((part.size() + back.size()) * cell_area >= min_area_m2) {
      part.insert(part.end(), back.begin(), back.end());
      out.push_back(std::move(part));
    } else {
      for (std::size_t k : back) kind[std::size_t(along(k) - a0) * cols + (across(k) - c0)] = 1;
    }
  }
  for (std::size_t k : region) {
    const std::size_t b = std::size_t(along(k) - a0) * cols + (across(k) - c0);
    if (kind[b] == 1) out[0].push_back(k);
  }
  // The rest's parts not split off stay with the band.
  std::vector<std::uint8_t> split(std::size_t(lines) * cols, 0);
  for (std::size_t q = 1; q < out.size(); ++q)
    for (std::size_t k : out[q]) split[std::size_t(along(k) - a0) * cols + (across(k) - c0)] = 1;
  for (std::size_t k : region) {
    const std::size_t b = std::size_t(along(k) - a0) * cols + (across(k) - c0);
    if (kind[b] == 2 && !split[b]) out[0].push_back(k);
  }
  // One patch beside the band. Two or more (the top and bottom bars of a warm window frame beside one of its
  // sides, a comb of patches) are a shape of their own: not split.
  if (out.size() != 2) return {};
  return out;
}

}  // namespace

std::vector<std::vector<std::size_t>> splitOffBand(const SurfaceGrid& g, const std::vector<std::size_t>& region,
                                                   double min_area_m2, const std::vector<float>& d, float sign) {
  auto contrast = [&](std::size_t k) { return sign * d[k]; };
  const int w = g.width;
  auto col = [w](std::size_t k) { return int(k % std::size_t(w)); };
  auto row = [w](std::size_t k) { return int(k / std::size_t(w)); };
  auto out = splitAlong(g, region, min_area_m2, row, col, contrast);  // a band along v (an arch up a tunnel's wall)
  if (out.empty()) out = splitAlong(g, region, min_area_m2, col, row, contrast);  // along u
  if (out.empty()) out.push_back(region);
  return out;
}

}  // namespace thermomap::inspect
