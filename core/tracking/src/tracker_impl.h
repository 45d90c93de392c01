#pragma once
// Tracker's state and the steps of track() shared by its source files (tracker.cpp: track(); tracker_lidar.cpp:
// the LiDAR constraints and the local map; tracker_keyframes.cpp: keyframe creation). Private to core/tracking.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <vector>

#include "lidar_priors.h"
#include "local_map_worker.h"
#include "thermomap/tracking/tracker.h"

namespace thermomap {

namespace tracking_detail {
constexpr double kRadToDeg = 57.29577951308232;
inline double rotationDeg(const SE3& T) { return T.so3().log().norm() * kRadToDeg; }
}  // namespace tracking_detail

struct Tracker::Impl {
  RigCalibration calib;
  TrackerParams P;
  DirectAligner aligner;
  TrackingFrame work;                // reused for every frame
  std::vector<KeyframePtr> keyframes;
  std::map<int, Affine> kf_affine;   // latest affine of the current frame w.r.t. each keyframe
  std::shared_ptr<Keyframe> current_kf;

  bool have_last = false;
  SE3 T_world_last;
  std::int64_t last_stamp_ns = 0;
  Vec6 velocity = Vec6::Zero();      // body twist per second
  // The rms change of the angular rate from one image-tracked frame to the next (rad/s): how far the motion
  // model's rate may be off when it moves a sweep to a frame (JointParams::transport_sigma_degps).
  double rate_innovation_radps = 0;
  ThermalFramePtr last_raw;
  double sigma_ref = 0;              // running residual scale of good frames
  int lost_run = 0;
  std::int64_t lidar_offset_ns = 0;  // t_lidar of what a frame's image shows = stamp + this
  double image_lag_s = 0;            // imageLagS() with image_lag_compensation, else 0
  FixedPatternEstimator fpn;
  std::shared_ptr<LidarPlaneMap> planes;  // of the current keyframe's sweep
  int planes_kf = -1;
  bool have_icp_scan = false;
  std::uint64_t last_icp_scan = 0;     // the sweep last aligned (a sweep serves about three frames)
  std::int64_t last_icp_scan_stamp = 0;
  const LidarScan* last_icp_scan_ptr = nullptr;
  int kf_deferred = 0;
  bool uncertain_prediction = false;  // after a freeze (NUC) or a lost frame: the prediction may be far off
  bool icp_cached = false;            // the last sweep's alignment, for the other frames it serves
  SE3 T_world_icp;
  std::int64_t icp_stamp_ns = 0;
  Mat6 H_icp_cached = Mat6::Zero();
  // All six directions of the last LiDAR constraint, unscaled by lidar_weight (the fallback fuses it with the
  // motion model, in metric units).
  Mat6 H_icp_full = Mat6::Zero(), H_icp_full_cached = Mat6::Zero();
  // The pose of the last tracked frame that had a fresh sweep aligned (the LiDAR-carried velocity's start).
  bool have_fix = false;
  SE3 T_world_fix;
  std::int64_t fix_stamp_ns = 0;
  double fpn_motion_px = 0;          // image motion since the last fixed-pattern update
  bool last_tracked = false;
  // Joint alignment: the local LiDAR map (in the current keyframe's frame) and the current sweep's query points
  // with their ring normals, deskewed to the first frame that used the sweep (later frames move them on).
  tracking_detail::LocalMapWorker local_map;
  tracking_detail::LocalMapWorker::Runner runner;  // where the local map is built (null: in track())
  std::uint64_t frame_no = 0;        // track() calls so far (the local map's swap frame counts them)
  bool have_jq = false;
  std::uint64_t jq_index = 0;
  std::int64_t jq_scan_stamp = 0, jq_t0 = 0;
  Vec6 jq_velocity = Vec6::Zero();    // the velocity the sweep was deskewed with (to jq_t0)
  const LidarScan* jq_ptr = nullptr;
  std::vector<Eigen::Vector3d> jq_pts, jq_nrm;
  // With the joint alignment and lidar_scan_to_map: the sweep's surface points (lidar_surface_points) as the query
  // points of the frames the LiDAR carries (empty otherwise).
  std::vector<Eigen::Vector3d> jq_surface_pts, jq_surface_nrm;
  bool jq_surface_done = true;  // jq_surface_pts selected (or not wanted) for this sweep
  std::vector<int> jq_kind;           // LargePlane::Kind of a floor / ceiling query point, -1 for the others
  CameraPoints jq_sweep;              // the whole sweep, until its floor and ceiling are fitted
  bool jq_planes_done = true;
  // Keyframes whose sweep was deskewed with a known motion (the first one, made before any motion estimate, is
  // skewed by the whole sweep's motion: at 1 m/s 10 cm, which the local map would keep).
  std::set<int> deskewed_kf;
  // Keyframes whose pose the LiDAR gave (made on a LiDAR-carried frame) or whose image was distrusted (blackout):
  // not an anchor of the keyframes' map for lidar_map_anchor.
  std::set<int> carried_kf;
  bool carried_map_run = false;  // the carried sweeps' map was chosen in this carried run
  int geo_only_degenerate = 0;    // directions the last alignGeometryOnly left to the motion model
  bool carried_degenerate = false;  // ... in the last carried frame with a fresh sweep
  // The last fresh sweep's solve (carried or joint) left a direction below lidar_degeneracy_ratio
  // (lidar_textureless_blind_ratio).
  bool sweep_blind = false;
  bool carriedMapDue();
  // The keyframe whose image blacked out (blackout_info_ratio): its frames are LiDAR-carried.
  int distrusted_kf = -1;
  double image_info_ref = 0;          // the recent clear frames' image information (rotation trace), for blackouts
  int low_info_run = 0;               // frames in a row below blackout_info_ratio
  int image_info_frames = 0;          // frames that went into image_info_ref
  // The fresh sweeps of the frames the LiDAR carried, in a row, at their solved poses (lidar_map_sweeps), and the
  // current sweep as deskewed for the frame that first used it (the whole sweep, not only its query points).
  std::vector<std::pair<SE3, std::shared_ptr<const CameraPoints>>> carried_sweeps;
  std::shared_ptr<const CameraPoints> jq_whole;

