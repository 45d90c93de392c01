#pragma once
// Closing a surface raster over the gaps between a spinning LiDAR's rings. Near the path the rings are a few
// centimetres apart and fill_gap_m bridges them; farther away they spread with the range (2 deg apart on a
// VLP-16: 1.2 m on a facade 35 m away), so the closing radius grows with it. The cells it adds get their
// temperatures from the images like any other, so closing adds observed surface, not an interpolation.
#include <cstdint>
#include <vector>

#include "thermomap/inspect/anomaly.h"

namespace thermomap::inspect {

// The closing radius (m) at a point `range_m` from the nearest keyframe: max(fill_gap_m, range x ring
// spacing), so gaps up to twice the ring spacing close: the band at the sensor's height between its two
// middle rings reads wider than one spacing on a facade (the outermost points of a ring are linear, not planar,
// and are not in the map's geometry), 0.7 m at 13 m on the campus. The range is capped at view_range_m.
double ringGapRadiusM(double range_m, const InspectParams& p);

// Morphological closing of `occ` (w x h, 1 = a map point in the cell) in place: dilation then erosion by a
// radius that varies per block of `block` x `block` cells (block_radius_cells, row-major over the blocks,
// in cells; chamfer 3-4 distances). Cells only get added.
void closeSurfaceRaster(std::vector<std::uint8_t>& occ, int w, int h, const std::vector<double>& block_radius_cells,
                        int block);

}  // namespace thermomap::inspect
