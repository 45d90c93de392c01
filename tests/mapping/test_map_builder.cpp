#include <array>
#include <set>
#include <tuple>
// Temperature assignment on a scene built directly (analytic ray casting): a hot pole stands 3 m in front
// of a wall, the LiDAR sits 0.3 m beside the camera, so the LiDAR sees a strip of wall that the camera
// sees only through the pole. Those wall points must not take the pole's temperature.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <optional>

#include <fcntl.h>
#include <unistd.h>

#include <pcl/console/print.h>

#include <fstream>
#include <iterator>
#include <string>

#include "thermomap/mapping/map_builder.h"
#include "thermomap/mapping/mesher.h"

using namespace thermomap;

namespace {

constexpr double kWallX = 6.0, kPoleX = 3.0, kPoleY = 0.0, kPoleR = 0.1;
constexpr double kPoleK = 310.0, kSkyK = 250.0;
double wallK(const Vec3& p) { return 288.0 + 0.5 * p.y() + 0.3 * p.z(); }
// The floor meets the wall at the same temperature (heat flows across the corner), cooler towards the rig.
double floorK(const Vec3& p) { return 288.0 + 0.5 * p.y() - 0.3 * (kWallX - p.x()); }

struct Hit {
  double s;
  double temp_k;
  bool pole;
};

// Nearest hit of origin + s * dir (dir unit) with the wall (x = 6, |y| < 4, 0 < z < 5), the floor
// (z = 0, 0 < x < 6) or the pole.
std::optional<Hit> cast(const Vec3& o, const Vec3& d) {
  std::optional<Hit> best;
  if (std::abs(d.x()) > 1e-9) {
    const double s = (kWallX - o.x()) / d.x();
    const Vec3 p = o + s * d;
    if (s > 0 && std::abs(p.y()) < 4 && p.z() > 0 && p.z() < 5) best = Hit{s, wallK(p), false};
  }
  if (std::abs(d.z()) > 1e-9) {
    const double s = -o.z() / d.z();
    const Vec3 p = o + s * d;
    if (s > 0 && std::abs(p.y()) < 4 && p.x() > 0 && p.x() < kWallX && (!best || s < best->s))
      best = Hit{s, floorK(p), false};
  }
  // Cylinder (x - 3)^2 + y^2 = r^2, 0 < z < 3.
  const double ox = o.x() - kPoleX, oy = o.y() - kPoleY;
  const double a = d.x() * d.x() + d.y() * d.y(), b = 2 * (ox * d.x() + oy * d.y()), c = ox * ox + oy * oy - kPoleR * kPoleR;
  const double disc = b * b - 4 * a * c;
  if (a > 1e-12 && disc >= 0) {
    const double s = (-b - std::sqrt(disc)) / (2 * a);
    const Vec3 p = o + s * d;
    if (s > 0 && p.z() > 0 && p.z() < 3 && (!best || s < best->s)) best = Hit{s, kPoleK, true};
  }
  return best;
}

PinholeRadTan camera() {
  PinholeRadTan c;
  c.width = 320;
  c.height = 256;
  c.fx = c.fy = 300;
  c.cx = 159.5;
  c.cy = 127.5;
  return c;
}

// Camera at (0, y, 1.5) looking along +x (camera z = world x, camera x = -world y, camera y = -world z).
SE3 cameraPose(double y) {
  Mat3 R;
  R.col(0) = Vec3(0, -1, 0);
  R.col(1) = Vec3(0, 0, -1);
  R.col(2) = Vec3(1, 0, 0);
  return SE3(SO3(R), Vec3(0, y, 1.5));
}

ThermalFrame render(const PinholeRadTan& cam, const SE3& T_wc, const Radiometry& r) {
  ThermalFrame f;
  f.width = cam.width;
  f.height = cam.height;
  std::vector<double> k(std::size_t(cam.width) * cam.height);
  // 2x2 supersampling, then a 3x3 blur: mixed pixels at the pole's silhouette, as real optics give.
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      double sum = 0;
      for (int s = 0; s < 4; ++s) {
        const Vec3 ray = cam.unproject({x - 0.25 + 0.5 * (s & 1), y - 0.25 + 0.5 * (s >> 1)}).normalized();
        const auto h = cast(T_wc.translation(), T_wc.rotation() * ray);
        sum += h ? h->temp_k : kSkyK;
      }
      k[std::size_t(y) * cam.width + x] = sum / 4;
    }
  f.counts.resize(k.size());
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      double sum = 0;
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = std::clamp(x + dx, 0, cam.width - 1), yy = std::clamp(y + dy, 0, cam.height - 1);
          sum += k[std::size_t(yy) * cam.width + xx];
          ++n;
        }
      f.counts[std::size_t(y) * cam.width + x] = std::uint16_t(std::lround(r.kelvinToCounts(sum / n)));
    }
  return f;
}