  // The local LiDAR map is kept for the joint alignment and for the scan-to-map fallback.
  bool usesLocalMap() const { return P.joint.enabled || (P.lidar_fallback && P.lidar_scan_to_map); }

  // A new local map for the current keyframe, current from frame `due` (built on the worker unless
  // joint.map_lag_frames is 0).
  void requestLocalMap(std::uint64_t due);
  // After a frame (lidar_map_sweeps): `carried_fresh`, the LiDAR carried it with a fresh sweep, at T_world_cam.
  // The carried sweeps are kept and the map rebuilt from them; an image-tracked frame ends the run of them.
  void noteCarriedSweep(bool carried_fresh, bool image_tracked, const SE3& T_world_cam);

  // The geometric term of this frame (null without a sweep or a local map). `fresh`: the sweep is new.
  // `planes`: with the sweep's floor and ceiling points (joint.ring_planes). `surface`: the surface points as the
  // query points, where there are (jq_surface_pts).
  // `interpolate`: for the joint solve of an image-tracked frame (JointParams::sweep_interpolation).
  std::unique_ptr<GeometricTerm> jointTerm(const ThermalFrame& frame, const LidarScanPtr& scan, bool& fresh,
                                           bool planes, bool surface = false, bool interpolate = false);

  void applyJoint(AlignmentParams& a, GeometricTerm* geo) const {
    a.geometry = geo;
    a.geometric_weight = P.joint.geometric_weight;
    a.photometric_weight = P.joint.photometric_weight;
    a.degeneracy_ratio = P.joint.degeneracy_ratio;
    a.degeneracy_length_m = P.joint.degeneracy_length_m;
    a.hand_photometric = P.joint.hand_photometric;
    a.geometry_coarsest_level = P.joint.coarsest_level;
  }

