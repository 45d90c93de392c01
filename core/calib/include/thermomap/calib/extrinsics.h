#pragma once
// Thermal-camera-to-LiDAR extrinsics from board planes seen by both sensors (the paper's method, then
// beyond it): per view the board plane in the camera (PnP) and in the LiDAR (RANSAC on the points that
// fall on the board); a closed-form start from the three most different planes; a robust Ceres
// refinement over all planes; optionally a joint refinement with the board poses; a quality report.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "thermomap/calib/board.h"
#include "thermomap/calib/errors.h"
#include "thermomap/geometry/camera.h"
#include "thermomap/geometry/se3.h"
#include "thermomap/io/types.h"

namespace thermomap {

// n . x + d = 0 with |n| = 1, oriented so that d > 0 (the sensor origin on the positive side).
struct Plane {
  Vec3 normal = Vec3::UnitZ();
  double d = 0;
  double distance(const Vec3& p) const { return normal.dot(p) + d; }
  static Plane fromPointNormal(const Vec3& point, const Vec3& normal);  // normalises and orients
};

// The board plane in the camera frame for a board pose (the board's z = 0 plane).
Plane boardPlaneInCamera(const SE3& T_cam_board);

// One view usable for the extrinsics: the board seen by both sensors.
struct PlaneObservation {
  std::size_t view = 0;           // caller's view index
  std::string source;             // for reports
  SE3 T_cam_board;                // PnP
  Plane cam_plane;                // board plane, camera frame
  std::vector<Eigen::Vector2d> corners;  // detected corners (joint refinement); may be empty
  std::vector<Vec3> lidar_points;        // board inliers, LiDAR frame
  Plane lidar_plane;                     // RANSAC + least squares, LiDAR frame
  double plane_fit_rms_m = 0;
  int rings = 0;                  // distinct LiDAR rings among the inliers
};

struct BoardLidarOptions {
  double dilate_m = 0.05;            // board outline grown by this much before projecting (initial error)
  double plane_gate_m = 0.30;        // keep points within this distance of the camera's board plane
  double ransac_threshold_m = 0.05;  // RANSAC inlier distance (about 2.5 sigma of the range noise)
  int ransac_iterations = 500;
  int min_points = 30;
  int min_rings = 3;                 // fewer rings cannot fix the board's tilt about the scan direction
  double min_inlier_fraction = 0.5;
  double max_fit_rms_m = 0.06;
};

// Finds the board in one LiDAR sweep. Returns nothing (and a reason) when the view is unusable.
std::optional<PlaneObservation> extractBoardPlane(const std::vector<LidarPoint>& points, const SE3& T_cam_board,
                                                  const BoardSpec& board, const PinholeRadTan& camera,
                                                  const SE3& T_cam_lidar_init, const BoardLidarOptions& options,
                                                  std::string* reason = nullptr);

// The three observations whose camera normals differ most: maximises
// p(a, b, c) ~ exp(-(n_a.n_b + n_b.n_c + n_c.n_a)) over all triples (the paper's selection).
std::array<std::size_t, 3> selectThreePlanes(const std::vector<Vec3>& normals);

// Closed form: R from the SVD of sum n_v n_c^T, t from n_c . t = d_v - d_c (least squares over the
// given observations). Throws CalibrationError when the normals do not span 3D.
SE3 closedFormExtrinsic(const std::vector<PlaneObservation>& obs, const std::vector<std::size_t>& use);

struct RefineOptions {
  double range_sigma_m = 0;      // LiDAR noise along the normal; 0 = estimate from the plane fits
  double corner_sigma_px = 0;    // for the joint refinement; 0 = estimate from the PnP residuals
  double huber_sigmas = 2.5;     // robust loss: Huber at this many sigma
  int max_iterations = 100;
  bool joint = false;            // also refine the board poses with the corner reprojection residuals
};

struct RefineResult {
  SE3 T_cam_lidar;
  bool converged = false;
  int iterations = 0;
  double point_to_plane_rms_m = 0;   // over all points used
  Mat6 covariance = Mat6::Zero();    // [rotation (rad), translation (m)] of T_cam_lidar, left perturbation
  bool covariance_ok = false;
  std::vector<SE3> T_cam_board;      // joint: refined board poses; otherwise the PnP ones
};

// Point-to-plane refinement of T_cam_lidar: residual n_c . (T p_v) + d_c for every board point.
// The joint variant adds the board poses with corner reprojection residuals; each residual divided by
// its noise sigma.
RefineResult refineExtrinsic(const std::vector<PlaneObservation>& obs, const std::vector<std::size_t>& use,
                             const SE3& initial, const PinholeRadTan& camera, const BoardSpec& board,
                             const RefineOptions& options = {});

struct ExtrinsicsOptions {
  BoardLidarOptions lidar;
  RefineOptions refine;
  int min_views = 3;
  double condition_warn = 8.0;     // condition of the stacked normals above which poses are too alike
  double condition_fail = 40.0;    // above this the problem is degenerate and no answer is given
  int holdout_folds = 5;
  bool run_joint = true;
};

struct ExtrinsicsReport {
  SE3 T_cam_lidar;                 // final (joint when run, else refined)
  SE3 closed_form;
  SE3 refined;                     // point-to-plane refinement
  std::optional<SE3> joint;
  std::array<std::size_t, 3> closed_form_views{0, 0, 0};  // indices into observations
  std::size_t views_used = 0;
  double point_to_plane_rms_m = 0;
  double holdout_rms_m = 0;        // point-to-plane RMS on held-out views (k-fold)
  double condition = 0;            // sigma_max / sigma_min of the stacked camera normals
  std::vector<std::string> warnings;
  std::vector<double> plane_fit_rms_m;  // per observation
  Mat6 covariance = Mat6::Zero();
  bool covariance_ok = false;
  Vec3 std_rot_deg = Vec3::Zero();     // 1-sigma per axis (rotation vector components)
  Vec3 std_trans_m = Vec3::Zero();
  bool converged = false;
};

// Runs the whole chain on prepared observations. Throws CalibrationError on degenerate input.
ExtrinsicsReport calibrateExtrinsics(const std::vector<PlaneObservation>& obs, const PinholeRadTan& camera,
                                     const BoardSpec& board, const ExtrinsicsOptions& options = {});

// sigma_max / sigma_min of the stacked normals (infinity when rank deficient).
double normalsCondition(const std::vector<Vec3>& normals);

// Rotation angle (deg) and translation distance (m) between two transforms.
double rotationErrorDeg(const SE3& a, const SE3& b);
double translationError(const SE3& a, const SE3& b);

}  // namespace thermomap