// VLP-16-like sweep from a LiDAR at lidar_world (axes of the world), points returned in the camera frame.
std::vector<Eigen::Vector3f> sweep(const Vec3& lidar_world, const SE3& T_wc) {
  std::vector<Eigen::Vector3f> pts;
  const SE3 T_cw = T_wc.inverse();
  for (int ring = 0; ring < 16; ++ring) {
    const double el = (-15.0 + 2.0 * ring) * M_PI / 180;
    for (double az = -60; az <= 60; az += 0.2) {
      const double a = az * M_PI / 180;
      const Vec3 d(std::cos(el) * std::cos(a), std::cos(el) * std::sin(a), std::sin(el));
      const auto h = cast(lidar_world, d);
      if (h) pts.push_back((T_cw * (lidar_world + h->s * d)).cast<float>());
    }
  }
  return pts;
}

struct Scene {
  PinholeRadTan cam = camera();
  Radiometry radiometry;
  std::vector<KeyframeData> keyframes;
  // A builder holding every keyframe of the scene.
  MapBuilder builder(const MapParams& params = {}) const {
    MapBuilder b(cam, radiometry, params);
    for (const auto& kf : keyframes) b.addKeyframe(kf);
    return b;
  }
  Scene() {
    radiometry.kelvin_per_count = 0.01;
    for (int i = 0; i < 3; ++i) {  // three keyframes stepping sideways
      KeyframeData kf;
      kf.id = i;
      kf.stamp_ns = i * 100'000'000LL;
      kf.T_world_cam = cameraPose(0.1 * i);
      kf.frame = render(cam, kf.T_world_cam, radiometry);
      kf.points_cam = sweep(kf.T_world_cam.translation() + Vec3(0, 0.3, 0.0), kf.T_world_cam);
      keyframes.push_back(std::move(kf));
    }
  }
  // True temperature of a world point on the scene surfaces.
  static double truth(const Eigen::Vector3f& p) {
    if (std::abs(p.x() - kWallX) < 0.05) return wallK(p.cast<double>());
    if (p.z() < 0.05) return floorK(p.cast<double>());
    return kPoleK;
  }
  // True if the segment from the camera to p is blocked by the pole.
  static bool hiddenFrom(const SE3& T_wc, const Eigen::Vector3f& p) {
    const Vec3 o = T_wc.translation(), d = (p.cast<double>() - o);
    const auto h = cast(o, d.normalized());
    return h && h->pole && h->s < d.norm() - 0.05;
  }
};

}  // namespace

