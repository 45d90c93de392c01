#pragma once
// The geometric half of the joint photometric + geometric alignment (docs/tracking.md, "Joint alignment").
//
// The current sweep's points (deskewed to the image time, with a surface normal from ring-to-ring neighbours
// so that a 16-beam LiDAR's floor and ceiling rings count as planes) are matched to the planes of a local LiDAR
// map (a voxel hash of the recent keyframes' sweeps, in the current keyframe's frame) and give point-to-plane
// residuals. DirectAligner re-linearises them at every state it evaluates and adds them to its photometric
// normal equations: one Gauss-Newton solve on SE(3). Each term has its own robust scale (the t scale of the
// image residuals, a MAD scale with Tukey weights here). The weighting is degeneracy-aware: the eigen-directions
// of one term's information that it does not constrain, where the other does, are removed from it
// (`splitDegenerate`), so each direction is decided by the sensor that sees it.
#include <memory>
#include <string>
#include <vector>

#include "thermomap/geometry/se3.h"
#include "thermomap/io/types.h"
#include "thermomap/tracking/depth_sampler.h"
#include "thermomap/tracking/lidar_icp.h"
#include "thermomap/tracking/nearest_plane_map.h"
#include "thermomap/tracking/ring_planes.h"

namespace thermomap {

struct JointParams {
  // On by default with tracking.lidar_scan_to_map (docs/tracking-joint.md, session 11); the speed targets are not yet met
  // (sessions 9 and 10).
  bool enabled = true;
  int map_keyframes = 10;          // keyframe sweeps in the local LiDAR map (5 before session 8; a KITTI folder: 5)
  double map_voxel_m = 0.1;        // the local map's sweeps are thinned to one point per voxel of this size
  int max_query_points = 1000;     // current-sweep points per frame (evenly subsampled)
  int coarsest_level = 1;          // the geometric term joins the solve at this pyramid level and finer
  double max_distance_m = 0.3;     // a match farther than this from its plane is ignored
  double min_normal_cos = 0.9;     // |n_map . n_point| of a match
  double ring_max_gap_rel = 0.12;  // ring-to-ring neighbours farther than this * range (+ 0.1 m) are no surface
  double ring_normal_cos = 0.97;   // the two one-sided normals of a point must agree this well
  // surfacePoints: within 4 m a point is on a surface when its same-ring neighbours continue it on both sides, as
  // farther (else: when its ring-to-ring normals agree, which 2 cm range noise on 7 mm neighbour spacing allows for
  // only ~16 % of a corridor's wall points, docs/tracking-joint-2.md, session 14)
  bool surface_near_continuity = false;
  double geometric_weight = 1.0;   // scale of the point-to-plane information against the photometric (0.5 before session 9)
  double photometric_weight = 1.0; // scale of the photometric term (0: the LiDAR alone, for comparisons)
  double min_sigma_m = 0.01;       // floor of the robust residual scale
  // Floor of the Tukey cut-off (m), apart from the scale: the residuals keep their information (1 / sigma^2) but
  // no match within this of its plane is cut or downweighted to nothing. 0: the cut-off is 4.685 sigma alone.
  double tukey_min_m = 0.0;
  // The same floor in the sweep-only solves of the frames the LiDAR carries (alignGeometryOnly).
  double geometry_only_tukey_min_m = 0.0;
  // ... and in a NUC freeze's sweep-only solve.
  double freeze_tukey_min_m = 0.0;
  // The carried frames' sweep-only solve starts with a pass whose Tukey cut-off is at least this (m), then refines
  // with the usual one (solveGeometryCarried). Alone, the scale's cut-off (~5 cm where the walls fit to a
  // centimetre) drops a hall's few far floor and ceiling matches once the motion model's prediction is more than
  // that off in height, and the height stays where the prediction put it: at building-stairs' standstill each
  // sweep landed 10-25 cm from the last (docs/tracking-joint-2.md, session 15). 0: no first pass.
  double geometry_only_wide_m = 0.15;
  // The sweep is moved from its middle to the frame's time with the motion model, whose angular rate comes from
  // the last frames' poses. In the joint solve of an image-tracked frame the geometric term's rotation gets the
  // covariance of that move's error, (rate_sigma * |t_frame - t_sweep_middle|)^2, on top of its own: its
  // information becomes (H^-1 + Sigma)^-1, so however many points match, the sweep cannot hold the rotation
  // tighter than the move is known. rate_sigma is the rms change of the angular rate from frame to frame, at most
  // transport_sigma_degps. Without it a frame 50 ms from its sweep's middle was pulled to the extrapolation of
  // the last frames' jitter, and the yaw oscillated by 0.3 deg per frame before the 60 s campus's turns
  // (docs/tracking-joint-2.md, session 12). 0: off, the default: with 20 the held-out 60 s campus went from 0.230 to
  // 0.050 % (seed 4: 0.384 to 0.128 %); without transport_guard a weak image then held the rotation where the
  // sweep should (the KITTI folder and textureless corridor tests failed); with it they pass, but the 60 s stairs
  // (0.195 -> 0.242 %) and blackout (0.082 -> 0.115 %) and two 20 s rows lose, so it is not the default yet.
  // With sweep_interpolation (below, the default since session 13) it applies only to the frames that are not
  // interpolated (the sweep's middle before the previous frame).
  double transport_sigma_degps = 0.0;
  // The guard of that cap: in each eigen-direction of the sweep's rotation information the cap is applied in
  // proportion to how well the image holds that direction, fully where the image's own rotation information is
  // at least transport_guard times the capped sweep's, not at all where the image has none. A blank or weak image
  // (a textureless corridor, KITTI's 10 Hz frames) so never gets the rotation the capped sweep gives up
  // (docs/tracking-joint-2.md, session 12). 0: no guard (the cap everywhere).
  double transport_guard = 1.0;
  // The sweep as a constraint on the pose at its own middle time t_mid, expressed through the previous frame's
  // (known) pose and this frame's (unknown) one: T_mid = T_prev exp(s log(T_prev^-1 T_cur)), s = (t_mid -
  // t_prev) / (t_cur - t_prev). In the joint solve of an image-tracked frame with s >= interp_min_s (and at most
  // interp_max_s) the term is evaluated at T_mid, on the sweep deskewed to t_mid: its information on the current
  // pose is ~s^2 H and its gradient s g. The motion model's velocity (the difference of the last frames' poses)
  // no longer moves the sweep, so a pose error comes back as (1 - s) / s of itself, below 1 for s > 1/2
  // (docs/tracking-joint-2.md, session 13). The other frames (the sweep's middle at or before the previous frame:
  // its information was used there) keep the move by the motion model, with the transport cap above if it is on.
  // On by default (session 13): the held-out 60 s campus went from 0.230 to 0.069 %, the 60 s stairs from 0.195
  // to 0.169 %; the 60 s blackout 0.082 -> 0.148 % (a row that bit-level changes move by as much) and the 20 s day
  // campus and square lost 0.005 points, all within their bars.
  bool sweep_interpolation = true;
  double interp_min_s = 0.5;
  double interp_max_s = 4.0;
  // A direction is degenerate for a term when its eigenvalue (rotation scaled by degeneracy_length_m) is below
  // degeneracy_ratio of the term's largest; it is then handed to the other term if that one sees it better.
  double degeneracy_ratio = 0.1;
  double degeneracy_length_m = 2.0;
  // The length is at least the rms range of the matched sweep points (the lever arm a rotation acts through).
  // With a fixed 2 m, the campus's 20-60 m ranges made every rotation 100-900x stronger than any translation,
  // so all translations counted as degenerate and went to the image, with its scale bias (docs/tracking.md,
  // session 9).
  bool degeneracy_length_from_range = true;
  // Whether the image's degenerate directions are removed from it too (else only the LiDAR's are: the image's
  // weak directions still get the LiDAR's information by the sum, without losing its own).
  bool hand_photometric = false;
  int min_matched = 40;
  // Keyframes without image texture (tracking.lidar_textureless_ratio): their frames are aligned by the sweep
  // against the local map alone (true) or by the LiDAR fallback (false: the sweep against the keyframe's,
  // horizontal pose only, height/pitch/roll held), which measured better on the corridor (docs/tracking.md).
  // With nearest_map (the default) they are the sweep against the local map whatever this says: no held axes.
  bool textureless = false;
  // Floors and ceilings from ring-to-ring planes (ring_planes.h): the sweep's floor / ceiling inliers (up to
  // plane_points each) become query points matched to the local map's floor / ceiling plane, so the term
  // observes height, pitch and roll where a 16-beam LiDAR has no voxel planes on them (docs/tracking-joint.md, session 7).
  // On (with `enabled`): better on the 20 s corridors, the same poses where no frame is LiDAR-carried.
  bool ring_planes = true;
  int plane_points = 150;
  // Where the planes are used: in the frames the LiDAR carries for a textureless keyframe (the sweep against the
  // local map measures the height, pitch and roll that were held) and, with ring_planes_textured, also in the
  // joint solve of textured frames (measured worse on the corridor, docs/tracking-joint.md, session 7). Not in NUC
  // freezes (measured worse on the campus and the horseshoe tunnel).
  bool ring_planes_textured = false;
  // Their measurement of the height (m) and of pitch and roll (deg) in a LiDAR-carried frame, against the
  // last frame's pose held at 5 mm / 0.1 deg.
  double plane_sigma_m = 0.01;
  double plane_sigma_deg = 0.2;
  RingPlaneParams ring_plane;
  // The local map is built on a worker thread when a keyframe is made (or a loop correction moves keyframes)
  // and swapped in at the frame `map_lag_frames` after it (waiting for it there if need be), so a run's results
  // do not depend on timing. 0: built in the tracking thread. 1 gives the same results as 0.
  int map_lag_frames = 1;
  // How many frames after its frame a map not ready yet may be late: until then the last map stays current (moved
  // into the keyframe's frame by the geometric term) and the tracker does not wait for the worker; only then does
  // it wait. 0: it waits at the map's frame, and the poses never depend on timing; above 0 they do
  // (docs/tracking-speed.md, session 12).
  int map_max_late_frames = 0;
  // The local map as a plain scan-to-local-map ICP has it (nearest_plane_map.h: the recent sweeps downsampled,
  // normals from their nearest neighbours, nearest-neighbour matching) instead of the voxel planes, with the
  // query points the sweep downsampled to one per `query_voxel_m` (no ring normals needed). The frames of a
  // textureless keyframe are then aligned by the sweep against this map alone (an ICP, re-associated every
  // iteration), as the LiDAR-only peer is (docs/tracking-joint.md, session 8).
  // On (with `enabled`): better than the voxel planes and than the LiDAR-only peer on the 640x512 corridors
  // (docs/tracking-joint.md, session 8). A KITTI folder keeps the voxel planes (not measured there).
  bool nearest_map = true;
  NearestMapParams nearest;
  double query_voxel_m = 0.25;
  // At most this many query points (a VLP-16 corridor sweep has ~1400 voxels; all of them: better on the plain
  // corridor, worse on the 20 s corridor seed 12, docs/tracking-joint.md, session 8).
  int nearest_max_points = 1000;
  int icp_iterations = 15;
};

// Surface normals of a sweep's points from their ring neighbours: index-aligned with `points` (the sweep as
// lidarToCamera returned it, one point per scan point); (0, 0, 0) where the neighbours do not form a plane, and
// for all but every `stride`-th point (only those are wanted as query points).
std::vector<Eigen::Vector3f> ringNormals(const LidarScan& scan, const CameraPoints& points, const JointParams& P,
                                         std::size_t stride = 1);

// The sweep's query points for the geometric term (`points`: the sweep as lidarToCamera returned it): up to
// P.max_query_points points with a ring normal and a range within [min_range_m, max_range_m], evenly
// subsampled, replacing the contents of `q` and `normals`.
void sweepQueryPoints(const LidarScan& scan, const CameraPoints& points, const JointParams& P, double min_range_m,
                      double max_range_m, std::vector<Eigen::Vector3d>& q, std::vector<Eigen::Vector3d>& normals);

// The nearest-neighbour map's query points: the sweep (`points`, in the current camera frame) within
// [min_range_m, max_range_m], the centroid of each P.query_voxel_m voxel (as Open3D's voxel_down_sample: it
// averages the range noise of the voxel's points), evenly subsampled to P.nearest_max_points, with zero normals
// (no orientation test).
void sweepQueryPointsNearest(const CameraPoints& points, const JointParams& P, double min_range_m, double max_range_m,
                             std::vector<Eigen::Vector3d>& q, std::vector<Eigen::Vector3d>& normals);

// The local map: planes of the recent keyframes' sweeps (each in its keyframe's camera frame, with its world
// pose) expressed in the frame of `T_world_ref`.
std::unique_ptr<LidarPlaneMap> buildLocalMap(const std::vector<std::pair<SE3, const CameraPoints*>>& sweeps,
                                             const SE3& T_world_ref, const JointParams& P,
                                             const LidarIcpParams& icp);

// The same with its floor and ceiling (P.ring_planes; `T_cam_lidar` gives the LiDAR's up axis and position in the
// reference frame), and the frame it is in.
struct LocalLidarMap {
  std::unique_ptr<LidarPlaneMap> voxels;      // unless P.nearest_map
  std::unique_ptr<NearestPlaneMap> nearest;   // with P.nearest_map
  const PlaneMatcher& matcher() const { return nearest ? static_cast<const PlaneMatcher&>(*nearest) : *voxels; }
  std::vector<LargePlane> large;  // floor / ceiling, in the map's frame
  SE3 T_world_map;
  int keyframe = -1;              // the reference keyframe it was built for
  bool carried = false;           // built from the LiDAR-carried frames' sweeps (lidar_map_sweeps), not keyframes'
};
std::shared_ptr<const LocalLidarMap> buildLocalLidarMap(
    const std::vector<std::pair<SE3, std::shared_ptr<const CameraPoints>>>& sweeps, const SE3& T_world_ref,
    const JointParams& P, const LidarIcpParams& icp, const SE3& T_cam_lidar);

// Eigen-decomposition of a symmetric 6x6 by cyclic Jacobi rotations: eigenvalues ascending, vectors as columns
// (no Eigen solver instantiation, whose inlining trips -Wmaybe-uninitialized in GCC 12).
void symmetricEigen6(Mat6 A, Vec6& values, Mat6& vectors);

// Eigen-analysis of one term's information (6x6, [w, v], left perturbation).
struct Degeneracy {
  Vec6 eigenvalues = Vec6::Zero();  // ascending, of the scaled information
  Mat6 eigenvectors = Mat6::Identity();  // columns, scaled coordinates ([w * length, v])
  int degenerate = 0;               // directions below ratio * largest (the first `degenerate` columns)
};
Degeneracy analyseDegeneracy(const Mat6& H, double length_m, double ratio);

// Degeneracy-aware combination: directions degenerate for one term that the other term constrains better
// (more information along them) are projected out of the first. Returns the projected Ha, Hb, and the projectors (applied to the gradients as P^T g).
struct DegeneracySplit {
  Mat6 Pa = Mat6::Identity(), Pb = Mat6::Identity();
  int handed_a = 0, handed_b = 0;   // directions of a (b) handed to the other term
  Vec6 weakest_a = Vec6::Zero(), weakest_b = Vec6::Zero();  // unit, scaled coordinates ([w * length, v])
  bool a_degenerate = false, b_degenerate = false;
};
DegeneracySplit splitDegenerate(const Mat6& Ha, const Mat6& Hb, double length_m, double ratio);
// The projector P (H' = P^T H P, g' = P^T g) that removes from one term's information H the eigen-directions
// degenerate by analyseDegeneracy; `degenerate` gets their count, `weakest` the weakest (scaled coordinates).
Mat6 unobservedProjector(const Mat6& H, double length_m, double ratio, int& degenerate, Vec6& weakest);
// Whether a sweep's information H ([w, v], left perturbation; rotations at the lever arm max(lever_arm_m, 1 m))
// leaves a direction below `ratio` of its strongest (analyseDegeneracy): a direction the LiDAR cannot carry (a
// straight tunnel's axis), which the frames it carries dead-reckon at the motion model's velocity.
bool sweepLeavesADirection(const Mat6& H, double lever_arm_m, double ratio);
// The coherent fraction below which a keyframe is textureless (TrackerParams::lidar_textureless_ratio), lowered to
// `blind_ratio` (TrackerParams::lidar_textureless_blind_ratio) where the last sweep left a direction
// (`sweep_blind`): a weak image still measures what the LiDAR cannot. blind_ratio >= ratio: `ratio` either way.
double texturelessRatio(double ratio, double blind_ratio, bool sweep_blind);
// "tz" / "ry+tx": the dominant components of a scaled-coordinate direction (camera frame: x right, y down,
// z forward); "" for the zero vector.
std::string directionLabel(const Vec6& dir);

// The point-to-plane term of one frame. The aligner's unknown X is mapped to Y = X * offset = T_cur_ref (the
// reference being the local map's frame); a point q of the current sweep lies at Y^-1 q in the map.
class GeometricTerm {
 public:
  // `large` / `kinds`: the map's floor and ceiling, and per query point the LargePlane::Kind it lies on in its
  // own sweep (-1: none); such a point is matched to the map's plane of that kind instead of a voxel plane.
  GeometricTerm(const PlaneMatcher& map, std::vector<Eigen::Vector3d> points, std::vector<Eigen::Vector3d> normals,
                const JointParams& P, const std::vector<LargePlane>* large = nullptr, std::vector<int> kinds = {});
  void setOffset(const SE3& offset) { offset_ = offset; }
  // The rotation error (rad, 1 sigma) of moving the sweep from its middle to this frame with the motion model:
  // |dt_s| * rate_sigma_radps (JointParams::transport_sigma_degps). The joint solve adds it to the term's
  // rotation covariance (direct_aligner.cpp); 0: the term as measured.
  void setTransport(double dt_s, double rate_sigma_radps) { transport_rad_ = std::abs(dt_s) * std::max(rate_sigma_radps, 0.0); }
  double transportRad() const { return transport_rad_; }
  // JointParams::sweep_interpolation: the points given to the constructor are the sweep at its middle time, and
  // the term is evaluated at Y_mid = exp(s log(Y Y_prev^-1)) Y_prev (Y = X * offset, Y_prev the previous frame's
  // pose in the map's frame), its normal equations scaled to the current pose (s^2 H, s g). `points_here` /
  // `normals_here`: the same sweep moved to this frame by the motion model, for clearInterpolation().
  void setInterpolation(const SE3& Y_prev, double s, std::vector<Eigen::Vector3d> points_here,
                        std::vector<Eigen::Vector3d> normals_here);
  // Back to the sweep moved to this frame (the geometry-only solves, whose prior is on this frame's pose).
  void clearInterpolation();
  double interpolationS() const { return interp_s_; }
  // The floor of the Tukey cut-off (JointParams::tukey_min_m unless set here).
  void setTukeyMin(double m) { P_.tukey_min_m = m; }
  // Data association at X (matches within max_distance_m with compatible normals), robust scale by MAD.
  void associate(const SE3& X);
  // Normal equations and surrogate cost sum w (r / sigma)^2 at X, weights from the last associate/linearise.
  // `reweight`: recompute the Tukey weights at X (accepted state).
  void linearize(const SE3& X, Mat6& H, Vec6& g, double& cost, bool reweight);
  double cost(const SE3& X) const;
  int matched() const { return matched_; }
  // The rms range (m, current sensor frame) of the points matched at the last associate; 0 if none.
  double leverArmM() const { return lever_arm_m_; }
  int planeMatched() const { return plane_matched_; }  // floor / ceiling points matched at the last associate
  int points() const { return int(q_.size()); }
  double sigma() const { return sigma_; }
  const JointParams& params() const { return P_; }

