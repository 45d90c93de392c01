#include "lidar_priors.h"

#include <Eigen/Dense>
#include <time.h>

#include "thermomap/tracking/tracker.h"

namespace thermomap::tracking_detail {

// A 16-beam LiDAR scanning about its vertical axis observes its horizontal translation and yaw reliably, but
// height, roll and pitch only through floor and ceiling seen as single rings (lines, not planes), where the
// point-to-plane fit is biased by centimetres while its formal information claims millimetres. Keeps the
// marginal information of [yaw, x, y] in the LiDAR frame (Schur complement) and returns it in the camera frame.
Mat6 horizontalMarginal(const Mat6& H_cam, const SE3& T_cam_lidar) {
  // A left perturbation e_c (camera frame) equals Ad(T_cam_lidar) e_l in the LiDAR frame.
  const Mat6 Ad = T_cam_lidar.adjoint();
  const Mat6 H_l = Ad.transpose() * H_cam * Ad;
  const int keep[3] = {2, 3, 4}, drop[3] = {0, 1, 5};  // [wx wy wz vx vy vz]
  Eigen::Matrix3d Hkk, Hkd, Hdd;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Hkk(i, j) = H_l(keep[i], keep[j]);
      Hkd(i, j) = H_l(keep[i], drop[j]);
      Hdd(i, j) = H_l(drop[i], drop[j]);
    }
  Eigen::Matrix3d Hdd_reg = Hdd;
  for (int k = 0; k < 3; ++k) Hdd_reg(k, k) += 1e-9 * (1.0 + Hdd(k, k));
  const Eigen::Matrix3d M = Hkk - Hkd * Hdd_reg.ldlt().solve(Hkd.transpose());
  Mat6 Hm_l = Mat6::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Hm_l(keep[i], keep[j]) = M(i, j);
  const Mat6 Ad_inv = Ad.inverse();
  return Ad_inv.transpose() * Hm_l * Ad_inv;
}

// Information that holds the directions a 16-beam LiDAR observes poorly (height, pitch and roll about the
// LiDAR's horizontal axes), in the camera frame's left perturbation: sigma_t metres, sigma_r radians.
Mat6 nonHorizontalHold(const SE3& T_cam_lidar, double sigma_t, double sigma_r) {
  Mat6 H_l = Mat6::Zero();  // [wx wy wz vx vy vz] in the LiDAR frame
  H_l(0, 0) = H_l(1, 1) = 1.0 / (sigma_r * sigma_r);
  H_l(5, 5) = 1.0 / (sigma_t * sigma_t);
  const Mat6 Ad_inv = T_cam_lidar.adjoint().inverse();
  return Ad_inv.transpose() * H_l * Ad_inv;
}

// Several priors as one (their product), linearised about the first centre.
void setPrior(AlignmentParams& a, const std::vector<GaussPrior>& priors) {
  a.prior_information.setZero();
  a.prior_matrix.setZero();
  a.use_prior = !priors.empty();
  if (priors.empty()) return;
  const SE3 c0 = priors.front().center;
  Mat6 L = Mat6::Zero();
  Vec6 b = Vec6::Zero();
  for (const auto& p : priors) {
    L += p.info;
    b += p.info * (p.center * c0.inverse()).log();
  }
  Mat6 Ld = L;
  for (int k = 0; k < 6; ++k) Ld(k, k) += 1e-12 * (1.0 + L(k, k));
  const Vec6 mu = Ld.ldlt().solve(b);
  a.prior_center = mu.allFinite() ? SE3::exp(mu) * c0 : c0;
  a.prior_matrix = L;
}

double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

}  // namespace thermomap::tracking_detail

namespace thermomap {

const char* toString(TrackStatus s) {
  switch (s) {
    case TrackStatus::Initializing: return "initializing";
    case TrackStatus::Tracked: return "tracked";
    case TrackStatus::Frozen: return "frozen";
    case TrackStatus::Lost: return "lost";
    case TrackStatus::Reinitialized: return "reinitialized";
  }
  return "?";
}

}  // namespace thermomap
