// Trajectory evaluation against hand-computable cases (evo's definitions).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "thermomap/engine/trajectory_eval.h"
#include "thermomap/io/types.h"

using namespace thermomap;

namespace {
PoseTrajectory straightLine(int n, double step, double dt = 0.1) {
  PoseTrajectory t;
  for (int i = 0; i < n; ++i)
    t.push_back({i * dt, SE3(SO3::exp(Vec3(0, 0.01 * i, 0)), Vec3(step * i, 0.2 * std::sin(0.1 * i), 0.05 * i))});
  return t;
}
}  // namespace

TEST(Umeyama, RecoversAKnownSimilarity) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-5, 5);
  std::vector<Vec3> src, dst;
  const SE3 T = SE3::fromXYZRPY(1, -2, 3, 0.3, -0.2, 1.1);
  for (int i = 0; i < 50; ++i) {
    src.emplace_back(u(rng), u(rng), u(rng));
    dst.push_back(2.5 * (T.rotation() * src.back()) + T.translation());
  }
  const Sim3Transform s = umeyamaAlignment(src, dst, true);
  EXPECT_NEAR(s.scale, 2.5, 1e-9);
  EXPECT_LT((s.T.rotation() - T.rotation()).norm(), 1e-9);
  EXPECT_LT((s.T.translation() - T.translation()).norm(), 1e-8);
  const Sim3Transform r = umeyamaAlignment(src, dst, false);
  EXPECT_DOUBLE_EQ(r.scale, 1.0);
  EXPECT_LT((r.T.rotation() - T.rotation()).norm(), 1e-9);  // rotation unaffected by the scale
}

TEST(Eval, RigidlyMovedCopyHasZeroApeAfterSe3Alignment) {
  const PoseTrajectory gt = straightLine(200, 0.5);
  PoseTrajectory est = gt;
  const SE3 T = SE3::fromXYZRPY(10, 5, -3, 0.1, 0.2, -0.7);
  for (auto& p : est) p.pose = T * p.pose;
  const EvalResult r = evaluateTrajectory(gt, est, {});
  EXPECT_EQ(r.pairs, 200u);
  EXPECT_LT(r.ape.rmse, 1e-9);
  EXPECT_LT(r.rpe_trans.max, 1e-9);
  EvalOptions none;
  none.alignment = TrajectoryAlignment::None;
  EXPECT_GT(evaluateTrajectory(gt, est, none).ape.rmse, 5.0);
}

TEST(Eval, ScaledCopyNeedsSim3) {
  const PoseTrajectory gt = straightLine(100, 0.5);
  PoseTrajectory est = gt;
  for (auto& p : est) p.pose.translation() *= 0.5;
  EvalOptions se3, sim3;
  sim3.alignment = TrajectoryAlignment::Sim3;
  EXPECT_GT(evaluateTrajectory(gt, est, se3).ape.rmse, 1.0);
  const EvalResult r = evaluateTrajectory(gt, est, sim3);
  EXPECT_LT(r.ape.rmse, 1e-9);
  EXPECT_NEAR(r.alignment.scale, 2.0, 1e-9);
}

TEST(Eval, ConstantOffsetGivesKnownApeAndRpeCountsPairsAlongThePath) {
  // 101 poses 1 m apart on a straight line; estimate offset by +0.3 m in y for the second half only.
  PoseTrajectory gt, est;
  for (int i = 0; i <= 100; ++i) {
    gt.push_back({double(i), SE3(SO3(), Vec3(i, 0, 0))});
    est.push_back({double(i), SE3(SO3(), Vec3(i, i > 50 ? 0.3 : 0.0, 0))});
  }
  EvalOptions o;
  o.alignment = TrajectoryAlignment::None;
  o.rpe_delta_m = 10;
  const EvalResult r = evaluateTrajectory(gt, est, o);
  EXPECT_NEAR(r.ape.rmse, std::sqrt(50 * 0.09 / 101.0), 1e-12);
  EXPECT_NEAR(r.ape.max, 0.3, 1e-12);
  EXPECT_NEAR(r.path_length_m, 100.0, 1e-12);
  // evo: ids at 10, 20, ..., 100 -> 9 consecutive pairs; only (50, 60) crosses the step.
  EXPECT_EQ(r.rpe_pairs, 9u);
  EXPECT_NEAR(r.rpe_trans.max, 0.3, 1e-12);
  EXPECT_NEAR(r.rpe_trans.mean, 0.3 / 9, 1e-12);
}

