// Scenes, trajectories and the YAML front end (errors name the key).
#include <gtest/gtest.h>

#include <cmath>

#include "thermomap/io/types.h"
#include "thermomap/sim/session_sim.h"

using namespace thermomap;
using namespace thermomap::sim;

namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

SimSetup load(const std::string& scene, const std::string& yaml = "", const std::string& profile = "day") {
  SimOptions o;
  o.scene = scene;
  o.fast = true;
  o.config_yaml = yaml;
  o.profile = profile;
  return loadSimSetup(o);
}

const char* kBox = R"(
name: box-room
materials:
  wall: {temp_c: 20, reflectivity: 50}
  hot: {temp_c: 60}
geometry:
  - {type: room, min: [-5, -5, 0], max: [5, 5, 3], wall: wall}
  - {type: box, center: [3, 0, 1], size: [0.5, 0.5, 0.5], material: hot}
trajectory: {style: static, static_pose: {xyz_m: [0, 0, 1], rpy_deg: [0, 0, 0]}}
)";

}  // namespace

TEST(SimScene, RayHitsNearestSurfaceWithItsMaterial) {
  Scene s = Scene::fromYaml(kBox);
  EXPECT_EQ(s.name(), "box-room");
  const RayHit h = s.intersect(Vec3(0, 0, 1), Vec3(1, 0, 0), 0.0);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.distance_m, 2.75, 1e-4);
  EXPECT_EQ(h.material, s.materialId("hot"));
  EXPECT_NEAR(h.normal_world.x(), -1.0, 1e-6);
  EXPECT_NEAR(s.temperatureK(h.material, h.point_world, 0.0), 333.15, 1e-9);
  const RayHit w = s.intersect(Vec3(0, 0, 1), Vec3(-1, 0, 0), 0.0);
  ASSERT_TRUE(w.hit);
  EXPECT_NEAR(w.distance_m, 5.0, 1e-4);
  EXPECT_EQ(w.material, s.materialId("wall"));
}

TEST(SimScene, TemperatureFieldHasGradientTextureBlobsLinesAndDrift) {
  Scene s;
  Material m;
  m.name = "m";
  m.temp_k = 280;
  m.gradient_k_per_m = Vec3(0, 0, 1);
  m.drift_k_per_min = 0.6;
  const int id = s.addMaterial(m);
  s.addBlob({Vec3(5, 0, 0), 0.2, 3.0, -1});
  s.addLine({Vec3(0, 2, 0), Vec3(10, 2, 0), 0.02, 5.0, -1});
  Mesh mesh;
  mesh.addQuad(Vec3(0, -5, 0), Vec3(10, -5, 0), Vec3(10, 5, 0), Vec3(0, 5, 0), id);
  s.addStatic(mesh);
  s.commit();
  EXPECT_NEAR(s.temperatureK(id, Vec3(1, 0, 0), 0), 280, 1e-9);
  EXPECT_NEAR(s.temperatureK(id, Vec3(1, 0, 2), 0), 282, 1e-9);
  EXPECT_NEAR(s.temperatureK(id, Vec3(1, 0, 0), 120), 281.2, 1e-9);      // 0.6 K/min for 2 min
  EXPECT_NEAR(s.temperatureK(id, Vec3(5, 0, 0), 0), 283, 1e-9);          // blob centre
  EXPECT_NEAR(s.temperatureK(id, Vec3(5, 2, 0), 0), 285, 1e-9);          // on the hot line
  EXPECT_NEAR(s.temperatureK(id, Vec3(5, 2.2, 0), 0), 280, 1e-6);        // 10 sigma off the line
  EXPECT_LT(s.skyTemperatureK(Vec3(0, 0, 1)), s.skyTemperatureK(Vec3(1, 0, 0.01)));
}

