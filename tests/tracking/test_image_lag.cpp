// The camera's lag (a microbolometer's time constant): each image shows the scene some milliseconds before its
// stamp, while the LiDAR's points are where they are at their own stamps. With TrackerParams::
// image_lag_compensation the tracker estimates every pose at the time its image shows and reports the pose at the
// stamp moved on by the motion model; without it, the image and the sweeps disagree along the motion by the
// distance travelled in the lag, which varies with the speed and is not removed by aligning the trajectories.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "synthetic_room.h"
#include "thermomap/tracking/tracker.h"

using namespace thermomap;
using thermomap::testing::SyntheticRoom;

namespace {

// Forward along the room's axis at 0.3 to 2.1 m/s, with a little sway.
SE3 walk(double t) {
  return SE3::fromXYZRPY(0.2 * std::sin(0.9 * t), 0.03 * std::sin(1.7 * t), -4.0 + 1.2 * t - 0.35 * std::sin(2.5 * t),
                         0.015 * std::sin(1.1 * t), 0.05 * std::sin(0.7 * t), 0.01 * t);
}

// RMS of the reported positions' error about its mean (a translation-only alignment), in metres, over 3 s at 30
// Hz with sweeps at 10 Hz. The images show the walk `lag_s` before their stamps (the lag's first-order effect).
double residualRms(double lag_s, bool compensate, int* lost) {
  const PinholeRadTan cam = thermomap::testing::smallTestCamera();
  SyntheticRoom room;
  RigCalibration calib;
  calib.camera = cam;
  calib.camera_time_constant_s = lag_s;
  TrackerParams tp;
  tp.depth.grid_cell_px = 8;
  tp.image_lag_compensation = compensate;
  Tracker tracker(calib, tp);
  std::vector<Vec3> err;
  const SE3 T0 = walk(0);
  *lost = 0;
  for (int i = 0; i < 90; ++i) {
    const double t = i / 30.0;
    const std::int64_t ns = std::int64_t(std::llround(t * 1e9));
    auto f = std::make_shared<ThermalFrame>(room.render(cam, walk(t - lag_s), ns, std::uint64_t(i), 1.0, 100 + i));
    LidarScanPtr scan;
    if (i % 3 == 0) scan = std::make_shared<LidarScan>(room.scan(cam, walk(t), ns, 3));
    const TrackResult r = tracker.track(f, scan);
    if (r.status == TrackStatus::Lost) ++*lost;
    if (r.status != TrackStatus::Tracked) continue;
    err.push_back(r.T_world_cam_at_stamp.translation() - (T0.inverse() * walk(t)).translation());
  }
  Vec3 mean = Vec3::Zero();
  for (const Vec3& e : err) mean += e;
  mean /= double(std::max<std::size_t>(err.size(), 1));
  double s = 0;
  for (const Vec3& e : err) s += (e - mean).squaredNorm();
  return std::sqrt(s / double(std::max<std::size_t>(err.size(), 1)));
}

}  // namespace

TEST(ImageLag, CompensatedPosesFollowTheSweepsAtEverySpeed) {
  int lost_off = 0, lost_on = 0;
  const double off = residualRms(0.030, false, &lost_off);
  const double on = residualRms(0.030, true, &lost_on);
  EXPECT_EQ(lost_off, 0);
  EXPECT_EQ(lost_on, 0);
  // The speed changes by 1.8 m/s: 54 mm of lag offset between the slowest and the fastest frame.
  EXPECT_GT(off, 0.008) << "the lag's error should show without the compensation";
  EXPECT_LT(on, 0.5 * off) << "compensated " << on << " m, not " << off << " m";
  std::printf("residual rms: %.4f m without the compensation, %.4f m with it\n", off, on);
}

TEST(ImageLag, NoLagMeansTheSamePosesEitherWay) {
  // A camera without lag (time_constant_s 0): the switch changes nothing, to the last bit.
  int lost = 0;
  EXPECT_EQ(residualRms(0.0, false, &lost), residualRms(0.0, true, &lost));
}
