// Joint photometric + point-to-plane alignment: a known motion recovered where one sensor alone cannot see
// part of it, and the degeneracy directions reported, on synthetic geometry with exact answers.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "thermomap/tracking/direct_aligner.h"
#include "thermomap/tracking/joint_alignment.h"
#include "thermomap/tracking/tracker.h"
#include "thermomap/tracking/tracking_frame.h"

using namespace thermomap;

namespace {

// The inside of an axis-aligned box (camera frame conventions: x right, y down, z forward), each wall with its
// own temperature texture (counts) as a function of the world point.
struct Box {
  Vec3 half;
  std::function<double(const Vec3&, int axis)> texture;  // axis: the wall's normal axis

  double hit(const Vec3& o, const Vec3& d, int& axis) const {
    double t = 1e9;
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-12) continue;
      const double ta = ((d[a] > 0 ? half[a] : -half[a]) - o[a]) / d[a];
      if (ta > 0 && ta < t) {
        t = ta;
        axis = a;
      }
    }
    return t;
  }
  ThermalFramePtr render(const PinholeRadTan& cam, const SE3& T_world_cam, std::uint64_t index) const {
    auto f = std::make_shared<ThermalFrame>();
    f->width = cam.width;
    f->height = cam.height;
    f->index = index;
    f->stamp_ns = std::int64_t(index) * 33'000'000;
    f->counts.resize(std::size_t(cam.width) * cam.height);
    const Mat3 R = T_world_cam.rotation();
    const Vec3 o = T_world_cam.translation();
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        const Vec3 d = (R * cam.unproject(Eigen::Vector2d(x, y))).normalized();
        int axis = 0;
        const double t = hit(o, d, axis);
        f->counts[std::size_t(y) * cam.width + x] = std::uint16_t(std::lround(texture(o + t * d, axis)));
      }
    return f;
  }
  // Points on the walls whose normal axis is in `axes` (a LiDAR's view of them), with exact normals, in the
  // frame of T_world_sensor.
  void sample(const SE3& T_world_sensor, const std::vector<int>& axes, double step, std::vector<Vec3>& pts,
              std::vector<Vec3>& normals) const {
    const SE3 T_sw = T_world_sensor.inverse();
    for (int a : axes)
      for (int side = -1; side <= 1; side += 2) {
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        for (double u = -half[b] + 0.05; u < half[b]; u += step)
          for (double v = -half[c] + 0.05; v < half[c]; v += step) {
            Vec3 p;
            p[a] = side * half[a];
            p[b] = u;
            p[c] = v;
            if ((p - T_world_sensor.translation()).norm() > 25) continue;
            Vec3 n = Vec3::Zero();
            n[a] = 1;
            pts.push_back(T_sw * p);
            normals.push_back(T_sw.rotation() * n);
          }
      }
  }
};

// The local map of the box's walls `walls` as a sweep from T_w sees them (every `step` m), in T_w's frame.
std::unique_ptr<LidarPlaneMap> wallsMap(const Box& box, const SE3& T_w, const std::vector<int>& walls, double step,
                                        const JointParams& jp) {
  std::vector<Vec3> mp, mn;
  box.sample(T_w, walls, step, mp, mn);
  CameraPoints map_points;
  for (const auto& p : mp) map_points.push_back(p.cast<float>());
  return buildLocalMap({{T_w, &map_points}}, T_w, jp, LidarIcpParams());
}

PinholeRadTan smallCamera() {
  PinholeRadTan c;
  c.width = 240;
  c.height = 192;
  c.fx = c.fy = 200;
  c.cx = 119.5;
  c.cy = 95.5;
  return c;
}

struct Solve {
  AlignmentResult r;
  double trans_err = 0, rot_err_deg = 0;
};

