// Extrinsics: exact recovery without noise, the paper's three-plane selection, board extraction from a
// sweep, degenerate inputs that must give a clear error, and accuracy with realistic noise.
#include <gtest/gtest.h>

#include <random>

#include "synthetic.h"
#include "thermomap/calib/extrinsics.h"
#include "thermomap/calib/intrinsics.h"

namespace thermomap {
namespace {

using test::testBoard;
using test::testCamera;
using test::trueCamLidar;

// Plane observations straight from the geometry (no LiDAR simulation): points on the board in the
// camera frame, mapped into the LiDAR frame with the true transform.
std::vector<PlaneObservation> exactObservations(const std::vector<SE3>& poses, const SE3& T_cl) {
  std::vector<PlaneObservation> obs;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    PlaneObservation o;
    o.view = i;
    o.T_cam_board = poses[i];
    o.cam_plane = boardPlaneInCamera(poses[i]);
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 10; ++x)
        o.lidar_points.push_back(T_cl.inverse() * (poses[i] * Vec3(-0.1 + 0.1 * x, -0.1 + 0.1 * y, 0)));
    const Vec3 nl = T_cl.rotation().transpose() * o.cam_plane.normal;
    o.lidar_plane = Plane::fromPointNormal(o.lidar_points[0], nl);
    o.rings = 8;
    obs.push_back(o);
  }
  return obs;
}

TEST(ExtrinsicsTest, NoiseFreePlanePairsGiveTheExactTransform) {
  const BoardSpec b = testBoard();
  std::mt19937 rng(7);
  const auto poses = test::randomBoardPoses(b, 8, rng);
  const SE3 T = trueCamLidar();
  const auto obs = exactObservations(poses, T);

  const SE3 cf = closedFormExtrinsic(obs, {0, 1, 2, 3, 4, 5, 6, 7});
  EXPECT_LT(rotationErrorDeg(cf, T), 1e-7);
  EXPECT_LT(translationError(cf, T), 1e-9);

  const auto sel = selectThreePlanes({obs[0].cam_plane.normal, obs[1].cam_plane.normal, obs[2].cam_plane.normal});
  const SE3 cf3 = closedFormExtrinsic(obs, {sel[0], sel[1], sel[2]});
  EXPECT_LT(rotationErrorDeg(cf3, T), 1e-7);
  EXPECT_LT(translationError(cf3, T), 1e-9);

  // Refinement from a perturbed start lands on the truth.
  const SE3 start = SE3::exp((Vec6() << 0.03, -0.02, 0.04, 0.05, -0.04, 0.03).finished()) * T;
  const RefineResult r = refineExtrinsic(obs, {0, 1, 2, 3, 4, 5, 6, 7}, start, testCamera(), b,
                                         RefineOptions{0.01, 0.3, 2.5, 100, false});
  EXPECT_TRUE(r.converged);
  EXPECT_LT(rotationErrorDeg(r.T_cam_lidar, T), 1e-6);
  EXPECT_LT(translationError(r.T_cam_lidar, T), 1e-8);
  EXPECT_LT(r.point_to_plane_rms_m, 1e-8);
}

TEST(ExtrinsicsTest, ThreePlaneSelectionPicksTheMostDifferentNormals) {
  // Five nearly frontal boards and three strongly tilted in different directions.
  std::vector<Vec3> n{Vec3(0.01, 0.0, -1).normalized(),  Vec3(0.3, 0.0, -1).normalized(),
                      Vec3(0.0, 0.02, -1).normalized(),  Vec3(-0.6, 0.5, -1).normalized(),
                      Vec3(0.02, 0.02, -1).normalized(), Vec3(0.7, 0.5, -1).normalized(),
                      Vec3(-0.01, 0.01, -1).normalized(), Vec3(0.0, -0.9, -1).normalized()};
  auto s = selectThreePlanes(n);
  std::sort(s.begin(), s.end());
  EXPECT_EQ(s[0], 3u);
  EXPECT_EQ(s[1], 5u);
  EXPECT_EQ(s[2], 7u);
  // Brute force agrees: no other triple has a smaller sum of pairwise dot products.
  const double best = n[s[0]].dot(n[s[1]]) + n[s[1]].dot(n[s[2]]) + n[s[2]].dot(n[s[0]]);
  for (std::size_t a = 0; a < n.size(); ++a)
    for (std::size_t b = a + 1; b < n.size(); ++b)
      for (std::size_t c = b + 1; c < n.size(); ++c)
        EXPECT_GE(n[a].dot(n[b]) + n[b].dot(n[c]) + n[c].dot(n[a]), best - 1e-12);
}