TEST(MapBuilder, OccludedWallBehindPoleDoesNotTakeThePoleTemperature) {
  Scene scene;
  MapParams params;
  params.voxel_m = 0.05;
  MapBuilder builder(scene.cam, scene.radiometry, params);
  for (const auto& kf : scene.keyframes) builder.addKeyframe(kf);
  const ThermoCloud cloud = builder.build();
  ASSERT_GT(cloud.size(), 1000u);

  std::size_t hidden_everywhere = 0, wall = 0, wall_bad = 0, seen = 0;
  std::vector<double> err;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.xyz[i];
    const bool on_wall = std::abs(p.x() - kWallX) < 0.05;
    bool hidden = true;
    for (const auto& kf : scene.keyframes) hidden = hidden && Scene::hiddenFrom(kf.T_world_cam, p);
    if (on_wall && hidden) {
      ++hidden_everywhere;
      // No camera sees it: no temperature at all (never the pole's).
      EXPECT_TRUE(std::isnan(cloud.temp_k[i])) << p.transpose() << " got " << cloud.temp_k[i];
      continue;
    }
    if (!std::isfinite(cloud.temp_k[i])) continue;
    ++seen;
    const double e = std::abs(cloud.temp_k[i] - Scene::truth(p));
    if (getenv("TM_DEBUG") && e > 2.0) printf("badp %f %f %f t=%f truth=%f views=%d\n", p.x(), p.y(), p.z(), cloud.temp_k[i], Scene::truth(p), cloud.views[i]);
    err.push_back(e);
    if (on_wall) {
      ++wall;
      if (e > 2.0) {
        ++wall_bad;
        if (getenv("TM_DEBUG")) printf("bad %f %f %f t=%f truth=%f views=%d\n", p.x(), p.y(), p.z(), cloud.temp_k[i], Scene::truth(p), cloud.views[i]);
      }
    }
  }
  EXPECT_GT(hidden_everywhere, 20u) << "the scene must have wall points that only the LiDAR sees";
  ASSERT_GT(wall, 500u);
  EXPECT_LE(double(wall_bad) / double(wall), 0.01) << wall_bad << " of " << wall;
  const std::size_t above2 = std::count_if(err.begin(), err.end(), [](double e) { return e > 2.0; });
  EXPECT_LE(double(above2) / double(err.size()), 0.01) << above2 << " of " << err.size() << " points above 2 K";
  std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
  EXPECT_LT(err[err.size() / 2], 0.1);
  std::printf("occlusion scene: %zu points, %zu seen, median error %.3f K, %zu above 2 K, %zu hidden wall points\n",
              cloud.size(), seen, err[err.size() / 2], above2, hidden_everywhere);
  // View counts are kept: most wall points are seen by all three keyframes.
  std::size_t three = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) three += cloud.views[i] == 3;
  EXPECT_GT(three, cloud.size() / 2);
}

// Control: with the depth test switched off (huge tolerance) the same points do take the pole's heat,
// so the test above measures the occlusion handling.
TEST(MapBuilder, WithoutDepthTestHiddenPointsAreWrong) {
  Scene scene;
  MapParams params;
  params.occlusion_tolerance_m = 100.0;
  params.silhouette_weight = 1.0;
  params.outlier_k = 0.0;
  MapBuilder builder(scene.cam, scene.radiometry, params);
  for (const auto& kf : scene.keyframes) builder.addKeyframe(kf);
  const ThermoCloud cloud = builder.build();
  std::size_t hot = 0, hidden = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.xyz[i];
    if (std::abs(p.x() - kWallX) > 0.05 || !Scene::hiddenFrom(scene.keyframes[1].T_world_cam, p)) continue;
    ++hidden;
    hot += cloud.temp_k[i] > 300.0;
  }
  ASSERT_GT(hidden, 20u);
  EXPECT_GT(hot, hidden / 2);
}

