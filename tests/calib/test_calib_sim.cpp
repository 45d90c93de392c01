// The extrinsic calibration on the simulator's calibration-board scene (library API, a few seeds): the
// issue's setting (20 poses, 1.0 x 0.8 m board, corner noise 0.3 px, range noise 2 cm) from the session's
// perturbed nominal value must land within the p95 targets, refinement must beat the nominal start, and
// the truth must lie within the reported uncertainty.
#include <gtest/gtest.h>

#include "sim_views.h"

namespace thermomap {
namespace {

class CalibSimTest : public ::testing::TestWithParam<int> {};

TEST_P(CalibSimTest, ExtrinsicFromTheNominalStartMeetsTheTargets) {
  const test::SimBoardData d = test::simulateBoardObservations(std::uint64_t(GetParam()), 20, 0.3, 0.02);
  const SE3& truth = d.setup.T_cam_lidar;
  EXPECT_GE(d.views_visible, 18);
  ASSERT_GE(d.obs.size(), 15u);
  for (const auto& o : d.obs) {
    EXPECT_GE(o.rings, 3);
    // Range noise is along the beam: across a tilted board it is sigma * cos(incidence) <= 2 cm.
    EXPECT_GT(o.plane_fit_rms_m, 0.004);
    EXPECT_LT(o.plane_fit_rms_m, 0.025);
  }
  const ExtrinsicsReport rep = calibrateExtrinsics(d.obs, d.setup.camera.intrinsics, d.board);
  EXPECT_TRUE(rep.converged);
  ASSERT_TRUE(rep.joint.has_value());
  EXPECT_LT(rotationErrorDeg(rep.T_cam_lidar, truth), 0.3);
  EXPECT_LT(translationError(rep.T_cam_lidar, truth), 0.012);
  EXPECT_LT(rotationErrorDeg(rep.T_cam_lidar, truth), rotationErrorDeg(d.setup.T_cam_lidar_nominal, truth));
  EXPECT_LT(translationError(rep.T_cam_lidar, truth), translationError(d.setup.T_cam_lidar_nominal, truth));
  // Reported 1-sigma spreads are honest: the error is within 4 sigma per translation axis (+1 mm).
  const Vec3 dt = rep.T_cam_lidar.translation() - truth.translation();
  for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(dt[k]), 4 * rep.std_trans_m[k] + 0.001) << k;
  EXPECT_LT(rep.condition, 8.0);
  EXPECT_GT(rep.holdout_rms_m, 0.004);
  EXPECT_LT(rep.holdout_rms_m, 0.025);
  EXPECT_LT(rep.holdout_rms_m, 1.3 * rep.point_to_plane_rms_m);
}

INSTANTIATE_TEST_SUITE_P(Seeds, CalibSimTest, ::testing::Values(101, 202, 303));

}  // namespace
}  // namespace thermomap
