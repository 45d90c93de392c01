#pragma once
// Verification of a camera-LiDAR calibration without a board: the LiDAR's depth edges (where the range jumps
// between neighbouring returns of a ring) should fall on edges of the thermal image (objects differ in
// temperature from what lies behind them). The score is the mean thermal edge strength under the projected
// depth-edge points divided by the mean edge strength of the image: 1 is chance, higher is better aligned.
// A rotation error of one degree moves the edges by about fx/57 pixels and lowers the score.
#include <vector>

#include "thermomap/calib/chessboard.h"
#include "thermomap/geometry/camera.h"
#include "thermomap/geometry/se3.h"
#include "thermomap/io/types.h"

namespace thermomap {

struct EdgeAlignmentOptions {
  double min_jump_m = 0.3;         // range jump that makes a depth edge ...
  double min_jump_fraction = 0.05; // ... and at least this fraction of the range
  double max_azimuth_gap_deg = 1.0;  // neighbours further apart in azimuth are not compared
  double edge_blur_px = 1.5;       // Gaussian sigma applied to the gradient magnitude
  double min_depth_m = 0.3;
};

struct EdgeAlignment {
  double score = 0;               // mean edge strength at depth edges / mean edge strength of the image
  int depth_edges = 0;            // depth-edge points found in the sweep
  int projected_edges = 0;        // of them, inside the image
  int projected_points = 0;       // all sweep points inside the image
};

// The depth-edge points of a sweep (the nearer point of each jump), in the LiDAR frame.
std::vector<Vec3> lidarDepthEdges(const std::vector<LidarPoint>& sweep, const EdgeAlignmentOptions& options = {});

// Thermal edge strength (blurred gradient magnitude, robustly normalised), row-major floats of the image size.
std::vector<float> thermalEdgeMap(const GrayImage& image, const EdgeAlignmentOptions& options = {});

EdgeAlignment edgeAlignmentScore(const GrayImage& image, const std::vector<LidarPoint>& sweep,
                                 const PinholeRadTan& camera, const SE3& T_cam_lidar,
                                 const EdgeAlignmentOptions& options = {});

// The same with the edge map and depth edges already computed (several calibrations on one frame).
EdgeAlignment edgeAlignmentScore(const std::vector<float>& edge_map, int width, int height,
                                 const std::vector<Vec3>& depth_edges, std::size_t sweep_points_in_image,
                                 const PinholeRadTan& camera, const SE3& T_cam_lidar);

}  // namespace thermomap
