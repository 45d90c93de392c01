#pragma once
// Point-to-plane alignment of a LiDAR sweep to a keyframe's sweep, the geometric half of ThermoMap's tracking.
//
// The paper tracks on the thermal image alone, with LiDAR only as depth. Where the thermal image has no
// structure (a plain wall of uniform temperature filling the view, as at the end of a corridor) that alignment
// is unconstrained and drifts or sticks to the keyframe, while the LiDAR still sees the corridor's walls and
// corners all round. This aligner gives the relative pose and its information matrix; the tracker adds them to
// the photometric alignment as a Gaussian prior, so each sensor constrains the directions it observes.
//
// The keyframe sweep is summarised as planes in a voxel hash at two resolutions (mean and normal of the points in
// each voxel, kept only where they are planar); each point of the current sweep is matched to the plane of its
// voxel (fine first, then coarse) with a compatible normal, and Gauss-Newton with Tukey-weighted residuals solves for the pose.
#include <memory>
#include <vector>

#include "thermomap/geometry/se3.h"
#include "thermomap/tracking/depth_sampler.h"

namespace thermomap {

struct LidarIcpParams {
  double fine_voxel_m = 0.5;
  double coarse_voxel_m = 1.5;
  int min_points_per_voxel = 6;
  double max_planarity = 0.08;    // smallest / middle eigenvalue of a voxel's covariance
  double min_spread_rel = 0.2;    // sd along the plane's second axis, relative to the voxel size
  double max_thickness_m = 0.03;  // sd across the plane
  double max_range_m = 60.0;
  double min_range_m = 0.5;
  int max_query_points = 3000;    // current-sweep points used (evenly subsampled)
  int max_iterations = 12;
  double max_distance_m = 0.5;    // a match farther than this from its plane is ignored (first iteration)
  double final_distance_m = 0.15; // ... shrinking to this
  double initial_pull = 1e-4;     // Tikhonov pull towards the initial pose, relative to the mean information
  double min_normal_cos = 0.94;   // |n_target . n_source| of a match (20 deg)
  double noise_m = 0.03;          // residual sigma behind the information matrix
  double convergence_eps = 1e-5;
};

// What the point-to-plane terms match a point to: a plane (a point on it and its unit normal) near p. `n` is the
// point's own surface normal (zero: unknown, no orientation test); a match's normal is within acos(min_cos) of it.
class PlaneMatcher {
 public:
  virtual ~PlaneMatcher() = default;
  virtual std::size_t planes() const = 0;
  virtual bool match(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double min_cos, Eigen::Vector3d& centre,
                     Eigen::Vector3d& normal) const = 0;
  // A hint that match(p) follows: a loop over many points calls it with stage 0 a few points ahead and stage 1
  // nearer, so that the cache misses of the lookups overlap (no effect on the result).
  virtual void prefetch(const Eigen::Vector3d& /*p*/, int /*stage*/) const {}
};

// Planes of one sweep (the target), built once per keyframe.
class LidarPlaneMap : public PlaneMatcher {
 public:
  LidarPlaneMap(const CameraPoints& points, const LidarIcpParams& params);
  ~LidarPlaneMap() override;
  LidarPlaneMap(const LidarPlaneMap&) = delete;
  LidarPlaneMap& operator=(const LidarPlaneMap&) = delete;

  std::size_t planes() const override;
  // The plane (point on it, unit normal) matched to p, whose normal is within acos(min_cos) of n (the
  // point's own surface normal); false when none.
  bool match(const Eigen::Vector3d& p, const Eigen::Vector3d& n, double min_cos, Eigen::Vector3d& centre,
             Eigen::Vector3d& normal) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct LidarIcpResult {
  bool ok = false;
  SE3 T_target_source;            // maps source (current sweep) points into the target (keyframe) frame
  Mat6 information = Mat6::Zero();  // for T_target_source under left perturbation, [w, v], 1/rad^2 1/m^2
  int used = 0;                   // query points
  int matched = 0;                // with a plane within the final distance
  double rms_m = 0;
  int iterations = 0;
  double min_eigen_sd_m = 0;      // sd along the weakest direction of the translation block
};

// Aligns `source` points (current sweep, in the current camera frame) to `target` planes, from `initial`.
LidarIcpResult alignToPlanes(const LidarPlaneMap& target, const CameraPoints& source, const SE3& initial,
                             const LidarIcpParams& params);

}  // namespace thermomap
