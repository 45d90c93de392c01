#pragma once
// Velodyne VLP-16 simulator: fires the 16 lasers in the device's order and timing (2.304 us per laser,
// 55.296 us per firing sequence, 24 sequences per 1206-byte data packet), each firing at the rig pose of its
// own time, and emits real data packets (strongest return, factory bytes 0x37 0x22, top-of-hour us stamps)
// plus optional position packets. The exact simulated points are available for tests.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "thermomap/geometry/se3.h"
#include "thermomap/sim/scene.h"

namespace thermomap::sim {

struct LidarConfig {
  double rate_hz = 10.0;          // 5..20 Hz; azimuth step = rate * 360 * 55.296 us (0.2 deg at 10 Hz)
  double start_azimuth_deg = 0.0;
  bool range_noise = true;
  double range_noise_m = 0.02;    // Gaussian sigma
  double min_range_m = 0.4;
  double max_range_m = 100.0;
  bool grazing_dropout = true;    // returns lost at grazing incidence
  double grazing_cos_min = 0.08;  // below this cos(incidence) always lost; fades in up to 3x this
  bool motion_distortion = true;  // each firing at its own time (false: the whole sweep at its start time)
  bool position_packets = true;
  double position_rate_hz = 1.0;
  std::int64_t clock_origin_ns = 0;  // session clock at t = 0 (UNIX epoch ns), for stamps and top-of-hour
};

struct LidarPacket {
  std::vector<std::uint8_t> bytes;  // 1206 (data) or 512 (position)
  std::int64_t stamp_ns = 0;        // capture time on the session clock
  int port = 2368;
};

// One simulated return, exactly as fired (before the 2 mm quantisation of the packet).
struct SimLidarReturn {
  double time_s = 0;          // firing time of this laser
  int laser = 0;              // firing order index 0..15 (laser id in the packet)
  int ring = 0;               // ordered by elevation, 0 = lowest
  double azimuth_deg = 0;     // [0, 360)
  double elevation_deg = 0;
  double range_m = 0;         // measured (noisy) range from the beam origin; what the packet encodes, unquantised
  double true_range_m = 0;
  // Measured point in the LiDAR frame (beam vertical offset included) at the pose of its firing sequence (the 16
  // firings of one 55 us sequence share that pose).
  Vec3 point_lidar = Vec3::Zero();
  Vec3 point_world = Vec3::Zero();  // true surface point (a spurious return from steam or smoke: where it came from)
  int material = -1;          // -1: a spurious return from an obscurant (scene.h Obscurant)
  int object = -1;
  std::uint8_t reflectivity = 0;
};

class Vlp16Sim {
 public:
  Vlp16Sim(const Scene& scene, const LidarConfig& config, std::uint64_t seed);
  ~Vlp16Sim();
  Vlp16Sim(const Vlp16Sim&) = delete;
  Vlp16Sim& operator=(const Vlp16Sim&) = delete;

  // Emits every data packet whose first firing time lies in [t0_s, t1_s) (successive calls continue the
  // firing sequence, so call with adjoining intervals), plus position packets due in the interval.
  // T_world_lidar(t) is the sensor pose at time t. Returns appended to `truth` when given (zero returns omitted).
  void fire(double t0_s, double t1_s, const std::function<SE3(double)>& T_world_lidar,
            std::vector<LidarPacket>& packets, std::vector<SimLidarReturn>* truth = nullptr);

  // Device tables.
  static const std::array<double, 16>& elevationsDeg();  // by laser id (firing order): -15, 1, -13, 3, ...
  static const std::array<double, 16>& verticalOffsetsM();  // beam origin height per laser id (manual)
  static int ringOfLaser(int laser);
  static constexpr double kLaserPeriodUs = 2.304;
  static constexpr double kSequencePeriodUs = 55.296;
  static constexpr int kSequencesPerPacket = 24;

  const LidarConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap::sim
