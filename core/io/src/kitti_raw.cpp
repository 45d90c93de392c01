// KITTI raw layout (a synced + rectified drive): image_0X/data, velodyne_points/data, oxts/data, and the
// calibration files of the date folder. Ground truth from the OXTS GPS/IMU as the KITTI devkit's
// convertOxtsToPose does (Mercator with the first latitude's scale, R = Rz(yaw) Ry(pitch) Rx(roll)), moved to the
// camera with calib_imu_to_velo.txt and calib_velo_to_cam.txt.
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "kitti_internal.h"

namespace fs = std::filesystem;

namespace thermomap::kitti_detail {
namespace {

// "2011-09-26 13:02:25.964389445" (UTC) -> ns since the epoch.
std::int64_t parseStamp(const std::string& line, const std::string& path, std::size_t line_no) {
  int Y, M, D, h, m;
  char frac[32] = {0};
  int s;
  if (std::sscanf(line.c_str(), "%d-%d-%d %d:%d:%d.%31[0-9]", &Y, &M, &D, &h, &m, &s, frac) < 6)
    throw InputError(path + ": line " + std::to_string(line_no) + " '" + line +
                     "': expected a time stamp YYYY-MM-DD HH:MM:SS.fffffffff");
  std::tm tm{};
  tm.tm_year = Y - 1900;
  tm.tm_mon = M - 1;
  tm.tm_mday = D;
  tm.tm_hour = h;
  tm.tm_min = m;
  tm.tm_sec = s;
  const std::int64_t secs = std::int64_t(timegm(&tm));
  std::string f(frac);
  f.resize(9, '0');
  return secs * 1000000000LL + std::stoll(f);
}

std::vector<std::int64_t> readStamps(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": missing; expected one time stamp per frame");
  std::vector<std::int64_t> out;
  std::string line;
  std::size_t n = 0;
  while (std::getline(f, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    out.push_back(parseStamp(line, path, n));
  }
  return out;
}

SE3 fromRT(const std::vector<double>& R9, const std::vector<double>& T3) {
  Mat3 R;
  R << R9[0], R9[1], R9[2], R9[3], R9[4], R9[5], R9[6], R9[7], R9[8];
  return SE3(SO3(R), Vec3(T3[0], T3[1], T3[2]));
}

std::string findCalib(const fs::path& drive, const std::string& name) {
  for (const fs::path& d : {drive, drive.parent_path()})
    if (fs::exists(d / name)) return (d / name).string();
  return "";
}

}  // namespace

void openRaw(const std::string& drive_s, Layout& L) {
  const fs::path drive(drive_s);
  L.layout = KittiLayout::Raw;
  L.dir = drive_s;
  int cam = -1;
  for (int k : {0, 2, 1, 3})
    if (fs::is_directory(drive / ("image_0" + std::to_string(k)) / "data")) {
      cam = k;
      break;
    }
  if (cam < 0) throw InputError(drive_s + ": no image_00/data (or image_01..03/data) folder of camera images");
  L.camera = "image_0" + std::to_string(cam);
  L.image_dir = (drive / L.camera / "data").string();
  L.cloud_dir = (drive / "velodyne_points" / "data").string();
  if (!fs::is_directory(L.cloud_dir)) throw InputError(L.cloud_dir + ": missing (KITTI raw velodyne_points/data/*.bin)");

  const std::string c2c = findCalib(drive, "calib_cam_to_cam.txt"), v2c = findCalib(drive, "calib_velo_to_cam.txt");
  if (c2c.empty())
    throw InputError(drive_s + ": calib_cam_to_cam.txt missing (looked in " + drive_s + " and " +
                     drive.parent_path().string() + "); expected P_rect_0X and R_rect_00");
  if (v2c.empty())
    throw InputError(drive_s + ": calib_velo_to_cam.txt missing (looked in " + drive_s + " and " +
                     drive.parent_path().string() + "); expected R and T (velodyne to camera 0)");
  const auto cc = readKeyValues(c2c);
  const auto vc = readKeyValues(v2c);
  const std::string id = "0" + std::to_string(cam);
  const std::vector<double> P = requireKey(cc, c2c, "P_rect_" + id, 12, "3x4 rectified projection of camera " + id);
  const std::vector<double> Rr = requireKey(cc, c2c, "R_rect_00", 9, "rectifying rotation of camera 00");
  const SE3 T_cam0_velo = fromRT(requireKey(vc, v2c, "R", 9, "rotation velodyne to camera 0, row-major"),
                                 requireKey(vc, v2c, "T", 3, "translation velodyne to camera 0, metres"));
  auto& K = L.calib.camera;
  K.fx = P[0];
  K.fy = P[5];
  K.cx = P[2];
  K.cy = P[6];
  Mat3 Km;
  Km << P[0], P[1], P[2], P[4], P[5], P[6], P[8], P[9], P[10];
  const SE3 T_cam_rect0(SO3(), Km.inverse() * Vec3(P[3], P[7], P[11]));
  Mat3 R_rect;
  R_rect << Rr[0], Rr[1], Rr[2], Rr[3], Rr[4], Rr[5], Rr[6], Rr[7], Rr[8];
  const SE3 T_cam_velo = T_cam_rect0 * SE3(SO3(R_rect), Vec3::Zero()) * T_cam0_velo;
  L.calib.T_cam_lidar = T_cam_velo;
  L.calib.radiometric = false;
  // No radiometry: 1 "kelvin" per count, so the map's values are the 8-bit intensities (coloured as such).
  L.calib.radiometry.mode = Radiometry::Mode::TemperatureLinear;
  L.calib.radiometry.kelvin_per_count = 1.0;
  L.calib.radiometry.offset_k = 0.0;

  const std::string img_ts = (drive / L.camera / "timestamps.txt").string();
  const std::string velo_ts = (drive / "velodyne_points" / "timestamps.txt").string();
  const std::vector<std::int64_t> t_img = readStamps(img_ts);
  const std::vector<std::int64_t> t_velo = fs::exists(velo_ts) ? readStamps(velo_ts) : t_img;
  const std::vector<std::string> images = listFiles(L.image_dir, ".png");
  const std::vector<std::string> clouds = listFiles(L.cloud_dir, ".bin");
  if (images.empty()) throw InputError(L.image_dir + ": no .png images");
  requireSameCount(L.image_dir, images.size(), L.cloud_dir, clouds.size());
  requireSameCount(L.image_dir, images.size(), img_ts + " (lines)", t_img.size());
  requireSameCount(L.image_dir, images.size(), velo_ts + " (lines)", t_velo.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (i > 0 && t_img[i] <= t_img[i - 1])
      throw InputError(img_ts + ": line " + std::to_string(i + 1) + " is not after the line before");
    KittiFrame f;
    f.stamp_ns = t_img[i];
    f.scan_stamp_ns = t_velo[i];
    f.image = images[i];
    f.cloud = clouds[i];
    L.frames.push_back(f);
  }
  imageSize(images.front(), K.width, K.height);

  // Ground truth from OXTS.
  const fs::path oxts = drive / "oxts" / "data";
  const std::string i2v = findCalib(drive, "calib_imu_to_velo.txt");
  if (fs::is_directory(oxts) && !i2v.empty()) {
    const auto iv = readKeyValues(i2v);
    const SE3 T_velo_imu = fromRT(requireKey(iv, i2v, "R", 9, "rotation IMU to velodyne, row-major"),
                                  requireKey(iv, i2v, "T", 3, "translation IMU to velodyne, metres"));
    const SE3 T_cam_imu = T_cam_velo * T_velo_imu;
    const std::vector<std::string> files = listFiles(oxts.string(), ".txt");
    requireSameCount(L.image_dir, images.size(), oxts.string(), files.size());
    constexpr double er = 6378137.0;
    double scale = 0;
    SE3 T0_inv;
    for (std::size_t i = 0; i < files.size(); ++i) {
      std::ifstream f(files[i]);
      std::vector<double> v;
      double x;
      while (f >> x) v.push_back(x);
      if (v.size() < 6)
        throw InputError(files[i] + ": " + std::to_string(v.size()) +
                         " numbers; expected the 30 OXTS fields (lat lon alt roll pitch yaw ...)");
      const double lat = v[0], lon = v[1], alt = v[2];
      if (i == 0) scale = std::cos(lat * M_PI / 180.0);
      const Vec3 t(scale * lon * M_PI * er / 180.0, scale * er * std::log(std::tan((90.0 + lat) * M_PI / 360.0)), alt);
      const SE3 T_w_imu(SO3::fromRPY(v[3], v[4], v[5]), t);
      const SE3 T_w_cam = T_w_imu * T_cam_imu.inverse();
      if (i == 0) T0_inv = T_w_cam.inverse();
      const SE3 T = T0_inv * T_w_cam;
      L.gt.push_back(tumPose(double(t_img[i]) * 1e-9, T));
    }
  } else {
    L.notes.push_back(fs::is_directory(oxts) ? "no ground truth (oxts/data present but no calib_imu_to_velo.txt)"
                                             : "no ground truth (no oxts/data)");
  }
  L.notes.push_back("velodyne .bin clouds have no per-point time: sweeps are not deskewed");
  L.notes.push_back(L.camera + ": 8-bit non-radiometric camera: tracked on intensities, map coloured by intensity, "
                    "temperature features off");
}

}  // namespace thermomap::kitti_detail
