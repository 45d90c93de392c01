// KITTI odometry layout, velodyne .bin clouds and the reader itself (see kitti.h). The raw layout is in
// kitti_raw.cpp.
#include "thermomap/io/kitti.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "kitti_internal.h"
#include "thermomap/io/png.h"

namespace fs = std::filesystem;

namespace thermomap {
namespace kitti_detail {

namespace {

std::vector<std::uint8_t> readBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open: " + std::strerror(errno));
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

bool isDir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

}  // namespace

std::map<std::string, std::vector<double>> readKeyValues(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot open");
  std::map<std::string, std::vector<double>> kv;
  std::string line;
  while (std::getline(f, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon);
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t\r") + 1);
    std::vector<double> v;
    std::istringstream s(line.substr(colon + 1));
    double x;
    while (s >> x) v.push_back(x);
    if (!s.eof()) v.clear();  // not a list of numbers (e.g. calib_time: 09-Jan-2012 13:57:47)
    kv[key] = v;
  }
  return kv;
}

std::vector<double> requireKey(const std::map<std::string, std::vector<double>>& kv, const std::string& path,
                               const std::string& key, std::size_t count, const std::string& meaning) {
  const auto it = kv.find(key);
  if (it == kv.end())
    throw InputError(path + ": no '" + key + ":' line; expected " + std::to_string(count) + " numbers (" + meaning + ")");
  if (it->second.size() != count)
    throw InputError(path + ": '" + key + ":' has " + std::to_string(it->second.size()) + " numbers; expected " +
                     std::to_string(count) + " (" + meaning + ")");
  return it->second;
}

std::vector<std::string> listFiles(const std::string& dir, const std::string& ext) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ext) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

void imageSize(const std::string& png, int& width, int& height) {
  const std::vector<std::uint8_t> bytes = readBytes(png);
  std::vector<std::uint8_t> gray;
  decodePngGray8(bytes.data(), bytes.size(), png, width, height, gray);
}

void requireSameCount(const std::string& what_a, std::size_t a, const std::string& what_b, std::size_t b) {
  if (a != b)
    throw InputError("frame counts differ: " + what_a + " has " + std::to_string(a) + ", " + what_b + " has " +
                     std::to_string(b) + "; expected one of each per frame");
}

namespace {

// P (3x4 of a rectified camera) -> intrinsics and the camera's offset from camera 0 (P = K [I | t]).
void fromProjection(const std::vector<double>& P, PinholeRadTan& K, Vec3& t_cam_cam0) {
  K.fx = P[0];
  K.fy = P[5];
  K.cx = P[2];
  K.cy = P[6];
  K.k1 = K.k2 = K.p1 = K.p2 = K.k3 = 0;
  Eigen::Matrix3d M;
  M << P[0], P[1], P[2], P[4], P[5], P[6], P[8], P[9], P[10];
  t_cam_cam0 = M.inverse() * Vec3(P[3], P[7], P[11]);
}

SE3 fromRows(const std::vector<double>& v) {  // 12 numbers, a 3x4 row-major [R | t]
  Mat3 R;
  R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
  return SE3(SO3(R), Vec3(v[3], v[7], v[11]));
}

}  // namespace

void openOdometry(const std::string& seq, Layout& L) {
  L.layout = KittiLayout::Odometry;
  L.dir = seq;
  const std::string calib_path = (fs::path(seq) / "calib.txt").string();
  const std::string times_path = (fs::path(seq) / "times.txt").string();
  // Camera: image_0 (left grey) first, as the odometry benchmark does.
  int cam = -1;
  for (int k : {0, 2, 1, 3})
    if (isDir(fs::path(seq) / ("image_" + std::to_string(k)))) {
      cam = k;
      break;
    }
  if (cam < 0) throw InputError(seq + ": no image_0, image_1, image_2 or image_3 folder (KITTI odometry camera images)");
  L.camera = "image_" + std::to_string(cam);
  L.image_dir = (fs::path(seq) / L.camera).string();
  L.cloud_dir = (fs::path(seq) / "velodyne").string();
  if (!isDir(L.cloud_dir)) throw InputError(L.cloud_dir + ": missing (KITTI odometry velodyne/NNNNNN.bin clouds)");
  if (!fs::exists(calib_path))
    throw InputError(calib_path + ": missing; the KITTI odometry layout needs calib.txt with P0..P3 (3x4 projections) "
                     "and Tr (velodyne to camera 0)");
  if (!fs::exists(times_path)) throw InputError(times_path + ": missing; expected one time in seconds per frame");

  const auto kv = readKeyValues(calib_path);
  const std::string pk = "P" + std::to_string(cam);
  const std::vector<double> P = requireKey(kv, calib_path, pk, 12, "3x4 projection of " + L.camera + ", row-major");
  const std::vector<double> Tr = requireKey(kv, calib_path, "Tr", 12, "3x4 velodyne to camera 0, row-major");
  Vec3 t_cam_cam0;
  fromProjection(P, L.calib.camera, t_cam_cam0);
  const SE3 T_cam_cam0(SO3(), t_cam_cam0);
  L.calib.T_cam_lidar = T_cam_cam0 * fromRows(Tr);
  L.calib.radiometric = false;
  // No radiometry: 1 "kelvin" per count, so the map's values are the 8-bit intensities (coloured as such).
  L.calib.radiometry.mode = Radiometry::Mode::TemperatureLinear;
  L.calib.radiometry.kelvin_per_count = 1.0;
  L.calib.radiometry.offset_k = 0.0;
  L.calib.time_offset_s = 0.0;

  std::vector<double> times;
  {
    std::ifstream f(times_path);
    std::string line;
    std::size_t n = 0;
    while (std::getline(f, line)) {
      ++n;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      std::istringstream s(line);
      double t;
      if (!(s >> t) || !std::isfinite(t))
        throw InputError(times_path + ": line " + std::to_string(n) + " '" + line + "': expected a time in seconds");
      if (!times.empty() && t <= times.back())
        throw InputError(times_path + ": line " + std::to_string(n) + ": " + line + " s is not after the line before");
      times.push_back(t);
    }
  }
  const std::vector<std::string> images = listFiles(L.image_dir, ".png");
  const std::vector<std::string> clouds = listFiles(L.cloud_dir, ".bin");
  if (images.empty()) throw InputError(L.image_dir + ": no .png images");
  requireSameCount(L.image_dir, images.size(), L.cloud_dir, clouds.size());
  requireSameCount(L.image_dir, images.size(), times_path + " (lines)", times.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (fs::path(images[i]).stem() != fs::path(clouds[i]).stem())
      throw InputError(L.cloud_dir + ": frame " + std::to_string(i) + " is " + fs::path(clouds[i]).filename().string() +
                       " but the image is " + fs::path(images[i]).filename().string() + "; expected the same number");
    KittiFrame f;
    f.stamp_ns = f.scan_stamp_ns = std::llround(times[i] * 1e9);
    f.image = images[i];
    f.cloud = clouds[i];
    L.frames.push_back(f);
  }
  imageSize(images.front(), L.calib.camera.width, L.calib.camera.height);

  // Ground truth: ROOT/poses/NN.txt, the poses of camera 0 in its first frame (3x4 per line).
  const fs::path poses = fs::path(seq).parent_path().parent_path() / "poses" / (fs::path(seq).filename().string() + ".txt");
  if (fs::exists(poses)) {
    std::ifstream f(poses);
    std::string line;
    std::size_t n = 0;
    std::vector<SE3> T;
    while (std::getline(f, line)) {
      ++n;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      std::istringstream s(line);
      std::vector<double> v;
      double x;
      while (s >> x) v.push_back(x);
      if (v.size() != 12)
        throw InputError(poses.string() + ": line " + std::to_string(n) + " has " + std::to_string(v.size()) +
                         " numbers; expected 12 (3x4 pose of camera 0, row-major)");
      T.push_back(fromRows(v));
    }
    requireSameCount(L.image_dir, images.size(), poses.string() + " (poses)", T.size());
    // The pose of the camera used: T_ck0_cki = T_ck_c0 T_c00_c0i T_c0_ck.
    for (std::size_t i = 0; i < T.size(); ++i)
      L.gt.push_back(tumPose(times[i], T_cam_cam0 * T[i] * T_cam_cam0.inverse()));
  } else {
    L.notes.push_back("no ground truth (" + poses.string() + " not found)");
  }
  L.notes.push_back("velodyne .bin clouds have no per-point time: sweeps are not deskewed");
  L.notes.push_back(L.camera + ": 8-bit non-radiometric camera: tracked on intensities, map coloured by intensity, "
                    "temperature features off");
}

}  // namespace kitti_detail

