#pragma once
// Whole synthetic sessions: scene + trajectory + thermal camera + VLP-16, written as a session folder
// (format v1) with ground truth, or as a ROS1 bag. Same seed and options give byte-identical output.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "thermomap/io/calibration.h"
#include "thermomap/sim/lidar_sim.h"
#include "thermomap/sim/scene.h"
#include "thermomap/sim/thermal_camera.h"
#include "thermomap/sim/trajectory.h"

namespace thermomap::sim {

struct SimOptions {
  std::string scene = "building-corridor";  // built-in scene name or path to a scene .yaml
  double duration_s = -1;                    // < 0: the scene's default
  std::uint64_t seed = 1;
  std::string profile = "day";               // "day" or "night"
  bool fast = false;                         // 320x256, 1 sample per pixel, short default duration (5 s)
  std::string format = "session";            // "session", "bag" or "kitti" (odometry layout, kitti_sim.h)
  std::vector<std::string> config_files;     // YAML merged over the scene, in order
  std::string config_yaml;                   // YAML text merged last
  int threads = 2;
  std::function<void(double fraction)> progress;  // optional
};

// Everything a simulation is made of, resolved from the scene YAML + profile + overrides. Tests of other
// modules use this to render frames and sweeps directly.
struct SimSetup {
  std::string scene_name;
  Scene scene;
  Trajectory trajectory;
  ThermalCameraConfig camera;
  LidarConfig lidar;
  SE3 T_cam_lidar;          // truth
  SE3 T_cam_lidar_nominal;  // perturbed starting guess recorded in calibration.yaml
  double duration_s = 60;
  std::int64_t clock_origin_ns = 0;
  std::uint64_t seed = 1;

  SE3 T_world_cam(double t) const { return trajectory.T_world_rig(t) * Trajectory::T_rig_cam(); }
  SE3 T_world_lidar(double t) const { return T_world_cam(t) * T_cam_lidar; }
  RigCalibration calibration() const;  // truth intrinsics/radiometry + T_cam_lidar, nominal as starting guess
};

// Resolves options into a setup (reads the YAML, builds the scene). Throws InputError naming the key.
SimSetup loadSimSetup(const SimOptions& options);

struct SimResult {
  std::string output;          // session folder or .bag file
  std::size_t frames = 0;
  std::size_t frozen_frames = 0;
  std::size_t lidar_packets = 0;
  std::size_t lidar_points = 0;
  double duration_s = 0;
  double path_length_m = 0;    // of the camera over the session
  double wall_s = 0;
};

// anomalies_truth.yaml of a setup: its planted anomalies (shape, area, area left visible, contrast, how long
// the trajectory over the setup's duration saw each within range_m) and the scene's other thermal features.
std::string plantedAnomaliesYaml(const SimSetup& setup, double range_m = 50.0);

// Simulates and writes the session into out_dir (a folder, or a .bag file path with format "bag").
SimResult simulateSession(const SimOptions& options, const std::string& out_dir);

// Built-in scenes (resources/scenes/*.yaml), sorted by name.
std::vector<std::string> builtinSceneNames();
// Path of a built-in scene's YAML, or of `name_or_path` itself when it is a file. Throws InputError.
std::string resolveScenePath(const std::string& name_or_path);
// The resources folder holding scenes/: the installed package's, else the source tree's (thermomap::resourceDir).
std::string resourceDir();

}  // namespace thermomap::sim
