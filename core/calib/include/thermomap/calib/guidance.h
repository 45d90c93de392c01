#pragma once
// Capture guidance for the intrinsics (what the GUI wizard shows and `thermomap-cli calibrate coverage`
// prints): a heat map of the kept corners over the image, whether the coverage is sufficient to calibrate
// (and why not), and the next-pose hint: the board pose that would add the most coverage, as an outline on
// the image and a sentence ("move closer", "tilt the board left"). For the extrinsics: which tilt is missing
// from a set of board normals. No Qt, no OpenCV in this header.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "thermomap/calib/board.h"
#include "thermomap/calib/intrinsics.h"
#include "thermomap/calib/sample_selector.h"
#include "thermomap/geometry/camera.h"
#include "thermomap/geometry/se3.h"

namespace thermomap {

// Corner counts on a grid of cells over the image.
struct CoverageGrid {
  int cols = 0, rows = 0;
  int width = 0, height = 0;      // image size the grid covers
  std::vector<int> counts;        // row-major, cols * rows
  int at(int c, int r) const { return counts[std::size_t(r) * cols + c]; }
  double filledFraction() const;  // cells holding at least one corner
  int maxCount() const;
  void add(const std::vector<Eigen::Vector2d>& corners);
};
// cols x rows cells; rows = 0 picks square-ish cells (cols * height / width).
CoverageGrid makeCoverageGrid(int width, int height, int cols = 16, int rows = 0);
CoverageGrid coverageGrid(const std::vector<BoardView>& views, int width, int height, int cols = 16);

struct CoverageRequirements {
  int min_views = 6;                                   // the solver's minimum (IntrinsicsOptions::min_views)
  // x, y, size, skew bars (the selector's "full" is 1.0 on each). Below full on purpose: 24 hand-held real
  // views (the shared 6x5 folder: X 85 %, Y 34 %, size 39 %, fill 48 %) give a principal point to +-5 px
  // and must be allowed; views clustered in one place or all square-on must not.
  std::array<double, 4> min_progress{0.5, 0.3, 0.35, 0.3};
  double min_image_fill = 0.4;                         // heat-map cells with a corner
};

struct CoverageAssessment {
  Coverage bars;                  // the SampleSelector's X / Y / size / skew bars
  double image_fill = 0;          // heat-map cells with a kept corner, 0..1
  bool sufficient = false;
  std::string reason;             // why not (empty when sufficient), e.g. "the size bar is at 20 % (need 40 %): ..."
};

// Sufficient when there are at least min_views views and either the selector says "enough" (every bar full,
// or its enough_views) or every bar reaches its minimum and the heat map is filled enough.
CoverageAssessment assessCoverage(const std::vector<BoardView>& views, const BoardSpec& board, int width,
                                  int height, const SampleSelectorOptions& selector = {},
                                  const CoverageRequirements& req = {});

// A board pose the operator is asked to show next.
struct PoseHint {
  bool valid = false;                         // false when every candidate is useless (coverage complete)
  std::vector<Eigen::Vector2d> outline;       // the board plate's 4 corners in the image, pixels
  std::vector<Eigen::Vector2d> corners;       // the inner corners there (for the coverage gain)
  ViewParams target;                          // its X / Y / size / skew
  double tilt_x_deg = 0, tilt_y_deg = 0;      // board tilt about the camera's horizontal / vertical axis
  double distance_m = 0;
  SE3 T_cam_board;                            // the candidate pose, in the frame of the camera used to place it
  double gain = 0;                            // coverage added (sum of bar increases + heat-map fill increase)
  std::string sentence;                       // what to do, e.g. "move closer and tilt the board left"
};

struct PoseHintOptions {
  // The camera used to place candidate boards; unset: a guess from the image size (fx = fy = 1.2 x width,
  // the centre of the image; about a 45 degree lens).
  std::optional<PinholeRadTan> camera;
  std::array<double, 4> size_fractions{0.25, 0.4, 0.55, 0.7};  // board width / image width of the candidates
  int grid_x = 5, grid_y = 4;                                // candidate centres over the image
  std::vector<double> tilts_deg{-35, 0, 35};                 // about each axis
  double margin_px = 8;                                      // every corner this far inside the image
};

// The candidate (distances x positions x tilts, each seen through the camera, every corner inside the image,
// not a duplicate of a kept view for `selector`) that adds the most coverage to `views`; ties go to the one
// nearest the current view. `current`: the board detected now, if any (the sentence is relative to it).
PoseHint nextPoseHint(const std::vector<BoardView>& views, const std::optional<BoardView>& current,
                      const BoardSpec& board, int width, int height, const SampleSelectorOptions& selector = {},
                      const PoseHintOptions& options = {});

// The sentence for going from the board seen now (or none) to the hinted pose.
std::string hintSentence(const std::optional<ViewParams>& current, const PoseHint& hint);

// Extrinsics: which board tilt is missing from a set of camera-frame board normals (the direction of the
// smallest spread). Empty when the normals span the three directions well (condition below warn).
std::string missingTiltAdvice(const std::vector<Vec3>& camera_normals, double condition_warn = 8.0);

}  // namespace thermomap