TEST(MapBuilder, PoseCorrectionMovesAnchoredPoints) {
  Scene scene;
  MapBuilder builder(scene.cam, scene.radiometry);
  builder.addKeyframe(scene.keyframes[0]);
  const ThermoCloud before = builder.build();
  const SE3 shift = SE3::fromXYZRPY(0.0, 0.0, 1.0, 0, 0, 0);  // move the keyframe 1 m up
  builder.updatePoses({{0, shift * scene.keyframes[0].T_world_cam}});
  const ThermoCloud after = builder.build();
  ASSERT_EQ(before.size(), after.size());
  Eigen::Vector3d mb = Eigen::Vector3d::Zero(), ma = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < before.size(); ++i) {
    mb += before.xyz[i].cast<double>();
    ma += after.xyz[i].cast<double>();
  }
  EXPECT_NEAR((ma - mb).z() / double(before.size()), 1.0, 0.03);
  // Anchored output expresses the points in their keyframe's frame, independent of the pose.
  const auto anchored = builder.buildAnchored();
  ASSERT_EQ(anchored.size(), 1u);
  EXPECT_EQ(anchored[0].xyz_cam.size(), after.size());
}

// A point that only one keyframe sees: by default (min_views = 2) no temperature and views = 0, since a single
// view cannot be cross-checked (measured: docs/mapping.md); with min_views = 1 it keeps that view's
// temperature with views = 1.
TEST(MapBuilder, PointSeenByOneViewOnlyWithMinViewsOne) {
  Scene scene;
  MapBuilder builder(scene.cam, scene.radiometry);
  ASSERT_EQ(builder.params().min_views, 2);
  builder.addKeyframe(scene.keyframes[1]);
  const ThermoCloud strict = builder.build();
  EXPECT_EQ(std::count_if(strict.temp_k.begin(), strict.temp_k.end(), [](float t) { return std::isfinite(t); }), 0);
  EXPECT_EQ(std::count(strict.views.begin(), strict.views.end(), std::uint16_t(0)), std::ptrdiff_t(strict.size()));
  MapParams one = builder.params();
  one.min_views = 1;
  builder.setParams(one);  // also drops the cached fusion
  const ThermoCloud single = builder.build();
  std::size_t seen = 0;
  std::vector<double> err;
  for (std::size_t i = 0; i < single.size(); ++i) {
    if (!std::isfinite(single.temp_k[i])) {
      EXPECT_EQ(single.views[i], 0);
      continue;
    }
    ++seen;
    EXPECT_EQ(single.views[i], 1);
    err.push_back(std::abs(single.temp_k[i] - Scene::truth(single.xyz[i])));
  }
  ASSERT_GT(seen, 500u);
  std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
  EXPECT_LT(err[err.size() / 2], 0.1);
}

// Threads only split the work: the fused map is the same with one worker and with four.
TEST(MapBuilder, ResultDoesNotDependOnThreadCount) {
  Scene scene;
  MapParams one, four;
  one.threads = 1;
  four.threads = 4;
  const ThermoCloud ca = scene.builder(one).build(), cb = scene.builder(four).build();
  ASSERT_EQ(ca.size(), cb.size());
  for (std::size_t i = 0; i < ca.size(); ++i) {
    ASSERT_EQ(ca.xyz[i], cb.xyz[i]);
    ASSERT_EQ(ca.views[i], cb.views[i]);
    if (std::isfinite(ca.temp_k[i]) || std::isfinite(cb.temp_k[i])) {
      ASSERT_EQ(ca.temp_k[i], cb.temp_k[i]);
    }
  }
}

TEST(MapBuilder, VoxelSizeControlsDensity) {
  Scene scene;
  MapParams fine, coarse;
  fine.voxel_m = 0.03;
  coarse.voxel_m = 0.2;
  MapBuilder a(scene.cam, scene.radiometry, fine), b(scene.cam, scene.radiometry, coarse);
  for (const auto& kf : scene.keyframes) {
    a.addKeyframe(kf);
    b.addKeyframe(kf);
  }
  const auto ga = a.geometry(), gb = b.geometry();
  EXPECT_GT(ga.xyz.size(), 3 * gb.xyz.size());
  // No two points of the coarse map share a voxel.
  std::set<std::tuple<int, int, int>> cells;
  for (const auto& p : gb.xyz) {
    // centroids stay inside their voxel
    cells.insert({int(std::floor(p.x() / 0.2)), int(std::floor(p.y() / 0.2)), int(std::floor(p.z() / 0.2))});
  }
  EXPECT_EQ(cells.size(), gb.xyz.size());
}

