// Session folder and ROS bag summaries for `thermomap-cli info`.
#include "info_session.h"

#include <algorithm>
#include <filesystem>

#include "thermomap/io/pcap_reader.h"
#include "thermomap/io/rosbag_reader.h"
#include "thermomap/io/session.h"

namespace thermomap::cli {

nlohmann::json describeSession(const std::string& dir) {
  const SessionReader r(dir);
  const SessionInfo& info = r.info();
  nlohmann::json j;
  j["kind"] = "session";
  j["path"] = r.dir();
  j["name"] = info.name;
  j["format_version"] = info.format_version;

  // LiDAR: the packets as recorded, through the same pcap reader as a plain .pcap.
  PcapSummary s;
  s.sensor = "unknown";
  s.return_mode = "unknown";
  std::error_code ec;
  const auto pcap_size = std::filesystem::file_size(r.lidarPcapPath(), ec);
  if (!ec && pcap_size > 24) {  // more than the pcap file header: there are packets to summarise
    PcapReadOptions o;
    o.data_port = info.lidar_port;
    // Thermal stamps and pcap capture times share the session clock; anchor LiDAR times to it too, so the
    // duration below does not mix clocks (the sensor's own clock offset is reported separately).
    o.anchor_to_capture_clock = true;
    s = summarizePcap(r.lidarPcapPath(), o);
  }
  j["sensor"] = s.data_packets > 0 ? s.sensor : info.lidar_model;
  j["return_mode"] = s.return_mode;
  j["data_packets"] = s.data_packets;
  j["position_packets"] = s.position_packets;
  j["malformed_packets"] = s.malformed_packets;
  j["scans"] = s.scans;
  j["points"] = s.points;
  j["gps_fixes"] = s.gps_fixes;

  const auto& frames = r.frames();
  j["thermal_frames"] = frames.size();
  j["thermal_model"] = info.thermal_model;
  j["thermal_width"] = info.width;
  j["thermal_height"] = info.height;
  j["thermal_rate_hz"] = info.thermal_rate_hz;
  j["lidar_model"] = info.lidar_model;
  j["lidar_rate_hz"] = info.lidar_rate_hz;

  // Duration over both streams: first to last stamp of whichever started first / ended last.
  std::int64_t first = 0, last = 0;
  bool any = false;
  auto extend = [&](std::int64_t a, std::int64_t b) {
    if (!any) {
      first = a, last = b, any = true;
    } else {
      first = std::min(first, a), last = std::max(last, b);
    }
  };
  if (!frames.empty()) extend(frames.front().stamp_ns, frames.back().stamp_ns);
  if (s.data_packets > 0) extend(s.first_stamp_ns, s.last_stamp_ns);
  j["duration_s"] = any ? double(last - first) * 1e-9 : 0.0;
  j["thermal_duration_s"] = frames.size() > 1 ? double(frames.back().stamp_ns - frames.front().stamp_ns) * 1e-9 : 0.0;
  j["lidar_duration_s"] = s.duration_s;
  j["lidar_sensor_clock_offset_s"] = s.sensor_clock_offset_s;
  j["first_stamp_ns"] = first;
  j["last_stamp_ns"] = last;

  const RigCalibration& c = r.calibration();
  j["calibration"] = {{"fx", c.camera.fx},
                      {"fy", c.camera.fy},
                      {"cx", c.camera.cx},
                      {"cy", c.camera.cy},
                      {"distortion", c.camera.hasDistortion()},
                      {"radiometry", c.radiometry.mode == Radiometry::Mode::Planck ? "planck" : "temperature_linear"},
                      {"time_offset_s", c.time_offset_s},
                      {"image_lag_s", imageLagS(c)},
                      {"image_lag_from", c.camera_time_constant_s >= 0 ? "camera.time_constant_s" : "assumed"},
                      {"has_nominal_extrinsics", c.has_nominal}};
  j["groundtruth_poses"] = r.hasGroundTruth() ? r.groundTruth().size() : 0;
  j["warnings"] = s.warnings;
  return j;
}

nlohmann::json describeRosbag(const std::string& path) {
  RosbagReader r(path);
  RosbagMessage m;
  while (r.next(m)) {
  }
  const RosbagCounts& c = r.counts();
  nlohmann::json j;
  j["kind"] = "rosbag";
  j["path"] = path;
  j["sensor"] = c.sensor.empty() ? std::string("unknown") : c.sensor;
  j["return_mode"] = c.return_mode.empty() ? std::string("unknown") : c.return_mode;
  // Well-formed raw packets inside velodyne_msgs/VelodyneScan messages (as data_packets of a pcap).
  j["data_packets"] = c.velodyne_packets - c.malformed_packets;
  j["position_packets"] = 0;               // VelodyneScan carries data packets only
  j["malformed_packets"] = c.malformed_packets;
  j["scans"] = c.lidar_scans;
  j["points"] = c.lidar_points;
  j["duration_s"] = r.endTimeS() - r.startTimeS();
  j["thermal_frames"] = c.thermal_frames;
  j["gps_fixes"] = 0;
  j["thermal_topic"] = r.thermalTopic();
  j["lidar_topic"] = r.lidarTopic();
  j["skipped_messages"] = c.skipped_messages;
  nlohmann::json topics = nlohmann::json::array();
  for (const auto& t : r.topics())
    topics.push_back({{"topic", t.topic}, {"type", t.datatype}, {"messages", t.messages}, {"selected", t.selected}});
  j["topics"] = topics;
  j["warnings"] = r.warnings();
  return j;
}

}  // namespace thermomap::cli
