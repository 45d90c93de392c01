#pragma once
// Small simulated scenes for the mesh tests and bench/bench_mesh_quality.cpp: a room, a tunnel segment and a
// facade with a 10 cm warm painted stripe, walked hand-held (fast camera, ground-truth poses).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "mesh_metrics.h"
#include "sim_map_fixture.h"

namespace thermomap::meshscenes {

inline std::filesystem::path tempDir(const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("tm_tsdf_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

inline const char* kRoom = R"(name: test-room
duration_s: 8
sky: {zenith_c: -20, horizon_c: 0}
ambient_c: 20
materials:
  wall: {temp_c: 20.0, texture_k: 0.6, texture_scale_m: 0.6, emissivity: 0.95, reflectivity: 50}
  floor: {temp_c: 18.5, texture_k: 0.3, texture_scale_m: 0.4, emissivity: 0.95, reflectivity: 30}
  ceiling: {temp_c: 22.0, texture_k: 0.3, texture_scale_m: 1.0, emissivity: 0.95, reflectivity: 60}
geometry:
  - {type: room, min: [0, 0, 0], max: [6, 4, 2.8], wall: wall, floor: floor, ceiling: ceiling}
trajectory:
  style: handheld
  waypoints: [[1.0, 1.0, 1.5], [5.0, 1.2, 1.5], [5.0, 3.0, 1.5], [1.0, 3.0, 1.5], [1.0, 1.0, 1.5]]
  speed_mps: 1.0
  jitter_rot_deg: 0.7
lidar: {rate_hz: 10}
)";

inline const char* kTunnel = R"(name: test-tunnel
duration_s: 8
sky: {zenith_c: -20, horizon_c: 0}
ambient_c: 9
materials:
  concrete: {temp_c: 10.5, texture_k: 0.6, texture_scale_m: 0.7, emissivity: 0.95, reflectivity: 35}
  ceiling: {temp_c: 7.0, texture_k: 0.5, texture_scale_m: 1.1, emissivity: 0.95, reflectivity: 35}
  floor: {temp_c: 9.0, texture_k: 0.4, texture_scale_m: 0.3, emissivity: 0.96, reflectivity: 25}
  face: {temp_c: 12.0, texture_k: 0.8, texture_scale_m: 0.5, emissivity: 0.95, reflectivity: 35}
geometry:
  - {type: tunnel, shape: square, width_m: 2.5, height_m: 2.5, length_m: 12, section_m: 0.5, wall: concrete,
     ceiling: ceiling, floor: floor, end: face}
trajectory:
  style: handheld
  waypoints: [[1.0, 0.0, 1.4], [11.0, 0.05, 1.4]]
  speed_mps: 1.2
  jitter_rot_deg: 0.8
lidar: {rate_hz: 10}
)";

// A facade 5-7.5 m ahead with a 10 cm warm painted stripe (vertical, at y = 0), walked towards.
inline const char* kFacade = R"(name: test-facade
duration_s: 4
sky: {zenith_c: -20, horizon_c: 0}
ambient_c: 15
materials:
  render: {temp_c: 14.0, texture_k: 0.2, texture_scale_m: 1.0, emissivity: 0.95, reflectivity: 45}
  paint: {temp_c: 17.0, emissivity: 0.95, reflectivity: 45}
  ground: {temp_c: 12.0, texture_k: 0.3, texture_scale_m: 0.5, emissivity: 0.95, reflectivity: 25}
geometry:
  - {type: quad, corners: [[6, -6, 0], [6, 6, 0], [6, 6, 5], [6, -6, 5]], material: render}
  - {type: quad, corners: [[5.998, -0.05, 0], [5.998, 0.05, 0], [5.998, 0.05, 5], [5.998, -0.05, 5]], material: paint}
  - {type: quad, corners: [[-4, -6, 0], [6, -6, 0], [6, 6, 0], [-4, 6, 0]], material: ground}
trajectory:
  style: handheld
  waypoints: [[-1.5, 0.0, 1.5], [1.0, 0.0, 1.5]]
  speed_mps: 0.8
  jitter_rot_deg: 0.5
lidar: {rate_hz: 10}
)";