 private:
  const PlaneMatcher& map_;
  std::vector<Eigen::Vector3d> q_, qn_;
  JointParams P_;
  const LargePlane* large_[2] = {nullptr, nullptr};  // the map's floor and ceiling
  std::vector<int> kind_;
  SE3 offset_;
  std::vector<Eigen::Vector3d> c_, n_;  // matched plane (map frame); n = 0: unmatched
  std::vector<double> w_;
  double transport_rad_ = 0;
  // The pose the term is evaluated at for the unknown X (the interpolated one with sweep_interpolation).
  SE3 evalPose(const SE3& X) const;
  double interp_s_ = 0;  // 0: not interpolated
  SE3 Y_prev_;
  std::vector<Eigen::Vector3d> q_here_, qn_here_;
  double sigma_ = 0.02;
  double lever_arm_m_ = 0;
  int matched_ = 0;
  int plane_matched_ = 0;
};

// The geometry alone as an ICP: association and Tukey weights redone at every iteration, Gauss-Newton on the
// aligner's unknown X (left perturbation) with a Gaussian prior (prior_center, prior_info; zero info: none).
struct GeometrySolve {
  bool ok = false;
  SE3 X;
  int matched = 0, iterations = 0;
  double sigma = 0;
  Mat6 information = Mat6::Zero();  // the sweep's, unprojected
  int degenerate = 0;               // directions left to the prior at the last iteration (degeneracy_ratio > 0)
  Vec6 weakest = Vec6::Zero();      // the sweep's weakest direction (scaled coordinates)
};
// `degeneracy_ratio` > 0: the directions degenerate by analyseDegeneracy (at the matched points' rms range, at
// least 1 m) are decided by the prior alone, not pulled by the sweep's weak, biased information along them.
GeometrySolve solveGeometry(GeometricTerm& geo, const SE3& X0, const SE3& prior_center, const Mat6& prior_info,
                            int max_iterations, double degeneracy_ratio = 0);
// The sweep-only solve of the frames the LiDAR carries (Tracker's alignGeometryOnly): with `wide_m` > 0 a first
// solve with the Tukey cut-off at least `wide_m` finds the basin, and the term's own cut-off refines from there
// (JointParams::geometry_only_wide_m). The scale's cut-off alone (4.685 sigma, ~5 cm where the walls fit to a
// centimetre) drops the few far floor and ceiling matches once the start is more than that off in height, and the
// height then stays wherever the motion model put it (docs/tracking-joint-2.md, session 15).
GeometrySolve solveGeometryCarried(GeometricTerm& geo, const SE3& X0, const SE3& prior_center, const Mat6& prior_info,
                                   int max_iterations, double degeneracy_ratio, double wide_m);

}  // namespace thermomap