// Aligns the target view to the reference view: image alone (photometric weight 1, no geometry), geometry
// alone (photometric weight 0) or both.
// `sweep_rotation`: the query sweep turned by it (a sweep moved to the frame with a wrong angular rate);
// `transport_rad`: the rotation error of that move the solve is told of (GeometricTerm::setTransport);
// `transport_guard`: JointParams::transport_guard (0: the transport cap in every direction).
Solve solve(const Box& box, const SE3& T_w_ref, const SE3& T_w_tgt, const std::vector<int>& lidar_axes,
            bool photometric, bool geometric, const Mat3& sweep_rotation = Mat3::Identity(),
            double transport_rad = 0, double photometric_weight = 1.0, double transport_guard = 1.0) {
  const PinholeRadTan cam = smallCamera();
  TrackingFrame ref = TrackingFrame::build(box.render(cam, T_w_ref, 0), 3);
  ref.ensureGradients();
  const TrackingFrame tgt = TrackingFrame::build(box.render(cam, T_w_tgt, 1), 3);
  // Depth of the reference view: its visible wall points (exact), sampled by gradient.
  CameraPoints depth;
  for (int y = 4; y < cam.height - 4; y += 2)
    for (int x = 4; x < cam.width - 4; x += 2) {
      const Vec3 d = (T_w_ref.rotation() * cam.unproject(Eigen::Vector2d(x, y))).normalized();
      int axis = 0;
      const double t = box.hit(T_w_ref.translation(), d, axis);
      depth.push_back((T_w_ref.inverse() * (T_w_ref.translation() + t * d)).cast<float>());
    }
  DepthSamplingParams dp;
  dp.grid_cell_px = 6;
  dp.min_gradient = 0.5f;
  const CameraPoints pts = selectDepthPoints(depth, cam, ref.pyramid.gx[0], ref.pyramid.gy[0], dp);
  AlignmentReference reference(ref.pyramid, cam, pts);
  // The local map from the reference pose, the query sweep from the target pose.
  std::vector<Vec3> q, qn;
  box.sample(T_w_tgt, lidar_axes, 0.21, q, qn);
  for (std::size_t i = 0; i < q.size(); ++i) {
    q[i] = sweep_rotation * q[i];
    qn[i] = sweep_rotation * qn[i];
  }
  JointParams jp;
  jp.transport_guard = transport_guard;
  auto map = wallsMap(box, T_w_ref, lidar_axes, 0.08, jp);
  GeometricTerm geo(*map, q, qn, jp);
  geo.setTransport(1.0, transport_rad);
  AlignmentParams ap;
  ap.max_iterations = 25;
  ap.convergence_eps = 1e-7;
  if (geometric) {
    ap.geometry = &geo;
    ap.photometric_weight = photometric ? photometric_weight : 0.0;
    ap.degeneracy_ratio = jp.degeneracy_ratio;
    ap.degeneracy_length_m = jp.degeneracy_length_m;
    ap.geometry_coarsest_level = 10;
  }
  DirectAligner aligner;
  Solve s;
  s.r = aligner.align(reference, tgt.pyramid, SE3(), Affine{}, ap);
  const SE3 e = (T_w_tgt.inverse() * T_w_ref).inverse() * s.r.T_cam_world;
  s.trans_err = e.translation().norm();
  s.rot_err_deg = e.so3().log().norm() * 180 / M_PI;
  return s;
}

// A plain room of planes with texture on every wall, and a view from inside it with a small motion.
Box texturedRoom() {
  Box room;
  room.half = Vec3(5.0, 1.5, 6.0);
  room.texture = [](const Vec3& p, int) {
    return 7000.0 + 120.0 * (std::sin(3.1 * p.x() + 0.7 * p.y()) * std::cos(2.3 * p.z() - 0.4 * p.x()) +
                             0.6 * std::sin(5.3 * p.y() + 1.9 * p.z() + 0.5));
  };
  return room;
}
const SE3 kRoomRef = SE3::fromXYZRPY(0.3, 0.2, 0.5, 0.0, 0.0, 0.0);
const SE3 kRoomMotion = SE3::fromXYZRPY(0.08, -0.01, 0.05, -0.005, 0.01, 0.004);

}  // namespace

