#pragma once
// Recorded input for the pipeline: a session folder (16-bit frames + lidar.pcap), a KITTI folder or a ROS1 bag, read as one
// time-ordered stream of frames and sweeps (a sweep is emitted when it is complete, at its end time).
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "thermomap/io/calibration.h"
#include "thermomap/io/session.h"
#include "thermomap/io/types.h"

namespace thermomap {

struct SensorItem {
  ThermalFramePtr frame;  // exactly one of the two is set
  LidarScanPtr scan;
};

class SensorSource {
 public:
  virtual ~SensorSource() = default;
  virtual bool next(SensorItem& item) = 0;
  virtual const RigCalibration& calibration() const = 0;
  virtual std::vector<TumPose> groundTruth() const { return {}; }  // camera poses, empty when none
  virtual std::size_t frameCount() const { return 0; }              // 0 when unknown
  virtual std::string description() const = 0;
  // What this input lacks, for the run report (e.g. "no per-point time: sweeps are not deskewed").
  virtual std::vector<std::string> notes() const { return {}; }
  // Parameter values this kind of input is tracked best with (name -> value, as for --set); the CLI and the
  // GUI apply each one the user did not set (--set, --config, preferences), and the run report lists them.
  virtual std::vector<std::pair<std::string, std::string>> parameterDefaults() const { return {}; }

  // A session folder, a KITTI folder (odometry root or sequence, raw drive; io/kitti.h) or a .bag file. For a bag the calibration comes from `calibration_yaml`, else from
  // <bag>.calibration.yaml, <bag without .bag>.calibration.yaml or calibration.yaml beside it (ground truth
  // likewise from <bag>.groundtruth.tum, ...). Throws InputError.
  static std::unique_ptr<SensorSource> open(const std::string& path, const std::string& calibration_yaml = "");
  // A bare Velodyne pcap with its folder of 16-bit frames (core/io frame_folder.h, docs/session-format.md).
  // Empty `frames_dir` / `calibration_yaml`: found as locatePcapFrames() says. Throws InputError naming the
  // files looked for, or the calibration whose camera size differs from the frames'.
  static std::unique_ptr<SensorSource> openPcapFrames(const std::string& pcap, const std::string& frames_dir = "",
                                                      const std::string& calibration_yaml = "");
  static bool rosbagSupported();
};

}  // namespace thermomap
