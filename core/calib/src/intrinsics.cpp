#include "thermomap/calib/intrinsics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <opencv2/calib3d.hpp>

#include "cv_util.h"
#include "thermomap/calib/errors.h"

namespace thermomap {

namespace calib_detail {

cv::Matx33d cameraMatrix(const PinholeRadTan& c) { return {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1}; }
cv::Mat distCoeffs(const PinholeRadTan& c) { return (cv::Mat_<double>(1, 5) << c.k1, c.k2, c.p1, c.p2, c.k3); }

SE3 poseFromRvecTvec(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  Mat3 Re;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Re(i, j) = R(i, j);
  return SE3(SO3(Re), Vec3(tvec[0], tvec[1], tvec[2]));
}

std::vector<cv::Point3f> objectPointsCv(const BoardSpec& board) {
  std::vector<cv::Point3f> o;
  for (const auto& p : board.objectPoints()) o.emplace_back(float(p.x()), float(p.y()), float(p.z()));
  return o;
}

std::vector<cv::Point2f> toCv(const std::vector<Eigen::Vector2d>& c) {
  std::vector<cv::Point2f> o;
  o.reserve(c.size());
  for (const auto& p : c) o.emplace_back(float(p.x()), float(p.y()));
  return o;
}

}  // namespace calib_detail

using namespace calib_detail;

namespace {

double reprojectionRms(const std::vector<cv::Point3f>& obj, const std::vector<cv::Point2f>& img,
                       const cv::Vec3d& rvec, const cv::Vec3d& tvec, const cv::Matx33d& K, const cv::Mat& D) {
  std::vector<cv::Point2f> proj;
  cv::projectPoints(obj, rvec, tvec, K, D, proj);
  double s = 0;
  for (std::size_t i = 0; i < img.size(); ++i) {
    const cv::Point2f d = proj[i] - img[i];
    s += d.dot(d);
  }
  return std::sqrt(s / double(std::max<std::size_t>(1, img.size())));
}

}  // namespace

bool boardPoseFromCorners(const std::vector<Eigen::Vector2d>& corners, const BoardSpec& board,
                          const PinholeRadTan& camera, SE3& T_cam_board, double* rms_px) {
  if (int(corners.size()) != board.cornerCount()) return false;
  const auto obj = objectPointsCv(board);
  const auto img = toCv(corners);
  const cv::Matx33d K = cameraMatrix(camera);
  const cv::Mat D = distCoeffs(camera);
  cv::Vec3d rvec, tvec;
  // IPPE is exact for planar targets and has no local-minimum trouble; LM polishes it.
  if (!cv::solvePnP(obj, img, K, D, rvec, tvec, false, cv::SOLVEPNP_IPPE)) {
    if (!cv::solvePnP(obj, img, K, D, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE)) return false;
  }
  cv::solvePnPRefineLM(obj, img, K, D, rvec, tvec);
  if (tvec[2] <= 0) return false;
  T_cam_board = poseFromRvecTvec(rvec, tvec);
  if (rms_px) *rms_px = reprojectionRms(obj, img, rvec, tvec, K, D);
  return true;
}

IntrinsicsResult calibrateIntrinsics(const std::vector<BoardView>& views, const BoardSpec& board, int width,
                                     int height, const IntrinsicsOptions& options) {
  std::vector<std::size_t> valid;
  for (std::size_t i = 0; i < views.size(); ++i)
    if (int(views[i].corners.size()) == board.cornerCount()) valid.push_back(i);
  if (int(valid.size()) < options.min_views)
    throw CalibrationError("intrinsics: " + std::to_string(valid.size()) + " board views with all " +
                           std::to_string(board.cornerCount()) + " corners, need at least " +
                           std::to_string(options.min_views) +
                           "; record more views of the whole board at different positions and tilts");

  const auto obj = objectPointsCv(board);
  int flags = 0;
  if (!options.estimate_k3) flags |= cv::CALIB_FIX_K3;
  if (!options.estimate_tangential) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  const cv::TermCriteria term(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-10);

  IntrinsicsResult res;
  std::vector<std::size_t> used = valid;
  cv::Mat K, D, std_intr, std_extr, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  double rms = 0;
  for (int round = 0;; ++round) {
    std::vector<std::vector<cv::Point3f>> O(used.size(), obj);
    std::vector<std::vector<cv::Point2f>> I;
    for (auto i : used) I.push_back(toCv(views[i].corners));
    K = cv::Mat();
    D = cv::Mat();
    rms = cv::calibrateCamera(O, I, cv::Size(width, height), K, D, rvecs, tvecs, std_intr, std_extr,
                                      per_view, flags, term);
    if (round >= options.max_outlier_rounds) break;
    std::vector<double> e(per_view.begin<double>(), per_view.end<double>());
    std::vector<double> sorted = e;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double thr = std::max(options.outlier_abs_px, options.outlier_factor * sorted[sorted.size() / 2]);
    std::vector<std::size_t> keep;
    for (std::size_t k = 0; k < used.size(); ++k)
      if (e[k] <= thr) keep.push_back(used[k]);
    if (keep.size() == used.size() || int(keep.size()) < options.min_views) break;
    used = keep;
  }

  PinholeRadTan& cam = res.camera;
  cam.width = width;
  cam.height = height;
  cam.fx = K.at<double>(0, 0);
  cam.fy = K.at<double>(1, 1);
  cam.cx = K.at<double>(0, 2);
  cam.cy = K.at<double>(1, 2);
  const double* d = D.ptr<double>();
  const int nd = int(D.total());
  cam.k1 = nd > 0 ? d[0] : 0;
  cam.k2 = nd > 1 ? d[1] : 0;
  cam.p1 = nd > 2 ? d[2] : 0;
  cam.p2 = nd > 3 ? d[3] : 0;
  cam.k3 = nd > 4 ? d[4] : 0;
  res.rms_px = rms;
  res.used = used;
  for (std::size_t i : valid)
    if (std::find(used.begin(), used.end(), i) == used.end()) res.rejected.push_back(i);
  const double* s = std_intr.ptr<double>();
  res.std_fx = s[0];
  res.std_fy = s[1];
  res.std_cx = s[2];
  res.std_cy = s[3];
  res.std_dist.assign(s + 4, s + 9);

  res.view_rms_px.assign(views.size(), -1.0);
  res.T_cam_board.assign(views.size(), SE3());
  for (std::size_t k = 0; k < used.size(); ++k) {
    const cv::Vec3d rv(rvecs[k].ptr<double>()), tv(tvecs[k].ptr<double>());
    res.T_cam_board[used[k]] = poseFromRvecTvec(rv, tv);
    res.view_rms_px[used[k]] = per_view.at<double>(int(k));
  }
  for (std::size_t i : res.rejected) {
    double e = -1;
    SE3 T;
    if (boardPoseFromCorners(views[i].corners, board, cam, T, &e)) {
      res.T_cam_board[i] = T;
      res.view_rms_px[i] = e;
    }
  }
  return res;
}

}  // namespace thermomap
