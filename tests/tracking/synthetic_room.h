#pragma once
// A minimal test renderer independent of core/sim: the inside of a box room whose walls carry a smooth
// procedural temperature texture (in counts), seen by a pinhole camera. Exact depth by ray casting, so
// known-motion tests do not depend on the simulator's artefacts.
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "thermomap/geometry/camera.h"
#include "thermomap/geometry/se3.h"
#include "thermomap/io/types.h"
#include "thermomap/tracking/depth_sampler.h"

namespace thermomap::testing {

struct SyntheticRoom {
  Vec3 half{5.0, 2.0, 8.0};  // box [-half, half] in world (x right, y down, z forward)
  double base = 7000, amplitude = 120;

  double texture(const Vec3& p) const {
    double v = std::sin(3.1 * p.x() + 0.7 * p.y()) * std::cos(2.3 * p.z() - 0.4 * p.x()) +
               0.6 * std::sin(5.3 * p.y() + 1.9 * p.z() + 0.5) + 0.5 * std::cos(4.1 * p.x() - 3.7 * p.y() + 2.9 * p.z()) +
               0.8 * std::exp(-((p - Vec3(1.0, 0.5, 7.9)).squaredNorm()) / 0.3) +
               0.8 * std::exp(-((p - Vec3(-2.0, -1.0, 7.9)).squaredNorm()) / 0.2);
    return base + amplitude * v;
  }
  // Distance along unit ray d from o (inside the box) to the wall.
  double hit(const Vec3& o, const Vec3& d) const {
    double t = 1e9;
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-12) continue;
      const double ta = ((d[a] > 0 ? half[a] : -half[a]) - o[a]) / d[a];
      if (ta > 0) t = std::min(t, ta);
    }
    return t;
  }
  ThermalFrame render(const PinholeRadTan& cam, const SE3& T_world_cam, std::int64_t stamp_ns = 0,
                      std::uint64_t index = 0, double noise_counts = 0, std::uint64_t seed = 1,
                      double offset = 0) const {
    ThermalFrame f;
    f.width = cam.width;
    f.height = cam.height;
    f.stamp_ns = stamp_ns;
    f.index = index;
    f.counts.resize(std::size_t(cam.width) * cam.height);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n01(0, 1);
    const Mat3 R = T_world_cam.rotation();
    const Vec3 o = T_world_cam.translation();
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        const Vec3 d = (R * cam.unproject(Eigen::Vector2d(x, y))).normalized();
        const double v = texture(o + hit(o, d) * d) + offset + (noise_counts > 0 ? noise_counts * n01(rng) : 0.0);
        f.counts[std::size_t(y) * cam.width + x] = std::uint16_t(std::clamp(std::lround(v), 0L, 65535L));
      }
    return f;
  }
  // Points on the walls seen from the camera, on a grid of pixels (exact depth), in the camera frame.
  CameraPoints depthPoints(const PinholeRadTan& cam, const SE3& T_world_cam, int step = 3) const {
    CameraPoints pts;
    const Mat3 R = T_world_cam.rotation();
    const Vec3 o = T_world_cam.translation();
    for (int y = 0; y < cam.height; y += step)
      for (int x = 0; x < cam.width; x += step) {
        const Vec3 ray = cam.unproject(Eigen::Vector2d(x + 0.37, y + 0.61));
        const Vec3 d = (R * ray).normalized();
        const double t = hit(o, d);
        const Vec3 pw = o + t * d;
        pts.push_back((T_world_cam.inverse() * pw).cast<float>());
      }
    return pts;
  }
  // The same as a LiDAR sweep in the camera frame (T_cam_lidar = identity), all points at `stamp_ns`.
  LidarScan scan(const PinholeRadTan& cam, const SE3& T_world_cam, std::int64_t stamp_ns, int step = 3) const {
    LidarScan s;
    s.stamp_ns = s.end_stamp_ns = stamp_ns;
    for (const auto& p : depthPoints(cam, T_world_cam, step)) {
      LidarPoint lp;
      lp.x = p.x();
      lp.y = p.y();
      lp.z = p.z();
      lp.range_m = p.norm();
      lp.stamp_ns = stamp_ns;
      s.points.push_back(lp);
    }
    return s;
  }
};

inline PinholeRadTan testCamera(bool distorted = false) {
  PinholeRadTan c;
  c.width = 640;
  c.height = 512;
  c.fx = c.fy = 760;
  c.cx = 319.5;
  c.cy = 255.5;
  if (distorted) {
    c.k1 = -0.12;
    c.k2 = 0.05;
    c.p1 = 0.0005;
    c.p2 = -0.0003;
  }
  return c;
}

// testCamera() at half size (320x256): the tracker and pipeline tests' camera.
inline PinholeRadTan smallTestCamera() {
  PinholeRadTan c = testCamera();
  c.width = 320;
  c.height = 256;
  c.fx = c.fy = 380;
  c.cx = 159.5;
  c.cy = 127.5;
  return c;
}

}  // namespace thermomap::testing
