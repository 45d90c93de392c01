#pragma once
// A measurement tool drawn on a keyframe, as the patch of surface it covers: the map points the keyframe saw
// inside the tool (a box, a polygon, a spot or a line's pixels). A point counts when it projects (the keyframe's
// pose and the camera, distortion included) into one of the tool's pixels, in front of the camera, and is not
// hidden: within `depth_tolerance_m` of the nearest map point in its cell of a coarse depth buffer. The 3D view
// highlights these points; the GUI's thermal view asks for it with ThermalView::toolOnMapRequested.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "thermomap/geometry/camera.h"
#include "thermomap/geometry/se3.h"
#include "thermomap/inspect/image_tools.h"

namespace thermomap::inspect {

struct PatchPoint {
  std::size_t index = 0;  // into points_world
  Eigen::Vector3f xyz;    // world
  float depth_m = 0;      // along the keyframe's optical axis
  ImagePoint at;          // where it projects (image coordinates: pixel (i, j) covers [i, i+1) x [j, j+1))
};

struct PatchOptions {
  double depth_tolerance_m = 0.15;
  int cell_px = 4;           // depth-buffer cell (map points are sparser than pixels)
  double max_depth_m = 100;  // farther points are not "seen"
};

std::vector<PatchPoint> pointsSeenByTool(const std::vector<Eigen::Vector3f>& points_world, const SE3& T_world_cam,
                                         const PinholeRadTan& camera, const ImageTool& tool,
                                         const PatchOptions& options = {});

}  // namespace thermomap::inspect
