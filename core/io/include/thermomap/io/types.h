#pragma once
// The engine's sensor data types. Every source (session folder, ROS bag, pcap, live GigE camera,
// live UDP LiDAR, simulator) produces these same types; the pipeline never knows which fed it.
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace thermomap {

// A raw thermal frame: 14/16-bit counts exactly as the camera delivered them.
struct ThermalFrame {
  std::int64_t stamp_ns = 0;   // on the session clock
  std::uint64_t index = 0;     // position in the stream
  int width = 0, height = 0;
  std::vector<std::uint16_t> counts;  // row-major, width * height

  std::uint16_t at(int x, int y) const { return counts[std::size_t(y) * width + x]; }
  bool empty() const { return counts.empty(); }
};
using ThermalFramePtr = std::shared_ptr<const ThermalFrame>;

// One LiDAR return in the sensor frame (x forward, y left, z up for Velodyne).
struct LidarPoint {
  float x = 0, y = 0, z = 0;
  float range_m = 0;
  float azimuth_deg = 0;    // interpolated per firing, [0, 360)
  float intensity = 0;      // calibrated reflectivity 0..255
  std::uint16_t ring = 0;   // laser index ordered by elevation, 0 = lowest
  std::uint8_t return_index = 0;  // 0 = strongest/only, 1 = last (dual mode second return)
  std::int64_t stamp_ns = 0;      // firing time of this point on the session clock
};

// One rotation of the spinning LiDAR.
struct LidarScan {
  std::int64_t stamp_ns = 0;      // time of the first firing
  std::int64_t end_stamp_ns = 0;  // time of the last firing
  std::uint64_t index = 0;
  std::string sensor;             // "VLP-16", "VLP-32C", "HDL-32E"
  std::vector<LidarPoint> points;
};
using LidarScanPtr = std::shared_ptr<const LidarScan>;

// Boundary error: bad files, packets, devices, user input. The message names the file, the offset or
// field, and what was expected.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace thermomap
