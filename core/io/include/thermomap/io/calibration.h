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
  // The camera's response time (a microbolometer's thermal time constant): each image is the scene integrated
  // with an exponential of this time constant, so to first order it shows the scene this long before its stamp.
  // < 0: not given (YAML camera.time_constant_s absent); imageLagS() then assumes a typical value.
  double camera_time_constant_s = -1.0;
};

// A microbolometer's thermal time constant when the calibration does not give one (FLIR A65 / Tau2 / Boson class
// cores are specified at 8-12 ms).
constexpr double kTypicalBolometerTimeConstantS = 0.010;

// How long before its stamp an image shows the scene: the calibration's camera.time_constant_s; when absent, the
// typical bolometer's for a radiometric thermal camera and 0 for an 8-bit camera (a visible-light sensor).
inline double imageLagS(const RigCalibration& c) {
  if (c.camera_time_constant_s >= 0) return c.camera_time_constant_s;
  return c.radiometric ? kTypicalBolometerTimeConstantS : 0.0;
}

// Throw InputError naming the file and the key on any missing or malformed field.
RigCalibration loadCalibrationYaml(const std::string& path);
void saveCalibrationYaml(const RigCalibration& calib, const std::string& path);

}  // namespace thermomap
