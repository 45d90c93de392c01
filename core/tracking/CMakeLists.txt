# core/tracking: direct sparse tracking of raw thermal frames against LiDAR-depth keyframes, keyframe
# window refinement, depth sampling from LiDAR sweeps. Synchronous classes only (no threads: the local LiDAR map
# is built by a runner the engine passes in, Tracker::setBackgroundRunner).
thermomap_add_module(tracking
  SOURCES
    src/robust.cpp
    src/tracking_frame.cpp
    src/fixed_pattern.cpp
    src/lidar_icp.cpp
    src/joint_alignment.cpp
    src/nearest_plane_map.cpp
    src/ring_planes.cpp
    src/local_map_worker.cpp
    src/depth_sampler.cpp
    src/direct_aligner.cpp
    src/lidar_priors.cpp
    src/tracker.cpp
    src/tracker_lidar.cpp
    src/tracker_keyframes.cpp
  DEPS tm_io tm_geometry)

# The alignment kernel and sampling loops are written for the auto-vectoriser (see core/geometry).
set_source_files_properties(src/direct_aligner.cpp src/depth_sampler.cpp src/tracking_frame.cpp
  src/fixed_pattern.cpp
  PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Release>:-O3>")
