#pragma once
// `thermomap-cli info` for session folders and ROS1 bags (cmd_info.cpp dispatches here; .pcap is described
// there). Both return one JSON object with at least: kind (session|rosbag), sensor, return_mode,
// data_packets, position_packets, malformed_packets, scans, points, duration_s, thermal_frames, gps_fixes.
// Throw InputError naming the file and the problem when the input is not valid.
#include <nlohmann/json.hpp>
#include <string>

namespace thermomap::cli {

nlohmann::json describeSession(const std::string& dir);
nlohmann::json describeRosbag(const std::string& path);

}  // namespace thermomap::cli
