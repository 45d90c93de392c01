#pragma once
// Frame-to-keyframe direct tracking with multi-keyframe window refinement (the paper's tracking thread),
// made robust: frozen (NUC/shutter) frames skipped, the offset jump after a NUC absorbed by the affine
// terms, failures detected (valid-point ratio, inliers, residual scale, Hessian condition) and recovered
// from without corrupting the trajectory, frames without a LiDAR sweep still tracked (keyframe depth then
// propagated from the previous keyframes until LiDAR returns). Synchronous: track() returns the result.
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <vector>

#include "thermomap/io/calibration.h"
#include "thermomap/io/types.h"
#include "thermomap/tracking/depth_sampler.h"
#include "thermomap/tracking/joint_alignment.h"
#include "thermomap/tracking/lidar_icp.h"
#include "thermomap/tracking/direct_aligner.h"
#include "thermomap/tracking/tracking_frame.h"

namespace thermomap {

struct TrackerParams {
  int pyramid_levels = 4;
  AlignmentParams align;             // frame to keyframe
  DepthSamplingParams depth;
  // Scene-based fixed-pattern (non-uniformity) estimate subtracted from the frames tracking sees.
  FixedPatternParams fixed_pattern;
  // LiDAR point-to-plane alignment of each new sweep to the keyframe's sweep, added to the photometric
  // alignment as a Gaussian prior (information scaled by lidar_weight): the LiDAR constrains what a textureless
  // thermal view cannot. Off by default (the paper's image-only tracking): measured better on tunnel-square
  // but worse on building-corridor so far; see docs/tracking.md.
  bool lidar_alignment = false;
  double lidar_weight = 1.0;
  bool lidar_horizontal_only = true;     // only the LiDAR's horizontal translation and yaw (see tracker.cpp)
  double lidar_max_deviation_m = 0.5;    // an ICP result this far from the prediction is not used
  double lidar_max_deviation_deg = 10.0;
  double lidar_min_matched_ratio = 0.3;  // of the query points, matched to a plane within the final gate
  // When the image gives no usable alignment (a plain wall whose only texture is the sensor's fixed pattern),
  // the sweep is aligned to the keyframe's (whether or not lidar_alignment is on) and its horizontal pose, with
  // the height, pitch and roll held, carries the frame instead of it being lost; keyframes are then taken with
  // as few image points as there are, so the LiDAR keeps a near reference. This is what tracks the corridor.
  bool lidar_fallback = true;
  // The fallback as a full 6-DOF scan-to-local-map point-to-plane ICP: the sweep against the nearest-neighbour map
  // of the recent keyframe sweeps (joint.nearest, joint.map_keyframes), re-associated every iteration, with the
  // motion model as a weak prior that decides only the directions the sweep leaves open (a tunnel's axis). No
  // held axes: the floor and ceiling rings of several sweeps in the map give height, pitch and roll. false: the
  // sweep against the keyframe's sweep, horizontal pose only, height/pitch/roll held. On by default, with the joint
  // alignment (joint.enabled): together they meet the peer on 7 of session 11's 8 rows (not the 20 s corridor seed
  // 12, 1.40x) and both loop targets; alone, this option was worse on the horseshoe tunnel and short of the peer on
  // the corridor and the campus (docs/tracking-lidar.md, session 10, and docs/tracking-joint.md, session 11).
  bool lidar_scan_to_map = true;
  // The scan-to-map fallback's sweep points only where the neighbours on the same ring continue the surface on
  // both sides (within 3 firings, 3 % of the range + 5 cm): the spurious near returns of steam or smoke, at random ranges beam to
  // beam, move with the rig and would pin the pose to the last keyframe's. With the joint alignment only in the
  // frames the LiDAR carries (the image-tracked frames' query points are the whole sweep's; docs/tracking.md,
  // session 11).
  bool lidar_surface_points = true;
  // While the LiDAR carries the frames (lidar_scan_to_map), the local map is the last this many fresh sweeps at
  // their solved poses, rebuilt at each sweep, as the LiDAR-only peer keeps it (once at least 5 of them are in a
  // row), instead of the recent keyframes' sweeps: a chain of keyframes up a flight of stairs holds height errors
  // of 0.1-0.3 m between them, and the map then shows each floor and tread several times (docs/tracking.md,
  // session 10). With the joint alignment too (its carried frames: textureless keyframes, blackouts; session 11).
  // 0: the keyframes' sweeps only.
  int lidar_map_sweeps = 15;
  // With lidar_map_sweeps: the carried frames keep the recent keyframes' map while it is anchored (at least 5
  // sweeps, one of them an image-tracked keyframe's), and take the map of the carried sweeps only after, for the
  // rest of the carried run. The carried map follows the carried poses and keeps their drift in the directions the
  // sweep barely sees (the horseshoe tunnel's axis); the image-tracked keyframes' poses do not drift there. A
  // carried sweep with a direction below lidar_degeneracy_ratio takes the carried map at once: the anchor cannot
  // hold what the sweep does not see (docs/tracking-lidar.md, session 12).
  bool lidar_map_anchor = true;
  // The scan-to-map fallback leaves to the motion model alone the directions whose point-to-plane information
  // (rotations scaled by the matched points' rms range) is below this fraction of the strongest's (0: none; the
  // prediction is then a prior weighed against the sweep's weak information there).
  double lidar_degeneracy_ratio = 1e-3;
  // A blackout (with lidar_scan_to_map): an image alignment whose information (the rotation block's trace, which
  // the image's gradients give) is below this fraction of the recent clear frames' is not used; the LiDAR carries
  // the frame and the rest of its keyframe's. Steam or smoke lowers contrast to (1 - loss): the alignment still
  // converges, confidently, and stalls (tunnel-blackout, 320x256: 1.3e9-1.7e10 clear, 5e8-1.7e9 in the cloud; 0.15 let enough cloud frames through to stall the
  // motion model). With the joint alignment only where the sweep leaves a direction unobserved (below
  // lidar_degeneracy_ratio): elsewhere the sweep in the joint solve already holds the pose (session 11). 0: off.
  double blackout_info_ratio = 0.3;
  // With the joint alignment: a blackout only after this many frames in a row below blackout_info_ratio (a dip of
  // a frame or two keeps the joint pose). 1 (the default): at the first. 3 fixed the held-out horseshoe tunnel
  // (one frame's dip, 0.044 to 0.034 %) but took tunnel-long from 0.27 to 0.64 %, whose steam-like stretches
  // go in and out of the ratio (docs/tracking-lidar.md, session 12).
  int blackout_min_frames = 1;
  // A keyframe is textureless when fewer than this fraction of its depth points would also be chosen by their
  // coherent (3x3 mean) gradient: the rest sit on the sensor's fixed pattern, which pins the image alignment to
  // the keyframe. Frames tracked against it take the LiDAR fallback pose. 0: off. Measured (docs/tracking.md):
  // 0.00-0.12 on the corridor's plain end walls, at least 0.22 anywhere on the campus, 0.3-0.55 elsewhere.
  double lidar_textureless_ratio = 0.2;
  // ... and where the last fresh sweep left a direction to the motion model (below lidar_degeneracy_ratio: a
  // straight tunnel's axis), this lower ratio instead: the LiDAR cannot carry that direction, the frames it carries
  // dead-reckon it at the last image-tracked speed, and a weak image still measures it. tunnel-long's keyframes
  // have 0.12-0.23 (the corridor's plain end walls, which the sweep sees, 0.00-0.12): with 0.2 there its 60 s
  // session was 71 % LiDAR-carried and its ATE a lottery of which keyframes passed (0.24-0.72 % under changes that
  // do nothing on its axis; docs/tracking-joint-2.md, session 14). At or above lidar_textureless_ratio: no
  // difference (the arithmetic before session 14).
  double lidar_textureless_blind_ratio = 0.1;
  // ... and when its fixed-pattern points (the others) fill more than this fraction of the sampling grid's
  // cells: enough of them to pin the alignment. A plain wall with depth all over the view has 0.47 (640x512)
  // to 0.78 (320x256); the campus at night, whose low-texture views are mostly sky, at most 0.22.
  double lidar_pattern_cells = 0.35;
  LidarIcpParams icp;
  // Joint photometric + point-to-plane alignment against a local LiDAR map of the recent keyframe sweeps (one
  // Gauss-Newton solve, degeneracy-aware; joint_alignment.h). Off by default (tracking.joint): it halves the
  // tunnels' and the corridor's ATE but the 60 s campus got worse (docs/tracking-joint.md, session 5).
  JointParams joint;
  bool deskew = true;
  // A thermal image shows the scene about the camera's time constant before its stamp (imageLagS(): the
  // bolometer's lag). With this on, every frame's pose is estimated at that time (the sweeps are deskewed to it
  // and matched to it), so the image and the LiDAR agree on where the camera was; TrackResult::T_world_cam_at_stamp
  // is the pose moved on to the stamp by the motion model. Off: the image is taken as exposed at its stamp (the
  // arithmetic before session 15).
  bool image_lag_compensation = true;
  double velocity_smoothing = 0.25;  // weight of the previous velocity in the constant-velocity model
  // Constant-velocity motion prior in the frame alignment: the pose after dt may deviate from the prediction
  // by about sigma * dt (velocity uncertainty); it takes over along directions the image does not constrain.
  // Off by default (0): 0.15 m/s / 6 deg/s improved tunnel-square and campus-loop but made the (already
  // failing) building-corridor worse; see docs/tracking.md.
  double motion_prior_sigma_mps = 0.0;
  double motion_prior_sigma_degps = 0.0;
  // Window refinement (the paper's local refinement); window_size 1 switches it off.
  int window_size = 2;
  int refine_coarsest_level = 0;
  int refine_iterations = 3;
  double refine_max_correction_m = 0.10;  // a refinement moving the pose more than this is rejected
  double refine_max_correction_deg = 2.0;
  // Keyframe selection.
  double kf_min_visible_ratio = 0.70;
  double kf_max_translation_m = 1.5;
  double kf_max_translation_rel = 0.12;  // of the keyframe's median depth
  double kf_max_rotation_deg = 7.0;
  int kf_min_points = 40;
  // Frozen frames: mean |count difference| to the previous frame at or below this.
  double frozen_max_mean_diff = 0.02;
  // Failure detection.
  // Too few keyframe points in view: 0.15. After a NUC freeze in a turn the first live frame sees about 20 %
  // of its keyframe's points, enough for the pose (the aligner itself wants 12); at 0.25 the 105 s night
  // campus lost 2 frames there.
  double fail_min_valid_ratio = 0.15;
  // Too few keyframe points in view in absolute terms: a handful of points fits almost any pose.
  int fail_min_valid_points = 0;
  double fail_min_inlier_ratio = 0.45;
  double fail_max_sigma_factor = 5.0;  // 4: the 640x512 day campus lost one frame at 4.4x (docs/tracking.md)
  double fail_max_condition = 1e7;
  double fail_max_deviation_m = 2.0;  // from the motion model's prediction
  double fail_max_gain = 1.6;         // brightness gain a outside [1/x, x]
  int reinit_after_lost = 3;         // consecutive lost frames before a new keyframe is started
  double recovery_grid_step_deg = 6.0;  // rotation grid tried about the prediction when tracking fails
  int recovery_grid_steps = 4;          // per side and axis (yaw, then pitch)
};

// How long before its stamp the tracker takes each image to show the scene: imageLagS() with
// TrackerParams::image_lag_compensation, else 0. The tracker, the pipeline's sweep pairing and the run report use it.
inline double imageLagUsedS(const RigCalibration& calibration, const TrackerParams& params) {
  return params.image_lag_compensation ? imageLagS(calibration) : 0.0;
}

enum class TrackStatus { Initializing, Tracked, Frozen, Lost, Reinitialized };
const char* toString(TrackStatus s);

struct Keyframe {
  int id = -1;
  std::uint64_t frame_index = 0;
  std::int64_t stamp_ns = 0;
  SE3 T_world_cam;
  ThermalFramePtr raw;
  CameraPoints points;               // depth points in this keyframe's camera frame
  // The whole LiDAR sweep (all directions) deskewed into this keyframe's camera frame, for mapping; null when
  // the depth was propagated (LiDAR outage).
  std::shared_ptr<const CameraPoints> sweep;
  bool depth_from_lidar = false;     // false: propagated from earlier keyframes (LiDAR outage)
  std::uint64_t lidar_scan_index = 0;
  int previous_id = -1;
  SE3 T_previous_this;               // odometry edge to the previous keyframe
  Mat6 information = Mat6::Zero();   // of that edge (tracking Hessian / sigma^2), [w, v]
  std::shared_ptr<const AlignmentReference> reference;
  double median_depth_m = 0;
  int coherent_points = -1;          // depth points of coherent gradient (textureless test), -1: not counted
};
using KeyframePtr = std::shared_ptr<const Keyframe>;

struct TrackResult {
  std::uint64_t index = 0;
  std::int64_t stamp_ns = 0;
  TrackStatus status = TrackStatus::Initializing;
  // The camera's pose when the image was effectively exposed (stamp - imageLagS(), with
  // image_lag_compensation): what the keyframes, the map and the loop closing use.
  SE3 T_world_cam;
  // The pose at stamp_ns (T_world_cam moved on by the motion model over the lag): what trajectories report.
  SE3 T_world_cam_at_stamp;
  int reference_keyframe = -1;
  KeyframePtr new_keyframe;          // set when this frame became a keyframe
  bool had_lidar = false;
  bool refined = false;
  bool lidar_aligned = false;        // the LiDAR alignment of a new sweep constrained this frame
  int lidar_matched = 0;
  bool lidar_only = false;           // the image alignment failed; the LiDAR and the motion model gave the pose
  bool carried_map = false;          // ... against the map of the carried sweeps (lidar_map_sweeps), not keyframes'
  // ... and its height, pitch and roll were held at the last frame's (no floor / ceiling plane observed them).
  bool held = false;
  // The image blacked out (tracking.blackout_info_ratio): carried by the LiDAR.
  bool image_distrusted = false;
  Affine affine;
  double sigma = 0, rms = 0, inlier_ratio = 0, valid_ratio = 0, condition = 0;
  int points = 0, valid = 0, iterations = 0;
  // Joint alignment: whether it ran, sweep points matched to the local map and their robust scale (m), the
  // directions of each term handed to the other (counts) and each term's weakest eigen-direction (scaled
  // coordinates [w * length, v] in the camera frame; directionLabel() names it).
  bool joint = false;
  int geo_matched = 0;
  double geo_sigma = 0;
  int photo_handed = 0, geo_handed = 0;
  bool photo_degenerate = false, geo_degenerate = false;
  Vec6 photo_weakest = Vec6::Zero(), geo_weakest = Vec6::Zero();
  // Joint alignment: how much older (s) the image looks than the lag it was taken to have, along the frame's
  // motion (AlignmentResult::shift_sweep_s - shift_image_s), and the information of that figure (1/s^2; 0: not
  // measured, e.g. no motion, or a frame the LiDAR carried).
  double lag_error_s = 0, lag_error_info = 0;
  double tracking_ms = 0;            // CPU time of track() on its thread (one core)
  double tracking_wall_ms = 0;       // wall time of track() (includes waiting for a shared CPU)
  std::vector<Eigen::Vector2f> tracked_pixels;  // level-0 pixels of the valid keyframe points
};

class Tracker {
 public:
  Tracker(const RigCalibration& calibration, const TrackerParams& params);
  ~Tracker();
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;

  // Tracks one thermal frame. `scan` is the LiDAR sweep nearest the frame's time (null when none is near);
  // it becomes the depth of a keyframe created at this frame.
  TrackResult track(const ThermalFramePtr& frame, const LidarScanPtr& scan);

  const std::vector<KeyframePtr>& keyframes() const;
  const TrackerParams& params() const;
  // Where the joint alignment's local LiDAR map is built when a keyframe asks for one: `runner` runs a job on
  // another thread (the engine's worker; this class owns none) and returns at once. Null (the default): built in
  // track(). The poses are the same either way (the map's first frame is fixed: tracking.joint_map_lag_frames).
  void setBackgroundRunner(std::function<void(std::function<void()>)> runner);
  // Replaces the pose of keyframes (e.g. after a loop closure). Later frames continue from the corrected
  // reference keyframe; the last frame pose moves with it.
  void correctKeyframePoses(const std::vector<std::pair<int, SE3>>& id_pose);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap
