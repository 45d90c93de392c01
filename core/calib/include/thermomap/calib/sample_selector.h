#pragma once
// Choosing calibration samples from a stream of board detections (the ROS / RTAB-Map calibrator's
// scheme): each view is summarised by where the board is in the image (X, Y), how large it is (size,
// i.e. distance) and how tilted it is (skew). A view is kept when the board is still and when these
// parameters differ enough from every kept view; coverage bars show how much of each range is filled.
#include <array>
#include <cstdint>
#include <vector>

#include "thermomap/calib/board.h"
#include "thermomap/calib/intrinsics.h"

namespace thermomap {

struct ViewParams {
  double x = 0, y = 0;  // board position in the image, 0..1
  double size = 0;      // sqrt(board area / image area), 0..1
  double skew = 0;      // 0 = square-on, 1 = strongly tilted
};
// The four outer inner-corners give the board quadrilateral (as in ROS camera_calibration).
ViewParams viewParams(const std::vector<Eigen::Vector2d>& corners, const BoardSpec& board, int width, int height);

struct SampleSelectorOptions {
  // L1 distance in (x, y, size, skew) below which a view duplicates a kept one.
  double min_param_distance = 0.2;
  // Ranges that count as full coverage of x, y, size and skew.
  std::array<double, 4> full_ranges{0.7, 0.7, 0.4, 0.5};
  int enough_views = 40;  // coverage is also "enough" with this many views
  // Board motion: mean corner displacement between consecutive offered detections, in pixels. Above
  // it the board is moving (motion blur, and a LiDAR sweep would see it elsewhere).
  double max_corner_motion_px = 0.6;
  // Consecutive still detections needed before a view can be accepted (covers the exposure and, for
  // the extrinsics, the LiDAR sweep).
  int min_still_detections = 3;
  // Largest frame-index gap between two detections that still counts as consecutive.
  std::uint64_t max_index_gap = 3;
};

enum class SampleVerdict { kAccepted, kNoBoard, kMoving, kSettling, kDuplicate };
const char* toString(SampleVerdict v);

struct Coverage {
  std::array<double, 4> progress{0, 0, 0, 0};  // x, y, size, skew, each 0..1
  int views = 0;
  bool enough = false;
};

class SampleSelector {
 public:
  SampleSelector(const BoardSpec& board, int width, int height, const SampleSelectorOptions& options = {});
  // Offer the next detection of the stream (in frame order). Call noBoard() for frames without one.
  SampleVerdict offer(const BoardView& view);
  // The operator's "take this view": keeps a detection whatever its stillness and similarity (a complete
  // board is still required). Returns false when the view has no complete board.
  bool take(const BoardView& view);
  void noBoard(std::uint64_t frame_index);
  Coverage coverage() const;
  const std::vector<BoardView>& samples() const { return samples_; }
  const std::vector<ViewParams>& sampleParams() const { return params_; }

 private:
  BoardSpec board_;
  int width_, height_;
  SampleSelectorOptions opt_;
  std::vector<BoardView> samples_;
  std::vector<ViewParams> params_;
  bool have_prev_ = false;
  BoardView prev_;
  int still_count_ = 0;
};

// The coverage bars of a set of kept views (what SampleSelector::coverage() reports for its samples).
Coverage coverageOf(const std::vector<ViewParams>& params, const SampleSelectorOptions& options = {});

// Mean distance between corresponding corners of two detections (pixels).
double meanCornerMotion(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b);

}  // namespace thermomap
