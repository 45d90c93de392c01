#pragma once
// A region that is a straight band of constant width across its whole length (a tunnel's steel arch, a rib, a
// pipe in front of a wall) with a patch touching it: a crew sees the patch and the element beside it, not one
// anomaly of both areas. No edge separates them when they read about the same contrast (the horseshoe's T4,
// -1.3 K, against an arch of -1.0..-1.2 K); their shapes do.
#include <cstddef>
#include <vector>

#include "thermomap/inspect/anomaly.h"

namespace thermomap::inspect {

// The band: the columns (or rows) of the raster that hold a region cell in at least 40 % of the region's rows (or
// columns), one run, at least 1 m long, at most 0.5 m wide, at least 3 x longer than wide, the columns beside it
// at most half as long. Returned as regions:
// - parts of the rest on both sides of the band over the same lines (each at least half of min_area_m2): the
//   band crosses a patch; first the region over those parts' lines (the patch, the band's segment in front of it
//   included), then the band beyond them as its 8-connected pieces;
// - else the one part of the rest spanning at most half the band's length and of at least min_area_m2, a part
//   under it first taking back the band's cells in its lines that read nearer its contrast (`sign` x `d`) than the
//   band's median: the band, then the patch. Not when there are two such parts or more (a window frame's bars
//   beside one of its sides).
// The region itself when there is no such band or no such part (the rest's smaller parts stay with the band).
std::vector<std::vector<std::size_t>> splitOffBand(const SurfaceGrid& g, const std::vector<std::size_t>& region,
                                                   double min_area_m2, const std::vector<float>& d, float sign);

}  // namespace thermomap::inspect
