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

}  // namespace thermomap::inspect
