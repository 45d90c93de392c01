// Floors and ceilings from ring-to-ring planes: a simulated VLP-16's rings in a corridor (ray-cast, range noise)
// give the floor's and ceiling's height and tilt, and with them the point-to-plane term observes the height that
// a 16-beam LiDAR otherwise leaves open.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "thermomap/tracking/joint_alignment.h"
#include "thermomap/tracking/ring_planes.h"

using namespace thermomap;

namespace {

// A corridor along y (x across, z up): side walls at x = +-1.1, floor 1.55 m and ceiling 1.15 m from the
// sensor's rest height (z = 0), end walls at y = -8 and y = 12.
struct Corridor {
  Vec3 lo{-1.1, -8.0, -1.55}, hi{1.1, 12.0, 1.15};

  // One VLP-16 sweep from T_world_sensor: 16 rings at -15..15 deg, 0.2 deg azimuth steps, Gaussian range noise.
  LidarScan sweep(const SE3& T_world_sensor, double noise_m, unsigned seed) const {
    LidarScan scan;
    scan.sensor = "VLP-16";
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, noise_m);
    const Vec3 o = T_world_sensor.translation();
    const Mat3 R = T_world_sensor.rotation();
    for (int step = 0; step < 1800; ++step)
      for (int ring = 0; ring < 16; ++ring) {
        const double az = step * 0.2, el = (-15.0 + 2.0 * ring) * M_PI / 180.0, a = az * M_PI / 180.0;
        const Vec3 ds(std::cos(el) * std::sin(a), std::cos(el) * std::cos(a), std::sin(el));
        const Vec3 d = R * ds;
        double t = 1e9;
        for (int k = 0; k < 3; ++k) {
          if (std::abs(d[k]) < 1e-12) continue;
          const double tk = ((d[k] > 0 ? hi[k] : lo[k]) - o[k]) / d[k];
          if (tk > 0 && tk < t) t = tk;
        }
        if (t > 60) continue;
        const double r = t + noise(rng);
        LidarPoint p;
        p.x = float(r * ds.x());
        p.y = float(r * ds.y());
        p.z = float(r * ds.z());
        p.range_m = float(r);
        p.azimuth_deg = float(az);
        p.ring = std::uint16_t(ring);
        scan.points.push_back(p);
      }
    return scan;
  }
};

CameraPoints pointsOf(const LidarScan& scan) {
  CameraPoints out;
  for (const auto& p : scan.points) out.emplace_back(p.x, p.y, p.z);
  return out;
}

}  // namespace

// A tilted sensor (pitch 3 deg, roll -2 deg, 4 cm below its rest height): the floor and the ceiling come out at
// their true distance and tilt, in the sensor's frame, from its rings alone.
TEST(RingPlanes, FloorAndCeilingOfSyntheticVlp16RingsRecovered) {
  const Corridor c;
  const SE3 T_ws = SE3::fromXYZRPY(0.2, 0.0, -0.04, 3.0 * M_PI / 180, -2.0 * M_PI / 180, 0.3);
  const LidarScan scan = c.sweep(T_ws, 0.01, 1);
  std::vector<int> labels;
  const std::vector<LargePlane> planes =
      extractFloorCeiling(pointsOf(scan), Vec3::UnitZ(), Vec3::Zero(), RingPlaneParams{}, &labels);
  ASSERT_EQ(planes.size(), 2u);
  const Mat3 Rsw = T_ws.rotation().transpose();
  for (const LargePlane& pl : planes) {
    const bool floor = pl.kind == LargePlane::Floor;
    const Vec3 n_true = Rsw * Vec3(0, 0, floor ? 1.0 : -1.0);  // towards the sensor
    const double dist_true = floor ? 1.55 - 0.04 : 1.15 + 0.04;
    const double angle_deg = std::acos(std::min(1.0, pl.normal.dot(n_true))) * 180 / M_PI;
    EXPECT_LT(angle_deg, 0.1) << (floor ? "floor" : "ceiling");
    EXPECT_NEAR(pl.distance(Vec3::Zero()), dist_true, 0.005) << (floor ? "floor" : "ceiling");
    EXPECT_GE(pl.inliers, 200);
    EXPECT_GT(pl.extent_m, 0.3);
  }
  // The labels name exactly the inliers, and only points below (floor) or above (ceiling) the sensor.
  int labelled[2] = {0, 0};
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] < 0) continue;
    ++labelled[labels[i]];
    const double h = (T_ws.rotation() * Vec3(scan.points[i].x, scan.points[i].y, scan.points[i].z)).z();
    EXPECT_EQ(planes[std::size_t(labels[i])].kind == LargePlane::Floor, h < 0);
  }
  EXPECT_EQ(labelled[0], planes[0].inliers);
  EXPECT_EQ(labelled[1], planes[1].inliers);
  // Walls alone (no points more than 0.4 m below or above the sensor) give no plane.
  CameraPoints walls;
  for (const auto& p : pointsOf(scan))
    if (std::abs(p.z()) < 0.35) walls.push_back(p);
  EXPECT_TRUE(extractFloorCeiling(walls, Vec3::UnitZ(), Vec3::Zero(), RingPlaneParams{}).empty());
}

