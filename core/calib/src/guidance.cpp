#include "thermomap/calib/guidance.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Eigenvalues>

#include "thermomap/calib/extrinsics.h"

namespace thermomap {

namespace {
constexpr double kDeg = M_PI / 180.0;
const char* kBarNames[4] = {"X", "Y", "size", "skew"};
const char* kBarAdvice[4] = {"hold the board further left and right in the image",
                             "hold the board higher and lower in the image",
                             "hold the board both near (filling the image) and far",
                             "tilt the board more (30 to 50 degrees, in different directions)"};

double l1(const ViewParams& a, const ViewParams& b) {
  return std::abs(a.x - b.x) + std::abs(a.y - b.y) + std::abs(a.size - b.size) + std::abs(a.skew - b.skew);
}

std::string percent(double v) { return std::to_string(int(std::lround(100 * v))) + " %"; }
}  // namespace

CoverageGrid makeCoverageGrid(int width, int height, int cols, int rows) {
  CoverageGrid g;
  g.width = std::max(1, width);
  g.height = std::max(1, height);
  g.cols = std::max(1, cols);
  g.rows = rows > 0 ? rows : std::max(1, int(std::lround(double(g.cols) * g.height / g.width)));
  g.counts.assign(std::size_t(g.cols) * g.rows, 0);
  return g;
}

void CoverageGrid::add(const std::vector<Eigen::Vector2d>& corners) {
  for (const auto& c : corners) {
    const int cx = int(std::floor(c.x() / width * cols)), cy = int(std::floor(c.y() / height * rows));
    if (cx < 0 || cy < 0 || cx >= cols || cy >= rows) continue;
    ++counts[std::size_t(cy) * cols + cx];
  }
}

double CoverageGrid::filledFraction() const {
  if (counts.empty()) return 0;
  const auto n = std::count_if(counts.begin(), counts.end(), [](int c) { return c > 0; });
  return double(n) / double(counts.size());
}

int CoverageGrid::maxCount() const { return counts.empty() ? 0 : *std::max_element(counts.begin(), counts.end()); }

CoverageGrid coverageGrid(const std::vector<BoardView>& views, int width, int height, int cols) {
  CoverageGrid g = makeCoverageGrid(width, height, cols);
  for (const auto& v : views) g.add(v.corners);
  return g;
}

CoverageAssessment assessCoverage(const std::vector<BoardView>& views, const BoardSpec& board, int width,
                                  int height, const SampleSelectorOptions& selector, const CoverageRequirements& req) {
  CoverageAssessment a;
  std::vector<ViewParams> params;
  for (const auto& v : views) params.push_back(viewParams(v.corners, board, width, height));
  a.bars = coverageOf(params, selector);
  a.image_fill = coverageGrid(views, width, height).filledFraction();
  if (int(views.size()) < req.min_views) {
    a.reason = std::to_string(views.size()) + " view" + (views.size() == 1 ? "" : "s") + " kept, the solver needs at least " +
               std::to_string(req.min_views);
    return a;
  }
  if (a.bars.enough) {
    a.sufficient = true;
    return a;
  }
  std::vector<std::string> missing;
  for (int k = 0; k < 4; ++k)
    if (a.bars.progress[std::size_t(k)] < req.min_progress[std::size_t(k)])
      missing.push_back(std::string("the ") + kBarNames[k] + " bar is at " + percent(a.bars.progress[std::size_t(k)]) +
                        " (need " + percent(req.min_progress[std::size_t(k)]) + "): " + kBarAdvice[k]);
  if (a.image_fill < req.min_image_fill)
    missing.push_back("kept corners cover " + percent(a.image_fill) + " of the image (need " +
                      percent(req.min_image_fill) + "): bring the board into the empty parts of the heat map, "
                      "the corners of the image matter most for the distortion");
  if (missing.empty()) {
    a.sufficient = true;
    return a;
  }
  for (std::size_t i = 0; i < missing.size(); ++i) a.reason += (i ? "; " : "") + missing[i];
  return a;
}

std::string hintSentence(const std::optional<ViewParams>& cur, const PoseHint& h) {
  if (!h.valid) return "coverage is complete: press Calibrate";
  std::vector<std::string> parts;
  std::string tilt;
  const double tx = h.tilt_x_deg, ty = h.tilt_y_deg;
  if (std::abs(ty) >= 10) tilt = ty > 0 ? "tilt the board left (its left edge away from the camera)"
                                        : "tilt the board right (its right edge away from the camera)";
  if (std::abs(tx) >= 10) {
    const std::string t = tx > 0 ? "tilt its bottom edge away from the camera" : "tilt its top edge away from the camera";
    tilt = tilt.empty() ? t : tilt + " and " + t;
  }
  if (cur) {
    const double ds = h.target.size - cur->size, dx = h.target.x - cur->x, dy = h.target.y - cur->y;
    if (ds > 0.08) parts.push_back("move closer");
    if (ds < -0.08) parts.push_back("move further away");
    if (dx > 0.15) parts.push_back("move the board right");
    if (dx < -0.15) parts.push_back("move the board left");
    if (dy > 0.15) parts.push_back("lower the board");
    if (dy < -0.15) parts.push_back("raise the board");
    if (std::abs(h.target.skew - cur->skew) > 0.15 || (!tilt.empty() && cur->skew < 0.15)) {
      if (!tilt.empty()) parts.push_back(tilt);
      else parts.push_back("hold the board square to the camera");
    }
    if (parts.empty()) parts.push_back("hold it still there");
  } else {
    const char* col = h.target.x < 0.34 ? "left" : h.target.x > 0.66 ? "right" : "centre";
    const char* row = h.target.y < 0.34 ? "top" : h.target.y > 0.66 ? "bottom" : "middle";
    std::string where = std::string("show the board in the ") + row + " " + col + " of the image";
    if (std::string(row) == "middle" && std::string(col) == "centre") where = "show the board in the centre of the image";
    parts.push_back(where);
    parts.push_back(h.target.size > 0.45 ? "close (filling the outline)" : "further away (as small as the outline)");
    if (!tilt.empty()) parts.push_back(tilt);
  }
  std::string s;
  for (std::size_t i = 0; i < parts.size(); ++i)
    s += (i == 0 ? "" : i + 1 == parts.size() ? " and " : ", ") + parts[i];
  if (!s.empty()) s[0] = char(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

PoseHint nextPoseHint(const std::vector<BoardView>& views, const std::optional<BoardView>& current,
                      const BoardSpec& board, int width, int height, const SampleSelectorOptions& selector,
                      const PoseHintOptions& o) {
  PinholeRadTan cam;
  if (o.camera) {
    cam = *o.camera;
  } else {
    cam.width = width;
    cam.height = height;
    cam.fx = cam.fy = 1.2 * width;
    cam.cx = 0.5 * (width - 1);
    cam.cy = 0.5 * (height - 1);
  }
  std::vector<ViewParams> kept;
  for (const auto& v : views) kept.push_back(viewParams(v.corners, board, width, height));
  const Coverage before = coverageOf(kept, selector);
  const CoverageGrid grid0 = coverageGrid(views, width, height);
  const double fill0 = grid0.filledFraction();
  std::optional<ViewParams> cur;
  if (current && int(current->corners.size()) == board.cornerCount())
    cur = viewParams(current->corners, board, width, height);

  const auto object = board.objectPoints();
  const auto plate = board.outline();
  const Vec3 centre(0.5 * (board.cols - 1) * board.square_m, 0.5 * (board.rows - 1) * board.square_m, 0);
  const double pattern_w = (board.cols + 1) * board.square_m;
  PoseHint best;
  double best_score = 1e-3;  // below this a candidate adds nothing worth a view
  std::vector<ViewParams> with = kept;
  with.emplace_back();
  for (double s : o.size_fractions) {
    const double d = cam.fx * pattern_w / (s * width);
    for (int gy = 0; gy < o.grid_y; ++gy)
      for (int gx = 0; gx < o.grid_x; ++gx) {
        const Eigen::Vector2d uv(width * (gx + 0.5) / o.grid_x, height * (gy + 0.5) / o.grid_y);
        const Vec3 at = cam.unproject(uv) * d;
        for (double tx : o.tilts_deg)
          for (double ty : o.tilts_deg) {
            const SO3 R = SO3::fromRPY(tx * kDeg, ty * kDeg, 0);
            const SE3 T(R, at - R * centre);
            std::vector<Eigen::Vector2d> px;
            px.reserve(object.size());
            bool inside = true;
            for (const auto& X : object) {
              const auto p = cam.project(T * X, 0.1);
              if (!p || !cam.inImage(*p, o.margin_px)) {
                inside = false;
                break;
              }
              px.push_back(*p);
            }
            if (!inside) continue;
            const ViewParams vp = viewParams(px, board, width, height);
            bool dup = false;
            for (const auto& k : kept) dup = dup || l1(vp, k) <= selector.min_param_distance;
            if (dup) continue;
            with.back() = vp;
            const Coverage after = coverageOf(with, selector);
            double gain = 0;
            for (int k = 0; k < 4; ++k) gain += after.progress[std::size_t(k)] - before.progress[std::size_t(k)];
            CoverageGrid g = grid0;
            g.add(px);
            gain += g.filledFraction() - fill0;
            const double score = gain - (cur ? 0.01 * l1(vp, *cur) : 0.0);
            if (score <= best_score) continue;
            best_score = score;
            best.valid = true;
            best.gain = gain;
            best.corners = px;
            best.target = vp;
            best.tilt_x_deg = tx;
            best.tilt_y_deg = ty;
            best.distance_m = d;
            best.T_cam_board = T;
            best.outline.clear();
            for (const auto& X : plate) {
              const auto p = cam.project(T * X, 0.1);
              best.outline.push_back(p ? *p : Eigen::Vector2d(uv));
            }
          }
      }
  }
  best.sentence = hintSentence(cur, best);
  return best;
}

std::string missingTiltAdvice(const std::vector<Vec3>& normals, double condition_warn) {
  if (normals.size() < 2) return "only " + std::to_string(normals.size()) + " board pose: hold the board in more poses";
  const double cond = normalsCondition(normals);
  if (std::isfinite(cond) && cond < condition_warn) return {};
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  for (const auto& n : normals) M += n.normalized() * n.normalized().transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);  // ascending eigenvalues
  const Eigen::Vector3d lam = es.eigenvalues().cwiseMax(0.0);
  const Eigen::Vector3d e = es.eigenvectors().col(0).cwiseAbs();
  // Two weak directions: the boards are (nearly) parallel.
  if (lam(1) < lam(2) / (condition_warn * condition_warn))
    return "all boards are nearly parallel: tilt the board left and right (about its vertical axis) and also "
           "forward and back (about its horizontal axis), 20 to 50 degrees";
  // The weakest direction is the normal component that never varies.
  if (e.x() >= e.y() && e.x() >= e.z())
    return "the boards were only tilted forward and back: also tilt the board left and right (about its vertical "
           "axis), 20 to 50 degrees";
  if (e.y() >= e.x() && e.y() >= e.z())
    return "the boards were only tilted left and right: also tilt the board forward and back (about its horizontal "
           "axis), 20 to 50 degrees";
  return "the boards were all strongly tilted the same way: also hold the board square to the camera";
}

}  // namespace thermomap
