#include "thermomap/calib/sample_selector.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace thermomap {

const char* toString(SampleVerdict v) {
  switch (v) {
    case SampleVerdict::kAccepted: return "accepted";
    case SampleVerdict::kNoBoard: return "no board";
    case SampleVerdict::kMoving: return "board moving";
    case SampleVerdict::kSettling: return "waiting for the board to be still";
    case SampleVerdict::kDuplicate: return "too similar to a kept view";
  }
  return "?";
}

ViewParams viewParams(const std::vector<Eigen::Vector2d>& c, const BoardSpec& board, int width, int height) {
  ViewParams p;
  const int cols = board.cols, rows = board.rows;
  if (int(c.size()) != cols * rows) return p;
  const Eigen::Vector2d ul = c[0], ur = c[std::size_t(cols - 1)], dr = c[std::size_t(rows * cols - 1)],
                        dl = c[std::size_t((rows - 1) * cols)];
  // Quadrilateral area by the shoelace formula over ul, ur, dr, dl.
  auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); };
  const double area = 0.5 * std::abs(cross(ul, ur) + cross(ur, dr) + cross(dr, dl) + cross(dl, ul));
  const double border = std::sqrt(area);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& q : c) mean += q;
  mean /= double(c.size());
  p.x = std::clamp((mean.x() - border / 2) / std::max(1.0, width - border), 0.0, 1.0);
  p.y = std::clamp((mean.y() - border / 2) / std::max(1.0, height - border), 0.0, 1.0);
  p.size = std::sqrt(area / (double(width) * height));
  // Skew: how far the angle at the upper-right corner is from 90 degrees.
  const Eigen::Vector2d a = ul - ur, b = dr - ur;
  const double ang = std::acos(std::clamp(a.dot(b) / (a.norm() * b.norm() + 1e-12), -1.0, 1.0));
  p.skew = std::min(1.0, 2.0 * std::abs(M_PI / 2 - ang));
  return p;
}

double meanCornerMotion(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
  if (a.size() != b.size() || a.empty()) return std::numeric_limits<double>::infinity();
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]).norm();
  return s / double(a.size());
}

SampleSelector::SampleSelector(const BoardSpec& board, int width, int height, const SampleSelectorOptions& options)
    : board_(board), width_(width), height_(height), opt_(options) {}

void SampleSelector::noBoard(std::uint64_t) {
  have_prev_ = false;
  still_count_ = 0;
}

SampleVerdict SampleSelector::offer(const BoardView& view) {
  if (int(view.corners.size()) != board_.cornerCount()) {
    noBoard(view.frame_index);
    return SampleVerdict::kNoBoard;
  }
  const bool consecutive = have_prev_ && view.frame_index > prev_.frame_index &&
                           view.frame_index - prev_.frame_index <= opt_.max_index_gap;
  bool still = false;
  if (consecutive) still = meanCornerMotion(view.corners, prev_.corners) <= opt_.max_corner_motion_px;
  const bool moving = consecutive && !still;
  still_count_ = still ? still_count_ + 1 : 0;
  prev_ = view;
  have_prev_ = true;
  if (moving) return SampleVerdict::kMoving;
  // still_count_ counts still transitions; n still detections in a row give n - 1 transitions.
  if (still_count_ + 1 < opt_.min_still_detections) return SampleVerdict::kSettling;

  const ViewParams p = viewParams(view.corners, board_, width_, height_);
  double dmin = std::numeric_limits<double>::infinity();
  for (const auto& q : params_)
    dmin = std::min(dmin, std::abs(p.x - q.x) + std::abs(p.y - q.y) + std::abs(p.size - q.size) +
                              std::abs(p.skew - q.skew));
  if (dmin <= opt_.min_param_distance) return SampleVerdict::kDuplicate;
  samples_.push_back(view);
  params_.push_back(p);
  return SampleVerdict::kAccepted;
}

bool SampleSelector::take(const BoardView& view) {
  if (int(view.corners.size()) != board_.cornerCount()) return false;
  samples_.push_back(view);
  params_.push_back(viewParams(view.corners, board_, width_, height_));
  return true;
}

Coverage SampleSelector::coverage() const { return coverageOf(params_, opt_); }

Coverage coverageOf(const std::vector<ViewParams>& params, const SampleSelectorOptions& opt) {
  Coverage c;
  c.views = int(params.size());
  if (params.empty()) return c;
  std::array<double, 4> lo{1e9, 1e9, 1e9, 0.0}, hi{-1e9, -1e9, -1e9, -1e9};  // skew counts from 0
  for (const auto& p : params) {
    const std::array<double, 4> v{p.x, p.y, p.size, p.skew};
    for (int k = 0; k < 4; ++k) {
      if (k < 3) lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
  }
  bool all_full = true;
  for (int k = 0; k < 4; ++k) {
    c.progress[k] = std::clamp((hi[k] - lo[k]) / opt.full_ranges[k], 0.0, 1.0);
    all_full = all_full && c.progress[k] >= 1.0;
  }
  c.enough = all_full || c.views >= opt.enough_views;
  return c;
}

}  // namespace thermomap