// A square tunnel (4 m x 3 m) whose only thermal texture is on its floor, in stripes across the axis: the LiDAR
// cannot see motion along the axis (z), the camera cannot see motion across it (x). Together they see all.
TEST(JointAlignment, TunnelWithTextureOnlyAlongItRecoversTheMotion) {
  Box tunnel;
  tunnel.half = Vec3(2.0, 1.5, 200.0);
  tunnel.texture = [](const Vec3& p, int axis) {
    if (axis != 1 || p.y() < 0) return 7000.0;  // plain walls and ceiling (y down: the floor is y = +1.5)
    return 7000.0 + 150.0 * std::sin(2.3 * p.z()) + 80.0 * std::sin(5.1 * p.z() + 1.0);
  };
  const SE3 T_w_ref = SE3::fromXYZRPY(0.1, -0.2, 0, -0.2, 0.0, 0.0);  // pitched down 11 deg towards the floor
  const SE3 T_w_tgt = T_w_ref * SE3::fromXYZRPY(0.06, 0.01, 0.15, 0.004, 0.006, 0.008);
  const std::vector<int> walls = {0, 1};  // side walls, floor and ceiling
  const Solve geo_only = solve(tunnel, T_w_ref, T_w_tgt, walls, false, true);
  const Solve photo_only = solve(tunnel, T_w_ref, T_w_tgt, walls, true, false);
  const Solve joint = solve(tunnel, T_w_ref, T_w_tgt, walls, true, true);
  // The geometry alone reports the axis (the camera's z, 11 deg off the tunnel's) as its degenerate direction.
  EXPECT_TRUE(geo_only.r.geo_degenerate);
  EXPECT_EQ(directionLabel(geo_only.r.geo_weakest), "tz");
  // The stripes alone leave the lateral motion (x) weakly observed: centimetres off.
  EXPECT_GT(photo_only.trans_err, 0.005);
  // Together: the LiDAR's open direction handed to the image (the image keeps all of its own information; its
  // weakest direction, x, is reported), the motion recovered.
  ASSERT_TRUE(joint.r.ok);
  EXPECT_GE(joint.r.geo_handed, 1);
  EXPECT_EQ(joint.r.photo_handed, 0);
  // (compared at the sweep's range, ~10 m, the image's weak lateral motion comes with the yaw it trades with)
  const std::string photo_weakest = directionLabel(joint.r.photo_weakest);
  EXPECT_TRUE(photo_weakest == "tx" || photo_weakest == "ry" || photo_weakest == "ry+tx") << photo_weakest;
  EXPECT_EQ(directionLabel(joint.r.geo_weakest), "tz");
  EXPECT_LT(joint.trans_err, 0.005) << joint.r.T_cam_world.log().transpose();
  EXPECT_LT(joint.rot_err_deg, 0.1);
}

// A plain room of planes (a textured box): the LiDAR sees only the floor and the wall ahead, so it cannot see a
// sideways motion; the camera, looking at the textured walls, sees it. The sideways direction is reported as
// the geometry's degenerate one and handed to the image.
TEST(JointAlignment, TexturedPlainRoomHandsTheLidarsOpenDirectionToTheImage) {
  const Box room = texturedRoom();
  const SE3 T_w_ref = kRoomRef, T_w_tgt = kRoomRef * kRoomMotion;
  const std::vector<int> floor_and_front = {1, 2};  // y (floor, ceiling) and z (front, back) walls
  const Solve geo_only = solve(room, T_w_ref, T_w_tgt, floor_and_front, false, true);
  EXPECT_TRUE(geo_only.r.geo_degenerate);
  EXPECT_EQ(directionLabel(geo_only.r.geo_weakest), "tx");
  EXPECT_GT(geo_only.trans_err, 0.04);  // along x the planes give nothing: the solve wanders
  const Solve joint = solve(room, T_w_ref, T_w_tgt, floor_and_front, true, true);
  ASSERT_TRUE(joint.r.ok);
  EXPECT_GE(joint.r.geo_handed, 1);
  EXPECT_EQ(directionLabel(joint.r.geo_weakest), "tx");
  EXPECT_LT(joint.trans_err, 0.005);
  EXPECT_LT(joint.rot_err_deg, 0.1);
}

