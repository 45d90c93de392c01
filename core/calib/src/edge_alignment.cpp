#include "thermomap/calib/edge_alignment.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/imgproc.hpp>

#include "cv_util.h"

namespace thermomap {

std::vector<Vec3> lidarDepthEdges(const std::vector<LidarPoint>& sweep, const EdgeAlignmentOptions& o) {
  std::map<int, std::vector<const LidarPoint*>> rings;
  for (const auto& p : sweep)
    if (p.range_m > 0) rings[p.ring].push_back(&p);
  std::vector<Vec3> edges;
  for (auto& [ring, pts] : rings) {
    std::sort(pts.begin(), pts.end(), [](const LidarPoint* a, const LidarPoint* b) { return a->azimuth_deg < b->azimuth_deg; });
    std::vector<char> mark(pts.size(), 0);
    for (std::size_t i = 1; i < pts.size(); ++i) {
      const LidarPoint& a = *pts[i - 1];
      const LidarPoint& b = *pts[i];
      if (b.azimuth_deg - a.azimuth_deg > o.max_azimuth_gap_deg) continue;
      const double jump = std::abs(double(a.range_m) - double(b.range_m));
      const double near = std::min(a.range_m, b.range_m);
      if (jump < o.min_jump_m || jump < o.min_jump_fraction * near) continue;
      mark[a.range_m < b.range_m ? i - 1 : i] = 1;
    }
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (mark[i]) edges.emplace_back(pts[i]->x, pts[i]->y, pts[i]->z);
  }
  return edges;
}

std::vector<float> thermalEdgeMap(const GrayImage& image, const EdgeAlignmentOptions& o) {
  cv::Mat m16 = calib_detail::toMat16(image);
  double lo = 0, hi = 0;
  calib_detail::percentileRange(m16, cv::Mat(), 1.0, 99.0, lo, hi);
  cv::Mat f;
  m16.convertTo(f, CV_32F, 1.0 / std::max(1.0, hi - lo), -lo / std::max(1.0, hi - lo));
  cv::Mat gx, gy, mag;
  cv::Sobel(f, gx, CV_32F, 1, 0, 3);
  cv::Sobel(f, gy, CV_32F, 0, 1, 3);
  cv::magnitude(gx, gy, mag);
  if (o.edge_blur_px > 0) cv::GaussianBlur(mag, mag, cv::Size(0, 0), o.edge_blur_px);
  std::vector<float> out(std::size_t(image.width) * image.height);
  for (int y = 0; y < image.height; ++y) {
    const float* row = mag.ptr<float>(y);
    std::copy(row, row + image.width, out.begin() + std::size_t(y) * image.width);
  }
  return out;
}

EdgeAlignment edgeAlignmentScore(const std::vector<float>& map, int width, int height, const std::vector<Vec3>& edges,
                                 std::size_t sweep_in_image, const PinholeRadTan& cam, const SE3& T) {
  EdgeAlignment r;
  r.depth_edges = int(edges.size());
  r.projected_points = int(sweep_in_image);
  double mean_all = 0;
  for (float v : map) mean_all += v;
  mean_all /= std::max<std::size_t>(1, map.size());
  double sum = 0;
  for (const auto& X : edges) {
    const auto uv = cam.project(T * X, 0.3);
    if (!uv) continue;
    const int x = int(std::lround(uv->x())), y = int(std::lround(uv->y()));
    if (x < 0 || y < 0 || x >= width || y >= height) continue;
    sum += map[std::size_t(y) * width + x];
    ++r.projected_edges;
  }
  if (r.projected_edges > 0 && mean_all > 0) r.score = sum / r.projected_edges / mean_all;
  return r;
}

EdgeAlignment edgeAlignmentScore(const GrayImage& image, const std::vector<LidarPoint>& sweep, const PinholeRadTan& cam,
                                 const SE3& T, const EdgeAlignmentOptions& o) {
  const std::vector<float> map = thermalEdgeMap(image, o);
  const std::vector<Vec3> edges = lidarDepthEdges(sweep, o);
  std::size_t in_image = 0;
  for (const auto& p : sweep) {
    const auto uv = cam.project(T * Vec3(p.x, p.y, p.z), o.min_depth_m);
    if (uv && cam.inImage(*uv)) ++in_image;
  }
  return edgeAlignmentScore(map, image.width, image.height, edges, in_image, cam, T);
}

}  // namespace thermomap
