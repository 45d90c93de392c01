#pragma once
// KITTI folders as recorded input (docs/session-format.md, "KITTI folders"):
//  - the odometry layout: ROOT/sequences/NN/{image_0..3/NNNNNN.png, velodyne/NNNNNN.bin, calib.txt, times.txt},
//    ground truth in ROOT/poses/NN.txt when present. The path may be ROOT (with one sequence) or the sequence;
//  - the raw layout: a drive folder with image_0X/{data/*.png, timestamps.txt}, velodyne_points/{data/*.bin,
//    timestamps.txt}, oxts/data/*.txt (ground truth), and calib_cam_to_cam.txt / calib_velo_to_cam.txt
//    (/ calib_imu_to_velo.txt) in the drive folder or its parent (the date folder).
// Images are 8-bit grey or colour PNG (colour is converted to grey): the camera is non-radiometric
// (RigCalibration::radiometric = false). Velodyne .bin files are float32 x, y, z, reflectance without per-point
// time, so every point of a sweep carries the sweep's stamp (no deskew). Rings are recovered from the point
// order (each ring one full turn), else from the elevation.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "thermomap/io/calibration.h"
#include "thermomap/io/session.h"
#include "thermomap/io/types.h"

namespace thermomap {

enum class KittiLayout { Odometry, Raw };

struct KittiFrame {
  std::int64_t stamp_ns = 0;        // camera time (odometry: times.txt; raw: image_0X/timestamps.txt)
  std::int64_t scan_stamp_ns = 0;   // sweep time (odometry: the same; raw: velodyne_points/timestamps.txt)
  std::string image;                // absolute paths
  std::string cloud;
};

class KittiReader {
 public:
  // Finds the layout under `path` and validates it: calibration present and complete, frame counts equal
  // between the images, the clouds and the time stamps (and the ground truth when present). Throws InputError
  // naming the missing file or field and what was expected.
  explicit KittiReader(const std::string& path);
  ~KittiReader();
  KittiReader(const KittiReader&) = delete;
  KittiReader& operator=(const KittiReader&) = delete;

  // True when `path` is laid out like a KITTI odometry root, sequence or raw drive (not a session folder).
  static bool looksLikeKitti(const std::string& path);

  KittiLayout layout() const;
  const std::string& dir() const;      // the sequence or drive folder
  const std::string& camera() const;   // "image_0", "image_02", ...
  const RigCalibration& calibration() const;
  const std::vector<KittiFrame>& frames() const;
  ThermalFrame readFrame(std::size_t i) const;  // 8-bit intensities in counts; InputError naming the file
  LidarScan readScan(std::size_t i) const;      // InputError naming the file (and the offset)
  bool hasGroundTruth() const;
  std::vector<TumPose> groundTruth() const;     // poses of the camera used, in its first frame, at frame stamps
  const std::vector<std::string>& notes() const;  // what this input lacks (for the run report)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One KITTI velodyne .bin (float32 x, y, z, reflectance in 0..1, little-endian). Every point gets `stamp_ns`;
// intensity = 255 * reflectance. Throws InputError naming the file when its size is not a multiple of 16 bytes
// (with the offset of the truncated point) or a coordinate is not finite (with its offset).
LidarScan readKittiVelodyneBin(const std::string& path, std::int64_t stamp_ns, std::uint64_t index = 0);
// The same from x, y, z, reflectance floats in memory (e.g. the simulator's sweeps).
LidarScan kittiScan(const std::vector<float>& xyzr, std::int64_t stamp_ns, std::uint64_t index = 0);
// Writes one .bin (x, y, z, reflectance 0..1 per point); InputError naming the file when it cannot be written.
void writeKittiVelodyneBin(const std::string& path, const std::vector<float>& xyzr);

}  // namespace thermomap
