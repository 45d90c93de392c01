#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "thermomap/engine/parameters.h"
#include "thermomap/engine/pipeline.h"
#include "thermomap/io/types.h"

using namespace thermomap;

TEST(Parameters, DeclareSetValidate) {
  ParameterRegistry r;
  r.declareInt("tracking.window_size", 4, 1, 10, "window");
  r.declareDouble("depth.max_depth_m", 80, 1, 500, "far");
  r.declareBool("tracking.affine", true, "affine");
  r.declareString("engine.mode", "offline", "mode", {"offline", "live"});
  EXPECT_EQ(r.getInt("tracking.window_size"), 4);
  r.set("tracking.window_size", "7");
  EXPECT_EQ(r.getInt("tracking.window_size"), 7);
  EXPECT_FALSE(r.isDefault("tracking.window_size"));
  EXPECT_THROW(r.set("tracking.window_size", "11"), InputError);
  EXPECT_THROW(r.set("tracking.window_size", "3.5"), InputError);
  EXPECT_THROW(r.set("tracking.affine", "maybe"), InputError);
  EXPECT_THROW(r.set("engine.mode", "fast"), InputError);
  EXPECT_THROW(r.set("no.such", "1"), InputError);
  EXPECT_THROW(r.declareInt("tracking.window_size", 1, 0, 2, "again"), std::logic_error);
  r.setAssignment("depth.max_depth_m=12.5");
  EXPECT_DOUBLE_EQ(r.getDouble("depth.max_depth_m"), 12.5);
  EXPECT_THROW(r.setAssignment("depth.max_depth_m"), InputError);
  try {
    r.set("depth.max_depth_m", "abc", "cfg.yaml: key 'depth.max_depth_m' (line 3)");
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cfg.yaml"), std::string::npos);
    EXPECT_NE(m.find("[1, 500]"), std::string::npos);
  }
  r.resetAll();
  EXPECT_EQ(r.getInt("tracking.window_size"), 4);
}

TEST(Parameters, YamlRoundTripAndErrorsNameTheKey) {
  ParameterRegistry r;
  declarePipelineParameters(r);
  r.set("tracking.window_size", "2");
  r.set("depth.grid_cell_px", "24");
  const std::string yaml = r.toYaml();
  ParameterRegistry r2;
  declarePipelineParameters(r2);
  r2.loadYamlText(yaml, "roundtrip");
  EXPECT_EQ(r2.getInt("tracking.window_size"), 2);
  EXPECT_EQ(r2.getInt("depth.grid_cell_px"), 24);
  const PipelineParams p = pipelineParamsFrom(r2);
  EXPECT_EQ(p.tracker.window_size, 2);
  EXPECT_EQ(p.tracker.depth.grid_cell_px, 24);
  try {
    r2.loadYamlText("tracking:\n  window_size: 2\n  windw_size: 3\n", "my.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("my.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("tracking.windw_size"), std::string::npos);
  }
  EXPECT_THROW(r2.loadYamlText("tracking: [1, 2\n", "bad.yaml"), InputError);
  EXPECT_THROW(r2.loadYamlFile("/nonexistent/pipeline.yaml"), InputError);
}

TEST(Parameters, DefaultsMatchTheStructAndTheShippedConfig) {
  ParameterRegistry r;
  declarePipelineParameters(r);
  const PipelineParams d;
  const PipelineParams p = pipelineParamsFrom(r);
  EXPECT_EQ(p.tracker.window_size, d.tracker.window_size);
  EXPECT_EQ(p.tracker.pyramid_levels, d.tracker.pyramid_levels);
  EXPECT_DOUBLE_EQ(p.tracker.kf_max_rotation_deg, d.tracker.kf_max_rotation_deg);
  EXPECT_GE(p.tracker.pyramid_levels, 4);
  // config/pipeline.yaml holds exactly the defaults.
  r.loadYamlFile(std::string(THERMOMAP_SOURCE_DIR) + "/config/pipeline.yaml");
  for (const auto& s : r.specs()) EXPECT_TRUE(r.isDefault(s.name)) << s.name << " = " << r.text(s.name);
}

TEST(Parameters, AssignedEvenToTheDefaultValueUntilReset) {
  // A source's own defaults (SensorSource::parameterDefaults) apply only where the user set nothing, and
  // "--set tracking.joint=true" (the default value) is something set.
  ParameterRegistry r;
  declarePipelineParameters(r);
  EXPECT_FALSE(r.isAssigned("tracking.joint"));
  r.set("tracking.joint", "true", "--set");
  EXPECT_TRUE(r.isDefault("tracking.joint"));
  EXPECT_TRUE(r.isAssigned("tracking.joint"));
  r.reset("tracking.joint");
  EXPECT_FALSE(r.isAssigned("tracking.joint"));
  r.loadYamlText("tracking:\n  joint: true\n");
  EXPECT_TRUE(r.isAssigned("tracking.joint"));
  r.resetAll();
  EXPECT_FALSE(r.isAssigned("tracking.joint"));
}