TEST(Eval, RpePairsFollowTheEstimatesPathAsEvoUnlessFromReference) {
  // The estimate travels at half the reference's speed: along its own path it reaches 10 m every 20 poses.
  PoseTrajectory gt, est;
  for (int i = 0; i <= 100; ++i) {
    gt.push_back({double(i), SE3(SO3(), Vec3(i, 0, 0))});
    est.push_back({double(i), SE3(SO3(), Vec3(0.5 * i, 0, 0))});
  }
  EvalOptions o;
  o.alignment = TrajectoryAlignment::None;
  o.rpe_delta_m = 10;
  const EvalResult r = evaluateTrajectory(gt, est, o);
  EXPECT_EQ(r.rpe_pairs, 4u);  // ids 20, 40, 60, 80, 100
  EXPECT_NEAR(r.rpe_trans.mean, 10.0, 1e-9);
  o.pairs_from_reference = true;
  const EvalResult q = evaluateTrajectory(gt, est, o);
  EXPECT_EQ(q.rpe_pairs, 9u);  // ids 10, 20, ..., 100
  EXPECT_NEAR(q.rpe_trans.mean, 5.0, 1e-9);
}

TEST(Eval, AssociationByTimestampSkipsFarStamps) {
  PoseTrajectory gt, est;
  for (int i = 0; i < 10; ++i) gt.push_back({i * 0.1, SE3()});
  est.push_back({0.004, SE3()});
  est.push_back({0.15, SE3()});   // 50 ms from both neighbours: unmatched at 10 ms
  est.push_back({0.301, SE3()});
  const auto pairs = associateByTime(gt, est, 0.01);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0], std::make_pair(std::size_t(0), std::size_t(0)));
  EXPECT_EQ(pairs[1], std::make_pair(std::size_t(3), std::size_t(2)));
}

TEST(Eval, FilesTumKittiAndErrors) {
  const auto dir = std::filesystem::temp_directory_path() / "tm_eval_test";
  std::filesystem::create_directories(dir);
  const PoseTrajectory gt = straightLine(30, 1.0);
  writeTrajectoryTum((dir / "a.tum").string(), gt);
  const PoseTrajectory back = readTrajectory((dir / "a.tum").string(), TrajectoryFormat::Tum);
  ASSERT_EQ(back.size(), gt.size());
  EXPECT_LT((back[7].pose.translation() - gt[7].pose.translation()).norm(), 1e-5);
  {
    std::ofstream k(dir / "a.kitti");
    for (const auto& p : gt) {
      const auto M = p.pose.matrix3x4();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) k << M(r, c) << ((r == 2 && c == 3) ? "\n" : " ");
    }
  }
  const PoseTrajectory kb = readTrajectory((dir / "a.kitti").string(), TrajectoryFormat::Kitti);
  EvalOptions ko;
  ko.format = TrajectoryFormat::Kitti;
  EXPECT_LT(evaluateTrajectory(gt, kb, ko).ape.rmse, 1e-4);
  {
    std::ofstream b(dir / "bad.tum");
    b << "# header\n0 1 2 3 0 0 0 1\n1 2 3\n";
  }
  try {
    readTrajectory((dir / "bad.tum").string(), TrajectoryFormat::Tum);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos);
  }
  EXPECT_THROW(readTrajectory((dir / "missing.tum").string(), TrajectoryFormat::Tum), InputError);
  std::filesystem::remove_all(dir);
}
