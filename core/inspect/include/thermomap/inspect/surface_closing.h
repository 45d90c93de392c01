#pragma once
// Closing a surface raster over the gaps between a spinning LiDAR's rings. Near the path the rings are a few
// centimetres apart and fill_gap_m bridges them; farther away they spread with the range (2 deg apart on a
// VLP-16: 1.2 m on a facade 35 m away), so the closing radius grows with it. The cells it adds get their
// temperatures from the images like any other, so closing adds observed surface, not an interpolation.
#include <cstdint>
#include <utility>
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

// Where to sample each cell of a piece's raster (w x h) along the piece's normal (facing the observer), from the
// map's points in it (`points`: a point's cell, its offset along the normal). At the piece's border (a cell off the
// surface, occ 0, within border_cells, or the raster's edge): the mean offset of the points within 3 cells, else 8,
// else 20, where that puts the surface at least min_offset_m behind the plane; 0 everywhere else. A piece's plane is
// its voxels' mean normal through their centroid: at a crease the voxels lean towards the other surface and a
// curved lining leaves its chord, so at the border the plane can lie centimetres in front of the surface, and a cell
// sampled there at grazing incidence sees what lies beyond the crease (the corridor seed 3's floor along a warmer
// wall, 4.5 cm under the plane, read +1.2 K over 1.2 x 0.2 m; docs/inspection-log.md, Session 15). Where the plane
// lies behind the surface the sample moves a little along the same surface; inside a piece too.
std::vector<float> samplingOffsets(int w, int h, const std::vector<std::pair<std::size_t, float>>& points,
                                   const std::vector<std::uint8_t>& occ, int border_cells, float min_offset_m);

}  // namespace thermomap::inspect