// A textured room that the LiDAR sees whole, and a sweep that reaches the frame turned by 0.4 deg in yaw (moved
// from its middle with a wrong angular rate: 8 deg/s over 50 ms). Where the sweep's hundreds of matches outweigh
// the image in rotation, the joint solve follows the turned sweep; told the move's rotation error (1 deg), it
// takes its rotation from the image and still its translation from both.
TEST(JointAlignment, TransportRotationErrorLeavesTheRotationToTheImage) {
  const Box room = texturedRoom();
  const SE3 T_w_ref = kRoomRef, T_w_tgt = kRoomRef * kRoomMotion;
  const std::vector<int> all_walls = {0, 1, 2};
  const Mat3 yaw_error = SO3::exp(Vec3(0, 0.4 * M_PI / 180, 0)).matrix();
  // The image weighed down (1e-4) so that, as on the campus, the sweep's matches hold the rotation more tightly.
  const Solve photo_only = solve(room, T_w_ref, T_w_tgt, all_walls, true, false);
  const Solve told_nothing = solve(room, T_w_ref, T_w_tgt, all_walls, true, true, yaw_error, 0.0, 1e-4);
  const Solve told = solve(room, T_w_ref, T_w_tgt, all_walls, true, true, yaw_error, 1.0 * M_PI / 180, 1e-4);
  ASSERT_TRUE(photo_only.r.ok);
  ASSERT_TRUE(told_nothing.r.ok);
  ASSERT_TRUE(told.r.ok);
  EXPECT_LT(photo_only.rot_err_deg, 0.05);
  EXPECT_GT(told_nothing.rot_err_deg, 0.2);  // pulled most of the way to the turned sweep
  EXPECT_LT(told.rot_err_deg, 0.08);
  EXPECT_LT(told.rot_err_deg, 0.3 * told_nothing.rot_err_deg);
}

// The guard of the transport cap: where the image holds the rotation far less than the capped sweep would (an
// image weighed down to nothing, as a blank or fixed-pattern view), the cap does not hand the rotation to it.
TEST(JointAlignment, TransportGuardKeepsTheRotationWithTheSweepOverAWeakImage) {
  const Box room = texturedRoom();
  const SE3 T_w_ref = kRoomRef, T_w_tgt = kRoomRef * kRoomMotion;
  const std::vector<int> all_walls = {0, 1, 2};
  const Mat3 yaw_error = SO3::exp(Vec3(0, 0.4 * M_PI / 180, 0)).matrix();  // the sweep turned by 0.4 deg
  const double told = 1.0 * M_PI / 180;
  // An image 3e-6 as strong: its rotation information is below the capped sweep's.
  const Solve weak_unguarded = solve(room, T_w_ref, T_w_tgt, all_walls, true, true, yaw_error, told, 3e-6, 0.0);
  const Solve weak_guarded = solve(room, T_w_ref, T_w_tgt, all_walls, true, true, yaw_error, told, 3e-6, 1.0);
  // An image 1e-5 as strong: above it, so the guard leaves the cap as it is.
  const Solve strong_guarded = solve(room, T_w_ref, T_w_tgt, all_walls, true, true, yaw_error, told, 1e-5, 1.0);
  ASSERT_TRUE(weak_unguarded.r.ok);
  ASSERT_TRUE(weak_guarded.r.ok);
  ASSERT_TRUE(strong_guarded.r.ok);
  // Unguarded, the weak image takes a fifth of the rotation (measured 0.316 deg off, 0.084 towards the image);
  // guarded, the solve follows the sweep (0.388).
  EXPECT_LT(weak_unguarded.rot_err_deg, 0.34);
  EXPECT_GT(weak_guarded.rot_err_deg, 0.37);
  EXPECT_LT(0.4 - weak_guarded.rot_err_deg, 0.3 * (0.4 - weak_unguarded.rot_err_deg));
  EXPECT_LT(strong_guarded.rot_err_deg, 0.02);  // measured 0.003
}

