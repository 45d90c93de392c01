// Planted anomalies: every built-in scene has them where its trajectory sees them, they change the surface
// temperature by their contrast inside their shape and nothing outside, anomalies_truth.yaml is deterministic
// and describes them, and a scene file can declare its own (with errors naming the key).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>

#include "thermomap/sim/session_sim.h"

using namespace thermomap;
using namespace thermomap::sim;

namespace {

SimSetup setupOf(const std::string& scene, const std::string& yaml = "", double duration_s = -1) {
  SimOptions o;
  o.scene = scene;
  o.fast = true;
  o.config_yaml = yaml;
  o.duration_s = duration_s;
  return loadSimSetup(o);
}

}  // namespace

TEST(SimPlanted, EveryBuiltInSurveySceneHasPlantedAnomaliesInTheIssuesRanges) {
  for (const std::string name : {"building-corridor", "tunnel-horseshoe", "tunnel-square", "campus-loop"}) {
    const SimSetup s = setupOf(name);
    const auto& planted = s.scene.planted();
    // The campus: the facades its drive sees within 45 m (at most facade_anomalies.count).
    ASSERT_GE(planted.size(), name == "campus-loop" ? 3u : 8u) << name;
    bool hot = false, cold = false;
    for (const auto& a : planted) {
      EXPECT_GE(a.areaM2(), 0.045) << name << " " << a.id;
      EXPECT_LE(a.areaM2(), 2.0) << name << " " << a.id;
      EXPECT_GE(std::abs(a.delta_k), 0.8) << name << " " << a.id;
      EXPECT_LE(std::abs(a.delta_k), 10.0) << name << " " << a.id;
      hot |= a.delta_k > 0;
      cold |= a.delta_k < 0;
    }
    EXPECT_TRUE(hot && (cold || name == "campus-loop")) << name;  // the facades the drive sees first are warm
  }
}

TEST(SimPlanted, ContrastInsideTheShapeOnlyOnItsMaterial) {
  const SimSetup s = setupOf("building-corridor");
  const PlantedAnomaly* c1 = nullptr;
  for (const auto& a : s.scene.planted())
    if (a.id == "C1") c1 = &a;
  ASSERT_NE(c1, nullptr);
  const int mat = c1->material;
  const Vec3 in = c1->center + c1->axis_u * 0.05, out = c1->center + c1->axis_u * 0.2;  // 0.15 m wide pipe
  // Same point with and without the anomaly: a scene without it (overrides replace the list).
  const SimSetup bare = setupOf("building-corridor", "anomalies: []\n");
  EXPECT_NEAR(s.scene.temperatureK(mat, in, 1.0) - bare.scene.temperatureK(mat, in, 1.0), c1->delta_k, 1e-9);
  EXPECT_NEAR(s.scene.temperatureK(mat, out, 1.0) - bare.scene.temperatureK(mat, out, 1.0), 0.0, 1e-12);
  // Another material at the same point is untouched (e.g. a door in front of it).
  const int other = s.scene.materialId("door");
  EXPECT_NEAR(s.scene.temperatureK(other, in, 1.0) - bare.scene.temperatureK(other, in, 1.0), 0.0, 1e-12);
  // Off the wall (beyond the slab) nothing either.
  const Vec3 off = in + c1->normal * 0.2;
  EXPECT_NEAR(s.scene.temperatureK(mat, off, 1.0) - bare.scene.temperatureK(mat, off, 1.0), 0.0, 1e-12);
}

TEST(SimPlanted, TruthFileIsDeterministicAndDescribesEachAnomaly) {
  const SimSetup s = setupOf("building-corridor");
  const std::string y1 = plantedAnomaliesYaml(s), y2 = plantedAnomaliesYaml(setupOf("building-corridor"));
  EXPECT_EQ(y1, y2);
  const YAML::Node n = YAML::Load(y1);
  ASSERT_TRUE(n["anomalies"].IsSequence());
  EXPECT_EQ(n["anomalies"].size(), s.scene.planted().size());
  EXPECT_EQ(n["scene"].as<std::string>(), "building-corridor");
  EXPECT_GT(n["path_length_m"].as<double>(), 3.0);  // 5 s at 1.1 m/s
  int observed = 0;
  for (const auto& a : n["anomalies"]) {
    const double area = a["area_m2"].as<double>(), vis = a["visible_area_m2"].as<double>();
    EXPECT_GT(vis, 0.0);
    EXPECT_LE(vis, area * 1.02);
    EXPECT_NEAR(a["apparent_delta_k"].as<double>(), 0.93 * a["delta_k"].as<double>(), 1e-6);  // plaster / inner
    observed += a["observed_s"].as<double>() > 0;
    EXPECT_EQ(a["surface"].as<std::string>(), "wall");
  }
  EXPECT_GE(observed, 1);  // the first 5 s pass C1 and C3
  ASSERT_TRUE(n["features"].IsSequence());
  bool window = false, radiator = false, blob = false;
  for (const auto& f : n["features"]) {
    const std::string k = f["kind"].as<std::string>();
    window |= k == "window";
    radiator |= k == "radiator";
    blob |= k == "warm_blob" || k == "cold_blob";
  }
  EXPECT_TRUE(window && radiator && blob);
}

TEST(SimPlanted, CampusFacadesGetThemWhereTheDriveSeesThem) {
  const SimSetup s = setupOf("campus-loop", "", 60.0);
  ASSERT_GE(s.scene.planted().size(), 3u);  // the facades the 105 s drive sees within 45 m (count: 10 at most)
  const YAML::Node n = YAML::Load(plantedAnomaliesYaml(s));
  // Placed in the order the drive meets them: the first is in view in the first seconds.
  double first = 0;
  for (const auto& a : n["anomalies"]) {
    EXPECT_EQ(a["surface"].as<std::string>(), "wall");
    if (a["id"].as<std::string>() == "F1") first = a["observed_s"].as<double>();
  }
  EXPECT_GT(first, 0.0);
  // The geometry is the same as without them (placement uses no random numbers).
  const SimSetup bare = setupOf("campus-loop", "facade_anomalies: {count: 0}\n");
  EXPECT_EQ(bare.scene.triangleCount(), s.scene.triangleCount());
  EXPECT_TRUE(bare.scene.planted().empty());
}

TEST(SimPlanted, SceneFileDeclaresItsOwnAndBadEntriesNameTheKey) {
  const std::string own =
      "anomalies:\n  - {id: X1, kind: test, shape: disc, center: [10, 0, 1.2], normal: [0, 1, 0], size_m: [0.4], "
      "delta_k: 5}\n";
  const SimSetup s = setupOf("building-corridor", own);
  ASSERT_EQ(s.scene.planted().size(), 1u);
  EXPECT_EQ(s.scene.planted()[0].id, "X1");
  EXPECT_NEAR(s.scene.planted()[0].areaM2(), M_PI * 0.04, 1e-12);
  try {
    setupOf("building-corridor", "anomalies:\n  - {center: [1, 2, 3], delta_k: 2}\n");
    FAIL() << "a missing normal must be an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("anomalies[0].normal"), std::string::npos) << e.what();
  }
  try {
    setupOf("building-corridor", "anomalies:\n  - {center: [1, 2, 3], normal: [0, 1, 0], shape: star}\n");
    FAIL() << "an unknown shape must be an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("anomalies[0].shape"), std::string::npos) << e.what();
  }
}
