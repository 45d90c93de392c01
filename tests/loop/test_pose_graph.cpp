// Pose graph: a square loop with drifted odometry is pulled back to the truth by one loop edge.
#include <gtest/gtest.h>

#include <random>

#include "thermomap/loop/pose_graph.h"

using namespace thermomap;

TEST(PoseGraph, SyntheticLoopCorrectsDrift) {
  // Truth: 80 keyframes around a 20 m x 20 m square (1 m apart), turning 90 deg at the corners.
  std::vector<SE3> truth;
  SE3 T;
  for (int i = 0; i < 80; ++i) {
    truth.push_back(T);
    const double yaw = (i % 20 == 19) ? M_PI / 2 : 0.0;
    T = T * SE3(SO3::fromRPY(0, 0, yaw), Vec3(1, 0, 0));
  }
  // Odometry: each relative motion with a small bias (yaw and scale drift) and noise.
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0, 1);
  PoseGraph g;
  SE3 odo = truth[0];
  g.setNode(0, odo);
  Mat6 info = Mat6::Identity();
  info.topLeftCorner<3, 3>() *= 1.0 / (0.002 * 0.002);
  info.bottomRightCorner<3, 3>() *= 1.0 / (0.01 * 0.01);
  for (int i = 1; i < 80; ++i) {
    const SE3 rel = truth[std::size_t(i - 1)].inverse() * truth[std::size_t(i)];
    Vec6 noise;
    noise << 0.001 * n(rng), 0.001 * n(rng), 0.004 + 0.001 * n(rng), 0.01 + 0.005 * n(rng), 0.005 * n(rng), 0.005 * n(rng);
    const SE3 meas = SE3::exp(noise) * rel;
    odo = odo * meas;
    g.setNode(i, odo);
    g.addEdge({i - 1, i, meas, info, false});
  }
  const double drift_before = (g.node(79).translation() - truth[79].translation()).norm();
  EXPECT_GT(drift_before, 1.0);
  // Loop edge: keyframe 79 seen from keyframe 0 (true relative pose, tight).
  Mat6 loop_info = info * 10.0;
  g.addEdge({0, 79, truth[0].inverse() * truth[79], loop_info, true});
  const PoseGraphSummary s = g.optimize();
  EXPECT_LT(s.final_cost, s.initial_cost * 1e-2);
  double worst = 0;
  for (int i = 0; i < 80; ++i)
    worst = std::max(worst, (g.node(i).translation() - truth[std::size_t(i)].translation()).norm());
  EXPECT_LT(worst, 0.25 * drift_before);
  EXPECT_LT((g.node(79).translation() - truth[79].translation()).norm(), 0.1);
  // The gauge node stays where it was.
  EXPECT_LT(g.node(0).log().norm(), 1e-12);
}

TEST(PoseGraph, CauchyLossLimitsABadLoop) {
  // A straight line of 10 nodes with exact odometry; a wrong loop edge claims node 9 sits 5 m off.
  PoseGraph g;
  Mat6 info = Mat6::Identity() * 1e4;
  for (int i = 0; i < 10; ++i) g.setNode(i, SE3(SO3(), Vec3(i, 0, 0)));
  for (int i = 1; i < 10; ++i) g.addEdge({i - 1, i, SE3(SO3(), Vec3(1, 0, 0)), info, false});
  g.addEdge({0, 9, SE3(SO3(), Vec3(9, 5, 0)), Mat6::Identity() * 1e2, true});
  PoseGraph plain = g;
  PoseGraphParams robust;
  robust.loop_loss_scale = 1.0;
  g.optimize(robust);
  plain.optimize();
  EXPECT_GT((plain.node(9).translation() - Vec3(9, 0, 0)).norm(), 2.0 * (g.node(9).translation() - Vec3(9, 0, 0)).norm());
  EXPECT_LT((g.node(9).translation() - Vec3(9, 0, 0)).norm(), 0.5);
}

TEST(PoseGraph, EdgeErrorIsIdentityForASatisfiedEdgeAndTheOffsetOtherwise) {
  // The loop closer postpones the solve for a loop the graph already satisfies: edgeError must tell the two apart.
  PoseGraph g;
  g.setNode(0, SE3(SO3::fromRPY(0, 0, 0.3), Vec3(1, 2, 0)));
  g.setNode(1, g.node(0) * SE3(SO3::fromRPY(0, 0, 0.1), Vec3(2, 0, 0)));
  const PoseGraphEdge exact{0, 1, SE3(SO3::fromRPY(0, 0, 0.1), Vec3(2, 0, 0)), Mat6::Identity(), true};
  EXPECT_LT(g.edgeError(exact).log().norm(), 1e-12);
  const PoseGraphEdge off{0, 1, SE3(SO3::fromRPY(0, 0, 0.1), Vec3(2, 0.3, 0)), Mat6::Identity(), true};
  EXPECT_NEAR(g.edgeError(off).translation().norm(), 0.3, 1e-9);
  EXPECT_LT(g.edgeError(off).so3().log().norm(), 1e-12);
}
