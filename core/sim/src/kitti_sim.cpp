// Simulated KITTI odometry folders (kitti_sim.h): HDL-64-like sweeps, an 8-bit camera, the odometry layout.
#include "thermomap/sim/kitti_sim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "internal.h"
#include "thermomap/io/kitti.h"
#include "thermomap/io/png.h"
#include "thermomap/sim/thermal_camera.h"

namespace fs = std::filesystem;

namespace thermomap::sim {
namespace {
constexpr double kDeg = M_PI / 180.0;
}

const std::vector<double>& Hdl64Config::elevationsDeg() {
  static const std::vector<double> e = [] {
    std::vector<double> v;
    for (int i = 0; i < 32; ++i) v.push_back(2.0 - i / 3.0);     // upper block, 1/3 deg apart
    for (int i = 0; i < 32; ++i) v.push_back(-8.83 - i * 0.5);   // lower block, 1/2 deg apart
    return v;
  }();
  return e;
}

struct KittiSim::Impl {
  SimSetup setup;
  Hdl64Config lidar;
  ThermalCameraConfig cam_cfg;
  std::unique_ptr<ThermalCameraSim> cam;
  std::size_t frames = 0;
  int threads = 2;
  double lo = 0, hi = 0;  // counts -> 8 bits, fixed over the sequence from the first frame
  bool have_range = false;