// The sweep as a constraint on the pose at its own middle (JointParams::sweep_interpolation). The room is seen
// whole from the pose a fraction s of the way from the previous frame's (known) pose to this frame's. With the
// interpolation the geometry's unknown, this frame's pose, comes out at this frame's pose, with s^2 of the
// information; the same sweep taken as this frame's own (no interpolation, the default) puts the frame at the
// sweep's middle. clearInterpolation() gives back the sweep as moved to this frame.
TEST(JointAlignment, SweepInterpolationPutsTheSweepAtItsMiddleBetweenTheFrames) {
  const Box room = texturedRoom();
  const SE3 T_w_prev = kRoomRef;
  const SE3 step = SE3::fromXYZRPY(0.05, -0.01, 0.04, 0.004, 0.012, -0.006);
  const SE3 T_w_cur = T_w_prev * step;
  const std::vector<int> all_walls = {0, 1, 2};
  JointParams jp;
  jp.sweep_interpolation = true;
  auto map = wallsMap(room, T_w_prev, all_walls, 0.08, jp);  // the map in the previous frame's frame
  const SE3 X_true = T_w_cur.inverse() * T_w_prev;                    // T_cur_map, the unknown
  for (const double s : {0.55, 1.5}) {
    const SE3 T_w_mid = T_w_prev * SE3::exp(s * step.log());
    std::vector<Vec3> q, qn, q_here, qn_here;
    room.sample(T_w_mid, all_walls, 0.21, q, qn);
    room.sample(T_w_cur, all_walls, 0.21, q_here, qn_here);
    ASSERT_EQ(q.size(), q_here.size());
    GeometricTerm plain(*map, q, qn, jp);
    GeometricTerm interp(*map, q, qn, jp);
    interp.setInterpolation(SE3(), s, q_here, qn_here);  // Y_prev = T_prev_map = identity
    EXPECT_DOUBLE_EQ(interp.interpolationS(), s);
    const GeometrySolve gp = solveGeometry(plain, SE3(), SE3(), Mat6::Zero(), 30);
    const GeometrySolve gi = solveGeometry(interp, SE3(), SE3(), Mat6::Zero(), 30);
    ASSERT_TRUE(gp.ok);
    ASSERT_TRUE(gi.ok);
    const SE3 e_plain = X_true.inverse() * gp.X, e_interp = X_true.inverse() * gi.X;
    const SE3 e_plain_mid = (T_w_mid.inverse() * T_w_prev).inverse() * gp.X;
    EXPECT_LT(e_interp.translation().norm(), 1e-3) << "s " << s;
    EXPECT_LT(e_interp.so3().log().norm() * 180 / M_PI, 0.01) << "s " << s;
    EXPECT_GT(e_plain.translation().norm(), 0.01) << "s " << s;  // the plain term is at the middle
    EXPECT_LT(e_plain_mid.translation().norm(), 1e-3) << "s " << s;
    // The information on the current pose: s^2 that of the sweep at its middle.
    EXPECT_NEAR(gi.information.trace() / gp.information.trace(), s * s, 0.05 * s * s) << "s " << s;
    // Cleared: the sweep as moved to this frame, solved at this frame's pose.
    interp.clearInterpolation();
    EXPECT_EQ(interp.interpolationS(), 0.0);
    const GeometrySolve gc = solveGeometry(interp, SE3(), SE3(), Mat6::Zero(), 30);
    ASSERT_TRUE(gc.ok);
    EXPECT_LT((X_true.inverse() * gc.X).translation().norm(), 1e-3) << "s " << s;
  }
}