using namespace kitti_detail;

// --- velodyne .bin --------------------------------------------------------------------------------------------

namespace {

// Each KITTI ring is one full turn in the file's order, so the unwrapped azimuth counts the rings. Checked: the
// rings so found must have increasing (or decreasing) mean elevation; otherwise rings come from the elevation.
void assignRings(std::vector<LidarPoint>& pts) {
  if (pts.empty()) return;
  std::vector<int> order_ring(pts.size(), 0);
  double cum = 0, prev = pts[0].azimuth_deg;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    double d = pts[i].azimuth_deg - prev;
    if (d > 180) d -= 360;
    if (d < -180) d += 360;
    cum += d;
    prev = pts[i].azimuth_deg;
    order_ring[i] = int(std::floor(std::abs(cum) / 360.0 + 1e-9));
  }
  const int n_rings = order_ring.back() + 1;
  bool ok = n_rings >= 4 && n_rings <= 256;
  std::vector<double> elev_sum(std::size_t(std::max(n_rings, 1)), 0.0);
  std::vector<std::size_t> count(elev_sum.size(), 0);
  if (ok) {
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const auto& p = pts[i];
      elev_sum[std::size_t(order_ring[i])] += std::atan2(double(p.z), std::hypot(double(p.x), double(p.y)));
      ++count[std::size_t(order_ring[i])];
    }
    int dir = 0, bad = 0;
    double last = NAN;
    for (int r = 0; r < n_rings; ++r) {
      if (count[std::size_t(r)] == 0) continue;
      const double e = elev_sum[std::size_t(r)] / double(count[std::size_t(r)]);
      if (!std::isnan(last)) {
        const int d = e > last ? 1 : -1;
        if (dir == 0) dir = d;
        else if (d != dir) ++bad;
      }
      last = e;
    }
    ok = bad <= n_rings / 16;  // a few rings of near-equal elevation may swap
    if (ok) {
      for (std::size_t i = 0; i < pts.size(); ++i)
        pts[i].ring = std::uint16_t(dir < 0 ? n_rings - 1 - order_ring[i] : order_ring[i]);  // 0 = lowest
      return;
    }
  }
  // Fallback: 64 rings evenly over the elevation range.
  float lo = 1e9f, hi = -1e9f;
  std::vector<float> el(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    el[i] = std::atan2(pts[i].z, std::hypot(pts[i].x, pts[i].y));
    lo = std::min(lo, el[i]);
    hi = std::max(hi, el[i]);
  }
  const float span = std::max(hi - lo, 1e-6f);
  for (std::size_t i = 0; i < pts.size(); ++i)
    pts[i].ring = std::uint16_t(std::clamp(int((el[i] - lo) / span * 64.0f), 0, 63));
}

}  // namespace

