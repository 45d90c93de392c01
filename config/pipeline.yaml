# ThermoMap pipeline parameters (thermomap-cli run --print-config)
tracking:
  # pyramid levels of the raw-count image (coarse to fine alignment) (int [1, 6])
  pyramid_levels: 4
  # Gauss-Newton iterations per pyramid level (int [1, 100])
  max_iterations: 6
  # degrees of freedom nu of the t-distribution weights (double [1, 100])
  t_dof: 5
  # pose step norm below which a level has converged (double [1e-09, 0.01])
  convergence_eps: 1e-05
  # coarsest pyramid level of frame tracking (-1: the coarsest built) (int [-1, 8])
  coarsest_level: -1
  # t dof of a first, nearly quadratic pass at the finest level (<= t_dof: off) (double [0, 1000000])
  finest_gnc_nu: 100
  # iterations of the first, nearly quadratic pass at the finest level (int [1, 100])
  finest_gnc_iterations: 4
  # pyramid level (above the finest) of the nearly quadratic pass (int [0, 8])
  gnc_level: 0
  # warp the 8-pixel pattern into the target with the motion's local affine map (off: DSO's fixed offsets) (bool)
  warp_pattern: true
  # solve the affine brightness (a, b) alternately with the pose (bool)
  affine: true
  # counts^2 pulling the gain a towards 1 in low-contrast scenes (double [0, 1000000000])
  affine_gain_prior: 400
  # keyframes in the window refinement of the current pose (1 = off) (int [1, 10])
  window_size: 2
  # coarsest pyramid level used by the window refinement (int [0, 5])
  refine_coarsest_level: 0
  # iterations per level of the window refinement (int [1, 50])
  refine_iterations: 3
  # move each LiDAR point to the image time with the estimated motion (bool)
  deskew: true
  # estimate each pose when the image was effectively exposed, the camera's time constant before its stamp
  # (calibration camera.time_constant_s; 0.010 s for a thermal camera without it), and report it moved on to the stamp (bool)
  image_lag_compensation: true
  # weight of the previous velocity in the constant-velocity motion model (double [0, 0.95])
  velocity_smoothing: 0.25
  # estimate the camera's fixed-pattern noise from the moving image and remove it before tracking (bool)
  fixed_pattern: false
  # updates averaged by the fixed-pattern estimate once warm (double [1, 1000000])
  fixed_pattern_time_constant: 300
  # image motion (px) between two fixed-pattern updates (double [0, 1000])
  fixed_pattern_min_motion_px: 2
  # align each new LiDAR sweep to the keyframe's sweep (point to plane) and use it as a prior (bool)
  lidar_alignment: false
  # scale of the LiDAR alignment's information in the photometric alignment (double [0, 1000000])
  lidar_weight: 1
  # with lidar_alignment: a frame the image cannot track takes its pose from the LiDAR and the motion model (bool)
  lidar_fallback: true
  # with lidar_fallback: the LiDAR carries a frame by a 6-DOF scan-to-local-map point-to-plane ICP (false: sweep to keyframe sweep, height/pitch/roll held) (bool)
  lidar_scan_to_map: true
  # with lidar_scan_to_map: an image alignment with less information than this fraction of the recent clear frames' is a blackout (steam, smoke): the LiDAR carries its keyframe; with tracking.joint only where the sweep leaves a direction unobserved (0 = off) (double [0, 1])
  blackout_info_ratio: 0.3
  # with tracking.joint and blackout_info_ratio: a blackout only after this many frames in a row below the ratio (a shorter dip keeps the joint pose) (int [1, 1000])
  blackout_min_frames: 1
  # with lidar_scan_to_map: while the LiDAR carries the frames, the local map is its last this many sweeps at their solved poses, rebuilt at each sweep (0 = the recent keyframes' sweeps only) (int [0, 100])
  lidar_map_sweeps: 15
  # with lidar_map_sweeps: the carried frames keep the recent keyframes' map while it holds 5 sweeps and an image-tracked keyframe (unless the sweep is degenerate), the carried sweeps' map after (bool)
  lidar_map_anchor: true
  # with lidar_scan_to_map: directions whose point-to-plane information is below this fraction of the strongest's (rotations at the points' range) follow the motion model alone (0 = none) (double [0, 1])
  lidar_degeneracy_ratio: 0.001
  # with lidar_scan_to_map: only sweep points on a surface (within 4 m a ring-to-ring plane, farther continued along the ring on both sides): no spurious near returns from steam or smoke (bool)
  lidar_surface_points: true
  # with lidar_surface_points: within 4 m too, a point is on a surface when its same-ring neighbours continue it on both sides (else: when its ring-to-ring normals agree); not in steam or smoke: it lets a cloud's returns through (docs/tracking-joint-2.md, session 14) (bool)
  lidar_surface_near_continuity: false
  # with lidar_fallback: a keyframe whose depth points are less than this fraction coherent gradient (the rest fixed pattern) is tracked by the LiDAR (0 = off) (double [0, 1])
  lidar_textureless_ratio: 0.2
  # textureless test where the last sweep left a direction to the motion model (a tunnel's axis): this lower ratio (the LiDAR cannot carry that direction; >= lidar_textureless_ratio: the same test) (double [0, 1])
  lidar_textureless_blind_ratio: 0.1
  # textureless test: the keyframe's fixed-pattern points fill more than this fraction of the grid cells (double [0, 1])
  lidar_pattern_cells: 0.35
  # joint alignment: the sweep's point-to-plane residuals against a local LiDAR map in the image solve (bool)
  joint: true
  # joint alignment: keyframe sweeps in the local LiDAR map (int [1, 50])
  joint_map_keyframes: 10
  # joint alignment: sweep points per frame (evenly subsampled) (int [50, 100000])
  joint_max_points: 1000
  # joint alignment: scale of the point-to-plane information against the photometric (double [0, 1000000])
  joint_geometric_weight: 1
  # joint alignment: scale of the photometric term (0: the LiDAR alone, for comparisons) (double [0, 1000000])
  joint_photometric_weight: 1
  # joint alignment: a sweep point farther than this from its map plane is not matched (double [0.01, 5])
  joint_max_distance_m: 0.3
  # joint alignment: a direction below this fraction of a term's largest eigenvalue is degenerate for it and handed to the other term (0 = off) (double [0, 1])
  joint_degeneracy_ratio: 0.1
  # joint alignment: remove the image's degenerate directions from it too (else only the LiDAR's) (bool)
  joint_hand_photometric: false
  # joint alignment: coarsest pyramid level that has the point-to-plane term (int [0, 10])
  joint_coarsest_level: 1
  # joint alignment: frames of a textureless keyframe aligned by the sweep against the local map alone (else by the LiDAR fallback) (bool)
  joint_textureless: false
  # joint alignment: length that scales rotations against translations in the degeneracy test (double [0.01, 100])
  joint_degeneracy_length_m: 2
  # joint alignment: that length is at least the rms range of the matched sweep points (bool)
  joint_degeneracy_length_from_range: true
  # joint alignment: the sweep's floor and ceiling fitted across its rings, matched to the local map's (bool)
  joint_ring_planes: true
  # joint alignment: the floor and ceiling planes also in the joint solve of textured frames (else only in the frames the LiDAR carries) (bool)
  joint_ring_planes_textured: false
  # joint alignment: sd of the floor / ceiling planes' height in a LiDAR-carried frame (against the last frame's, held at 5 mm) (double [0.0001, 10])
  joint_plane_sigma_m: 0.01
  # joint alignment: sd of their pitch and roll (against the last frame's, held at 0.1 deg) (double [0.001, 90])
  joint_plane_sigma_deg: 0.2
  # joint alignment: query points taken from each of the sweep's floor and ceiling planes (int [1, 100000])
  joint_plane_points: 150
  # joint alignment: the local map is built on a worker thread and used from this many frames after its keyframe (0: built in the tracking thread; 1 gives the same poses as 0) (int [0, 10])
  joint_map_lag_frames: 1
  # joint alignment: a local map not ready at its frame may be this many frames late, the tracker going on with the last map meanwhile instead of waiting (0: it waits, and the poses never depend on timing) (int [0, 100000])
  joint_map_max_late_frames: 0
  # joint alignment: the local map as a scan-to-local-map ICP has it (nearest neighbours, normals from their neighbourhood; else voxel planes), and a textureless keyframe's frames aligned by it alone (bool)
  joint_nearest_map: true
  # joint alignment, nearest map: the local map downsampled to one point per voxel of this size (double [0.02, 5])
  joint_nn_voxel_m: 0.25
  # joint alignment, nearest map: neighbourhood radius of a map point's normal (double [0.05, 10])
  joint_nn_normal_radius_m: 1
  # joint alignment, nearest map: at most this many neighbours for a map point's normal (int [3, 1000])
  joint_nn_normal_max_nn: 20
  # joint alignment, nearest map: a sweep point's nearest map point must be this close (double [0.01, 5])
  joint_nn_radius_m: 0.3
  # joint alignment, nearest map: the sweep's query points, the centroid of each voxel of this size (double [0.01, 5])
  joint_query_voxel_m: 0.25
  # joint alignment, nearest map: at most this many query points per sweep (evenly subsampled) (int [50, 100000])
  joint_nn_max_points: 1000
  # joint alignment: floor of the point-to-plane residuals' robust scale (Tukey cut-off 4.685 x it) (double [0.0001, 1])
  joint_min_sigma_m: 0.01
  # joint alignment: floor of the point-to-plane Tukey cut-off, apart from the scale (0 = 4.685 x the scale alone) (double [0, 5])
  joint_tukey_min_m: 0
  # joint alignment: the same floor in the sweep-only solves of LiDAR-carried frames (double [0, 5])
  joint_geometry_only_tukey_min_m: 0
  # joint alignment: the same floor in a NUC freeze's sweep-only solve (double [0, 5])
  joint_freeze_tukey_min_m: 0
  # joint alignment: the sweep-only solve of a LiDAR-carried frame starts with a pass whose Tukey cut-off is at least this, then refines with the usual one: the height comes back from an off prediction (0 = no first pass) (double [0, 5])
  joint_geometry_only_wide_m: 0.15
  # joint alignment: ceiling of the angular-rate uncertainty (deg/s; the rate's recent frame-to-frame change) of moving the sweep from its middle to the frame, added to the point-to-plane term's rotation covariance (0 = off) (double [0, 1000])
  joint_transport_sigma_degps: 0
  # joint alignment: the transport cap applies in a rotation direction in proportion to the image's rotation information there over this times the capped sweep's, fully at or above it (0 = no guard) (double [0, 1000])
  joint_transport_guard: 1
  # joint alignment: the sweep constrains the pose at its middle time, interpolated between the previous frame's pose and this one's (where the middle is at least joint_interp_min_s of the way), instead of being moved to the frame by the motion model (bool)
  joint_sweep_interpolation: true
  # joint alignment, sweep interpolation: the least fraction s = (t_mid - t_prev) / (t_cur - t_prev) of the way from the previous frame to this one at which the sweep's middle is interpolated (double [0.01, 100])
  joint_interp_min_s: 0.5
  # joint alignment, sweep interpolation: the largest such fraction (above 1: extrapolated, the sweep's middle after this frame) (double [0.01, 100])
  joint_interp_max_s: 4
  # joint alignment, nearest map: iterations of the LiDAR-only (textureless) alignment (int [1, 100])
  joint_icp_iterations: 15
  # LiDAR alignment: voxel of the fine plane grid (double [0.05, 10])
  icp_fine_voxel_m: 0.5
  # LiDAR alignment: voxel of the coarse plane grid (double [0.1, 20])
  icp_coarse_voxel_m: 1.5
  # velocity uncertainty of the constant-velocity prior in the alignment (0 = off) (double [0, 100])
  motion_prior_sigma_mps: 0
  # angular-rate uncertainty of the constant-velocity prior in the alignment (0 = off) (double [0, 1000])
  motion_prior_sigma_degps: 0
