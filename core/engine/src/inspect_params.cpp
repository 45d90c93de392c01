// Every anomaly-detection parameter is declared here once: name, range, description and the struct field it
// feeds (whose member initialiser is the default).
#include "thermomap/engine/inspect_params.h"

namespace thermomap {

void declareInspectParameters(ParameterRegistry& r) {
  const inspect::InspectParams p;
  r.declareDouble("inspect.delta_k", p.delta_k, 0.05, 100,
                  "anomaly threshold: |temperature - background of its surface| a region reaches (K)");
  r.declareDouble("inspect.min_area_m2", p.min_area_m2, 0.0, 1000, "smaller regions are not reported (m2)");
  r.declareDouble("inspect.max_area_m2", p.max_area_m2, 0.01, 1e6,
                  "larger regions are surfaces of their own (another material), not reported (m2)");
  r.declareDouble("inspect.background_radius_m", p.background_radius_m, 0.2, 20,
                  "background: median of the same surface within this radius, leaving out the region (m)");
  r.declareDouble("inspect.cell_m", p.cell_m, 0.01, 0.5, "surface raster cell edge; areas count these cells (m)");
  r.declareDouble("inspect.fill_gap_m", p.fill_gap_m, 0.0, 2.0,
                  "gaps between LiDAR rings up to twice this are filled on a surface (m)");
  r.declareDouble("inspect.ring_spacing_deg", p.ring_spacing_deg, 0.0, 10.0,
                  "the LiDAR's ring spacing: far from the path, gaps up to 2 x range x this are filled too "
                  "(deg; 0 = only fill_gap_m)");
  r.declareDouble("inspect.min_surface_m2", p.min_surface_m2, 0.05, 1e6, "smaller planar pieces are not inspected (m2)");
  r.declareDouble("inspect.view_range_m", p.view_range_m, 1, 200,
                  "keyframes give temperatures to surface cells at most this far (m)");
  r.declareInt("inspect.min_views", p.min_views, 1, 1000, "views a surface cell needs for a temperature");
  r.declareDouble("inspect.edge_strip_m", p.edge_strip_m, 0.0, 1.0,
                  "a region whose every cell is within this of its surface's edge (no temperature beyond) is the "
                  "edge's mixed pixels (sky at a roof line or a corner), not reported (m; 0 = off)");
}

inspect::InspectParams inspectParamsFrom(const ParameterRegistry& r) {
  inspect::InspectParams p;
  p.delta_k = r.getDouble("inspect.delta_k");
  p.min_area_m2 = r.getDouble("inspect.min_area_m2");
  p.max_area_m2 = r.getDouble("inspect.max_area_m2");
  p.background_radius_m = r.getDouble("inspect.background_radius_m");
  p.cell_m = r.getDouble("inspect.cell_m");
  p.fill_gap_m = r.getDouble("inspect.fill_gap_m");
  p.ring_spacing_deg = r.getDouble("inspect.ring_spacing_deg");
  p.min_surface_m2 = r.getDouble("inspect.min_surface_m2");
  p.view_range_m = r.getDouble("inspect.view_range_m");
  p.min_views = int(r.getInt("inspect.min_views"));
  p.edge_strip_m = r.getDouble("inspect.edge_strip_m");
  return p;
}

MapParams inspectMapParams(const inspect::InspectParams& p, MapParams base) {
  base.view_max_range_m = p.view_range_m;
  base.min_views = p.min_views;
  base.object = p.object;
  base.threads = p.threads;
  return base;
}

}  // namespace thermomap
