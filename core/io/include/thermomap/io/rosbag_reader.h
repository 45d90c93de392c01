#pragma once
// ROS1 bag reader (Debian's rosbag_storage; ROS and Boost headers stay in the .cpp).
//  sensor_msgs/Image (mono16, 16UC1, mono8; either byte order)   -> ThermalFrame
//  sensor_msgs/PointCloud2 (x y z [intensity] [ring] [time|t|timestamp]) -> LidarScan
//  velodyne_msgs/VelodyneScan (raw 1206-byte packets)            -> LidarScan via the shared ScanAssembler
// Messages come out in bag (record) time order; each carries its header stamp (the record time when the
// header stamp is zero).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "thermomap/io/types.h"
#include "thermomap/io/velodyne.h"

namespace thermomap {

struct RosbagOptions {
  // Empty: guessed from the message types (see RosbagReader::topics()). A named topic that is absent or of
  // an unsupported type is an InputError.
  std::string thermal_topic;
  std::string lidar_topic;
  bool read_thermal = true;
  bool read_lidar = true;
  // VelodyneScan decoding: force the model whatever the packets' factory byte says.
  std::optional<VelodyneModel> force_model;
};

struct RosbagTopicInfo {
  std::string topic;
  std::string datatype;   // e.g. "sensor_msgs/Image"
  std::string md5sum;
  std::uint64_t messages = 0;
  bool supported = false;  // a type this reader converts
  bool selected = false;   // chosen as the thermal or lidar stream
};

struct RosbagMessage {
  enum class Kind { Thermal, Lidar };
  Kind kind = Kind::Thermal;
  std::string topic;
  std::int64_t bag_time_ns = 0;  // record time in the bag
  ThermalFrame thermal;          // kind == Thermal
  LidarScan lidar;               // kind == Lidar
};

struct RosbagCounts {
  std::uint64_t thermal_frames = 0;
  std::uint64_t lidar_scans = 0;
  std::uint64_t lidar_points = 0;
  std::uint64_t velodyne_packets = 0;       // raw packets seen in VelodyneScan messages
  std::uint64_t malformed_packets = 0;      // VelodyneScan packets the decoder rejected
  std::uint64_t skipped_messages = 0;       // selected-topic messages that could not be converted
  std::string sensor;                       // from the decoder (VelodyneScan) or "PointCloud2"
  std::string return_mode;                  // VelodyneScan only
};

class RosbagReader {
 public:
  // Throws InputError naming the file if it is not a readable ROS1 bag, or if a requested topic is absent.
  RosbagReader(const std::string& path, const RosbagOptions& options = {});
  ~RosbagReader();
  RosbagReader(const RosbagReader&) = delete;
  RosbagReader& operator=(const RosbagReader&) = delete;

  std::vector<RosbagTopicInfo> topics() const;
  const std::string& thermalTopic() const;  // empty when none was found/selected
  const std::string& lidarTopic() const;
  double startTimeS() const;  // bag time range
  double endTimeS() const;

  // The next frame or scan in time order; false at the end. A malformed message is skipped and counted
  // (warnings() says why), never fatal.
  bool next(RosbagMessage& msg);

  const RosbagCounts& counts() const;
  const std::vector<std::string>& warnings() const;
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap
