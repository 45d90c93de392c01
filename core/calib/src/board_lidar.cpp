// Board plane in one LiDAR sweep: the points whose camera rays hit the (dilated) board, then a PCL
// RANSAC plane and a least-squares polish on its inliers. PCL stays inside this file.
#include <algorithm>
#include <cmath>
#include <set>

#include <pcl/ModelCoefficients.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <Eigen/Eigenvalues>

#include "thermomap/calib/extrinsics.h"

namespace thermomap {

Plane Plane::fromPointNormal(const Vec3& point, const Vec3& normal) {
  Plane p;
  p.normal = normal.normalized();
  p.d = -p.normal.dot(point);
  if (p.d < 0) {
    p.normal = -p.normal;
    p.d = -p.d;
  }
  return p;
}

Plane boardPlaneInCamera(const SE3& T_cam_board) {
  return Plane::fromPointNormal(T_cam_board.translation(), T_cam_board.rotation().col(2));
}

namespace {

struct PlaneFit {
  Plane plane;
  double rms = 0;
  Vec3 eigenvalues = Vec3::Zero();  // ascending, of the point covariance
};

PlaneFit leastSquaresPlane(const std::vector<Vec3>& pts) {
  PlaneFit f;
  Vec3 mean = Vec3::Zero();
  for (const auto& p : pts) mean += p;
  mean /= double(pts.size());
  Mat3 C = Mat3::Zero();
  for (const auto& p : pts) C += (p - mean) * (p - mean).transpose();
  C /= double(pts.size());
  Eigen::SelfAdjointEigenSolver<Mat3> es(C);
  f.eigenvalues = es.eigenvalues();
  f.plane = Plane::fromPointNormal(mean, es.eigenvectors().col(0));
  double s = 0;
  for (const auto& p : pts) s += std::pow(f.plane.distance(p), 2);
  f.rms = std::sqrt(s / double(pts.size()));
  return f;
}

}  // namespace

std::optional<PlaneObservation> extractBoardPlane(const std::vector<LidarPoint>& points, const SE3& T_cam_board,
                                                  const BoardSpec& board, const PinholeRadTan& camera,
                                                  const SE3& T_cam_lidar_init, const BoardLidarOptions& opt,
                                                  std::string* reason) {
  auto fail = [&](const std::string& why) -> std::optional<PlaneObservation> {
    if (reason) *reason = why;
    return std::nullopt;
  };
  const Plane cam_plane = boardPlaneInCamera(T_cam_board);
  const SE3 T_board_cam = T_cam_board.inverse();
  const auto outline = board.outline();
  const double x0 = outline[0].x() - opt.dilate_m, x1 = outline[2].x() + opt.dilate_m;
  const double y0 = outline[0].y() - opt.dilate_m, y1 = outline[2].y() + opt.dilate_m;

  std::vector<Vec3> cand;
  std::vector<std::uint16_t> cand_ring;
  for (const auto& lp : points) {
    const Vec3 pv(lp.x, lp.y, lp.z);
    const Vec3 pc = T_cam_lidar_init * pv;
    if (pc.z() <= 0.05) continue;
    const auto uv = camera.project(pc);
    if (!uv || !camera.inImage(*uv)) continue;
    if (std::abs(cam_plane.distance(pc)) > opt.plane_gate_m) continue;
    // Where the pixel's ray meets the board: the point "falls on the board" in the image.
    const double denom = cam_plane.normal.dot(pc);
    if (std::abs(denom) < 1e-9) continue;
    const Vec3 hit = pc * (-cam_plane.d / denom);
    const Vec3 b = T_board_cam * hit;
    if (b.x() < x0 || b.x() > x1 || b.y() < y0 || b.y() > y1) continue;
    cand.push_back(pv);
    cand_ring.push_back(lp.ring);
  }
  if (int(cand.size()) < opt.min_points)
    return fail(std::to_string(cand.size()) + " LiDAR points on the board (need " + std::to_string(opt.min_points) +
                "); the board may be outside the LiDAR's view or the initial extrinsic far off");

  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(cand.size());
  for (const auto& p : cand) cloud->push_back(pcl::PointXYZ(float(p.x()), float(p.y()), float(p.z())));
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(opt.ransac_threshold_m);
  seg.setMaxIterations(opt.ransac_iterations);
  seg.setInputCloud(cloud);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coeff;
  seg.segment(inliers, coeff);
  if (inliers.indices.size() < 3 || coeff.values.size() != 4) return fail("RANSAC found no plane on the board");

  // Polish: least squares on the RANSAC inliers, then re-select inliers against the polished plane.
  std::vector<Vec3> in;
  for (int i : inliers.indices) in.push_back(cand[std::size_t(i)]);
  PlaneFit fit = leastSquaresPlane(in);
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < cand.size(); ++i)
    if (std::abs(fit.plane.distance(cand[i])) <= opt.ransac_threshold_m) idx.push_back(i);
  in.clear();
  std::set<std::uint16_t> rings;
  for (auto i : idx) {
    in.push_back(cand[i]);
    rings.insert(cand_ring[i]);
  }
  if (int(in.size()) < opt.min_points)
    return fail(std::to_string(in.size()) + " plane inliers on the board (need " + std::to_string(opt.min_points) + ")");
  if (int(rings.size()) < opt.min_rings)
    return fail("the board is crossed by " + std::to_string(rings.size()) + " LiDAR ring(s), need " +
                std::to_string(opt.min_rings) + " to fix its tilt; bring it closer or tilt the rig");
  fit = leastSquaresPlane(in);
  if (double(in.size()) < opt.min_inlier_fraction * double(cand.size()))
    return fail("only " + std::to_string(in.size()) + " of " + std::to_string(cand.size()) +
                " board points lie on one plane (board bent, occluded, or the extrinsic guess is far off)");
  if (fit.rms > opt.max_fit_rms_m)
    return fail("board plane fit RMS " + std::to_string(fit.rms) + " m exceeds " + std::to_string(opt.max_fit_rms_m));
  if (std::sqrt(std::max(0.0, fit.eigenvalues[1])) < 0.02)
    return fail("the board points lie along a line (too few rings or a thin sliver of the board)");

  PlaneObservation o;
  o.T_cam_board = T_cam_board;
  o.cam_plane = cam_plane;
  o.lidar_points = std::move(in);
  o.lidar_plane = fit.plane;
  o.plane_fit_rms_m = fit.rms;
  o.rings = int(rings.size());
  return o;
}

}  // namespace thermomap
