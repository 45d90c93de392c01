#pragma once
// Rig trajectories. The rig (body) frame is x forward, y left, z up, with its origin at the thermal camera's
// optical centre. The camera (z forward, x right, y down) and the LiDAR (x forward, y left, z up) follow:
//   T_world_cam(t)   = T_world_rig(t) * T_rig_cam
//   T_world_lidar(t) = T_world_cam(t) * T_cam_lidar
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "thermomap/geometry/se3.h"

namespace thermomap::sim {

struct TrajectoryConfig {
  enum class Style { Handheld, Vehicle, Static };
  Style style = Style::Handheld;
  std::vector<Vec3> waypoints;  // path through the world (z = height of the camera); at least 2 unless Static
  bool closed = false;          // loop back to the first waypoint (and keep going round)
  double speed_mps = 1.2;       // nominal; Vehicle varies between speed_min_mps and speed_max_mps
  double speed_min_mps = 5.0;
  double speed_max_mps = 8.0;
  double corner_radius_m = 1.0;  // waypoint corners rounded with this radius
  // Hand-held: gait bob/sway and hand jitter (amplitudes).
  double gait_frequency_hz = 1.8;
  double gait_bob_m = 0.02;
  double gait_sway_m = 0.015;
  double jitter_rot_deg = 0.6;   // smooth random rotation jitter amplitude
  double jitter_frequency_hz = 0.7;
  double pitch_deg = 0.0;        // constant camera pitch (+ looks down)
  double yaw_offset_deg = 0.0;   // camera yaw relative to the direction of travel
  double pitch_follows_slope = 0.0;  // 0..1: the camera pitches with the path's slope (a walker on a ramp or stairs)
  SE3 static_pose;               // Style::Static: T_world_rig
  std::uint64_t seed = 1;        // jitter phases
};

class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(const TrajectoryConfig& config);

  SE3 T_world_rig(double t_s) const;
  double pathLengthM() const;       // one pass along the waypoints (closed: including the way back)
  // Time to cover the waypoint path once at the nominal speed profile.
  double lapTimeS() const;
  const TrajectoryConfig& config() const { return config_; }

  // Fixed axis change rig (x fwd, y left, z up) -> camera (z fwd, x right, y down).
  static SE3 T_rig_cam();

 private:
  double distanceAt(double t_s) const;
  SE3 poseAtDistance(double s) const;

  TrajectoryConfig config_;
  std::vector<Vec3> dense_;       // smoothed dense polyline
  std::vector<double> cum_;       // cumulative arc length
  std::vector<double> speed_t_;   // vehicle speed profile: time samples
  std::vector<double> speed_s_;   // distance at speed_t_
  std::array<double, 9> phases_{};  // jitter phases from the seed
};

// Default rig: LiDAR 10 cm above the camera, small mounting rotation; returns T_cam_lidar.
SE3 defaultTCamLidar();

}  // namespace thermomap::sim
