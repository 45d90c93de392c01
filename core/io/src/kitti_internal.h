#pragma once
// Shared by kitti.cpp (odometry layout, .bin clouds, the reader) and kitti_raw.cpp (raw layout).
#include <map>
#include <string>
#include <vector>

#include "thermomap/io/kitti.h"

namespace thermomap::kitti_detail {

struct Layout {
  KittiLayout layout = KittiLayout::Odometry;
  std::string dir;      // sequence or drive folder
  std::string camera;   // image folder name
  std::string image_dir, cloud_dir;
  RigCalibration calib;
  std::vector<KittiFrame> frames;
  std::vector<TumPose> gt;
  std::vector<std::string> notes;
};

// "KEY: v0 v1 ..." lines. Values that are not numbers (raw calib_time) leave the key with no numbers.
std::map<std::string, std::vector<double>> readKeyValues(const std::string& path);
// The numbers of `key`, which must be exactly `count` of them; InputError naming the file and the key.
std::vector<double> requireKey(const std::map<std::string, std::vector<double>>& kv, const std::string& path,
                               const std::string& key, std::size_t count, const std::string& meaning);
// Sorted files with the extension (".png", ".bin", ".txt") in dir.
std::vector<std::string> listFiles(const std::string& dir, const std::string& ext);
// Width and height of the first image; InputError naming it.
void imageSize(const std::string& png, int& width, int& height);
void requireSameCount(const std::string& what_a, std::size_t a, const std::string& what_b, std::size_t b);

void openOdometry(const std::string& seq_dir, Layout& out);
void openRaw(const std::string& drive_dir, Layout& out);

}  // namespace thermomap::kitti_detail