depth:
  # nearest usable depth (double [0.05, 10])
  min_depth_m: 0.3
  # farthest usable depth (double [1, 500])
  max_depth_m: 80
  # sampling grid cell (one point per cell, strongest gradient) (int [2, 128])
  grid_cell_px: 16
  # depth points per keyframe (int [20, 20000])
  max_points: 1200
  # minimum raw-count gradient (counts/px) of a sampled point (double [0, 1000])
  min_gradient: 2
  # score points by their 3x3 mean gradient, which cancels the per-pixel fixed pattern (off: mean magnitude) (bool)
  coherent_gradient: false
  # z-buffer cell for removing points hidden by camera/LiDAR parallax (int [1, 32])
  zbuffer_cell_px: 4
  # relative depth margin behind the nearest point in the cell neighbourhood (double [0, 10])
  occlusion_rel: 0.08
  # absolute depth margin of the occlusion test (double [0, 10])
  occlusion_abs_m: 0.15
  # reject a point with a farther return in its neighbourhood beyond (1+rel) z + abs (-1 = keep) (double [-1, 10])
  silhouette_rel: -1
  # absolute margin of the silhouette test (double [0, 10])
  silhouette_abs_m: 0.3
keyframe:
  # new keyframe when fewer of the keyframe's points are visible (double [0, 1])
  min_visible_ratio: 0.7
  # new keyframe after this translation (double [0.01, 100])
  max_translation_m: 1.5
  # new keyframe after this translation relative to the keyframe's median depth (double [0.001, 10])
  max_translation_rel: 0.12
  # new keyframe after this rotation (double [0.1, 180])
  max_rotation_deg: 7
  # fewest depth points a keyframe may have (int [5, 10000])
  min_points: 40