TEST(ExtrinsicsTest, BoardExtractionKeepsTheBoardAndDropsTheWall) {
  const BoardSpec b = testBoard();
  const SE3 T = trueCamLidar();
  std::mt19937 rng(3);
  const SE3 Tcb = test::boardPose(b, 3.0, 0.3, -0.4, 0.1);
  const auto pts = test::sweepBoard(Tcb, b, T, 0.02, rng, 0.6);
  // A start 2 degrees and 5 cm off, as a rig drawing would give.
  const SE3 init = SE3::exp((Vec6() << 0.02, -0.02, 0.02, 0.03, 0.03, -0.03).finished()) * T;
  std::string why;
  const auto o = extractBoardPlane(pts, Tcb, b, testCamera(), init, BoardLidarOptions{}, &why);
  ASSERT_TRUE(o.has_value()) << why;
  EXPECT_GE(o->rings, 4);
  EXPECT_GT(o->lidar_points.size(), 200u);
  EXPECT_LT(o->plane_fit_rms_m, 0.03);
  EXPECT_GT(o->plane_fit_rms_m, 0.01);
  const Plane truth = Plane::fromPointNormal(T.inverse() * Tcb.translation(), T.rotation().transpose() * Tcb.rotation().col(2));
  EXPECT_GT(o->lidar_plane.normal.dot(truth.normal), std::cos(2.0 * M_PI / 180));
  EXPECT_NEAR(o->lidar_plane.d, truth.d, 0.01);
  // No wall point survives: every inlier lies on the true board plane.
  for (const auto& p : o->lidar_points) EXPECT_LT(std::abs(truth.distance(p)), 0.12);
}

TEST(ExtrinsicsTest, NoisyViewsMeetTheAccuracyTarget) {
  const BoardSpec b = testBoard();
  const PinholeRadTan cam = testCamera();
  const SE3 T = trueCamLidar();
  std::mt19937 rng(11);
  const auto poses = test::randomBoardPoses(b, 20, rng);
  const SE3 init = SE3::exp((Vec6() << 0.02, 0.015, -0.02, 0.04, -0.03, 0.03).finished()) * T;
  std::vector<PlaneObservation> obs;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto corners = test::projectCorners(poses[i], b, cam, 0.3, rng);
    SE3 Tcb;
    ASSERT_TRUE(boardPoseFromCorners(corners, b, cam, Tcb));
    const auto pts = test::sweepBoard(poses[i], b, T, 0.02, rng, 0.8);
    auto o = extractBoardPlane(pts, Tcb, b, cam, init, BoardLidarOptions{});
    if (!o) continue;
    o->corners = corners;
    o->view = i;
    obs.push_back(*o);
  }
  ASSERT_GE(obs.size(), 15u);
  const ExtrinsicsReport rep = calibrateExtrinsics(obs, cam, b);
  EXPECT_TRUE(rep.converged);
  EXPECT_LT(rotationErrorDeg(rep.refined, T), 0.2);
  EXPECT_LT(translationError(rep.refined, T), 0.006);
  ASSERT_TRUE(rep.joint.has_value());
  EXPECT_LT(rotationErrorDeg(*rep.joint, T), 0.2);
  EXPECT_LT(translationError(*rep.joint, T), 0.006);
  // The refinement improves on the three-plane closed form, and the report is self-consistent.
  EXPECT_LE(translationError(rep.refined, T), translationError(rep.closed_form, T) + 1e-3);
  EXPECT_NEAR(rep.point_to_plane_rms_m, 0.02, 0.006);
  EXPECT_GT(rep.holdout_rms_m, 0.01);
  EXPECT_LT(rep.holdout_rms_m, 0.03);
  EXPECT_TRUE(rep.covariance_ok);
  EXPECT_GT(rep.std_trans_m.maxCoeff(), 0.0);
  EXPECT_LT(rep.std_trans_m.maxCoeff(), 0.01);
  EXPECT_LT(rep.condition, 8.0);
  EXPECT_TRUE(rep.warnings.empty());
}