// Mesh of the same scene: vertices lie on the true surfaces, triangles exist, vertex temperatures match.
TEST(Mesher, GreedyProjectionMeshOnTheTrueSurfaces) {
  Scene scene;
  MapParams params;
  params.voxel_m = 0.05;
  MapBuilder builder(scene.cam, scene.radiometry, params);
  for (const auto& kf : scene.keyframes) builder.addKeyframe(kf);
  MeshParams greedy;
  greedy.method = MeshMethod::GreedyProjection;
  const ThermoMesh mesh = buildMesh(builder, greedy);
  ASSERT_GT(mesh.triangleCount(), 500u);
  ASSERT_EQ(mesh.temp_k.size(), mesh.vertexCount());
  std::vector<double> dist, terr;
  for (std::size_t i = 0; i < mesh.vertexCount(); ++i) {
    const Eigen::Vector3d p = mesh.vertices[i].cast<double>();
    const double d_wall = std::abs(p.x() - kWallX), d_floor = std::abs(p.z());
    const double d_pole = std::abs(std::hypot(p.x() - kPoleX, p.y() - kPoleY) - kPoleR);
    dist.push_back(std::min({d_wall, d_floor, d_pole}));
    if (std::isfinite(mesh.temp_k[i])) terr.push_back(std::abs(mesh.temp_k[i] - Scene::truth(mesh.vertices[i])));
  }
  std::nth_element(dist.begin(), dist.begin() + dist.size() / 2, dist.end());
  EXPECT_LT(dist[dist.size() / 2], 0.01);
  ASSERT_GT(terr.size(), mesh.vertexCount() / 3);
  std::nth_element(terr.begin(), terr.begin() + terr.size() / 2, terr.end());
  EXPECT_LT(terr[terr.size() / 2], 0.2);
  // Edges are bounded: no triangle bridges more than the configured maximum (3 voxels).
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) EXPECT_LE((mesh.vertices[t[k]] - mesh.vertices[t[(k + 1) % 3]]).norm(), 0.15f + 1e-4f);
}

namespace {
// Everything written to stdout and stderr (PCL uses both) while fn runs.
template <typename Fn>
std::string captureOutput(Fn&& fn) {
  char path[] = "/tmp/tm_output_XXXXXX";
  const int fd = ::mkstemp(path);
  EXPECT_GE(fd, 0);
  std::fflush(stdout);
  std::fflush(stderr);
  const int saved_out = ::dup(1), saved_err = ::dup(2);
  ::dup2(fd, 1);
  ::dup2(fd, 2);
  fn();
  std::fflush(stdout);
  std::fflush(stderr);
  ::dup2(saved_out, 1);
  ::dup2(saved_err, 2);
  ::close(saved_out);
  ::close(saved_err);
  ::close(fd);
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ::unlink(path);
  return text;
}
}  // namespace

// PCL prints warnings ("Not enough neighbors ...") and, at debug level, a summary on every greedy projection;
// the mesher silences PCL's console while it runs (counts come back in MeshReport) and restores the level.
TEST(Mesher, PclConsoleStaysQuiet) {
  Scene scene;
  const MapBuilder builder = scene.builder();
  const auto level = pcl::console::getVerbosityLevel();
  pcl::console::setVerbosityLevel(pcl::console::L_DEBUG);
  // The capture works: PCL does print at this level.
  EXPECT_NE(captureOutput([] { PCL_DEBUG("pcl speaks\n"); }), "");
  MeshReport rep;
  ThermoMesh mesh;
  MeshParams greedy;  // the PCL reconstruction
  greedy.method = MeshMethod::GreedyProjection;
  const std::string out = captureOutput([&] { mesh = buildMesh(builder, greedy, {}, &rep); });
  EXPECT_EQ(out, "");
  EXPECT_EQ(pcl::console::getVerbosityLevel(), pcl::console::L_DEBUG);
  pcl::console::setVerbosityLevel(level);
  ASSERT_GT(mesh.triangleCount(), 500u);
  EXPECT_EQ(rep.triangles, mesh.triangleCount());
  EXPECT_EQ(rep.vertices, mesh.vertexCount());
  EXPECT_EQ(rep.input_points, rep.vertices + rep.unconnected_points);
  EXPECT_GE(rep.map_points, rep.input_points);
}

