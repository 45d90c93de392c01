#pragma once
// Board observations from the simulator's library API (the `calibration-board` scene): the board pose in
// the middle of every pause, the true inner corners projected with Gaussian noise (what a detector gives
// on a sharp board), one simulated VLP-16 sweep centred on that moment, then PnP and the board plane in
// the LiDAR from the session's perturbed nominal extrinsic. Shared by calib_sweep and test_calib_sim.
#include <cmath>
#include <random>
#include <sstream>
#include <vector>

#include "thermomap/calib/extrinsics.h"
#include "thermomap/calib/intrinsics.h"
#include "thermomap/sim/lidar_sim.h"
#include "thermomap/sim/session_sim.h"

namespace thermomap::test {

struct SimBoardData {
  sim::SimSetup setup;
  BoardSpec board;
  int views_visible = 0;                 // poses with every corner inside the image
  std::vector<PlaneObservation> obs;     // views with the board found in the LiDAR sweep
};

inline SimBoardData simulateBoardObservations(std::uint64_t seed, int views, double corner_noise, double range_noise) {
  SimBoardData out;
  sim::SimOptions o;
  o.scene = "calibration-board";
  o.seed = seed;
  // The board builder makes duration / (move + pause) + 1 poses; move 1.4 s + pause 1.1 s in the scene.
  std::ostringstream y;
  y << "duration_s: " << (views - 1) * 2.5 + 0.01 << "\nlidar: {range_noise_m: " << range_noise << "}\n";
  o.config_yaml = y.str();
  out.setup = sim::loadSimSetup(o);
  const sim::SimSetup& s = out.setup;
  const PinholeRadTan cam = s.camera.intrinsics;
  BoardSpec& board = out.board;
  board.cols = 9;
  board.rows = 7;
  board.square_m = 0.08;
  board.board_width_m = 1.0;
  board.board_height_m = 0.8;

  // Pauses: runs of identical board poses sampled every 20 ms.
  std::vector<std::pair<double, double>> pauses;
  const double dt = 0.02;
  double start = -1;
  SE3 prev = s.scene.objectPose(0, 0);
  for (double t = dt; t <= s.duration_s + 3.0; t += dt) {
    const SE3 p = s.scene.objectPose(0, t);
    const bool same = (p.matrix() - prev.matrix()).cwiseAbs().maxCoeff() < 1e-12;
    if (same && start < 0) start = t - dt;
    if (!same && start >= 0) {
      pauses.emplace_back(start, t - dt);
      start = -1;
    }
    prev = p;
  }
  if (start >= 0) pauses.emplace_back(start, s.duration_s + 3.0);

  std::mt19937 rng(std::uint32_t(seed * 7919 + 17));
  std::normal_distribution<double> N(0, 1);
  for (std::size_t v = 0; v < pauses.size() && int(v) < views; ++v) {
    const double t = 0.5 * (pauses[v].first + pauses[v].second);
    const SE3 T_cam_board = s.T_world_cam(t).inverse() * s.scene.objectPose(0, t);
    std::vector<Eigen::Vector2d> corners;
    bool visible = true;
    for (const auto& X : board.objectPoints()) {
      const auto uv = cam.project(T_cam_board * X);
      if (!uv || !cam.inImage(*uv, 3)) {
        visible = false;
        break;
      }
      corners.push_back(*uv + corner_noise * Eigen::Vector2d(N(rng), N(rng)));
    }
    if (!visible) continue;
    ++out.views_visible;
    SE3 T_pnp;
    if (!boardPoseFromCorners(corners, board, cam, T_pnp)) continue;
    sim::Vlp16Sim lidar(s.scene, s.lidar, seed * 1000 + v);
    std::vector<sim::LidarPacket> packets;
    std::vector<sim::SimLidarReturn> returns;
    lidar.fire(t - 0.5 / s.lidar.rate_hz, t + 0.5 / s.lidar.rate_hz, [&](double tt) { return s.T_world_lidar(tt); },
               packets, &returns);
    std::vector<LidarPoint> pts;
    pts.reserve(returns.size());
    for (const auto& r : returns) {
      LidarPoint p;
      p.x = float(r.point_lidar.x());
      p.y = float(r.point_lidar.y());
      p.z = float(r.point_lidar.z());
      p.range_m = float(r.range_m);
      p.ring = std::uint16_t(r.ring);
      pts.push_back(p);
    }
    auto ob = extractBoardPlane(pts, T_pnp, board, cam, s.T_cam_lidar_nominal, BoardLidarOptions{});
    if (!ob) continue;
    ob->corners = corners;
    ob->view = v;
    out.obs.push_back(std::move(*ob));
  }
  return out;
}

}  // namespace thermomap::test