// Degeneracy on synthetic point-to-plane information: planes of a corridor along z leave z open; adding an end
// wall closes it; rotations are scaled by the length so a rotation is compared in metres at that distance.
TEST(JointAlignment, DegeneracyDirectionsOfSyntheticGeometry) {
  auto info = [](const std::vector<std::pair<Vec3, Vec3>>& point_normal) {
    Mat6 H = Mat6::Zero();
    for (const auto& [p, n] : point_normal) {
      Vec6 J;
      J.head<3>() = p.cross(n);
      J.tail<3>() = n;
      H += J * J.transpose();
    }
    return H;
  };
  std::vector<std::pair<Vec3, Vec3>> corridor;
  for (double z = -10; z <= 10; z += 0.5)
    for (double s = -1; s <= 1; s += 0.25) {
      corridor.push_back({Vec3(-1.5, s, z), Vec3(1, 0, 0)});
      corridor.push_back({Vec3(1.5, s, z), Vec3(-1, 0, 0)});
      corridor.push_back({Vec3(s * 1.5, 1.2, z), Vec3(0, -1, 0)});
      corridor.push_back({Vec3(s * 1.5, -1.2, z), Vec3(0, 1, 0)});
    }
  const Degeneracy d = analyseDegeneracy(info(corridor), 2.0, 0.02);
  EXPECT_EQ(d.degenerate, 1);
  EXPECT_EQ(directionLabel(d.eigenvectors.col(0)), "tz");
  std::vector<std::pair<Vec3, Vec3>> closed = corridor;
  for (double x = -1.5; x <= 1.5; x += 0.25)
    for (double y = -1.2; y <= 1.2; y += 0.25) closed.push_back({Vec3(x, y, 10), Vec3(0, 0, -1)});
  EXPECT_EQ(analyseDegeneracy(info(closed), 2.0, 0.02).degenerate, 0);
  // The split hands the corridor's axis to a term that sees it, and keeps it where neither does.
  Mat6 Hz = Mat6::Zero();
  Hz(5, 5) = info(corridor).trace();
  const DegeneracySplit sp = splitDegenerate(Hz, info(corridor), 2.0, 0.02);
  EXPECT_EQ(sp.handed_b, 1);
  EXPECT_LT((sp.Pb * Vec6::Unit(5)).norm(), 1e-9);
  EXPECT_NEAR((sp.Pb * Vec6::Unit(3)).norm(), 1.0, 1e-9);
  const DegeneracySplit none = splitDegenerate(info(corridor), info(corridor), 2.0, 0.02);
  EXPECT_EQ(none.handed_a + none.handed_b, 0);
  // The scan-to-map fallback's projector removes the corridor's axis from the sweep's information and gradient
  // (the motion model alone decides it there) and keeps the other five directions as they were.
  int removed = 0;
  Vec6 weakest;
  const Mat6 Pj = unobservedProjector(info(corridor), 2.0, 0.02, removed, weakest);
  EXPECT_EQ(removed, 1);
  EXPECT_EQ(directionLabel(weakest), "tz");
  EXPECT_LT((Pj * Vec6::Unit(5)).norm(), 1e-9);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR((Pj * Vec6::Unit(k) - Vec6::Unit(k)).norm(), 0.0, 1e-6) << k;
  EXPECT_LT((Pj.transpose() * info(corridor) * Pj).col(5).norm(), 1e-6 * info(corridor).norm());
  EXPECT_TRUE(unobservedProjector(info(closed), 2.0, 0.02, removed, weakest).isApprox(Mat6::Identity()));
  EXPECT_EQ(removed, 0);
}

