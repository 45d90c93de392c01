#pragma once
// The rig calibration as stored in a session's calibration.yaml (see docs/session-format.md).
#include <string>

#include "thermomap/geometry/camera.h"
#include "thermomap/geometry/radiometry.h"
#include "thermomap/geometry/se3.h"
#include "thermomap/io/types.h"  // InputError, thrown by the loaders

namespace thermomap {

struct RigCalibration {
  PinholeRadTan camera;
  Radiometry radiometry;
  SE3 T_cam_lidar;               // maps LiDAR-frame points into the camera frame
  bool has_nominal = false;
  SE3 T_cam_lidar_nominal;       // a starting guess (e.g. from the rig drawing); calibrate refines it
  double time_offset_s = 0.0;    // t_lidar = t_camera + time_offset_s
  // false: an 8-bit non-radiometric camera (KITTI's, a mono8 bag): the counts are intensities 0..255, tracking
  // and map colouring use them as they are, and every temperature feature is off. YAML: radiometry.radiometric.
  bool radiometric = true;
};

// Throw InputError naming the file and the key on any missing or malformed field.
RigCalibration loadCalibrationYaml(const std::string& path);
void saveCalibrationYaml(const RigCalibration& calib, const std::string& path);

}  // namespace thermomap
