#include "thermomap/inspect/tool_patch.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace thermomap::inspect {

std::vector<PatchPoint> pointsSeenByTool(const std::vector<Eigen::Vector3f>& points_world, const SE3& T_world_cam,
                                         const PinholeRadTan& camera, const ImageTool& tool,
                                         const PatchOptions& o) {
  const int w = camera.width, h = camera.height;
  std::vector<char> mask(std::size_t(w) * std::size_t(h), 0);
  for (std::size_t i : toolPixels(tool, w, h)) mask[i] = 1;
  const int cell = std::max(1, o.cell_px);
  const int cw = (w + cell - 1) / cell, ch = (h + cell - 1) / cell;
  std::vector<float> nearest(std::size_t(cw) * std::size_t(ch), std::numeric_limits<float>::infinity());
  const SE3 T_cam_world = T_world_cam.inverse();

  // Pass 1: project everything once; the depth buffer holds the nearest point of each cell.
  struct Hit {
    std::size_t index;
    float depth;
    Eigen::Vector2d uv;
  };
  std::vector<Hit> hits;
  for (std::size_t i = 0; i < points_world.size(); ++i) {
    const Eigen::Vector3d pc = T_cam_world * points_world[i].cast<double>();
    if (!(pc.z() > 0.05) || pc.z() > o.max_depth_m) continue;
    const auto uv = camera.project(pc);
    // project() puts pixel centres at integers; image coordinates put them at i + 0.5.
    if (!uv) continue;
    const double x = uv->x() + 0.5, y = uv->y() + 0.5;
    if (!(x >= 0 && y >= 0 && x < w && y < h)) continue;
    const int px = int(x), py = int(y);
    float& n = nearest[std::size_t(py / cell) * std::size_t(cw) + std::size_t(px / cell)];
    n = std::min(n, float(pc.z()));
    if (mask[std::size_t(py) * std::size_t(w) + std::size_t(px)]) hits.push_back({i, float(pc.z()), {x, y}});
  }
  // Pass 2: the tool's points that are the visible surface in their cell.
  std::vector<PatchPoint> out;
  for (const Hit& hit : hits) {
    const int px = int(hit.uv.x()), py = int(hit.uv.y());
    if (hit.depth > nearest[std::size_t(py / cell) * std::size_t(cw) + std::size_t(px / cell)] + o.depth_tolerance_m)
      continue;
    out.push_back({hit.index, points_world[hit.index], hit.depth, {hit.uv.x(), hit.uv.y()}});
  }
  return out;
}

}  // namespace thermomap::inspect
