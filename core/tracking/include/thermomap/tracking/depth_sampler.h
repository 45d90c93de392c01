#pragma once
// LiDAR sweep -> sparse depth points of one thermal image: moved into the camera with T_cam_lidar,
// deskewed to the image time with the estimated motion (per-point firing times), projected, occluded points
// (camera/LiDAR parallax) removed with a z-buffer, then sampled where the image gradient is strong and
// spread over the image by a grid.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "thermomap/geometry/camera.h"
#include "thermomap/geometry/image.h"
#include "thermomap/geometry/se3.h"
#include "thermomap/io/types.h"

namespace thermomap {

struct DepthSamplingParams {
  double min_depth_m = 0.3;
  double max_depth_m = 80.0;
  int border_px = 6;              // keep the pattern and its pyramid footprint inside the image
  int zbuffer_cell_px = 4;        // z-buffer resolution (level-0 pixels per cell)
  double occlusion_rel = 0.08;    // a point farther than (1 + rel) * nearest-in-neighbourhood + abs is hidden
  double occlusion_abs_m = 0.15;
  // A point with a much farther LiDAR return in its z-buffer neighbourhood sits on a silhouette; its pattern
  // straddles two depths. Rejected when farthest > (1 + rel) * z + abs; rel < 0 keeps them (the default).
  double silhouette_rel = -1.0;
  double silhouette_abs_m = 0.3;
  int grid_cell_px = 16;          // one candidate per cell (the strongest gradient)
  float min_gradient = 2.0f;      // counts per pixel (|grad| of the raw counts at level 0)
  // Score a candidate by the magnitude of its 3x3 mean gradient (coherent structure) instead of the mean
  // gradient magnitude. The latter is as large for the sensor's per-pixel fixed pattern (white in space) as
  // for a scene edge, and on a plain wall the pattern is then all that is selected: it does not move with the
  // scene and pins the pose to the keyframe's. The mean gradient keeps edges and cancels the pattern.
  // Off by default: on building-corridor those pattern points are all that holds the pose at the plain end
  // wall (with it on the corridor loses 133 frames); tunnel-square 0.09 -> 0.28 %, horseshoe 0.15 -> 0.12 %.
  bool coherent_gradient = false;
  int max_points = 1200;
  double deskew_bin_s = 0.00025;  // motion exponentials cached per time bin
};

struct DepthSamplingStats {
  std::size_t input = 0, in_front = 0, in_image = 0, occluded = 0, selected = 0;
  // Points the coherent (3x3 mean) gradient score would select (what `coherent_gradient` would give).
  std::size_t coherent = 0;
};

// A point of a sweep in a frame's camera coordinates, already deskewed to the image time.
using CameraPoints = std::vector<Eigen::Vector3f>;

// Moves sweep points into the camera at `image_stamp_ns`. Point times are on the LiDAR clock:
// t_camera = t_lidar - lidar_offset_ns. velocity_body is the camera's body twist per second in [w, v]
// ordering (T_world_cam(t + dt) = T_world_cam(t) exp(dt * velocity_body)); zero disables deskewing.
CameraPoints lidarToCamera(const LidarScan& scan, const SE3& T_cam_lidar, const Vec6& velocity_body,
                           std::int64_t image_stamp_ns, std::int64_t lidar_offset_ns,
                           const DepthSamplingParams& params);

// Removes hidden points (z-buffer) and samples the rest by image gradient. gx/gy: level-0 gradients of the
// frame. `camera` includes distortion (points are projected through it).
CameraPoints selectDepthPoints(const CameraPoints& points, const PinholeRadTan& camera, const ImageF& gx,
                               const ImageF& gy, const DepthSamplingParams& params,
                               DepthSamplingStats* stats = nullptr);

}  // namespace thermomap
