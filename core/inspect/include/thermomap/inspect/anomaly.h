#pragma once
// Thermal anomalies located in 3D. The map's surfaces are cut into near-planar pieces (walls, floors,
// ceilings, facades), each rasterised into square cells of known area; every cell gets an occlusion-aware
// temperature from the keyframes (MapBuilder::temperaturesAt, object parameters applied as in the export),
// so the gaps between LiDAR rings on a distant facade are filled from the images, not interpolated. On each
// piece a cell's temperature is compared with a robust background of its own surface (median of 0.25 m block
// medians within a radius, a second pass leaving out the first pass's regions); regions grow where |dT|
// passes the threshold and end at half of their own peak contrast (the edge of a blurred step), so their area
// is the true patch area. Per region: area, centroid, extent, dT, temperatures, views, the surface class, and
// the best keyframe (most frontal and nearest, unhidden) with the region's outline on its image.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "thermomap/geometry/radiometry.h"
#include "thermomap/geometry/se3.h"
#include "thermomap/io/types.h"

namespace thermomap {
class MapBuilder;
}

namespace thermomap::inspect {

enum class SurfaceClass { Floor, Wall, Ceiling };
const char* surfaceClassName(SurfaceClass c);
// From a unit normal facing the observer and the map's up direction: up = floor, down = ceiling, else wall.
SurfaceClass surfaceClassOf(const Vec3& normal, const Vec3& up = Vec3::UnitZ());
// The map's up direction: the keyframe cameras' mean "up" (-y of a camera held upright: hand-held rigs and
// vehicles keep their camera level within a few degrees). A tracked map is in its first camera's frame, where
// up is not z.
Vec3 mapUpDirection(const MapBuilder& builder);

struct InspectParams {
  double delta_k = 1.0;              // |dT| a region's seed cells reach
  double min_area_m2 = 0.05;         // smaller regions are dropped
  double max_area_m2 = 6.0;          // larger ones are surfaces of their own (another material), not anomalies
  double background_radius_m = 1.5; // background: median over this radius on the same surface
  double cell_m = 0.05;              // raster cell of the surfaces
  double fill_gap_m = 0.35;          // holes between LiDAR rings up to twice this are closed on a surface
  double ring_spacing_deg = 2.0;     // and, farther away, up to 2 x range x this (the LiDAR's ring spacing)
  double plane_angle_deg = 20.0;     // a surface piece: normals within this of its plane
  double plane_distance_m = 0.06;    // and points within this of it
  double min_surface_m2 = 1.0;       // smaller pieces are not inspected (poles, pipes, clutter)
  double view_range_m = 50.0;        // keyframes give temperatures to cells at most this far
  int min_views = 2;                 // a cell needs this many views for a temperature
  // A region whose every cell lies within this of the surface's edge (a cell without a temperature that is not
  // the region's own) is that edge's mixed pixels, not an anomaly: a roof line or a building's corner against
  // the sky, the end of a narrow strip of ground. 0 = off.
  double edge_strip_m = 0.05;
  ObjectParameters object;           // emissivity / reflected temperature, as `export --emissivity`
  int threads = 0;                   // 0 = one per hardware thread
};

// One planar piece of the map, rasterised. Cell (i, j) has its centre at
// origin + (i + 0.5) * cell_m * u + (j + 0.5) * cell_m * v.
struct SurfaceGrid {
  int id = 0;
  Vec3 origin = Vec3::Zero(), u = Vec3::UnitX(), v = Vec3::UnitY(), normal = Vec3::UnitZ();
  Vec3 up = Vec3::UnitZ();  // the map's up (surface class)
  double cell_m = 0.05;
  int width = 0, height = 0;
  std::vector<float> temp_k;          // NaN = outside the surface or no temperature
  std::vector<std::uint16_t> views;   // per cell (may be empty)
  // The largest closing radius on the piece (buildSurfaceGrids): beyond fill_gap_m the piece is far enough from
  // the path for its LiDAR rings to leave bands, and regions are joined across cells without a temperature.
  double closing_radius_m = 0;
  // Cells taken over from adjacent pieces of the same curved surface (detectOnGrids): their centres in the
  // world and the id of the piece they belong to (0 = this piece's own). Empty for a plain piece.
  std::vector<Vec3> borrowed_xyz;
  std::vector<int> borrowed_from;
  Vec3 cellCenter(int i, int j) const {
    if (!borrowed_from.empty() && borrowed_from[index(i, j)] != 0) return borrowed_xyz[index(i, j)];
    return origin + ((i + 0.5) * u + (j + 0.5) * v) * cell_m;
  }
  std::size_t index(int i, int j) const { return std::size_t(j) * width + i; }
};

struct Anomaly {
  int id = 0;                      // 1..N in the order of the path (of the keyframe nearest to it)
  bool hot = true;
  SurfaceClass surface = SurfaceClass::Wall;
  int surface_id = 0;
  Vec3 centroid = Vec3::Zero(), normal = Vec3::UnitZ();
  Vec3 extent_lo = Vec3::Zero(), extent_hi = Vec3::Zero();  // world box
  double length_m = 0, width_m = 0;  // extent along the surface's u and v
  double area_m2 = 0;
  double delta_peak_k = 0, delta_mean_k = 0;  // signed, against the background
  double temp_min_k = 0, temp_max_k = 0, temp_mean_k = 0, background_k = 0;
  int views = 0;                    // median over its cells
  // Cells: centres in the world, in the surface's (u, v) with this size (outline, snapshot, GUI).
  std::vector<Vec3> cells;
  Vec3 axis_u = Vec3::UnitX(), axis_v = Vec3::UnitY();
  double cell_m = 0.05;
  // Best view: a keyframe (id; -1 none), its distance and incidence, the region's outline in its image
  // (pixel coordinates of the region's boundary cells' centres).
  std::int64_t keyframe_id = -1;
  double view_range_m = 0, view_incidence_deg = 0;
  std::int64_t keyframe_stamp_ns = 0;
  int nearest_keyframe_index = 0;  // position of the nearest keyframe along the path (numbering)
};

// The region's boundary on its surface, as 3D segments (consecutive point pairs): the edges of its cells that
// border a cell outside the region, lifted `lift_m` off the surface along its normal so a view draws them over
// the map. Holes in the region are outlined too.
std::vector<Vec3> outlineSegments(const Anomaly& a, double lift_m = 0.02);

// Detection on one surface raster (the painted-wall tests call this directly). Ids are 0; cells etc. filled.
// On a raster with borrowed cells, an anomaly's surface_id is the piece holding most of its cells.
// `judged` (optional): per cell, 1 where the contrast could be computed (a temperature and a background).
std::vector<Anomaly> detectOnGrid(const SurfaceGrid& grid, const InspectParams& params,
                                  std::vector<std::uint8_t>* judged = nullptr);

// A piece's raster widened by `reach_m` on every side with the cells of adjacent pieces of the same curved
// surface (normals within 2 x plane_angle_deg, within 0.2 m of this plane), resampled into it: a tunnel's arch,
// a round facade, a wall the piece growth cut in two. The raster itself when no piece is adjacent.
SurfaceGrid withAdjacentPieces(const std::vector<SurfaceGrid>& grids, std::size_t which, const InspectParams& params,
                               double reach_m);

// Detection on all the rasters of a map: each piece with its adjacent pieces (withAdjacentPieces over the
// background radius), so a region and its background cross the crease between two pieces of a curved wall;
// each region is reported once, by the piece holding most of it.
std::vector<Anomaly> detectOnGrids(const std::vector<SurfaceGrid>& grids, const InspectParams& params);

struct InspectReport {
  std::size_t map_points = 0, surfaces = 0, cells = 0, cells_with_temperature = 0;
  double surface_area_m2 = 0, observed_area_m2 = 0;
  double segment_s = 0, sample_s = 0, detect_s = 0, views_s = 0, total_s = 0;
};

using InspectProgress = std::function<void(double fraction)>;

// The surfaces of a map (segmented from its geometry, rasterised, temperatures from the keyframes).
std::vector<SurfaceGrid> buildSurfaceGrids(const MapBuilder& builder, const InspectParams& params,
                                           InspectReport* report = nullptr, const InspectProgress& progress = {});

// Everything: surfaces, detection on each, best views, numbering along the path.
std::vector<Anomaly> detectAnomalies(const MapBuilder& builder, const InspectParams& params,
                                     InspectReport* report = nullptr, const InspectProgress& progress = {},
                                     std::vector<SurfaceGrid>* grids_out = nullptr);

// The best keyframe for each anomaly (fills keyframe_id, view_range_m, view_incidence_deg, stamp).
void chooseBestViews(const MapBuilder& builder, std::vector<Anomaly>& anomalies, const InspectParams& params);

// An anomaly's snapshot: its keyframe's thermal image around the region (iron colormap over the crop's own
// range), upscaled to at least min_width pixels, with the region outlined (white, dark border).
struct Snapshot {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // 3 bytes per pixel
  std::int64_t keyframe_id = -1;
  double lo_k = 0, hi_k = 0;      // colour range
  bool empty() const { return rgb.empty(); }
};
Snapshot renderSnapshot(const MapBuilder& builder, const Anomaly& a, const InspectParams& params,
                        int min_width = 240);

}  // namespace thermomap::inspect
