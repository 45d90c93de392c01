# core/sim: synthetic scenes, thermal camera and VLP-16 simulators (Embree), synthetic sessions.
find_package(embree 3 REQUIRED)
find_package(yaml-cpp REQUIRED)

set(sim_sources
  src/mesh.cpp
  src/scene.cpp
  src/yaml_util.cpp
  src/scene_yaml.cpp
  src/scene_builders.cpp
  src/scene_lined_tunnel.cpp
  src/planted.cpp
  src/trajectory.cpp
  src/thermal_camera.cpp
  src/lidar_sim.cpp
  src/session_sim.cpp
  src/kitti_sim.cpp)

set(sim_private_deps embree yaml-cpp Threads::Threads tm_buildinfo)
# ROS1 bag output through core/io's thermomap_rosbag target (librosbag-storage-dev, no catkin CMake).
set(sim_have_bag OFF)
if(TARGET thermomap_rosbag AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/bag_output.cpp)
  set(sim_have_bag ON)
  list(APPEND sim_sources src/bag_output.cpp)
  list(APPEND sim_private_deps thermomap_rosbag)
endif()

thermomap_add_module(sim SOURCES ${sim_sources} DEPS tm_io tm_geometry PRIVATE_DEPS ${sim_private_deps})
if(sim_have_bag)
  target_compile_definitions(tm_sim PRIVATE THERMOMAP_HAVE_ROSBAG=1)
endif()
# Per-pixel shading loops: -O3 for the renderer (per source, nothing global).
set_source_files_properties(src/thermal_camera.cpp src/scene.cpp
  PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Release>:-O3>")
