#pragma once
// A simulated scene as KITTI would have recorded it (thermomap-cli simulate --format kitti): an HDL-64-like
// LiDAR (64 beams from +2 to -24.3 deg, 10 Hz, > 100 k points a sweep) and an 8-bit non-radiometric camera at
// 1226x370 with KITTI's intrinsics (613x185 with --fast), both at 10 Hz on the same clock. A sweep is cast at
// one pose, that of its frame (KITTI's .bin clouds carry no per-point time; the reader cannot deskew), and is
// ordered ring by ring from the top beam down, each ring one turn from the rear, like KITTI's files. Written in
// the odometry layout: sequences/00/{image_0, velodyne, calib.txt, times.txt} and poses/00.txt.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "thermomap/io/calibration.h"
#include "thermomap/io/types.h"
#include "thermomap/sim/session_sim.h"

namespace thermomap::sim {

struct Hdl64Config {
  int columns = 2250;            // firings per turn (0.16 deg)
  double min_range_m = 0.9;
  double max_range_m = 120.0;
  double range_noise_m = 0.02;   // Gaussian sigma; 0 = exact
  double grazing_cos_min = 0.05; // returns below this cos(incidence) are lost
  static const std::vector<double>& elevationsDeg();  // 64, top first
};

// One simulated frame of the KITTI output.
struct KittiSimFrame {
  double time_s = 0;              // from the first frame
  ThermalFrame image;             // 8-bit intensities (0..255) in counts
  std::vector<float> cloud;       // x, y, z, reflectance (0..1) per point, LiDAR frame, file order
  SE3 T_world_cam;                // truth
};

class KittiSim {
 public:
  explicit KittiSim(const SimOptions& options);
  ~KittiSim();
  KittiSim(const KittiSim&) = delete;
  KittiSim& operator=(const KittiSim&) = delete;

  std::size_t frameCount() const;
  // Frame k; call in increasing k (the camera's noise is a sequence).
  KittiSimFrame frame(std::size_t k);
  // Camera 0 intrinsics (rectified, no distortion), T_cam_lidar, radiometric = false.
  RigCalibration calibration() const;
  const SimSetup& setup() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes the odometry layout under out_dir (via out_dir.partial, renamed when complete).
SimResult writeKittiSession(const SimOptions& options, const std::string& out_dir);

}  // namespace thermomap::sim