// The point-to-plane term in that corridor, from ring neighbours' normals alone: the floor and ceiling rings are
// too far apart for them, and the height and pitch are weakly observed. With the ring-to-ring planes they are
// observed, and a motion with a height and pitch change is recovered from the geometry alone.
TEST(RingPlanes, CorridorHeightNoLongerDegenerateWithFloorPlanes) {
  const Corridor c;
  const SE3 T_w_ref = SE3::fromXYZRPY(0.1, 0.0, 0.0, 0.0, 0.0, 0.0);
  // The map: three sweeps along the corridor (as a local map of keyframes), in the first's frame.
  std::vector<std::pair<SE3, std::shared_ptr<const CameraPoints>>> sweeps;
  for (int k = 0; k < 3; ++k) {
    const SE3 T = T_w_ref * SE3::fromXYZRPY(0.0, 0.4 * k, 0.02 * k, 0.0, 0.0, 0.0);
    sweeps.push_back({T, std::make_shared<const CameraPoints>(pointsOf(c.sweep(T, 0.02, 10 + unsigned(k))))});
  }
  const SE3 T_w_cur = T_w_ref * SE3::fromXYZRPY(0.03, 0.35, 0.05, 0.6 * M_PI / 180, -0.4 * M_PI / 180, 0.01);
  const LidarScan scan = c.sweep(T_w_cur, 0.02, 3);
  const CameraPoints pts = pointsOf(scan);
  const SE3 Y_true = T_w_cur.inverse() * T_w_ref;  // T_cur_ref, the term's unknown
  struct Outcome {
    double height_sd = 0, pitch_sd_deg = 0;  // marginal, in units of the term's robust scale
    double height_err = 0, pitch_err_deg = 0;
  };
  auto run = [&](bool ring_planes) {
    JointParams P;
    P.ring_planes = ring_planes;
    P.nearest_map = false;  // the floor and ceiling planes belong to the voxel-plane map
    auto map = buildLocalLidarMap(sweeps, T_w_ref, P, LidarIcpParams{}, SE3());
    EXPECT_EQ(map->large.size(), ring_planes ? 2u : 0u);
    const std::vector<Eigen::Vector3f> nrm = ringNormals(scan, pts, P, 3);
    std::vector<Vec3> q, qn;
    std::vector<int> kinds;
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (nrm[i].squaredNorm() > 0 && pts[i].norm() > 0.5) {
        q.push_back(pts[i].cast<double>());
        qn.push_back(nrm[i].cast<double>());
        kinds.push_back(-1);
      }
    if (ring_planes) appendPlaneQueryPoints(pts, SE3(), P.ring_plane, P.plane_points, q, qn, kinds);
    GeometricTerm geo(*map->voxels, q, qn, P, &map->large, kinds);
    Outcome o;
    Mat6 H;
    Vec6 g;
    double cost = 0;
    geo.associate(Y_true);
    geo.linearize(Y_true, H, g, cost, true);
    const Mat6 C = H.inverse();
    o.height_sd = std::sqrt(C(5, 5));
    o.pitch_sd_deg = std::sqrt(C(0, 0)) * 180 / M_PI;
    // Gauss-Newton from no motion, a weak pull to the start for what the planes leave open.
    SE3 Y;
    for (int it = 0; it < 15; ++it) {
      geo.associate(Y);
      geo.linearize(Y, H, g, cost, true);
      Mat6 Hd = H;
      for (int k = 0; k < 6; ++k) Hd(k, k) += 1e-6 * H.trace();
      const Vec6 eps = -Hd.ldlt().solve(g + 1e-6 * H.trace() * Y.log());
      Y = SE3::exp(eps) * Y;
    }
    const SE3 e = Y * Y_true.inverse();  // in the current frame: z up
    o.height_err = std::abs(e.translation().z());
    o.pitch_err_deg = std::abs(e.so3().log().x()) * 180 / M_PI;
    return o;
  };
  const Outcome rings = run(false), planes = run(true);
  // The height's marginal uncertainty (the covariance of the term's information): the floor and ceiling rings
  // observe it more than twice as well as the ring neighbours' normals, which find few floor points.
  EXPECT_LT(planes.height_sd, rings.height_sd / 2) << rings.height_sd << " -> " << planes.height_sd;
  EXPECT_LT(planes.pitch_sd_deg, rings.pitch_sd_deg / 3) << rings.pitch_sd_deg << " -> " << planes.pitch_sd_deg;
  EXPECT_LT(planes.height_err, 0.003);
  EXPECT_LT(planes.pitch_err_deg, 0.03);
  EXPECT_LT(planes.height_err, rings.height_err) << rings.height_err;
}
