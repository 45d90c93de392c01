#pragma once
// Session format v1: a folder with session.yaml, thermal/ (16-bit PNG frames + frames.csv),
// lidar.pcap, calibration.yaml and optional groundtruth.tum. See docs/session-format.md.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "thermomap/io/calibration.h"
#include "thermomap/io/types.h"

namespace thermomap {

struct SessionInfo {
  int format_version = 1;
  std::string name;
  std::string thermal_model = "FLIR A65";
  std::string lidar_model = "VLP-16";
  int width = 640, height = 512;
  double thermal_rate_hz = 30.0;
  double lidar_rate_hz = 10.0;
  int lidar_port = 2368;
  std::string created_by = "thermomap";
};

struct FrameIndexEntry {
  std::uint64_t index = 0;
  std::int64_t stamp_ns = 0;
  std::string file;  // relative to thermal/
};

struct TumPose {
  double stamp_s = 0;
  double tx = 0, ty = 0, tz = 0, qx = 0, qy = 0, qz = 0, qw = 1;
};
// A pose as a TUM row (translation, then the rotation's unit quaternion).
TumPose tumPose(double stamp_s, const SE3& T);

class SessionReader {
 public:
  // Validates session.yaml, frames.csv and the presence of the streams; throws InputError.
  explicit SessionReader(const std::string& dir);
  ~SessionReader();
  SessionReader(const SessionReader&) = delete;
  SessionReader& operator=(const SessionReader&) = delete;

  const SessionInfo& info() const;
  const RigCalibration& calibration() const;
  const std::string& dir() const;
  const std::vector<FrameIndexEntry>& frames() const;
  ThermalFrame readFrame(std::size_t i) const;   // throws InputError naming the file
  std::string lidarPcapPath() const;              // dir/lidar.pcap
  bool hasGroundTruth() const;
  std::vector<TumPose> groundTruth() const;       // groundtruth.tum

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes into dir + ".partial" and renames to dir in finish(); an unfinished writer leaves no folder that
// looks complete.
class SessionWriter {
 public:
  SessionWriter(const std::string& dir, const SessionInfo& info, const RigCalibration& calib);
  ~SessionWriter();  // without finish(): the .partial folder stays, the target is untouched
  SessionWriter(const SessionWriter&) = delete;
  SessionWriter& operator=(const SessionWriter&) = delete;

  void addFrame(const ThermalFrame& frame);
  // Raw UDP payload of one LiDAR packet with its capture time; written to lidar.pcap as Ethernet/IPv4/UDP.
  void addLidarPacket(const std::uint8_t* payload, std::size_t size, std::int64_t stamp_ns, int dst_port);
  void setGroundTruth(const std::vector<TumPose>& camera_poses, const std::string& file = "groundtruth.tum");
  // Extra file written verbatim into the session (e.g. groundtruth_lidar.tum).
  void addTextFile(const std::string& relative_path, const std::string& content);
  void finish();
  // Hands frames.csv and lidar.pcap to the kernel, so a killed recorder leaves every frame and packet written
  // so far in the .partial folder; throws InputError (disk full).
  void flush();
  const std::string& stagingDir() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

std::vector<TumPose> readTum(const std::string& path);
void writeTum(const std::string& path, const std::vector<TumPose>& poses);

}  // namespace thermomap