  // The geometry alone (the image has no usable texture), with a weak constant-velocity prior for the directions
  // the planes leave open. True when the sweep matched the map well enough and the pose is plausible.
  bool alignGeometryOnly(GeometricTerm& geo, const Keyframe& kf, const TrackingFrame& tf, const SE3& T_pred,
                         const SE3& X_init, std::int64_t stamp_ns, AlignmentResult& out_res,
                         bool carried = true);

  AlignmentParams trackParams() const {
    AlignmentParams a = P.align;
    if (sigma_ref > 0 && a.inlier_threshold <= 0) a.inlier_threshold = 3.0 * sigma_ref;
    return a;
  }

  // A result is only a pose if it is physically plausible: within fail_max_deviation_m of the motion
  // model's prediction, and with a brightness gain near 1 (a NUC shifts the offset; a gain at the solver's
  // clamp means the affine term absorbed a misalignment). Catches a recovery attempt that "converged" tens of
  // metres away on a low-contrast night frame after a freeze.
  bool implausible(const AlignmentResult& r, const Keyframe& kf, const SE3& T_pred) const {
    const SE3 T_world_cam = kf.T_world_cam * r.T_cam_world.inverse();
    if ((T_pred.inverse() * T_world_cam).translation().norm() > P.fail_max_deviation_m) return true;
    const double a = r.affine.empty() ? 1.0 : r.affine[0].a;
    return a < 1.0 / P.fail_max_gain || a > P.fail_max_gain;
  }

  bool failed(const AlignmentResult& r) const {
    if (!r.ok) return true;
    if (r.valid_ratio < P.fail_min_valid_ratio || r.valid < P.fail_min_valid_points) return true;
    if (r.condition > P.fail_max_condition) return true;
    if (sigma_ref > 0 && r.sigma > P.fail_max_sigma_factor * sigma_ref) return true;
    if (sigma_ref > 0 && r.inlier_ratio < P.fail_min_inlier_ratio) return true;
    return false;
  }

  SE3 predict(std::int64_t stamp_ns) const {
    const double dt = double(stamp_ns - last_stamp_ns) * 1e-9;
    return T_world_last * SE3::exp(velocity * dt);
  }

  // `lidar_reference`: the keyframe is taken for its LiDAR sweep (the image has no texture to track); it is
  // made with however few image points there are.
  std::shared_ptr<Keyframe> makeKeyframe(TrackingFrame& tf, const SE3& T_world_cam, const LidarScanPtr& scan,
                                         const Vec6& vel, bool lidar_reference = false);

  // The LiDAR's constraint on this frame's T_cam_kf (X) as a Gaussian (X_icp, H_icp). A sweep not aligned
  // before is aligned point to plane to the keyframe's sweep from the prediction; a sweep already aligned for
  // an earlier frame (a sweep serves about three frames) gives that result moved on by the motion model, with
  // half the information. `stale` says the latter.
  // `for_fallback`: called for the LiDAR fallback alone (tracking.lidar_alignment off).
  bool lidarPrior(const ThermalFrame& frame, const LidarScanPtr& scan, const Keyframe& kf, const SE3& T_pred,
                  SE3& X_icp, Mat6& H_icp, bool& stale, TrackResult& out, bool for_fallback = false);

  // Cells of the depth sampler's grid over the image.
  double gridCells() const {
    const int c = std::max(1, P.depth.grid_cell_px);
    return double((calib.camera.width + c - 1) / c) * double((calib.camera.height + c - 1) / c);
  }

  // T_cam_kf from the LiDAR's constraint (X_icp, H_icp) and the constant-velocity prediction T_pred, whose
  // uncertainty grows with the time since the last pose (at least 0.5 m/s and 30 deg/s): the LiDAR wins in the
  // directions it observes, the prediction in the others.
  SE3 fuseWithMotion(std::int64_t stamp_ns, const SE3& T_pred, const Keyframe& kf, const SE3& X_icp,
                     const Mat6& H_icp, const std::vector<tracking_detail::GaussPrior>& extra = {}) const;

  void install(const std::shared_ptr<Keyframe>& kf, const Affine& affine_to_prev);
};

}  // namespace thermomap