// Large clouds are triangulated in tiles (PCL's greedy projection is quadratic in the number of parts);
// tiles give about the same mesh as one piece, every triangle once (greedy projection's own duplicates dropped).
TEST(Mesher, TiledGreedyProjectionMatchesOnePiece) {
  Scene scene;
  const MapBuilder builder = scene.builder();
  MeshParams whole, tiled;
  whole.method = tiled.method = MeshMethod::GreedyProjection;
  whole.tile_points = 0;
  tiled.tile_points = 400;
  MeshReport rw, rt;
  const ThermoMesh a = buildMesh(builder, whole, {}, &rw), b = buildMesh(builder, tiled, {}, &rt);
  ASSERT_GT(rw.input_points, 4u * 400u) << "the scene must need several tiles";
  ASSERT_GT(a.triangleCount(), 500u);
  EXPECT_NEAR(double(b.triangleCount()), double(a.triangleCount()), 0.05 * double(a.triangleCount()));
  EXPECT_NEAR(double(b.vertexCount()), double(a.vertexCount()), 0.03 * double(a.vertexCount()));
  auto duplicates = [](const ThermoMesh& m) {
    std::set<std::tuple<int, int, int>> seen;
    std::size_t dup = 0;
    for (const auto& t : m.triangles) {
      std::array<int, 3> v{t[0], t[1], t[2]};
      std::sort(v.begin(), v.end());
      dup += !seen.insert({v[0], v[1], v[2]}).second;
    }
    return dup;
  };
  EXPECT_EQ(duplicates(a), 0u);
  EXPECT_EQ(duplicates(b), 0u);
}

// Poisson (selectable) closes holes with invented surface; what no map point supports is trimmed, and the
// rest lies on the true surfaces.
TEST(Mesher, PoissonIsTrimmedToSupportedSurface) {
  Scene scene;
  const MapBuilder builder = scene.builder();
  MeshParams mp;
  mp.method = MeshMethod::Poisson;
  MeshReport rep;
  const ThermoMesh mesh = buildMesh(builder, mp, {}, &rep);
  ASSERT_GT(mesh.triangleCount(), 200u);
  EXPECT_GT(rep.unsupported_triangles, 0u) << "Poisson's closed surface must have been trimmed";
  const auto g = builder.sharedGeometry();
  std::vector<double> dist;
  for (const auto& v : mesh.vertices) {
    float best = 1e9f;
    for (std::size_t i = 0; i < g->xyz.size(); ++i)
      if (g->support[i] >= 2) best = std::min(best, (g->on_plane[i] - v).norm());
    EXPECT_LE(best, 0.15f + 1e-3f);
    const Eigen::Vector3d p = v.cast<double>();
    dist.push_back(std::min({std::abs(p.x() - kWallX), std::abs(p.z()),
                             std::abs(std::hypot(p.x() - kPoleX, p.y() - kPoleY) - kPoleR)}));
  }
  std::nth_element(dist.begin(), dist.begin() + dist.size() / 2, dist.end());
  EXPECT_LT(dist[dist.size() / 2], 0.02);
  EXPECT_EQ(mesh.temp_k.size(), mesh.vertexCount());
}
