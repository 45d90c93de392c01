// The Tracker on short synthetic sequences (own renderer, independent of core/sim): accuracy, frozen
// frames with an offset jump after them, and a LiDAR outage tracked through with depth recovered after.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "synthetic_room.h"
#include "thermomap/tracking/tracker.h"

using namespace thermomap;
using thermomap::testing::SyntheticRoom;

namespace {

PinholeRadTan smallCamera() { return thermomap::testing::smallTestCamera(); }

// Walk forward through the room with a gentle sway.
SE3 truthPose(double t) {
  return SE3::fromXYZRPY(0.3 * std::sin(0.8 * t), 0.05 * std::sin(2.0 * t), -4.0 + 0.9 * t, 0.02 * std::sin(1.3 * t),
                         0.08 * std::sin(0.6 * t), 0.01 * t);
}

struct RunStats {
  double max_trans_err = 0, max_rot_err_deg = 0;
  int lost = 0, frozen = 0, keyframes_lidar = 0, keyframes_propagated = 0;
  int keyframes_lidar_after_outage = 0;
  double max_frozen_trans_err = 0;  // of the poses given to frozen frames
  int lidar_aligned = 0;
  int lidar_only = 0;
  int carried_map = 0;  // LiDAR-carried frames matched to the map of the carried sweeps
  double max_blank_trans_err = 0;  // of the frames in the blank interval
  double max_blank_horizontal_err = 0;  // the same in the camera's x-z plane (horizontal on the rig)
};

// A view with no thermal structure, as a plain wall at one temperature filling the image: a constant level,
// temporal noise and the sensor's fixed pattern (the same per-pixel offsets in every frame, +-3 counts).
ThermalFramePtr blankFrame(const ThermalFrame& like, std::int64_t ns, std::uint64_t index) {
  auto f = std::make_shared<ThermalFrame>(like);
  f->stamp_ns = ns;
  f->index = index;
  std::uint32_t noise = 0x9E3779B9u ^ std::uint32_t(index * 2654435761u);
  for (std::size_t p = 0; p < f->counts.size(); ++p) {
    std::uint32_t h = std::uint32_t(p) * 2246822519u;
    h ^= h >> 15;
    h *= 3266489917u;
    h ^= h >> 13;
    noise = noise * 1664525u + 1013904223u;
    f->counts[p] = std::uint16_t(8000 + int(h % 7) - 3 + int((noise >> 30) & 1u));
  }
  return f;
}

// frames at 30 Hz; scans at 10 Hz (every third frame) except in [outage_t0, outage_t1);
// frames in [freeze_t0, freeze_t1) repeat the last image; after the freeze the counts are offset.
// Frames in [blank_t0, blank_t1) show a view with no structure (blankFrame); with `fallback`, the tracker's
// LiDAR fallback and textureless-keyframe test are on. `joint`: the joint alignment (the default); off for the
// comparisons of the older LiDAR paths (the prior, the held fallback) with the image alone.
RunStats run(double duration_s, double outage_t0, double outage_t1, double freeze_t0, double freeze_t1,
             double nuc_offset, bool lidar_alignment = false, double blank_t0 = -1, double blank_t1 = -1,
             bool fallback = false, bool scan_to_map = TrackerParams().lidar_scan_to_map,
             bool joint = TrackerParams().joint.enabled, bool map_anchor = TrackerParams().lidar_map_anchor,
             bool surround = false, double kf_max_translation_m = TrackerParams().kf_max_translation_m) {
  const PinholeRadTan cam = smallCamera();
  SyntheticRoom room;
  RigCalibration calib;
  calib.camera = cam;
  calib.camera_time_constant_s = 0;  // the synthetic room's renderer has no bolometer lag
  TrackerParams tp;
  tp.depth.grid_cell_px = 8;
  // The fallback runs mount the "LiDAR" upright as on the rig (x forward along the optical axis, z up), since
  // the fallback trusts the LiDAR only in its horizontal directions; its points are the room's depth points.
  SE3 T_cam_lidar;
  if (fallback) {
    Mat3 R;
    R << 0, -1, 0, 0, 0, -1, 1, 0, 0;  // columns: the LiDAR's x, y, z in the camera
    T_cam_lidar = SE3(SO3(R), Vec3(0, -0.1, 0));
  }
  calib.T_cam_lidar = T_cam_lidar;
  const SE3 T_lidar_cam = T_cam_lidar.inverse();
  tp.lidar_alignment = lidar_alignment;
  tp.lidar_fallback = fallback;
  tp.lidar_scan_to_map = scan_to_map;
  tp.joint.enabled = joint;
  tp.lidar_map_anchor = map_anchor;
  tp.kf_max_translation_m = kf_max_translation_m;
  tp.lidar_textureless_ratio = fallback ? 0.2 : 0.0;
  Tracker tracker(calib, tp);
  RunStats st;
  const SE3 T0 = truthPose(0);
  ThermalFramePtr last;
  LidarScanPtr last_scan;
  const int n = int(duration_s * 30);
  for (int i = 0; i < n; ++i) {
    const double t = i / 30.0;
    const std::int64_t ns = std::int64_t(std::llround(t * 1e9));
    ThermalFramePtr f;
    if (t >= freeze_t0 && t < freeze_t1 && last) {
      auto copy = std::make_shared<ThermalFrame>(*last);
      copy->stamp_ns = ns;
      copy->index = std::uint64_t(i);
      f = copy;
    } else {
      const double off = t >= freeze_t1 ? nuc_offset : 0.0;
      f = std::make_shared<ThermalFrame>(room.render(cam, truthPose(t), ns, std::uint64_t(i), 1.0, 100 + i, off));
      if (t >= blank_t0 && t < blank_t1) f = blankFrame(*f, ns, std::uint64_t(i));
      last = f;
    }
    LidarScanPtr scan;
    if (i % 3 == 0 && !(t >= outage_t0 && t < outage_t1))
    {
      LidarScan sc = room.scan(cam, truthPose(t), ns, 3);
      if (surround) {
        // A sweep all around (four views about the camera's vertical, a quarter of the points each) instead of
        // the camera's view alone.
        sc.points.clear();
        for (int k = 0; k < 4; ++k) {
          const SO3 R(Eigen::AngleAxisd(k * M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix());
          for (LidarPoint lp : room.scan(cam, truthPose(t) * SE3(R, Vec3::Zero()), ns, 6).points) {
            const Vec3 q = R * Vec3(lp.x, lp.y, lp.z);
            lp.x = float(q.x());
            lp.y = float(q.y());
            lp.z = float(q.z());
            sc.points.push_back(lp);
          }
        }
      }
      for (auto& lp : sc.points) {
        const Vec3 q = T_lidar_cam * Vec3(lp.x, lp.y, lp.z);
        lp.x = float(q.x());
        lp.y = float(q.y());
        lp.z = float(q.z());
      }
      scan = std::make_shared<LidarScan>(std::move(sc));
    }
    // As the pipeline does, the fallback runs give every frame the nearest sweep (one sweep serves three frames).
    if (fallback) {
      if (scan) last_scan = scan;
      else scan = last_scan;
    }
    const TrackResult r = tracker.track(f, scan);
    if (r.status == TrackStatus::Lost) ++st.lost;
    if (r.lidar_aligned) ++st.lidar_aligned;
    if (r.lidar_only) ++st.lidar_only;
    if (r.carried_map) ++st.carried_map;
    if (r.status == TrackStatus::Frozen) {
      ++st.frozen;
      const SE3 err = (T0.inverse() * truthPose(t)).inverse() * r.T_world_cam;
      st.max_frozen_trans_err = std::max(st.max_frozen_trans_err, err.translation().norm());
      continue;
    }
    if (r.new_keyframe) {
      if (r.new_keyframe->depth_from_lidar) {
        ++st.keyframes_lidar;
        if (t >= outage_t1 && outage_t1 > outage_t0) ++st.keyframes_lidar_after_outage;
      } else {
        ++st.keyframes_propagated;
      }
    }
    const SE3 truth = T0.inverse() * truthPose(t);
    const SE3 err = truth.inverse() * r.T_world_cam;
    st.max_trans_err = std::max(st.max_trans_err, err.translation().norm());
    st.max_rot_err_deg = std::max(st.max_rot_err_deg, err.so3().log().norm() * 180 / M_PI);
    if (t >= blank_t0 && t < blank_t1) {
      st.max_blank_trans_err = std::max(st.max_blank_trans_err, err.translation().norm());
      st.max_blank_horizontal_err =
          std::max(st.max_blank_horizontal_err, std::hypot(err.translation().x(), err.translation().z()));
    }
  }
  return st;
}

}  // namespace

TEST(Tracker, FollowsASyntheticWalk) {
  const RunStats s = run(4.0, -1, -1, -1, -1, 0);
  EXPECT_EQ(s.lost, 0);
  EXPECT_GE(s.keyframes_lidar, 2);
  EXPECT_LT(s.max_trans_err, 0.02);  // 3.6 m walked
  EXPECT_LT(s.max_rot_err_deg, 0.3);
}

TEST(Tracker, FrozenFramesSkippedAndOffsetJumpAbsorbed) {
  const RunStats s = run(3.0, -1, -1, 1.0, 1.5, 20.0);
  EXPECT_GE(s.frozen, 14);
  EXPECT_LE(s.frozen, 15);
  EXPECT_EQ(s.lost, 0);
  EXPECT_LT(s.max_trans_err, 0.03);
  EXPECT_LT(s.max_rot_err_deg, 0.4);
}

TEST(Tracker, LidarOutageTrackedThroughThenDepthRecovered) {
  const RunStats s = run(5.0, 1.0, 3.0, -1, -1, 0);
  EXPECT_EQ(s.lost, 0);
  EXPECT_GE(s.keyframes_propagated, 1);         // keyframes during the outage carry propagated depth
  EXPECT_GE(s.keyframes_lidar_after_outage, 1);  // and fresh LiDAR depth once the sweeps return
  EXPECT_LT(s.max_trans_err, 0.04);
}

TEST(Tracker, LidarAlignmentKeepsAccuracyAndCarriesThePoseThroughAFreeze) {
  // The LiDAR prior against the image alone: without the joint alignment, whose sweep would be in both runs.
  const RunStats off = run(3.0, -1, -1, 1.0, 1.7, 20.0, false, -1, -1, false, false, false);
  const RunStats on = run(3.0, -1, -1, 1.0, 1.7, 20.0, true, -1, -1, false, false, false);
  EXPECT_GT(on.lidar_aligned, 10);  // about one sweep in three frames is aligned
  EXPECT_EQ(off.lidar_aligned, 0);
  EXPECT_EQ(on.lost, 0);
  EXPECT_LT(on.max_trans_err, 0.03);
  EXPECT_LT(on.max_rot_err_deg, 0.4);
  // Through the 0.7 s freeze the constant-velocity extrapolation drifts with the sway; the sweeps hold it.
  EXPECT_LT(on.max_frozen_trans_err, off.max_frozen_trans_err) << on.max_frozen_trans_err << " vs "
                                                              << off.max_frozen_trans_err;
}

TEST(Tracker, LidarFallbackCarriesTheTrackThroughAViewWithNoThermalStructure) {
  // 1.2 s of a structureless view (only temporal noise and the fixed pattern) in a 4 s walk.
  // The held fallback against the image alone, both without the joint alignment (with it, the sweep against the
  // local map carries the blank frames even with lidar_fallback off: 15 carried frames in the "image only" run).
  const RunStats image_only = run(4.0, -1, -1, -1, -1, 0, true, 1.5, 2.7, false, false, false);
  const RunStats fallback = run(4.0, -1, -1, -1, -1, 0, true, 1.5, 2.7, true, false, false);
  EXPECT_EQ(image_only.lidar_only, 0);
  EXPECT_GE(fallback.lidar_only, 20);  // most of the 36 blank frames
  EXPECT_EQ(fallback.lost, 0);
  // The image alone sticks to the fixed pattern (or loses the frames) while the rig walks 1.1 m; the LiDAR
  // holds the horizontal pose, and the image takes over again after. The height and pitch are held, not
  // observed, through the blank: the walk's 5 cm bob and 1 deg pitch sway show in the full error.
  EXPECT_LT(fallback.max_blank_horizontal_err, 0.03) << fallback.max_blank_horizontal_err;
  EXPECT_LT(fallback.max_blank_trans_err, 0.10);
  EXPECT_LT(fallback.max_blank_trans_err, 0.5 * image_only.max_blank_trans_err)
      << fallback.max_blank_trans_err << " vs " << image_only.max_blank_trans_err;
  EXPECT_LT(fallback.max_trans_err, 0.15);
  std::printf("blank: horizontal %.3f m, full %.3f m (image only %.3f m); whole walk %.3f m\n",
              fallback.max_blank_horizontal_err, fallback.max_blank_trans_err, image_only.max_blank_trans_err,
              fallback.max_trans_err);
  // The scan-to-local-map fallback (6-DOF): this synthetic "LiDAR" is the room's depth points in the camera's view,
  // without rings, so all its points are used (no surface test without ring neighbours). It holds the blank as
  // well as the held fallback, with the height and pitch observed, not held (measured 0.011 m horizontal, 0.021 m
  // full against the held fallback's 0.014 / 0.047 m; the surface test on a ring-less cloud had left 0.09 / 0.11 m).
  // The same bounds without and with the joint alignment (the defaults: the blank keyframes' frames are then the
  // sweep against the map of the carried sweeps, the others the joint solve).
  for (const bool joint : {false, true}) {
    const RunStats to_map = run(4.0, -1, -1, -1, -1, 0, true, 1.5, 2.7, true, true, joint);
    EXPECT_EQ(to_map.lost, 0);
    EXPECT_GE(to_map.lidar_only, 20);
    EXPECT_LT(to_map.max_blank_horizontal_err, 0.03) << to_map.max_blank_horizontal_err;
    EXPECT_LT(to_map.max_blank_trans_err, 0.05) << to_map.max_blank_trans_err;
    EXPECT_LT(to_map.max_trans_err, 0.15) << to_map.max_trans_err;
    std::printf("%sscan to map: blank horizontal %.3f m, full %.3f m; whole walk %.3f m\n", joint ? "joint + " : "",
                to_map.max_blank_horizontal_err, to_map.max_blank_trans_err, to_map.max_trans_err);
  }
}

TEST(Tracker, CarriedFramesKeepTheKeyframesMapWhileAnImageTrackedKeyframeAnchorsIt) {
  // A blank as above (1.2 s, 12 sweeps), after 2 s of image tracking with a keyframe every 0.25 m (the keyframes'
  // map has its five sweeps, at least, before the blank). With a sweep all around the room, which
  // sees every direction, lidar_map_anchor keeps the carried frames on the recent keyframes' map, which still
  // holds the image-tracked keyframes; without it they take the map of the carried sweeps (from the fifth on).
  // Both hold the blank to the same bounds. (The rule for a degenerate sweep, which takes the carried map with the
  // anchor too, is not covered here: with the camera's view alone as the sweep and this keyframe spacing the
  // carried frames do not reach five carried sweeps.)
  for (const bool anchor : {true, false}) {
    const RunStats st = run(3.6, -1, -1, -1, -1, 0, true, 2.0, 3.2, true, true, true, anchor, true, 0.25);
    EXPECT_EQ(st.lost, 0);
    EXPECT_GE(st.lidar_only, 20);
    if (anchor) EXPECT_EQ(st.carried_map, 0);
    else EXPECT_GE(st.carried_map, 10) << "of " << st.lidar_only;
    EXPECT_LT(st.max_blank_horizontal_err, 0.03) << st.max_blank_horizontal_err;
    EXPECT_LT(st.max_blank_trans_err, 0.06) << st.max_blank_trans_err;
    std::printf("anchor %d: %d carried, %d on the carried map; blank horizontal %.3f m, full %.3f m\n", int(anchor),
                st.lidar_only, st.carried_map, st.max_blank_horizontal_err, st.max_blank_trans_err);
  }
}
