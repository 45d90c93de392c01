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
  // The map holds apparent temperatures, as the camera reports them. Against the surface temperature itself
  // the campus is off by the emissivities (0.80 to 0.97 under an 18 C ambient). The object parameters of one
  // material (here 0.95: asphalt, tyres) bring that material's points to their surface temperature, as a
  // thermographer sets the emissivity of the surface being inspected.
  MapParams po = builder.params();
  po.object.emissivity = 0.95;
  po.object.reflected_temp_k = m.setup.scene.ambientTemperatureK();
  MapBuilder corrected(m.setup.calibration(), po);
  for (const auto& kf : m.keyframes) corrected.addKeyframe(kf);
  const ThermoCloud cc = corrected.build();
  const simmap::TemperatureErrors raw95 = simmap::temperatureErrors(m, builder, cloud, 0.95);
  const simmap::TemperatureErrors cor95 = simmap::temperatureErrors(m, corrected, cc, 0.95);
  const simmap::TemperatureErrors all = simmap::temperatureErrors(m, corrected, cc);
  std::printf("emissivity-0.95 surfaces (%zu points): vs surface %.3f K apparent, %.3f K with object parameters "
              "0.95 / %.2f K; all surfaces with them: %.3f K\n",
              cor95.with_truth, raw95.median_abs_true_surface_k, cor95.median_abs_true_surface_k,
              po.object.reflected_temp_k, all.median_abs_true_surface_k);
  ASSERT_GT(cor95.with_truth, 200u);
  EXPECT_LE(cor95.median_abs_true_surface_k, 0.3);
  EXPECT_GT(raw95.median_abs_true_surface_k, 0.5);
}
