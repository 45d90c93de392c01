#pragma once
// Synthetic fixtures for the calibration tests: board poses, VLP-16-like sweeps over a board (and an
// optional wall behind it), rendered low-contrast 14-bit board images.
#include <cmath>
#include <random>
#include <vector>

#include "thermomap/calib/board.h"
#include "thermomap/geometry/camera.h"
#include "thermomap/geometry/se3.h"
#include "thermomap/io/types.h"

namespace thermomap::test {

inline PinholeRadTan testCamera() {
  PinholeRadTan c;
  c.width = 640;
  c.height = 512;
  c.fx = 770;
  c.fy = 772;
  c.cx = 321.5;
  c.cy = 254.0;
  c.k1 = -0.18;
  c.k2 = 0.09;
  c.p1 = 0.0006;
  c.p2 = -0.0004;
  return c;
}

// Camera z forward, x right, y down; LiDAR x forward, y left, z up, 10 cm above and slightly rotated.
inline SE3 trueCamLidar() {
  Mat3 axes;
  axes << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  const SO3 small = SO3::fromRPY(0.02, -0.015, 0.03);
  return SE3(small * SO3(axes), Vec3(0.03, -0.10, -0.02));
}

inline BoardSpec testBoard() {
  BoardSpec b;
  b.cols = 9;
  b.rows = 7;
  b.square_m = 0.08;
  b.board_width_m = 1.0;
  b.board_height_m = 0.8;
  return b;
}

// A board pose in the camera frame at distance d with tilts (rad) about x and y, centred at (px, py).
inline SE3 boardPose(const BoardSpec& b, double d, double tilt_x, double tilt_y, double roll, double px = 0,
                     double py = 0) {
  const Vec3 centre(0.5 * (b.cols - 1) * b.square_m, 0.5 * (b.rows - 1) * b.square_m, 0);
  const SO3 R = SO3::fromRPY(tilt_x, tilt_y, roll);
  return SE3(R, Vec3(px, py, d) - R * centre);
}

inline std::vector<SE3> randomBoardPoses(const BoardSpec& b, int n, std::mt19937& rng, double max_tilt_deg = 50) {
  std::uniform_real_distribution<double> U(-1, 1), D(2.0, 5.0);
  std::vector<SE3> poses;
  const double mt = max_tilt_deg * M_PI / 180;
  for (int i = 0; i < n; ++i) {
    const double d = D(rng);
    poses.push_back(boardPose(b, d, mt * U(rng), mt * U(rng), 0.25 * U(rng), 0.25 * d * U(rng), 0.15 * d * U(rng)));
  }
  return poses;
}

// VLP-16 sweep (16 rings, -15..15 deg, 0.2 deg azimuth) against the board plate and, optionally, a wall
// `wall_behind_m` behind the board centre and parallel to the camera image plane.
inline std::vector<LidarPoint> sweepBoard(const SE3& T_cam_board, const BoardSpec& b, const SE3& T_cam_lidar,
                                          double noise_m, std::mt19937& rng, double wall_behind_m = 0) {
  std::normal_distribution<double> N(0, 1);
  const SE3 T_lidar_board = T_cam_lidar.inverse() * T_cam_board;
  const auto outline = b.outline();
  const Vec3 n = T_lidar_board.rotation().col(2), o = T_lidar_board.translation();
  const SE3 T_board_lidar = T_lidar_board.inverse();
  const Vec3 board_centre_l = T_lidar_board * Vec3(0.5 * (b.cols - 1) * b.square_m, 0.5 * (b.rows - 1) * b.square_m, 0);
  std::vector<LidarPoint> pts;
  for (int ring = 0; ring < 16; ++ring) {
    const double e = (-15.0 + 2.0 * ring) * M_PI / 180;
    for (double a_deg = -60; a_deg <= 60; a_deg += 0.2) {
      const double a = a_deg * M_PI / 180;
      const Vec3 dir(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
      double range = -1;
      const double den = n.dot(dir);
      if (std::abs(den) > 1e-9) {
        const double s = n.dot(o) / den;
        if (s > 0.4) {
          const Vec3 pb = T_board_lidar * Vec3(s * dir);
          if (pb.x() >= outline[0].x() && pb.x() <= outline[2].x() && pb.y() >= outline[0].y() &&
              pb.y() <= outline[2].y())
            range = s;
        }
      }
      if (range < 0 && wall_behind_m > 0 && dir.x() > 0.1) range = (board_centre_l.x() + wall_behind_m) / dir.x();
      if (range < 0) continue;
      range += noise_m * N(rng);
      LidarPoint p;
      const Vec3 q = range * dir;
      p.x = float(q.x());
      p.y = float(q.y());
      p.z = float(q.z());
      p.range_m = float(range);
      p.azimuth_deg = float(a_deg < 0 ? a_deg + 360 : a_deg);
      p.ring = std::uint16_t(ring);
      pts.push_back(p);
    }
  }
  return pts;
}

// Exact corner projections (+ Gaussian noise).
inline std::vector<Eigen::Vector2d> projectCorners(const SE3& T_cam_board, const BoardSpec& b, const PinholeRadTan& cam,
                                                   double noise_px, std::mt19937& rng) {
  std::normal_distribution<double> N(0, 1);
  std::vector<Eigen::Vector2d> c;
  for (const auto& X : b.objectPoints()) {
    auto uv = cam.project(T_cam_board * X);
    c.push_back(*uv + noise_px * Eigen::Vector2d(N(rng), N(rng)));
  }
  return c;
}

// A raw 14-bit frame of the board: copper squares `contrast` counts warmer than the substrate, a left-to-right
// heating gradient across the board, a background with its own gradient, Gaussian noise; 4x4 supersampled.
inline ThermalFrame renderBoardFrame(const SE3& T_cam_board, const BoardSpec& b, const PinholeRadTan& cam,
                                     double contrast, double noise_counts, std::mt19937& rng) {
  std::normal_distribution<double> N(0, 1);
  ThermalFrame f;
  f.width = cam.width;
  f.height = cam.height;
  f.counts.resize(std::size_t(f.width) * f.height);
  const SE3 T_board_cam = T_cam_board.inverse();
  const Vec3 n = T_cam_board.rotation().col(2), o = T_cam_board.translation();
  const auto outline = b.outline();
  const int ss = 4;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      double acc = 0;
      for (int sy = 0; sy < ss; ++sy)
        for (int sx = 0; sx < ss; ++sx) {
          const Eigen::Vector2d uv(x - 0.5 + (sx + 0.5) / ss, y - 0.5 + (sy + 0.5) / ss);
          const Vec3 ray = cam.unproject(uv);
          double v = 7000 + 0.3 * x + 0.2 * y;  // background
          const double s = n.dot(o) / n.dot(ray);
          if (s > 0) {
            const Vec3 pb = T_board_cam * Vec3(s * ray);
            if (pb.x() >= outline[0].x() && pb.x() <= outline[2].x() && pb.y() >= outline[0].y() &&
                pb.y() <= outline[2].y()) {
              v = 7080 + 40 * (pb.x() - outline[0].x());  // substrate, unevenly heated
              const int i = int(std::floor(pb.x() / b.square_m)) + 1, j = int(std::floor(pb.y() / b.square_m)) + 1;
              if (i >= 0 && j >= 0 && i <= b.cols && j <= b.rows && (i + j) % 2 == 0) v += contrast;
            }
          }
          acc += v;
        }
      f.counts[std::size_t(y) * f.width + x] = std::uint16_t(std::lround(acc / (ss * ss) + noise_counts * N(rng)));
    }
  return f;
}

}  // namespace thermomap::test