LidarScan kittiScan(const std::vector<float>& xyzr, std::int64_t stamp_ns, std::uint64_t index) {
  LidarScan scan;
  scan.stamp_ns = scan.end_stamp_ns = stamp_ns;
  scan.index = index;
  const std::size_t n = xyzr.size() / 4;
  scan.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float* v = xyzr.data() + 4 * i;
    LidarPoint p;
    p.x = v[0];
    p.y = v[1];
    p.z = v[2];
    p.range_m = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (p.range_m < 1e-3f) continue;  // (0, 0, 0): no return
    float az = std::atan2(-v[1], v[0]) * float(180.0 / M_PI);  // Velodyne: clockwise from +x seen from above
    if (az < 0) az += 360.0f;
    if (az >= 360.0f) az -= 360.0f;
    p.azimuth_deg = az;
    p.intensity = std::clamp(v[3] <= 1.0f ? v[3] * 255.0f : v[3], 0.0f, 255.0f);
    p.stamp_ns = stamp_ns;
    scan.points.push_back(p);
  }
  assignRings(scan.points);
  int rings = 0;
  for (const auto& p : scan.points) rings = std::max(rings, int(p.ring) + 1);
  scan.sensor = std::to_string(rings) + "-beam (KITTI .bin)";
  return scan;
}

LidarScan readKittiVelodyneBin(const std::string& path, std::int64_t stamp_ns, std::uint64_t index) {
  const std::vector<std::uint8_t> bytes = readBytes(path);
  if (bytes.size() % 16 != 0)
    throw InputError(path + ": " + std::to_string(bytes.size()) + " bytes is not a multiple of 16 (float32 x, y, z, "
                     "reflectance per point): truncated point at byte offset " + std::to_string(bytes.size() / 16 * 16));
  std::vector<float> xyzr(bytes.size() / 4);
  std::memcpy(xyzr.data(), bytes.data(), bytes.size());
  for (std::size_t k = 0; k < xyzr.size(); ++k)
    if (!std::isfinite(xyzr[k]))
      throw InputError(path + ": point " + std::to_string(k / 4) + " at byte offset " + std::to_string(4 * k) + ": " +
                       "xyzr"[k % 4] + " is not a finite number");
  return kittiScan(xyzr, stamp_ns, index);
}

