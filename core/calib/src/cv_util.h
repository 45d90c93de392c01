#pragma once
// OpenCV helpers shared by the calib sources (private: OpenCV never appears in a public header).
#include <opencv2/core.hpp>

#include "thermomap/calib/chessboard.h"
#include "thermomap/geometry/camera.h"
#include "thermomap/geometry/se3.h"

namespace thermomap::calib_detail {

void percentileRange(const cv::Mat& img16, const cv::Mat& mask, double low_pct, double high_pct, double& lo,
                     double& hi);
cv::Mat stretch(const cv::Mat& img16, double lo, double hi);
cv::Mat toMat16(const GrayImage& g);

cv::Matx33d cameraMatrix(const PinholeRadTan& c);
cv::Mat distCoeffs(const PinholeRadTan& c);
SE3 poseFromRvecTvec(const cv::Vec3d& rvec, const cv::Vec3d& tvec);
std::vector<cv::Point3f> objectPointsCv(const BoardSpec& board);
std::vector<cv::Point2f> toCv(const std::vector<Eigen::Vector2d>& c);

}  // namespace thermomap::calib_detail
