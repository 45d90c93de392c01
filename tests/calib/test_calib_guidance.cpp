// Capture guidance (coverage sufficiency with its reason, the next-pose hint and its sentence, the missing
// tilt of the extrinsics) and the edge-alignment verification score.
#include <gtest/gtest.h>

#include <random>

#include "guidance_study.h"
#include "synthetic.h"
#include "thermomap/calib/edge_alignment.h"
#include "thermomap/calib/extrinsics.h"
#include "thermomap/calib/guidance.h"

namespace thermomap {
namespace {

constexpr double kDeg = M_PI / 180.0;

BoardView viewAt(const SE3& T, std::mt19937& rng) {
  BoardView v;
  v.corners = test::projectCorners(T, test::testBoard(), test::testCamera(), 0.05, rng);
  return v;
}

TEST(GuidanceTest, CoverageInsufficientWithReasonUntilTheBarsFill) {
  const BoardSpec b = test::testBoard();
  const PinholeRadTan cam = test::testCamera();
  std::mt19937 rng(1);
  std::vector<BoardView> views;
  for (int i = 0; i < 3; ++i) views.push_back(viewAt(test::boardPose(b, 3.0, 0, 0, 0, 0.02 * i, 0), rng));
  CoverageAssessment a = assessCoverage(views, b, cam.width, cam.height);
  EXPECT_FALSE(a.sufficient);
  EXPECT_NE(a.reason.find("3 views kept"), std::string::npos) << a.reason;
  // Enough views but all square-on at the centre: the reason names the bars that are short.
  for (int i = 3; i < 8; ++i) views.push_back(viewAt(test::boardPose(b, 3.0 + 0.1 * i, 0, 0, 0, 0.02 * i, 0), rng));
  a = assessCoverage(views, b, cam.width, cam.height);
  EXPECT_FALSE(a.sufficient);
  EXPECT_NE(a.reason.find("the X bar"), std::string::npos) << a.reason;
  EXPECT_NE(a.reason.find("the skew bar"), std::string::npos) << a.reason;
  // Spread over the image, near and far, tilted: sufficient.
  for (double d : {2.2, 5.5})
    for (double x : {-0.6, 0.6})
      for (double y : {-0.4, 0.4})
        for (double tilt : {0.0, 0.7}) views.push_back(viewAt(test::boardPose(b, d, tilt, -tilt, 0, x * d / 2.5, y * d / 2.5), rng));
  a = assessCoverage(views, b, cam.width, cam.height);
  EXPECT_TRUE(a.sufficient) << a.reason;
  EXPECT_TRUE(a.reason.empty());
  EXPECT_GT(a.image_fill, 0.5);
}

TEST(GuidanceTest, HintGoesWhereTheHeatMapIsEmptyAndSaysHow) {
  const BoardSpec b = test::testBoard();
  const PinholeRadTan cam = test::testCamera();
  std::mt19937 rng(2);
  // Views only in the left half of the image: the hint must be on the right.
  std::vector<BoardView> views;
  for (int i = 0; i < 4; ++i) views.push_back(viewAt(test::boardPose(b, 4.0, 0.1 * i, 0, 0, -0.9, -0.3 + 0.2 * i), rng));
  const PoseHint h = nextPoseHint(views, views.back(), b, cam.width, cam.height);
  ASSERT_TRUE(h.valid);
  ASSERT_EQ(h.outline.size(), 4u);
  double mx = 0;
  for (const auto& p : h.outline) mx += p.x() / 4;
  EXPECT_GT(mx, cam.width / 2.0) << h.sentence;
  EXPECT_GT(h.gain, 0.1);
  EXPECT_NE(h.sentence.find("right"), std::string::npos) << h.sentence;
  // The hinted corners lie inside the image.
  for (const auto& p : h.corners) EXPECT_TRUE(cam.inImage(p));

  // Sentences relative to the board seen now.
  PoseHint near = h;
  near.target = {0.5, 0.5, 0.6, 0.0};
  near.tilt_x_deg = near.tilt_y_deg = 0;
  EXPECT_NE(hintSentence(ViewParams{0.5, 0.5, 0.2, 0.0}, near).find("ove closer"), std::string::npos);
  PoseHint tilt = near;
  tilt.target = {0.5, 0.5, 0.2, 0.5};
  tilt.tilt_y_deg = 35;
  EXPECT_NE(hintSentence(ViewParams{0.5, 0.5, 0.2, 0.0}, tilt).find("ilt the board left"), std::string::npos);
  tilt.tilt_y_deg = -35;
  EXPECT_NE(hintSentence(ViewParams{0.5, 0.5, 0.2, 0.0}, tilt).find("ilt the board right"), std::string::npos);
}

TEST(GuidanceTest, FollowingTheHintFillsTheBarsInFewerPosesThanRandomPoses) {
  int hint = 0, random = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    hint += test::posesToFillBars(true, seed);
    random += test::posesToFillBars(false, seed);
  }
  EXPECT_LT(hint, random) << "hint " << hint << " random " << random;
}

TEST(GuidanceTest, MissingTiltIsNamed) {
  std::vector<Vec3> only_lr, only_fb, parallel, good;
  for (double a : {-0.5, -0.2, 0.1, 0.4}) {
    only_lr.push_back(SO3::fromRPY(0, a, 0).matrix().col(2));
    only_fb.push_back(SO3::fromRPY(a, 0, 0).matrix().col(2));
    parallel.push_back(SO3::fromRPY(0.01 * a, 0.01 * a, 0).matrix().col(2));
    good.push_back(SO3::fromRPY(2 * a, 0, 0).matrix().col(2));
    good.push_back(SO3::fromRPY(0, 2 * a, 0).matrix().col(2));
  }
  EXPECT_NE(missingTiltAdvice(only_lr).find("also tilt the board forward and back"), std::string::npos)
      << missingTiltAdvice(only_lr);
  EXPECT_NE(missingTiltAdvice(only_fb).find("also tilt the board left and right"), std::string::npos)
      << missingTiltAdvice(only_fb);
  EXPECT_NE(missingTiltAdvice(parallel).find("parallel"), std::string::npos) << missingTiltAdvice(parallel);
  EXPECT_EQ(missingTiltAdvice(good), "") << normalsCondition(good);
}

TEST(EdgeAlignmentTest, OneDegreeRotationErrorLowersTheScore) {
  const BoardSpec b = test::testBoard();
  const PinholeRadTan cam = test::testCamera();
  const SE3 T = test::trueCamLidar();
  std::mt19937 rng(3);
  double s_true = 0, s_yaw = 0, s_pitch = 0;
  int n = 0;
  for (double roll : {-0.45, 0.45})
    for (double d : {3.0}) {
      const SE3 Tcb = test::boardPose(b, d, 0.2, -0.3, roll, 0.2, 0.1);
      const ThermalFrame f = test::renderBoardFrame(Tcb, b, cam, 60, 2.0, rng);
      const auto sweep = test::sweepBoard(Tcb, b, T, 0.02, rng, 1.5);
      const GrayImage img = GrayImage::fromFrame(f);
      const EdgeAlignment good = edgeAlignmentScore(img, sweep, cam, T);
      ASSERT_GT(good.projected_edges, 10);
      s_true += good.score;
      // One degree about the camera's vertical and horizontal axes.
      s_yaw += edgeAlignmentScore(img, sweep, cam, SE3(SO3::fromRPY(0, 1 * kDeg, 0), Vec3::Zero()) * T).score;
      s_pitch += edgeAlignmentScore(img, sweep, cam, SE3(SO3::fromRPY(1 * kDeg, 0, 0), Vec3::Zero()) * T).score;
      ++n;
    }
  EXPECT_GT(s_true / n, 1.5) << "aligned depth edges lie on thermal edges";
  EXPECT_LT(s_yaw, 0.8 * s_true) << s_yaw / n << " vs " << s_true / n;
  EXPECT_LT(s_pitch, 0.8 * s_true) << s_pitch / n << " vs " << s_true / n;
}

}  // namespace
}  // namespace thermomap
