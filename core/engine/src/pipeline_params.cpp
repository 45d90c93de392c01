// Every pipeline parameter is declared here once: name, range, description, and where it lives in
// PipelineParams (whose member initialisers are the defaults). YAML, CLI, GUI and session store all go
// through the registry built from this table.
#include <functional>

#include "thermomap/engine/pipeline.h"

namespace thermomap {

namespace {

struct Binding {
  std::function<void(ParameterRegistry&, const PipelineParams&)> declare;
  std::function<void(const ParameterRegistry&, PipelineParams&)> read;
};

template <class T>
Binding num(const char* name, T& (*field)(PipelineParams&), double min, double max, const char* desc) {
  Binding b;
  b.declare = [=](ParameterRegistry& r, const PipelineParams& d) {
    T v = field(const_cast<PipelineParams&>(d));
    if constexpr (std::is_same_v<T, bool>) r.declareBool(name, v, desc);
    else if constexpr (std::is_integral_v<T>) r.declareInt(name, (long long)v, (long long)min, (long long)max, desc);
    else r.declareDouble(name, double(v), min, max, desc);
  };
  b.read = [=](const ParameterRegistry& r, PipelineParams& p) {
    if constexpr (std::is_same_v<T, bool>) field(p) = r.getBool(name);
    else if constexpr (std::is_integral_v<T>) field(p) = T(r.getInt(name));
    else field(p) = T(r.getDouble(name));
  };
  return b;
}

#define TM_FIELD(type, expr) +[](PipelineParams& p) -> type& { return p.expr; }

const std::vector<Binding>& table() {
  static const std::vector<Binding> t = {
      num<int>("tracking.pyramid_levels", TM_FIELD(int, tracker.pyramid_levels), 1, 6,
               "pyramid levels of the raw-count image (coarse to fine alignment)"),
      num<int>("tracking.max_iterations", TM_FIELD(int, tracker.align.max_iterations), 1, 100,
               "Gauss-Newton iterations per pyramid level"),
      num<double>("tracking.t_dof", TM_FIELD(double, tracker.align.nu), 1, 100,
                  "degrees of freedom nu of the t-distribution weights"),
      num<double>("tracking.convergence_eps", TM_FIELD(double, tracker.align.convergence_eps), 1e-9, 1e-2,
                  "pose step norm below which a level has converged"),
      num<int>("tracking.coarsest_level", TM_FIELD(int, tracker.align.coarsest_level), -1, 8,
               "coarsest pyramid level of frame tracking (-1: the coarsest built)"),
      num<double>("tracking.finest_gnc_nu", TM_FIELD(double, tracker.align.finest_gnc_nu), 0, 1e6,
                  "t dof of a first, nearly quadratic pass at the finest level (<= t_dof: off)"),
      num<int>("tracking.finest_gnc_iterations", TM_FIELD(int, tracker.align.finest_gnc_iterations), 1, 100,
               "iterations of the first, nearly quadratic pass at the finest level"),
      num<int>("tracking.gnc_level", TM_FIELD(int, tracker.align.gnc_level), 0, 8,
               "pyramid level (above the finest) of the nearly quadratic pass"),
      num<bool>("tracking.warp_pattern", TM_FIELD(bool, tracker.align.warp_pattern), 0, 0,
                "warp the 8-pixel pattern into the target with the motion's local affine map (off: DSO's fixed offsets)"),
      num<bool>("tracking.affine", TM_FIELD(bool, tracker.align.affine), 0, 0,
                "solve the affine brightness (a, b) alternately with the pose"),
      num<double>("tracking.affine_gain_prior", TM_FIELD(double, tracker.align.affine_gain_prior), 0, 1e9,
                  "counts^2 pulling the gain a towards 1 in low-contrast scenes"),
      num<int>("tracking.window_size", TM_FIELD(int, tracker.window_size), 1, 10,
               "keyframes in the window refinement of the current pose (1 = off)"),
      num<int>("tracking.refine_coarsest_level", TM_FIELD(int, tracker.refine_coarsest_level), 0, 5,
               "coarsest pyramid level used by the window refinement"),
      num<int>("tracking.refine_iterations", TM_FIELD(int, tracker.refine_iterations), 1, 50,
               "iterations per level of the window refinement"),
      num<bool>("tracking.deskew", TM_FIELD(bool, tracker.deskew), 0, 0,
                "move each LiDAR point to the image time with the estimated motion"),
      num<bool>("tracking.image_lag_compensation", TM_FIELD(bool, tracker.image_lag_compensation), 0, 0,
                "estimate each pose when the image was effectively exposed, the camera's time constant before its "
                "stamp (calibration camera.time_constant_s; 0.010 s for a thermal camera without it), and report it "
                "moved on to the stamp"),
      num<double>("tracking.velocity_smoothing", TM_FIELD(double, tracker.velocity_smoothing), 0, 0.95,
                  "weight of the previous velocity in the constant-velocity motion model"),
      num<bool>("tracking.fixed_pattern", TM_FIELD(bool, tracker.fixed_pattern.enabled), 0, 0,
                "estimate the camera's fixed-pattern noise from the moving image and remove it before tracking"),
      num<double>("tracking.fixed_pattern_time_constant", TM_FIELD(double, tracker.fixed_pattern.time_constant_frames),
                  1, 1e6, "updates averaged by the fixed-pattern estimate once warm"),
      num<double>("tracking.fixed_pattern_min_motion_px", TM_FIELD(double, tracker.fixed_pattern.min_motion_px), 0,
                  1000, "image motion (px) between two fixed-pattern updates"),
      num<bool>("tracking.lidar_alignment", TM_FIELD(bool, tracker.lidar_alignment), 0, 0,
                "align each new LiDAR sweep to the keyframe's sweep (point to plane) and use it as a prior"),
      num<double>("tracking.lidar_weight", TM_FIELD(double, tracker.lidar_weight), 0, 1e6,
                  "scale of the LiDAR alignment's information in the photometric alignment"),
      num<bool>("tracking.lidar_fallback", TM_FIELD(bool, tracker.lidar_fallback), 0, 0,
                "with lidar_alignment: a frame the image cannot track takes its pose from the LiDAR and the motion model"),
      num<bool>("tracking.lidar_scan_to_map", TM_FIELD(bool, tracker.lidar_scan_to_map), 0, 0,
                "with lidar_fallback: the LiDAR carries a frame by a 6-DOF scan-to-local-map point-to-plane ICP "
                "(false: sweep to keyframe sweep, height/pitch/roll held)"),
      num<double>("tracking.blackout_info_ratio", TM_FIELD(double, tracker.blackout_info_ratio), 0, 1,
                  "with lidar_scan_to_map: an image alignment with less information than this fraction of the recent "
                  "clear frames' is a blackout (steam, smoke): the LiDAR carries its keyframe; with tracking.joint "
                  "only where the sweep leaves a direction unobserved (0 = off)"),
      num<int>("tracking.blackout_min_frames", TM_FIELD(int, tracker.blackout_min_frames), 1, 1000,
               "with tracking.joint and blackout_info_ratio: a blackout only after this many frames in a row below "
               "the ratio (a shorter dip keeps the joint pose)"),
      num<int>("tracking.lidar_map_sweeps", TM_FIELD(int, tracker.lidar_map_sweeps), 0, 100,
               "with lidar_scan_to_map: while the LiDAR carries the frames, the local map is its last this many sweeps "
               "at their solved poses, rebuilt at each sweep (0 = the recent keyframes' sweeps only)"),
      num<bool>("tracking.lidar_map_anchor", TM_FIELD(bool, tracker.lidar_map_anchor), 0, 0,
                "with lidar_map_sweeps: the carried frames keep the recent keyframes' map while it holds 5 sweeps and "
                "an image-tracked keyframe (unless the sweep is degenerate), the carried sweeps' map after"),
      num<double>("tracking.lidar_degeneracy_ratio", TM_FIELD(double, tracker.lidar_degeneracy_ratio), 0, 1,
                  "with lidar_scan_to_map: directions whose point-to-plane information is below this fraction of the "
                  "strongest's (rotations at the points' range) follow the motion model alone (0 = none)"),
      num<bool>("tracking.lidar_surface_points", TM_FIELD(bool, tracker.lidar_surface_points), 0, 0,
                "with lidar_scan_to_map: only sweep points on a surface (within 4 m a ring-to-ring plane, farther "
                "continued along the ring on both sides): no spurious near returns from steam or smoke"),
      num<bool>("tracking.lidar_surface_near_continuity", TM_FIELD(bool, tracker.joint.surface_near_continuity), 0, 0,
                "with lidar_surface_points: within 4 m too, a point is on a surface when its same-ring neighbours "
                "continue it on both sides (else: when its ring-to-ring normals agree); not in steam or smoke: it lets "
                "a cloud's returns through (docs/tracking-joint-2.md, session 14)"),
      num<double>("tracking.lidar_textureless_ratio", TM_FIELD(double, tracker.lidar_textureless_ratio), 0, 1,
                  "with lidar_fallback: a keyframe whose depth points are less than this fraction coherent gradient "
                  "(the rest fixed pattern) is tracked by the LiDAR (0 = off)"),
      num<double>("tracking.lidar_textureless_blind_ratio", TM_FIELD(double, tracker.lidar_textureless_blind_ratio), 0, 1,
                  "textureless test where the last sweep left a direction to the motion model (a tunnel's axis): this "
                  "lower ratio (the LiDAR cannot carry that direction; >= lidar_textureless_ratio: the same test)"),
      num<double>("tracking.lidar_pattern_cells", TM_FIELD(double, tracker.lidar_pattern_cells), 0, 1,
                  "textureless test: the keyframe's fixed-pattern points fill more than this fraction of the grid cells"),
      num<bool>("tracking.joint", TM_FIELD(bool, tracker.joint.enabled), 0, 0,
                "joint alignment: the sweep's point-to-plane residuals against a local LiDAR map in the image solve"),
      num<int>("tracking.joint_map_keyframes", TM_FIELD(int, tracker.joint.map_keyframes), 1, 50,
               "joint alignment: keyframe sweeps in the local LiDAR map"),
      num<int>("tracking.joint_max_points", TM_FIELD(int, tracker.joint.max_query_points), 50, 100000,
               "joint alignment: sweep points per frame (evenly subsampled)"),
      num<double>("tracking.joint_geometric_weight", TM_FIELD(double, tracker.joint.geometric_weight), 0, 1e6,
                  "joint alignment: scale of the point-to-plane information against the photometric"),
      num<double>("tracking.joint_photometric_weight", TM_FIELD(double, tracker.joint.photometric_weight), 0, 1e6,
                  "joint alignment: scale of the photometric term (0: the LiDAR alone, for comparisons)"),
      num<double>("tracking.joint_max_distance_m", TM_FIELD(double, tracker.joint.max_distance_m), 0.01, 5,
                  "joint alignment: a sweep point farther than this from its map plane is not matched"),
      num<double>("tracking.joint_degeneracy_ratio", TM_FIELD(double, tracker.joint.degeneracy_ratio), 0, 1,
                  "joint alignment: a direction below this fraction of a term's largest eigenvalue is degenerate "
                  "for it and handed to the other term (0 = off)"),
      num<bool>("tracking.joint_hand_photometric", TM_FIELD(bool, tracker.joint.hand_photometric), 0, 0,
                "joint alignment: remove the image's degenerate directions from it too (else only the LiDAR's)"),
      num<int>("tracking.joint_coarsest_level", TM_FIELD(int, tracker.joint.coarsest_level), 0, 10,
               "joint alignment: coarsest pyramid level that has the point-to-plane term"),
      num<bool>("tracking.joint_textureless", TM_FIELD(bool, tracker.joint.textureless), 0, 0,
                "joint alignment: frames of a textureless keyframe aligned by the sweep against the local map alone "
                "(else by the LiDAR fallback)"),
      num<double>("tracking.joint_degeneracy_length_m", TM_FIELD(double, tracker.joint.degeneracy_length_m), 0.01,
                  100, "joint alignment: length that scales rotations against translations in the degeneracy test"),
      num<bool>("tracking.joint_degeneracy_length_from_range", TM_FIELD(bool, tracker.joint.degeneracy_length_from_range),
                0, 0, "joint alignment: that length is at least the rms range of the matched sweep points"),
      num<bool>("tracking.joint_ring_planes", TM_FIELD(bool, tracker.joint.ring_planes), 0, 0,
                "joint alignment: the sweep's floor and ceiling fitted across its rings, matched to the local map's"),
      num<bool>("tracking.joint_ring_planes_textured", TM_FIELD(bool, tracker.joint.ring_planes_textured), 0, 0,
                "joint alignment: the floor and ceiling planes also in the joint solve of textured frames (else only "
                "in the frames the LiDAR carries)"),
      num<double>("tracking.joint_plane_sigma_m", TM_FIELD(double, tracker.joint.plane_sigma_m), 1e-4, 10,
                  "joint alignment: sd of the floor / ceiling planes' height in a LiDAR-carried frame (against the last "
                  "frame's, held at 5 mm)"),
      num<double>("tracking.joint_plane_sigma_deg", TM_FIELD(double, tracker.joint.plane_sigma_deg), 1e-3, 90,
                  "joint alignment: sd of their pitch and roll (against the last frame's, held at 0.1 deg)"),
      num<int>("tracking.joint_plane_points", TM_FIELD(int, tracker.joint.plane_points), 1, 100000,
               "joint alignment: query points taken from each of the sweep's floor and ceiling planes"),
      num<int>("tracking.joint_map_lag_frames", TM_FIELD(int, tracker.joint.map_lag_frames), 0, 10,
               "joint alignment: the local map is built on a worker thread and used from this many frames after its "
               "keyframe (0: built in the tracking thread; 1 gives the same poses as 0)"),
      num<int>("tracking.joint_map_max_late_frames", TM_FIELD(int, tracker.joint.map_max_late_frames), 0, 100000,
               "joint alignment: a local map not ready at its frame may be this many frames late, the tracker going "
               "on with the last map meanwhile instead of waiting (0: it waits, and the poses never depend on timing)"),
      num<bool>("tracking.joint_nearest_map", TM_FIELD(bool, tracker.joint.nearest_map), 0, 0,
                "joint alignment: the local map as a scan-to-local-map ICP has it (nearest neighbours, normals from "
                "their neighbourhood; else voxel planes), and a textureless keyframe's frames aligned by it alone"),
      num<double>("tracking.joint_nn_voxel_m", TM_FIELD(double, tracker.joint.nearest.voxel_m), 0.02, 5,
                  "joint alignment, nearest map: the local map downsampled to one point per voxel of this size"),
      num<double>("tracking.joint_nn_normal_radius_m", TM_FIELD(double, tracker.joint.nearest.normal_radius_m), 0.05,
                  10, "joint alignment, nearest map: neighbourhood radius of a map point's normal"),
      num<int>("tracking.joint_nn_normal_max_nn", TM_FIELD(int, tracker.joint.nearest.normal_max_nn), 3, 1000,
               "joint alignment, nearest map: at most this many neighbours for a map point's normal"),
      num<double>("tracking.joint_nn_radius_m", TM_FIELD(double, tracker.joint.nearest.radius_m), 0.01, 5,
                  "joint alignment, nearest map: a sweep point's nearest map point must be this close"),
      num<double>("tracking.joint_query_voxel_m", TM_FIELD(double, tracker.joint.query_voxel_m), 0.01, 5,
                  "joint alignment, nearest map: the sweep's query points, the centroid of each voxel of this size"),
      num<int>("tracking.joint_nn_max_points", TM_FIELD(int, tracker.joint.nearest_max_points), 50, 100000,
               "joint alignment, nearest map: at most this many query points per sweep (evenly subsampled)"),
      num<double>("tracking.joint_min_sigma_m", TM_FIELD(double, tracker.joint.min_sigma_m), 1e-4, 1,
                  "joint alignment: floor of the point-to-plane residuals' robust scale (Tukey cut-off 4.685 x it)"),
      num<double>("tracking.joint_tukey_min_m", TM_FIELD(double, tracker.joint.tukey_min_m), 0, 5,
                  "joint alignment: floor of the point-to-plane Tukey cut-off, apart from the scale (0 = 4.685 x the scale alone)"),
      num<double>("tracking.joint_geometry_only_tukey_min_m", TM_FIELD(double, tracker.joint.geometry_only_tukey_min_m), 0, 5,
                  "joint alignment: the same floor in the sweep-only solves of LiDAR-carried frames"),
      num<double>("tracking.joint_freeze_tukey_min_m", TM_FIELD(double, tracker.joint.freeze_tukey_min_m), 0, 5,
                  "joint alignment: the same floor in a NUC freeze's sweep-only solve"),
      num<double>("tracking.joint_geometry_only_wide_m", TM_FIELD(double, tracker.joint.geometry_only_wide_m), 0, 5,
                  "joint alignment: the sweep-only solve of a LiDAR-carried frame starts with a pass whose Tukey cut-off "
                  "is at least this, then refines with the usual one: the height comes back from an off prediction "
                  "(0 = no first pass)"),
      num<double>("tracking.joint_transport_sigma_degps", TM_FIELD(double, tracker.joint.transport_sigma_degps), 0, 1000,
                  "joint alignment: ceiling of the angular-rate uncertainty (deg/s; the rate's recent frame-to-frame "
                  "change) of moving the sweep from its middle to the frame, added to the point-to-plane term's rotation "
                  "covariance (0 = off)"),
      num<double>("tracking.joint_transport_guard", TM_FIELD(double, tracker.joint.transport_guard), 0, 1000,
                  "joint alignment: the transport cap applies in a rotation direction in proportion to the image's "
                  "rotation information there over this times the capped sweep's, fully at or above it (0 = no guard)"),
      num<bool>("tracking.joint_sweep_interpolation", TM_FIELD(bool, tracker.joint.sweep_interpolation), 0, 0,
                "joint alignment: the sweep constrains the pose at its middle time, interpolated between the previous "
                "frame's pose and this one's (where the middle is at least joint_interp_min_s of the way), instead of "
                "being moved to the frame by the motion model"),
      num<double>("tracking.joint_interp_min_s", TM_FIELD(double, tracker.joint.interp_min_s), 0.01, 100,
                  "joint alignment, sweep interpolation: the least fraction s = (t_mid - t_prev) / (t_cur - t_prev) "
                  "of the way from the previous frame to this one at which the sweep's middle is interpolated"),
      num<double>("tracking.joint_interp_max_s", TM_FIELD(double, tracker.joint.interp_max_s), 0.01, 100,
                  "joint alignment, sweep interpolation: the largest such fraction (above 1: extrapolated, the "
                  "sweep's middle after this frame)"),
      num<int>("tracking.joint_icp_iterations", TM_FIELD(int, tracker.joint.icp_iterations), 1, 100,
               "joint alignment, nearest map: iterations of the LiDAR-only (textureless) alignment"),
      num<double>("tracking.icp_fine_voxel_m", TM_FIELD(double, tracker.icp.fine_voxel_m), 0.05, 10,
                  "LiDAR alignment: voxel of the fine plane grid"),
      num<double>("tracking.icp_coarse_voxel_m", TM_FIELD(double, tracker.icp.coarse_voxel_m), 0.1, 20,
                  "LiDAR alignment: voxel of the coarse plane grid"),
      num<double>("tracking.motion_prior_sigma_mps", TM_FIELD(double, tracker.motion_prior_sigma_mps), 0, 100,
                  "velocity uncertainty of the constant-velocity prior in the alignment (0 = off)"),
      num<double>("tracking.motion_prior_sigma_degps", TM_FIELD(double, tracker.motion_prior_sigma_degps), 0, 1000,
                  "angular-rate uncertainty of the constant-velocity prior in the alignment (0 = off)"),
      num<double>("depth.min_depth_m", TM_FIELD(double, tracker.depth.min_depth_m), 0.05, 10, "nearest usable depth"),
      num<double>("depth.max_depth_m", TM_FIELD(double, tracker.depth.max_depth_m), 1, 500, "farthest usable depth"),
      num<int>("depth.grid_cell_px", TM_FIELD(int, tracker.depth.grid_cell_px), 2, 128,
               "sampling grid cell (one point per cell, strongest gradient)"),
      num<int>("depth.max_points", TM_FIELD(int, tracker.depth.max_points), 20, 20000, "depth points per keyframe"),
      num<float>("depth.min_gradient", TM_FIELD(float, tracker.depth.min_gradient), 0, 1000,
                  "minimum raw-count gradient (counts/px) of a sampled point"),
      num<bool>("depth.coherent_gradient", TM_FIELD(bool, tracker.depth.coherent_gradient), 0, 0,
                "score points by their 3x3 mean gradient, which cancels the per-pixel fixed pattern (off: mean magnitude)"),
      num<int>("depth.zbuffer_cell_px", TM_FIELD(int, tracker.depth.zbuffer_cell_px), 1, 32,
               "z-buffer cell for removing points hidden by camera/LiDAR parallax"),
      num<double>("depth.occlusion_rel", TM_FIELD(double, tracker.depth.occlusion_rel), 0, 10,
                  "relative depth margin behind the nearest point in the cell neighbourhood"),
      num<double>("depth.occlusion_abs_m", TM_FIELD(double, tracker.depth.occlusion_abs_m), 0, 10,
                  "absolute depth margin of the occlusion test"),
      num<double>("depth.silhouette_rel", TM_FIELD(double, tracker.depth.silhouette_rel), -1, 10,
                  "reject a point with a farther return in its neighbourhood beyond (1+rel) z + abs (-1 = keep)"),
      num<double>("depth.silhouette_abs_m", TM_FIELD(double, tracker.depth.silhouette_abs_m), 0, 10,
                  "absolute margin of the silhouette test"),
      num<double>("keyframe.min_visible_ratio", TM_FIELD(double, tracker.kf_min_visible_ratio), 0, 1,
                  "new keyframe when fewer of the keyframe's points are visible"),
      num<double>("keyframe.max_translation_m", TM_FIELD(double, tracker.kf_max_translation_m), 0.01, 100,
                  "new keyframe after this translation"),
      num<double>("keyframe.max_translation_rel", TM_FIELD(double, tracker.kf_max_translation_rel), 0.001, 10,
                  "new keyframe after this translation relative to the keyframe's median depth"),
      num<double>("keyframe.max_rotation_deg", TM_FIELD(double, tracker.kf_max_rotation_deg), 0.1, 180,
                  "new keyframe after this rotation"),
      num<int>("keyframe.min_points", TM_FIELD(int, tracker.kf_min_points), 5, 10000,
               "fewest depth points a keyframe may have"),
      num<double>("robust.frozen_max_mean_diff", TM_FIELD(double, tracker.frozen_max_mean_diff), 0, 100,
                  "a frame whose mean |count change| is at most this repeats the last one (NUC) and is skipped"),
      num<double>("robust.fail_min_valid_ratio", TM_FIELD(double, tracker.fail_min_valid_ratio), 0, 1,
                  "tracking fails when fewer keyframe points project into the frame"),
      num<int>("robust.fail_min_valid_points", TM_FIELD(int, tracker.fail_min_valid_points), 0, 100000,
               "tracking fails when fewer keyframe points than this project into the frame"),
      num<double>("robust.fail_min_inlier_ratio", TM_FIELD(double, tracker.fail_min_inlier_ratio), 0, 1,
                  "tracking fails when fewer residuals are inliers (3 sigma of good frames)"),
      num<double>("robust.fail_max_sigma_factor", TM_FIELD(double, tracker.fail_max_sigma_factor), 1, 1000,
                  "tracking fails when the residual scale exceeds this multiple of the running scale"),
      num<double>("robust.fail_max_condition", TM_FIELD(double, tracker.fail_max_condition), 10, 1e20,
                  "tracking fails when the normalised Hessian is worse conditioned"),
      num<double>("robust.fail_max_deviation_m", TM_FIELD(double, tracker.fail_max_deviation_m), 0.01, 1e6,
                  "tracking fails when the pose is farther than this from the motion model's prediction"),
      num<double>("robust.fail_max_gain", TM_FIELD(double, tracker.fail_max_gain), 1.01, 100,
                  "tracking fails when the brightness gain a leaves [1/x, x]"),
      num<int>("robust.reinit_after_lost", TM_FIELD(int, tracker.reinit_after_lost), 1, 1000,
               "consecutive lost frames before tracking restarts from a new keyframe"),
      num<double>("robust.recovery_grid_step_deg", TM_FIELD(double, tracker.recovery_grid_step_deg), 0.1, 45,
                  "rotation step of the grid of starting poses tried when tracking fails"),
      num<int>("robust.recovery_grid_steps", TM_FIELD(int, tracker.recovery_grid_steps), 0, 20,
               "grid steps per side and axis (yaw, pitch); 0 = no grid"),
      num<double>("sync.lidar_max_dt_s", TM_FIELD(double, lidar_max_dt_s), 0.001, 1,
                  "a sweep serves a frame when its mid time is this close"),
      num<double>("sync.max_wait_s", TM_FIELD(double, sync_max_wait_s), 0, 5,
                  "stream time a frame waits for its sweep before going without"),
      num<bool>("engine.loop_closure", TM_FIELD(bool, loop_closure), 0, 0, "run loop closing in the mapping thread"),
      num<int>("engine.keyframe_queue", TM_FIELD(int, keyframe_queue_capacity), 1, 10000,
               "capacity of the queue from tracking to mapping"),
      num<int>("engine.input_queue", TM_FIELD(int, input_queue_capacity), 1, 10000,
               "capacity of the queue from the reader to tracking"),
  };
  return t;
}

}  // namespace

void declarePipelineParameters(ParameterRegistry& registry) {
  const PipelineParams defaults;
  for (const auto& b : table()) b.declare(registry, defaults);
}

PipelineParams pipelineParamsFrom(const ParameterRegistry& registry) {
  PipelineParams p;
  for (const auto& b : table()) b.read(registry, p);
  return p;
}

}  // namespace thermomap