  std::vector<float> sweep(const SE3& T_world_lidar, double t, std::size_t k) const {
    const auto& el = Hdl64Config::elevationsDeg();
    const int rings = int(el.size()), cols = lidar.columns;
    std::vector<std::vector<float>> per_ring(static_cast<std::size_t>(rings));
    const Mat3 R = T_world_lidar.rotation();
    const Vec3 o = T_world_lidar.translation();
    auto work = [&](int r0, int r1) {
      const std::size_t n = static_cast<std::size_t>(cols);
      std::vector<Vec3> org(n, o), dir(n), dl(n);
      std::vector<RayHit> hits(n);
      for (int r = r0; r < r1; ++r) {
        const double ce = std::cos(el[std::size_t(r)] * kDeg), se = std::sin(el[std::size_t(r)] * kDeg);
        for (int c = 0; c < cols; ++c) {
          // From the rear (azimuth 180 deg), clockwise seen from above as a Velodyne turns.
          const double a = (180.0 + 360.0 * c / cols) * kDeg;
          dl[std::size_t(c)] = Vec3(ce * std::cos(a), -ce * std::sin(a), se);
          dir[std::size_t(c)] = R * dl[std::size_t(c)];
        }
        setup.scene.intersect(std::size_t(cols), org.data(), dir.data(), t, hits.data(), 0.0, lidar.max_range_m + 5.0);
        detail::Rng rng(detail::mixSeed(setup.seed, 0x64000000ull + std::uint64_t(k) * 64 + std::uint64_t(r)));
        std::vector<float>& out = per_ring[std::size_t(r)];
        const auto& mats = setup.scene.materials();
        for (int c = 0; c < cols; ++c) {
          const double noise = rng.normal();
          const RayHit& h = hits[std::size_t(c)];
          if (!h.hit) continue;
          const double cosi = std::abs(h.normal_world.dot(dir[std::size_t(c)]));
          if (cosi < lidar.grazing_cos_min) continue;
          const double range = h.distance_m + lidar.range_noise_m * noise;
          if (range < lidar.min_range_m || range > lidar.max_range_m) continue;
          const double refl0 = h.material >= 0 && h.material < int(mats.size()) ? mats[std::size_t(h.material)].reflectivity : 10.0;
          const Vec3 p = range * dl[std::size_t(c)];
          out.insert(out.end(), {float(p.x()), float(p.y()), float(p.z()),
                                 float(std::clamp(refl0 * (0.6 + 0.4 * cosi) / 255.0, 0.0, 1.0))});
        }
      }
    };
    const int nt = std::clamp(threads, 1, 8);
    std::vector<std::thread> pool;
    for (int i = 0; i < nt; ++i) pool.emplace_back(work, rings * i / nt, rings * (i + 1) / nt);
    for (auto& th : pool) th.join();
    std::vector<float> cloud;
    for (const auto& v : per_ring) cloud.insert(cloud.end(), v.begin(), v.end());
    return cloud;
  }
};

KittiSim::KittiSim(const SimOptions& o) : impl_(std::make_unique<Impl>()) {
  auto& I = *impl_;
  I.setup = loadSimSetup(o);
  I.threads = o.threads;
  // KITTI's rectified camera 0 (sequence 00): 1226x370, f = 707.09 px; half with --fast.
  ThermalCameraConfig c = I.setup.camera;
  const double s = o.fast ? 0.5 : 1.0;
  c.intrinsics = PinholeRadTan{};
  c.intrinsics.width = o.fast ? 613 : 1226;
  c.intrinsics.height = o.fast ? 185 : 370;
  c.intrinsics.fx = c.intrinsics.fy = 707.0912 * s;
  c.intrinsics.cx = (601.8873 + 0.5) * s - 0.5;
  c.intrinsics.cy = (183.1104 + 0.5) * s - 0.5;
  c.rate_hz = 10.0;
  c.samples_per_pixel = 1;
  c.nuc = false;  // a global-shutter visible-light camera: no shutter events, no bolometer lag
  c.lag = false;
  I.cam_cfg = c;
  I.setup.camera = c;
  I.setup.lidar.rate_hz = 10.0;
  if (o.fast) I.lidar.columns = 1125;
  I.cam = std::make_unique<ThermalCameraSim>(I.setup.scene, c, o.seed, o.threads);
  I.frames = std::size_t(std::floor(I.setup.duration_s * 10.0 - 1e-9)) + 1;
}

KittiSim::~KittiSim() = default;
std::size_t KittiSim::frameCount() const { return impl_->frames; }
const SimSetup& KittiSim::setup() const { return impl_->setup; }

RigCalibration KittiSim::calibration() const {
  RigCalibration c;
  c.camera = impl_->cam_cfg.intrinsics;
  c.T_cam_lidar = impl_->setup.T_cam_lidar;
  c.radiometric = false;
  c.radiometry.kelvin_per_count = 1.0;  // as KittiReader: the values are intensities
  c.radiometry.offset_k = 0.0;
  return c;
}

KittiSimFrame KittiSim::frame(std::size_t k) {
  auto& I = *impl_;
  KittiSimFrame f;
  f.time_s = double(k) / 10.0;
  f.T_world_cam = I.setup.T_world_cam(f.time_s);
  ThermalFrame raw = I.cam->render([&](double t) { return I.setup.T_world_cam(t); }, f.time_s, k);
  if (!I.have_range) {
    // A fixed exposure: the first frame's 2nd..98th percentile, widened by 20 % each side.
    std::vector<std::uint16_t> v = raw.counts;
    std::sort(v.begin(), v.end());
    const double a = v[v.size() * 2 / 100], b = v[v.size() * 98 / 100];
    I.lo = a - 0.2 * (b - a);
    I.hi = b + 0.2 * (b - a) + 1;
    I.have_range = true;
  }
  f.image = raw;
  for (auto& px : f.image.counts)
    px = std::uint16_t(std::clamp(std::lround((double(px) - I.lo) * 255.0 / (I.hi - I.lo)), 0L, 255L));
  f.image.index = k;
  f.cloud = I.sweep(I.setup.T_world_lidar(f.time_s), f.time_s, k);
  return f;
}

namespace {

void writeText(const fs::path& p, const std::string& s) {
  std::ofstream f(p, std::ios::trunc);
  f << s;
  f.flush();
  if (!f) throw InputError(p.string() + ": cannot write");
}

std::string row12(const Eigen::Matrix<double, 3, 4>& M) {
  std::string s;
  char buf[40];
  for (int i = 0; i < 12; ++i) {
    std::snprintf(buf, sizeof buf, "%s%.12e", i ? " " : "", M(i / 4, i % 4));
    s += buf;
  }
  return s;
}

}  // namespace

SimResult writeKittiSession(const SimOptions& o, const std::string& out) {
  const auto wall0 = std::chrono::steady_clock::now();
  std::error_code ec;
  if (fs::exists(out, ec)) throw InputError(out + ": already exists; refusing to overwrite it (remove it or choose another folder)");
  const fs::path staging = out + ".partial";
  fs::remove_all(staging, ec);
  const fs::path seq = staging / "sequences" / "00";
  fs::create_directories(seq / "image_0");
  fs::create_directories(seq / "velodyne");
  fs::create_directories(staging / "poses");
  KittiSim sim(o);
  const RigCalibration calib = sim.calibration();
  {
    const auto& K = calib.camera;
    Eigen::Matrix3d Km;
    Km << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1;
    auto P = [&](double baseline_m) {  // a rectified camera baseline_m to the right of camera 0
      Eigen::Matrix<double, 3, 4> M;
      M.leftCols<3>() = Km;
      M.col(3) = Km * Vec3(-baseline_m, 0, 0);
      return M;
    };
    writeText(seq / "calib.txt", "P0: " + row12(P(0)) + "\nP1: " + row12(P(0.54)) + "\nP2: " + row12(P(-0.06)) +
                                     "\nP3: " + row12(P(0.48)) + "\nTr: " + row12(calib.T_cam_lidar.matrix3x4()) + "\n");
  }
  SimResult res;
  res.output = out;
  res.duration_s = sim.setup().duration_s;
  std::string times, poses;
  SE3 T0_inv;
  Vec3 last = Vec3::Zero();
  char name[32], buf[64];
  for (std::size_t k = 0; k < sim.frameCount(); ++k) {
    const KittiSimFrame f = sim.frame(k);
    std::snprintf(name, sizeof name, "%06zu", k);
    std::vector<std::uint8_t> g(f.image.counts.begin(), f.image.counts.end());
    writePngFile((seq / "image_0" / (std::string(name) + ".png")).string(),
                 encodePngGray8(g.data(), f.image.width, f.image.height, 1));
    writeKittiVelodyneBin((seq / "velodyne" / (std::string(name) + ".bin")).string(), f.cloud);
    std::snprintf(buf, sizeof buf, "%.6e\n", f.time_s);
    times += buf;
    if (k == 0) {
      T0_inv = f.T_world_cam.inverse();
      last = f.T_world_cam.translation();
    }
    poses += row12((T0_inv * f.T_world_cam).matrix3x4()) + "\n";
    res.path_length_m += (f.T_world_cam.translation() - last).norm();
    last = f.T_world_cam.translation();
    res.lidar_points += f.cloud.size() / 4;
    ++res.frames;
    if (o.progress) o.progress(double(k + 1) / double(sim.frameCount()));
  }
  writeText(seq / "times.txt", times);
  writeText(staging / "poses" / "00.txt", poses);
  fs::rename(staging, out, ec);
  if (ec) throw InputError(out + ": cannot rename " + staging.string() + " into place: " + ec.message());
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace thermomap::sim