// A street (facades 8 m either side, the road, a building across the end 40 m ahead): every direction is seen,
// but rotations act through lever arms of tens of metres. Compared at a fixed 2 m, translations look degenerate
// beside the rotations (and were handed to the image, with its scale bias: docs/tracking-lidar.md, session 9);
// compared at the rms range of the points, none is. GeometricTerm reports that range for its matched points.
TEST(JointAlignment, DegeneracyLengthFollowsTheSweepsRange) {
  std::vector<std::pair<Vec3, Vec3>> street;
  for (double z = -40; z <= 40; z += 0.5)
    for (double h = -6; h <= 1.5; h += 0.5) {
      street.push_back({Vec3(-8, h, z), Vec3(1, 0, 0)});
      street.push_back({Vec3(8, h, z), Vec3(-1, 0, 0)});
    }
  for (double z = -40; z <= 40; z += 0.5)
    for (double x = -7.5; x <= 7.5; x += 1.0) street.push_back({Vec3(x, 1.6, z), Vec3(0, -1, 0)});
  for (double x = -8; x <= 8; x += 0.25)
    for (double h = -6; h <= 1.5; h += 0.25) {
      street.push_back({Vec3(x, h, 40), Vec3(0, 0, -1)});
      street.push_back({Vec3(x, h, -40), Vec3(0, 0, 1)});
    }
  Mat6 H = Mat6::Zero();
  double r2 = 0;
  for (const auto& [p, n] : street) {
    Vec6 J;
    J.head<3>() = p.cross(n);
    J.tail<3>() = n;
    H += J * J.transpose();
    r2 += p.squaredNorm();
  }
  const double range_m = std::sqrt(r2 / double(street.size()));
  const double ratio = JointParams().degeneracy_ratio;
  // Degenerate directions that are mostly translation (the scaled vector's translation part dominates).
  auto translations = [&](double length_m) {
    const Degeneracy d = analyseDegeneracy(H, length_m, ratio);
    int n = 0;
    for (int i = 0; i < d.degenerate; ++i) n += d.eigenvectors.col(i).tail<3>().norm() > 0.7;
    return n;
  };
  EXPECT_GE(translations(2.0), 2);
  EXPECT_EQ(translations(range_m), 0);

  // The lever arm of a term: a wall 20 m ahead, matched at the identity.
  CameraPoints wall;
  std::vector<Vec3> q, qn;
  for (double x = -3; x <= 3; x += 0.1)
    for (double y = -2; y <= 2; y += 0.1) {
      wall.push_back(Eigen::Vector3f(float(x), float(y), 20.f));
      if (std::abs(std::fmod(x + 3.0, 0.5)) < 1e-6 || std::abs(std::fmod(x + 3.0, 0.5) - 0.5) < 1e-6) {
        q.push_back(Vec3(x, y, 20.0));
        qn.push_back(Vec3(0, 0, -1));
      }
    }
  JointParams jp;
  const CameraPoints* sweep = &wall;
  auto map = buildLocalMap({{SE3(), sweep}}, SE3(), jp, LidarIcpParams());
  GeometricTerm geo(*map, q, qn, jp);
  geo.associate(SE3());
  ASSERT_GT(geo.matched(), int(q.size() / 2));
  EXPECT_GT(geo.leverArmM(), 20.0);
  EXPECT_LT(geo.leverArmM(), 20.5);
}

