// Closing of a surface raster with a radius that grows with the range (surface_closing.h).
#include "thermomap/inspect/surface_closing.h"

#include <algorithm>
#include <cmath>

namespace thermomap::inspect {

namespace {

// Chamfer (3-4) distance, in thirds of a cell, of every cell to the nearest cell with src != 0.
std::vector<int> chamfer(const std::vector<std::uint8_t>& src, int w, int h) {
  const int inf = 1 << 28;
  std::vector<int> d(src.size());
  for (std::size_t k = 0; k < src.size(); ++k) d[k] = src[k] ? 0 : inf;
  auto at = [&](int x, int y) -> int& { return d[std::size_t(y) * w + x]; };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int& c = at(x, y);
      if (x > 0) c = std::min(c, at(x - 1, y) + 3);
      if (y > 0) {
        c = std::min(c, at(x, y - 1) + 3);
        if (x > 0) c = std::min(c, at(x - 1, y - 1) + 4);
        if (x + 1 < w) c = std::min(c, at(x + 1, y - 1) + 4);
      }
    }
  for (int y = h - 1; y >= 0; --y)
    for (int x = w - 1; x >= 0; --x) {
      int& c = at(x, y);
      if (x + 1 < w) c = std::min(c, at(x + 1, y) + 3);
      if (y + 1 < h) {
        c = std::min(c, at(x, y + 1) + 3);
        if (x + 1 < w) c = std::min(c, at(x + 1, y + 1) + 4);
        if (x > 0) c = std::min(c, at(x - 1, y + 1) + 4);
      }
    }
  return d;
}

}  // namespace

double ringGapRadiusM(double range_m, const InspectParams& p) {
  const double spacing = p.ring_spacing_deg * M_PI / 180.0 * std::min(range_m, p.view_range_m);
  return std::max(p.fill_gap_m, spacing);
}

void closeSurfaceRaster(std::vector<std::uint8_t>& occ, int w, int h, const std::vector<double>& block_radius_cells,
                        int block) {
  if (w <= 0 || h <= 0) return;
  const int bw = (w + block - 1) / block;
  std::vector<int> r3(block_radius_cells.size());
  for (std::size_t b = 0; b < r3.size(); ++b) r3[b] = std::max(1, int(std::lround(3.0 * block_radius_cells[b])));
  auto radiusOf = [&](std::size_t k) { return r3[std::size_t(k / w / block) * bw + (k % w) / block]; };
  std::vector<int> d = chamfer(occ, w, h);
  std::vector<std::uint8_t> outside(occ.size());
  for (std::size_t k = 0; k < occ.size(); ++k) outside[k] = d[k] > radiusOf(k);
  d = chamfer(outside, w, h);
  for (std::size_t k = 0; k < occ.size(); ++k) occ[k] = occ[k] || d[k] > radiusOf(k);
}

std::vector<float> samplingOffsets(int w, int h, const std::vector<std::pair<std::size_t, float>>& points,
                                   const std::vector<std::uint8_t>& occ, int border_cells, float min_offset_m) {
  const std::size_t n = std::size_t(w) * h, W1 = std::size_t(w) + 1;
  // Summed-area tables of the offsets and of the counts, (w + 1) x (h + 1).
  std::vector<double> S(W1 * (h + 1), 0.0), C(W1 * (h + 1), 0.0), E(W1 * (h + 1), 0.0);
  for (std::size_t k = 0; k < std::min(n, occ.size()); ++k) E[(k / w + 1) * W1 + (k % w + 1)] = occ[k] ? 0.0 : 1.0;
  for (const auto& [k, off] : points) {
    if (k >= n) continue;
    const std::size_t a = (k / w + 1) * W1 + (k % w + 1);
    S[a] += off;
    C[a] += 1.0;
  }
  for (int y = 1; y <= h; ++y)
    for (int x = 1; x <= w; ++x) {
      const std::size_t a = std::size_t(y) * W1 + x;
      S[a] += S[a - 1] + S[a - W1] - S[a - W1 - 1];
      C[a] += C[a - 1] + C[a - W1] - C[a - W1 - 1];
      E[a] += E[a - 1] + E[a - W1] - E[a - W1 - 1];
    }
  auto box = [&](const std::vector<double>& T, int x0, int y0, int x1, int y1) {
    x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, w - 1), y1 = std::min(y1, h - 1);
    return T[std::size_t(y1 + 1) * W1 + (x1 + 1)] - T[std::size_t(y0) * W1 + (x1 + 1)] -
           T[std::size_t(y1 + 1) * W1 + x0] + T[std::size_t(y0) * W1 + x0];
  };
  std::vector<float> out(n, 0.f);
  const auto border = [&](int x, int y) {  // a cell off the surface within border_cells, or the raster's edge
    const int b = border_cells;
    return x < b || y < b || x >= w - b || y >= h - b || box(E, x - b, y - b, x + b, y + b) > 0;
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!border(x, y)) continue;
      for (int r : {3, 8, 20}) {
        const double c = box(C, x - r, y - r, x + r, y + r);
        if (c <= 0) continue;
        const float mean = float(box(S, x - r, y - r, x + r, y + r) / c);
        if (mean <= -min_offset_m) out[std::size_t(y) * w + x] = mean;
        break;
      }
    }
  return out;
}

}  // namespace thermomap::inspect