TEST(ExtrinsicsTest, ParallelBoardsAreRejectedWithAClearError) {
  const BoardSpec b = testBoard();
  std::vector<SE3> poses;
  for (int i = 0; i < 10; ++i) poses.push_back(test::boardPose(b, 2.0 + 0.3 * i, 0.0, 0.0, 0.1 * i, 0.1 * i, 0));
  const auto obs = exactObservations(poses, trueCamLidar());
  try {
    calibrateExtrinsics(obs, testCamera(), b);
    FAIL() << "parallel boards must not give an answer";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("too alike"), std::string::npos) << e.what();
  }
}

TEST(ExtrinsicsTest, BoardsTiltedAboutOneAxisOnlyAreRejected) {
  const BoardSpec b = testBoard();
  std::vector<SE3> poses;
  for (int i = 0; i < 10; ++i) poses.push_back(test::boardPose(b, 3.0, 0.0, -0.6 + 0.13 * i, 0.0));
  const auto obs = exactObservations(poses, trueCamLidar());
  EXPECT_THROW(calibrateExtrinsics(obs, testCamera(), b), CalibrationError);
}

TEST(ExtrinsicsTest, TooFewRingsOnTheBoardIsReported) {
  const BoardSpec b = testBoard();
  std::mt19937 rng(5);
  // 14 m away the 0.8 m board spans about 3 degrees: one or two of the 2-degree-spaced rings.
  const SE3 Tcb = test::boardPose(b, 14.0, 0.0, 0.2, 0.0, 0.0, 0.15);
  const auto pts = test::sweepBoard(Tcb, b, trueCamLidar(), 0.02, rng);
  BoardLidarOptions opt;
  opt.min_points = 10;
  std::string why;
  const auto o = extractBoardPlane(pts, Tcb, b, testCamera(), trueCamLidar(), opt, &why);
  EXPECT_FALSE(o.has_value());
  EXPECT_NE(why.find("ring"), std::string::npos) << why;
}

TEST(ExtrinsicsTest, NoBoardInTheLidarViewIsReported) {
  const BoardSpec b = testBoard();
  std::mt19937 rng(5);
  const SE3 Tcb = test::boardPose(b, 3.0, 0.2, 0.2, 0.0);
  // The sweep sees only a wall: the board is somewhere else entirely.
  const auto pts = test::sweepBoard(test::boardPose(b, 3.0, 0.2, 0.2, 0.0, 0.0, -40.0), b, trueCamLidar(), 0.02,
                                    rng, 3.0);
  std::string why;
  EXPECT_FALSE(extractBoardPlane(pts, Tcb, b, testCamera(), trueCamLidar(), BoardLidarOptions{}, &why).has_value());
  EXPECT_NE(why.find("points on the board"), std::string::npos) << why;
  EXPECT_FALSE(extractBoardPlane({}, Tcb, b, testCamera(), trueCamLidar(), BoardLidarOptions{}, &why).has_value());
  // And with no usable view at all the solver refuses instead of guessing.
  EXPECT_THROW(calibrateExtrinsics({}, testCamera(), b), CalibrationError);
}

}  // namespace
}  // namespace thermomap
