#pragma once
// Pinhole + radial-tangential intrinsics from chessboard views, with per-view reprojection errors,
// rejection of outlier views (re-solved without them) and standard deviations of the parameters.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "thermomap/calib/board.h"
#include "thermomap/calib/errors.h"
#include "thermomap/geometry/camera.h"
#include "thermomap/geometry/se3.h"

namespace thermomap {

struct BoardView {
  std::vector<Eigen::Vector2d> corners;  // row-major as BoardSpec::objectPoints
  std::uint64_t frame_index = 0;         // position in the stream (or in the image list)
  std::int64_t stamp_ns = 0;
  std::string source;                    // file name or "frame N", for reports
};

struct IntrinsicsOptions {
  bool estimate_k3 = false;        // k3 is poorly constrained on narrow thermal lenses; off by default
  bool estimate_tangential = true;
  // A view is an outlier when its RMS exceeds max(outlier_abs_px, outlier_factor * median view RMS).
  double outlier_factor = 3.0;
  double outlier_abs_px = 1.0;
  int max_outlier_rounds = 3;
  int min_views = 6;
};

struct IntrinsicsResult {
  PinholeRadTan camera;
  double rms_px = 0;                      // over the views used
  std::vector<std::size_t> used;          // indices into the input views
  std::vector<std::size_t> rejected;      // outlier views removed before the final solve
  std::vector<double> view_rms_px;        // per input view, from the final model (rejected views too)
  std::vector<SE3> T_cam_board;           // per input view (rejected views: their PnP pose)
  // 1-sigma of fx fy cx cy k1 k2 p1 p2 k3 (0 for fixed parameters).
  double std_fx = 0, std_fy = 0, std_cx = 0, std_cy = 0;
  std::vector<double> std_dist;           // k1 k2 p1 p2 k3
};

// Throws CalibrationError with a clear message when fewer than options.min_views views are given.
IntrinsicsResult calibrateIntrinsics(const std::vector<BoardView>& views, const BoardSpec& board, int width,
                                     int height, const IntrinsicsOptions& options = {});

// Board pose from corners with known intrinsics (iterative PnP, refined by Levenberg-Marquardt).
// Returns false when the solve fails. rms_px receives the reprojection RMS.
bool boardPoseFromCorners(const std::vector<Eigen::Vector2d>& corners, const BoardSpec& board,
                          const PinholeRadTan& camera, SE3& T_cam_board, double* rms_px = nullptr);

}  // namespace thermomap
