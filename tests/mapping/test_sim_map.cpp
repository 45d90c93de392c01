// Temperature error bounds of the map built from a short simulated session (ground-truth poses), and the
// mesh's distance to the true surface, on building-corridor with default simulator noise.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "sim_map_fixture.h"
#include "thermomap/mapping/mesher.h"

using namespace thermomap;

TEST(SimulatedMap, TemperatureErrorBoundsOnBuildingCorridor) {
  sim::SimOptions o;
  o.scene = "building-corridor";
  o.fast = true;
  o.seed = 7;
  simmap::SimMap m = simmap::simulateKeyframes(o, 4.0, 0.4);
  ASSERT_GE(m.keyframes.size(), 8u);
  MapBuilder builder(m.setup.calibration());
  for (const auto& kf : m.keyframes) builder.addKeyframe(kf);
  const ThermoCloud cloud = builder.build();
  const simmap::TemperatureErrors e = simmap::temperatureErrors(m, builder, cloud);
  std::printf("building-corridor (fast, 4 s, %zu keyframes): %zu points, %zu with temperature, %zu with truth; "
              "median |err| %.3f K (vs surface %.3f K), p90 %.3f K, above 2 K %.3f%%\n",
              m.keyframes.size(), e.points, e.with_temperature, e.with_truth, e.median_abs_k,
              e.median_abs_true_surface_k, e.p90_abs_k, 100 * e.fraction_above_2k);
  ASSERT_GT(e.with_truth, 2000u);
  EXPECT_LE(e.median_abs_k, 0.3);
  EXPECT_LE(e.fraction_above_2k, 0.01);

  const ThermoMesh mesh = buildMesh(builder);
  const double d = simmap::medianVertexDistance(m, mesh, m.keyframe_times.front());
  std::printf("mesh: %zu vertices, %zu triangles, median vertex-surface distance %.4f m\n", mesh.vertexCount(),
              mesh.triangleCount(), d);
  ASSERT_GT(mesh.triangleCount(), 1000u);
  EXPECT_LE(d, 0.03);
}

TEST(SimulatedMap, TemperatureErrorBoundsOnCampusLoop) {
  sim::SimOptions o;
  o.scene = "campus-loop";
  o.fast = true;
  o.seed = 5;
  simmap::SimMap m = simmap::simulateKeyframes(o, 5.0, 0.5);
  MapBuilder builder(m.setup.calibration());
  for (const auto& kf : m.keyframes) builder.addKeyframe(kf);
  const ThermoCloud cloud = builder.build();
  const simmap::TemperatureErrors e = simmap::temperatureErrors(m, builder, cloud);
  std::printf("%s (fast, 5 s, %zu keyframes): %zu points, %zu with temperature, %zu with truth; "
              "median |err| %.3f K (vs surface %.3f K), p90 %.3f K, above 2 K %.3f%%\n",
              o.scene.c_str(), m.keyframes.size(), e.points, e.with_temperature, e.with_truth, e.median_abs_k,
              e.median_abs_true_surface_k, e.p90_abs_k, 100 * e.fraction_above_2k);
  ASSERT_GT(e.with_truth, 2000u);
  EXPECT_LE(e.median_abs_k, 0.3);
  EXPECT_LE(e.fraction_above_2k, 0.01);
}
