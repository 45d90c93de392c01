#pragma once
// The guidance study (issue 15): how many board poses an operator shows before the four coverage bars are
// full, when following the next-pose hint versus holding the board at random poses. Each pose is projected
// through the true camera (not the guess the hint uses), with corner noise; an operator following the hint
// is imprecise (position +-5 % of the distance, tilts +-5 degrees, roll +-5 degrees); random poses come from
// the same space the hint chooses from (see randomPose); each pose is held still
// for three frames and offered to the engine's SampleSelector like a stream. Shared by the test and the
// calib_guidance_study tool.
#include <random>

#include "synthetic.h"
#include "thermomap/calib/guidance.h"
#include "thermomap/calib/sample_selector.h"

namespace thermomap::test {

inline bool barsFull(const Coverage& c) {
  for (double p : c.progress)
    if (p < 1.0) return false;
  return true;
}

// Poses shown until every bar is full (until_sufficient: until assessCoverage() enables Calibrate), or
// max_poses + 1 when that never happens.
inline int posesToFillBars(bool follow_hint, std::uint64_t seed, int max_poses = 80, Coverage* final_coverage = nullptr,
                           bool until_sufficient = false) {
  const BoardSpec b = testBoard();
  const PinholeRadTan cam = testCamera();
  std::mt19937 rng(std::uint32_t(seed * 7919 + (follow_hint ? 1 : 2)));
  std::uniform_real_distribution<double> U(-1, 1);
  SampleSelector sel(b, cam.width, cam.height);
  std::uint64_t frame = 0;
  const double pattern_w = (b.cols + 1) * b.square_m;
  std::optional<BoardView> current;
  auto visible = [&](const SE3& T, std::vector<Eigen::Vector2d>& px) {
    px.clear();
    for (const auto& X : b.objectPoints()) {
      const auto p = cam.project(T * X, 0.1);
      if (!p || !cam.inImage(*p, 2)) return false;
      px.push_back(*p);
    }
    return true;
  };
  // Random poses from the same space the hint chooses from: board width 25..70 % of the image, centred
  // anywhere in the image, tilted up to 35 degrees about each axis; kept when every corner is visible.
  auto randomPose = [&]() {
    const Vec3 centre(0.5 * (b.cols - 1) * b.square_m, 0.5 * (b.rows - 1) * b.square_m, 0);
    // The size first (uniform), then a position and tilt where that board is visible, so large boards are
    // not under-sampled by the visibility test.
    for (;;) {
      const double s = 0.25 + 0.45 * 0.5 * (U(rng) + 1);
      const double d = cam.fx * pattern_w / (s * cam.width);
      for (int attempt = 0; attempt < 500; ++attempt) {
      const Eigen::Vector2d uv(cam.width * 0.5 * (U(rng) + 1), cam.height * 0.5 * (U(rng) + 1));
      const SO3 R = SO3::fromRPY(35 * M_PI / 180 * U(rng), 35 * M_PI / 180 * U(rng), 5 * M_PI / 180 * U(rng));
      const SE3 T(R, cam.unproject(uv) * d - R * centre);
      std::vector<Eigen::Vector2d> px;
      if (visible(T, px)) return T;
      }
    }
  };
  // The first pose is the operator's own choice in both arms.
  SE3 pose = randomPose();
  for (int n = 1; n <= max_poses; ++n) {
    std::vector<Eigen::Vector2d> px;
    if (!visible(pose, px)) pose = randomPose();
    sel.noBoard(frame++);  // the board moved between poses
    for (int k = 0; k < 3; ++k) {
      BoardView v;
      v.corners = projectCorners(pose, b, cam, 0.1, rng);
      v.frame_index = frame++;
      sel.offer(v);
      current = v;
    }
    if (final_coverage) *final_coverage = sel.coverage();
    if (!until_sufficient && barsFull(sel.coverage())) return n;
    if (until_sufficient && assessCoverage(sel.samples(), b, cam.width, cam.height).sufficient) return n;
    if (follow_hint) {
      const PoseHint h = nextPoseHint(sel.samples(), current, b, cam.width, cam.height);
      if (!h.valid) {
        pose = randomPose();
        continue;
      }
      const double d = h.T_cam_board.translation().norm();
      const SO3 jitter = SO3::fromRPY(5 * M_PI / 180 * U(rng), 5 * M_PI / 180 * U(rng), 5 * M_PI / 180 * U(rng));
      const Vec3 centre(0.5 * (b.cols - 1) * b.square_m, 0.5 * (b.rows - 1) * b.square_m, 0);
      const Vec3 c = h.T_cam_board * centre + 0.05 * d * Vec3(U(rng), U(rng), U(rng));
      const SO3 R = jitter * h.T_cam_board.so3();
      pose = SE3(R, c - R * centre);
    } else {
      pose = randomPose();
    }
  }
  return max_poses + 1;
}

}  // namespace thermomap::test