// kFacade's walk towards a wall 6 m ahead, now with a 1.8 m wide opening (|y| < 0.9, the full height) and a
// back wall 3 m behind it that the LiDAR sees through the opening: the TSDF's gap filling must leave it open.
inline std::string openingYaml() {
  std::string s = kFacade;
  const std::size_t a = s.find("geometry:"), b = s.find("trajectory:");
  s.replace(a, b - a, R"(geometry:
  - {type: quad, corners: [[6, -6, 0], [6, -0.9, 0], [6, -0.9, 4], [6, -6, 4]], material: render}
  - {type: quad, corners: [[6, 0.9, 0], [6, 6, 0], [6, 6, 4], [6, 0.9, 4]], material: render}
  - {type: quad, corners: [[9, -4, 0], [9, 4, 0], [9, 4, 4], [9, -4, 4]], material: paint}
  - {type: quad, corners: [[-4, -6, 0], [9, -6, 0], [9, 6, 0], [-4, 6, 0]], material: ground}
)");
  return s;
}

inline simmap::SimMap simulateYaml(const std::string& name, const std::string& yaml, double duration_s,
                            double period_s = 0.4) {
  const std::filesystem::path f = tempDir("scenes") / (name + ".yaml");
  std::ofstream(f) << yaml;
  sim::SimOptions o;
  o.scene = f.string();
  o.fast = true;
  o.seed = 3;
  return simmap::simulateKeyframes(o, duration_s, period_s);
}


// kFacade's stripe across, seen from the keyframe nearest to 5 m: median apparent temperature on the stripe
// (|y| < 2 cm) minus the wall's (|y| > 30 cm), in the truth and in the atlas (NaN when too few samples).
struct StripeContrast {
  double true_k = NAN, atlas_k = NAN;
  Vec3 origin = Vec3::Zero();
};
inline StripeContrast facadeStripeContrast(const simmap::SimMap& m, const ThermoMesh& mesh, const TexturedMesh& tex) {
  StripeContrast c;
  const meshq::MeshRaycaster rc(mesh);
  std::size_t best = 0;
  for (std::size_t k = 0; k < m.keyframes.size(); ++k)
    if (std::abs(6.0 - m.keyframes[k].T_world_cam.translation().x() - 5.0) <
        std::abs(6.0 - m.keyframes[best].T_world_cam.translation().x() - 5.0))
      best = k;
  const Vec3 o = m.keyframes[best].T_world_cam.translation();
  c.origin = o;
  std::vector<double> in_true, in_atlas, out_true, out_atlas;
  for (double y = -0.6; y <= 0.6; y += 0.005) {
    const Vec3 d = (Vec3(5.998, y, 1.5) - o).normalized();
    const sim::RayHit h = m.setup.scene.intersect(o, d, m.keyframe_times[best]);
    const meshq::MeshRaycaster::Hit mh = rc.cast(o, d, 20.f);
    if (!h.hit || !mh.hit) continue;
    const float a = meshq::atlasAt(tex, mh);
    if (!std::isfinite(a)) continue;
    const double t = m.setup.scene.apparentTemperatureK(h.material, h.point_local, m.keyframe_times[best], h.object);
    if (std::abs(y) < 0.02) in_true.push_back(t), in_atlas.push_back(a);
    if (std::abs(y) > 0.3) out_true.push_back(t), out_atlas.push_back(a);
  }
  if (in_atlas.size() < 3 || out_atlas.size() < 20) return c;
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  c.true_k = median(in_true) - median(out_true);
  c.atlas_k = median(in_atlas) - median(out_atlas);
  return c;
}

}  // namespace thermomap::meshscenes