// The floor of the Tukey cut-off (JointParams::tukey_min_m): a third of the sweep's matches 10 cm off their plane,
// the rest on it. The robust scale stays at its 1 cm floor either way; by default (cut-off 4.685 cm) the far
// matches get no weight, with a 23 cm floor they count, and the on-plane matches weigh the same.
TEST(JointAlignment, TukeyFloorKeepsMatchesTheScaleWouldCut) {
  CameraPoints wall;
  for (double x = -2; x <= 2; x += 0.1)
    for (double y = -2; y <= 2; y += 0.1) wall.push_back(Eigen::Vector3f(float(x), float(y), 5.f));
  NearestPlaneMap map(wall, NearestMapParams{});
  std::vector<Vec3> q, n;
  for (int i = 0; i < 300; ++i) {
    const double x = -1.5 + 0.01 * i, y = 0.7 * std::sin(0.1 * i);
    q.emplace_back(x, y, i % 3 == 0 ? 5.1 : 5.0);
    n.emplace_back(0, 0, 0);
  }
  auto solveWith = [&](double floor_m, double& hzz) {
    JointParams jp;
    jp.tukey_min_m = floor_m;
    GeometricTerm geo(map, q, n, jp);
    geo.associate(SE3());
    Mat6 H;
    Vec6 g;
    double cost = 0;
    geo.linearize(SE3(), H, g, cost, true);
    hzz = H(5, 5);
    EXPECT_NEAR(geo.sigma(), 0.01, 1e-12);
    return geo.matched();
  };
  double h_default = 0, h_floor = 0;
  EXPECT_EQ(solveWith(0.0, h_default), 200);
  EXPECT_EQ(solveWith(0.23, h_floor), 300);
  // The on-plane matches keep their weight (~1 each, 1 / sigma^2), the far ones add (1 - (0.1/0.23)^2)^2 = 0.66.
  EXPECT_GT(h_floor, h_default * 1.25);
  EXPECT_LT(h_floor, h_default * 1.4);
}

// The textureless test where the sweep is blind in a direction (TrackerParams::lidar_textureless_blind_ratio): a
// straight tunnel's walls leave its axis to the motion model, a closed room's do not. A keyframe with 15 % of its
// depth points on coherent gradient (tunnel-long's keyframes have 12-23 %) is handed to the LiDAR in the room, and
// kept by the image in the tunnel, whose axis the LiDAR would only dead-reckon (docs/tracking-joint-2.md, session 14).
TEST(JointAlignment, TexturelessTestKeepsAWeakImageWhereTheSweepIsBlind) {
  const TrackerParams tp;
  auto blindFor = [&](const std::vector<int>& walls) {
    Box box;
    box.half = Vec3(2.0, 1.5, 20.0);
    box.texture = [](const Vec3&, int) { return 7000.0; };
    const SE3 T_w = SE3::fromXYZRPY(0.2, 0.1, 0.0, 0.0, 0.0, 0.0);
    JointParams jp;
    auto map = wallsMap(box, T_w, walls, 0.08, jp);
    std::vector<Vec3> q, qn;
    box.sample(T_w, walls, 0.21, q, qn);
    GeometricTerm geo(*map, q, qn, jp);
    geo.associate(SE3());
    Mat6 H;
    Vec6 g;
    double cost = 0;
    geo.linearize(SE3(), H, g, cost, true);
    EXPECT_GT(geo.matched(), int(q.size() / 2));
    return sweepLeavesADirection(H, geo.leverArmM(), tp.lidar_degeneracy_ratio);
  };
  // The tunnel: walls across x and y only, 40 m long; the room: its ends 20 m ahead and behind as well.
  const bool tunnel_blind = blindFor({0, 1}), room_blind = blindFor({0, 1, 2});
  EXPECT_TRUE(tunnel_blind);
  EXPECT_FALSE(room_blind);
  const double points = 580, coherent = 87;  // 0.15
  auto textureless = [&](bool blind) {
    return coherent < texturelessRatio(tp.lidar_textureless_ratio, tp.lidar_textureless_blind_ratio, blind) * points;
  };
  EXPECT_TRUE(textureless(room_blind));
  EXPECT_FALSE(textureless(tunnel_blind));
  // At or above lidar_textureless_ratio the blind ratio changes nothing (the test before session 14).
  EXPECT_EQ(texturelessRatio(0.2, 0.2, true), 0.2);
  EXPECT_EQ(texturelessRatio(0.2, 0.5, true), 0.2);
  EXPECT_EQ(texturelessRatio(0.2, 0.1, false), 0.2);
}