void writeKittiVelodyneBin(const std::string& path, const std::vector<float>& xyzr) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw InputError(path + ": cannot create: " + std::strerror(errno));
  f.write(reinterpret_cast<const char*>(xyzr.data()), std::streamsize(xyzr.size() * sizeof(float)));
  f.flush();
  if (!f) throw InputError(path + ": writing failed: " + std::strerror(errno));
}

// --- the reader -------------------------------------------------------------------------------------------------

struct KittiReader::Impl {
  Layout L;
};

bool KittiReader::looksLikeKitti(const std::string& path) {
  const fs::path p(path);
  if (!isDir(p) || fs::exists(p / "session.yaml")) return false;
  if (isDir(p / "sequences")) return true;
  const bool image = isDir(p / "image_0") || isDir(p / "image_1") || isDir(p / "image_2") || isDir(p / "image_3");
  if (image && (isDir(p / "velodyne") || fs::exists(p / "calib.txt") || fs::exists(p / "times.txt"))) return true;
  if (isDir(p / "velodyne") && (fs::exists(p / "times.txt") || fs::exists(p / "calib.txt"))) return true;
  return isDir(p / "velodyne_points") || isDir(p / "oxts") || isDir(p / "image_00") || isDir(p / "image_02");
}

KittiReader::KittiReader(const std::string& path_in) : impl_(std::make_unique<Impl>()) {
  fs::path p(path_in);
  if (!isDir(p)) throw InputError(path_in + ": no such KITTI folder");
  if (isDir(p / "sequences")) {
    std::vector<std::string> seqs;
    for (const auto& e : fs::directory_iterator(p / "sequences"))
      if (e.is_directory()) seqs.push_back(e.path().filename().string());
    std::sort(seqs.begin(), seqs.end());
    if (seqs.empty()) throw InputError((p / "sequences").string() + ": no sequence folder (expected sequences/NN)");
    if (seqs.size() > 1) {
      std::string list;
      for (const auto& s : seqs) list += (list.empty() ? "" : ", ") + s;
      throw InputError((p / "sequences").string() + ": " + std::to_string(seqs.size()) + " sequences (" + list +
                       "); open one of them, e.g. " + (p / "sequences" / seqs.front()).string());
    }
    p = p / "sequences" / seqs.front();
  }
  if (isDir(p / "velodyne_points") || isDir(p / "oxts") || isDir(p / "image_00") || isDir(p / "image_02"))
    openRaw(p.string(), impl_->L);
  else
    openOdometry(p.string(), impl_->L);
}

KittiReader::~KittiReader() = default;
KittiLayout KittiReader::layout() const { return impl_->L.layout; }
const std::string& KittiReader::dir() const { return impl_->L.dir; }
const std::string& KittiReader::camera() const { return impl_->L.camera; }
const RigCalibration& KittiReader::calibration() const { return impl_->L.calib; }
const std::vector<KittiFrame>& KittiReader::frames() const { return impl_->L.frames; }
bool KittiReader::hasGroundTruth() const { return !impl_->L.gt.empty(); }
std::vector<TumPose> KittiReader::groundTruth() const { return impl_->L.gt; }
const std::vector<std::string>& KittiReader::notes() const { return impl_->L.notes; }

ThermalFrame KittiReader::readFrame(std::size_t i) const {
  const KittiFrame& kf = impl_->L.frames.at(i);
  const std::vector<std::uint8_t> bytes = readBytes(kf.image);
  ThermalFrame f;
  std::vector<std::uint8_t> gray;
  decodePngGray8(bytes.data(), bytes.size(), kf.image, f.width, f.height, gray);
  const auto& K = impl_->L.calib.camera;
  if (f.width != K.width || f.height != K.height)
    throw InputError(kf.image + ": " + std::to_string(f.width) + "x" + std::to_string(f.height) + "; expected " +
                     std::to_string(K.width) + "x" + std::to_string(K.height) + " like the first image");
  f.counts.assign(gray.begin(), gray.end());
  f.stamp_ns = kf.stamp_ns;
  f.index = i;
  return f;
}

LidarScan KittiReader::readScan(std::size_t i) const {
  const KittiFrame& kf = impl_->L.frames.at(i);
  return readKittiVelodyneBin(kf.cloud, kf.scan_stamp_ns, i);
}

}  // namespace thermomap
