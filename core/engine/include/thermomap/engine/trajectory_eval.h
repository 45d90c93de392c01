#pragma once
// Trajectory evaluation with the definitions of the evo tool (github.com/MichaelGrupp/evo), so figures compare
// with published ones:
//  - association: TUM by timestamp (nearest within max_dt, one-to-one in time order), KITTI by index;
//  - alignment: Umeyama (1991) of the estimated positions onto the reference, SE(3) or Sim(3), or none;
//  - APE: translation error ||t_ref - t_est_aligned|| per associated pose (rmse, mean, median, max ...);
//  - RPE: pairs (i, j) taken each time the *estimate's* path has advanced delta metres (evo's default,
//    filter_pairs_by_path on the estimate; EvalOptions::pairs_from_reference takes the reference's path), error E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j), translation ||t(E)|| and angle of R(E).
#include <string>
#include <vector>

#include "thermomap/geometry/se3.h"

namespace thermomap {

struct StampedPose {
  double stamp_s = 0;
  SE3 pose;
};
using PoseTrajectory = std::vector<StampedPose>;

enum class TrajectoryFormat { Tum, Kitti };
enum class TrajectoryAlignment { None, SE3, Sim3 };

struct TumPose;  // thermomap/io/session.h
// A pose list as a trajectory: poses with stamp_ns and T_world_cam (mapping's TimedPose, the pipeline's
// summary), or TUM rows (a session's ground truth).
template <class Poses>
PoseTrajectory stampedTrajectory(const Poses& poses) {
  PoseTrajectory t;
  t.reserve(poses.size());
  for (const auto& p : poses) t.push_back({double(p.stamp_ns) * 1e-9, p.T_world_cam});
  return t;
}
PoseTrajectory tumTrajectory(const std::vector<TumPose>& poses);

// Throw InputError naming the file and line.
PoseTrajectory readTrajectory(const std::string& path, TrajectoryFormat format);
void writeTrajectoryTum(const std::string& path, const PoseTrajectory& trajectory);

struct Sim3Transform {
  double scale = 1.0;
  SE3 T;  // p -> scale * R p + t
  Vec3 apply(const Vec3& p) const { return scale * (T.rotation() * p) + T.translation(); }
};
// Least-squares dst ~= s R src + t (Umeyama). Needs >= 3 non-collinear points for a unique rotation.
Sim3Transform umeyamaAlignment(const std::vector<Vec3>& src, const std::vector<Vec3>& dst, bool with_scale);

// Index pairs (reference, estimate).
std::vector<std::pair<std::size_t, std::size_t>> associateByTime(const PoseTrajectory& ref, const PoseTrajectory& est,
                                                                 double max_dt_s = 0.01);

struct ErrorStats {
  std::size_t count = 0;
  double rmse = 0, mean = 0, median = 0, max = 0, min = 0, std = 0;
};
ErrorStats errorStats(std::vector<double> errors);

struct EvalOptions {
  TrajectoryFormat format = TrajectoryFormat::Tum;
  TrajectoryAlignment alignment = TrajectoryAlignment::SE3;
  double rpe_delta_m = 100.0;  // <= 0 or longer than the path: a quarter of the path length
  double max_dt_s = 0.01;
  // RPE pairs along the reference's path instead of the (aligned) estimate's, as evo's --pairs_from_reference.
  bool pairs_from_reference = false;
};

struct EvalResult {
  std::size_t pairs = 0;
  double path_length_m = 0;       // of the associated reference poses
  Sim3Transform alignment;
  ErrorStats ape;                 // metres
  std::vector<double> ape_errors; // per associated pose
  std::vector<Vec3> ref_positions, est_positions_aligned;
  std::vector<double> stamps_s;   // per associated pose: the reference's time (KITTI: the pose index)
  double rpe_delta_m = 0;         // the delta actually used
  ErrorStats rpe_trans;           // metres
  ErrorStats rpe_rot_deg;
  std::size_t rpe_pairs = 0;
  std::vector<double> rpe_errors_m, rpe_stamps_s;  // per RPE pair: translation error, time of the pair's end
  // Normalised forms of the run report.
  double ape_percent() const { return path_length_m > 0 ? 100.0 * ape.rmse / path_length_m : 0; }
  double rpe_trans_percent() const { return rpe_delta_m > 0 ? 100.0 * rpe_trans.mean / rpe_delta_m : 0; }
  double rpe_rot_deg_per_100m() const { return rpe_delta_m > 0 ? rpe_rot_deg.mean * 100.0 / rpe_delta_m : 0; }
};

// Throws InputError when nothing can be associated.
EvalResult evaluateTrajectory(const PoseTrajectory& ref, const PoseTrajectory& est, const EvalOptions& options);
// A trajectory on its own, for its figure when there is no ground truth: the positions (no alignment), the
// stamps and the path length; no reference, no errors.
EvalResult trajectoryWithoutReference(const PoseTrajectory& est);

// The figure of an evaluation (top view, APE/RPE against time): plot/include/thermomap/plot/trajectory_figure.h.

}  // namespace thermomap