robust:
  # a frame whose mean |count change| is at most this repeats the last one (NUC) and is skipped (double [0, 100])
  frozen_max_mean_diff: 0.02
  # tracking fails when fewer keyframe points project into the frame (double [0, 1])
  fail_min_valid_ratio: 0.15
  # tracking fails when fewer keyframe points than this project into the frame (int [0, 100000])
  fail_min_valid_points: 0
  # tracking fails when fewer residuals are inliers (3 sigma of good frames) (double [0, 1])
  fail_min_inlier_ratio: 0.45
  # tracking fails when the residual scale exceeds this multiple of the running scale (double [1, 1000])
  fail_max_sigma_factor: 5
  # tracking fails when the normalised Hessian is worse conditioned (double [10, 1e+20])
  fail_max_condition: 10000000
  # tracking fails when the pose is farther than this from the motion model's prediction (double [0.01, 1000000])
  fail_max_deviation_m: 2
  # tracking fails when the brightness gain a leaves [1/x, x] (double [1.01, 100])
  fail_max_gain: 1.6
  # consecutive lost frames before tracking restarts from a new keyframe (int [1, 1000])
  reinit_after_lost: 3
  # rotation step of the grid of starting poses tried when tracking fails (double [0.1, 45])
  recovery_grid_step_deg: 6
  # grid steps per side and axis (yaw, pitch); 0 = no grid (int [0, 20])
  recovery_grid_steps: 4
sync:
  # a sweep serves a frame when its mid time is this close (double [0.001, 1])
  lidar_max_dt_s: 0.06
  # stream time a frame waits for its sweep before going without (double [0, 5])
  max_wait_s: 0.25
engine:
  # run loop closing in the mapping thread (bool)
  loop_closure: false
  # capacity of the queue from tracking to mapping (int [1, 10000])
  keyframe_queue: 32
  # capacity of the queue from the reader to tracking (int [1, 10000])
  input_queue: 64