TEST(SimScene, BuiltInScenesAreListedAndLoad) {
  const auto names = builtinSceneNames();
  for (const char* n : {"tunnel-horseshoe", "tunnel-square", "building-corridor", "campus-loop", "calibration-board"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  for (const auto& n : names) {
    SimSetup s = load(n);
    EXPECT_GT(s.scene.triangleCount(), 100u) << n;
    EXPECT_GT(s.duration_s, 0) << n;
  }
}

TEST(SimScene, SceneTrajectoriesMatchTheSpec) {
  SimSetup campus = load("campus-loop");
  EXPECT_GE(campus.trajectory.pathLengthM(), 600.0);
  SimOptions o;
  o.scene = "campus-loop";
  SimSetup full = loadSimSetup(o);
  // Driven at 5-8 m/s, and long enough to pass the start again (a revisit).
  double len = 0;
  for (double t = 0.1; t < full.duration_s; t += 0.1) {
    const double v = (full.T_world_cam(t).translation() - full.T_world_cam(t - 0.1).translation()).norm() / 0.1;
    EXPECT_GT(v, 4.8);
    EXPECT_LT(v, 8.3);
    len += v * 0.1;
  }
  EXPECT_GE(len, full.trajectory.pathLengthM());

  SimOptions oc;
  oc.scene = "building-corridor";
  SimSetup corr = loadSimSetup(oc);
  const double lap = corr.trajectory.pathLengthM() / corr.trajectory.config().speed_mps;
  EXPECT_LT(lap, corr.duration_s);  // returns to the start within the session
  EXPECT_LT((corr.T_world_cam(lap).translation() - corr.T_world_cam(0).translation()).norm(), 0.3);

  SimSetup tun = load("tunnel-horseshoe");
  const double speed = (tun.T_world_cam(20).translation() - tun.T_world_cam(10).translation()).norm() / 10;
  EXPECT_NEAR(speed, 1.2, 0.1);

  SimSetup board = load("calibration-board");
  EXPECT_EQ(board.scene.dynamicObjectCount(), 1u);
  // Static rig; the board moves and pauses, 2 to 5 m from the camera.
  EXPECT_NEAR((board.T_world_cam(0).translation() - board.T_world_cam(30).translation()).norm(), 0.0, 1e-12);
  for (double t = 0; t < 60; t += 0.5) {
    const Vec3 c = (board.T_world_cam(t).inverse() * board.scene.objectPose(0, t)).translation();
    EXPECT_GT(c.z(), 1.5);
    EXPECT_LT(c.z(), 5.5);
  }
}

TEST(SimScene, TrajectoriesStayClearOfTheGeometry) {
  for (const char* name : {"tunnel-horseshoe", "tunnel-square", "building-corridor", "campus-loop"}) {
    SimOptions o;
    o.scene = name;
    SimSetup s = loadSimSetup(o);
    const bool car = std::string(name) == "campus-loop";
    double nearest = 1e9;
    for (double t = 0; t < s.duration_s; t += 0.25) {
      const SE3 T = s.trajectory.T_world_rig(t);
      // A walker's head, or a car body (0.8 m up, 0.9 m half width) must not go through anything.
      const Vec3 o3 = car ? Vec3(T.translation().x(), T.translation().y(), 0.8) : T.translation();
      for (int k = 0; k < 16; ++k) {
        const double a = 2 * M_PI * k / 16;
        const RayHit h = s.scene.intersect(o3, Vec3(std::cos(a), std::sin(a), 0), t);
        if (h.hit) nearest = std::min(nearest, h.distance_m);
      }
    }
    EXPECT_GT(nearest, car ? 1.0 : 0.35) << name;
  }
}

TEST(SimScene, RigExtrinsicIsLikeARealMountAndNominalIsPerturbed) {
  SimSetup s = load("tunnel-square");
  const Vec3 lidar_in_cam = s.T_cam_lidar.translation();
  EXPECT_NEAR(lidar_in_cam.y(), -0.10, 0.01);  // 10 cm above (camera y points down)
  // LiDAR x (forward) is the camera z; LiDAR z (up) is camera -y.
  EXPECT_GT((s.T_cam_lidar.rotation() * Vec3::UnitX()).z(), 0.999);
  EXPECT_LT((s.T_cam_lidar.rotation() * Vec3::UnitZ()).y(), -0.999);
  const SE3 d = s.T_cam_lidar_nominal * s.T_cam_lidar.inverse();
  EXPECT_NEAR(d.translation().norm(), 0.03, 1e-9);
  EXPECT_NEAR(d.so3().log().norm() * 180 / M_PI, 1.5, 1e-6);
}

TEST(SimScene, NightProfileIsColdAndLowContrast) {
  SimSetup day = load("campus-loop", "", "day"), night = load("campus-loop", "", "night");
  auto spread = [](const Scene& s) {
    double lo = 1e9, hi = -1e9;
    for (const auto& m : s.materials()) {
      if (m.name == "lamp_head") continue;
      lo = std::min(lo, m.temp_k);
      hi = std::max(hi, m.temp_k);
    }
    return std::make_pair(lo, hi);
  };
  const auto d = spread(day.scene), n = spread(night.scene);
  EXPECT_GE(n.first, 273.15 - 0.01);
  EXPECT_LE(n.second, 278.15 + 0.01);
  EXPECT_GT(d.second - d.first, 3 * (n.second - n.first));
}

TEST(SimScene, BadYamlNamesTheKey) {
  EXPECT_NE(errorOf([] { load("tunnel-square", "camera: {netd_k: fifty}\n"); }).find("camera.netd_k"), std::string::npos);
  EXPECT_NE(errorOf([] { load("tunnel-square", "camera: {netd_k: fifty}\n"); }).find("expected a number"),
            std::string::npos);
  EXPECT_NE(errorOf([] { load("tunnel-square", "lidar: {rate_hz: 50}\n"); }).find("lidar.rate_hz"), std::string::npos);
  EXPECT_NE(errorOf([] { load("tunnel-square", "lidar: {rate_hz: 50}\n"); }).find("[5, 20]"), std::string::npos);
  EXPECT_NE(errorOf([] { load("tunnel-square", "camera: {netd: 0.1}\n"); }).find("camera.netd"), std::string::npos);
  EXPECT_NE(errorOf([] { load("tunnel-square", "camera: {blur: maybe}\n"); }).find("true or false"), std::string::npos);
  EXPECT_NE(errorOf([] { load("tunnel-square", "materials: {concrete: {temp_c: [1, 2]}}\n"); })
                .find("materials.concrete.temp_c"),
            std::string::npos);
  const std::string geo = errorOf([] {
    Scene::fromYaml("materials: {a: {temp_c: 1}}\ngeometry:\n  - {type: box, material: nope}\n");
  });
  EXPECT_NE(geo.find("geometry[0].material"), std::string::npos) << geo;
  EXPECT_NE(geo.find("nope"), std::string::npos);
  EXPECT_NE(errorOf([] { Scene::fromYaml("materials: {a: {temp_c: 1}}\ngeometry:\n  - {type: cube}\n"); })
                .find("geometry[0].type"),
            std::string::npos);
  EXPECT_NE(errorOf([] { Scene::fromYaml("materials: [1, 2\n  bad: {"); }).find("line"), std::string::npos);
  EXPECT_NE(errorOf([] { load("no-such-scene"); }).find("no-such-scene"), std::string::npos);
  EXPECT_NE(errorOf([] { load("tunnel-square", "trajectory: {waypoints: [[0, 0]]}\n"); }).find("trajectory.waypoints"),
            std::string::npos);
}
