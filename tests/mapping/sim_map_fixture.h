#pragma once
// Builds a thermographic map from a simulated session with ground-truth poses (the tracker is not in the
// loop): keyframes every `keyframe_period_s`, each with the rendered raw frame and the VLP-16 sweep around
// its time, deskewed with the true poses into the keyframe camera. Measures map-point temperatures against
// the simulator's surface temperatures. Shared by tests/mapping and bench/bench_mapping.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "thermomap/mapping/map_builder.h"
#include "thermomap/sim/session_sim.h"

namespace thermomap::simmap {

struct SimMap {
  sim::SimSetup setup;
  std::vector<KeyframeData> keyframes;
  std::vector<double> keyframe_times;
};

inline SimMap simulateKeyframes(const sim::SimOptions& options, double duration_s, double keyframe_period_s) {
  SimMap m{sim::loadSimSetup(options), {}, {}};
  const sim::SimSetup& s = m.setup;
  sim::ThermalCameraSim camera(s.scene, s.camera, s.seed, 2);
  sim::Vlp16Sim lidar(s.scene, s.lidar, s.seed);
  const double sweep = 1.0 / s.lidar.rate_hz;
  auto T_wc = [&s](double t) { return s.T_world_cam(t); };
  auto T_wl = [&s](double t) { return s.T_world_lidar(t); };
  std::vector<sim::LidarPacket> packets;
  std::vector<sim::SimLidarReturn> returns;
  double fired = 0;
  std::int64_t id = 0;
  for (double t = 0.5 * sweep + 0.01; t < duration_s; t += keyframe_period_s) {
    returns.clear();
    packets.clear();
    lidar.fire(fired, t - 0.5 * sweep, T_wl, packets, nullptr);  // keep the firing sequence continuous
    lidar.fire(t - 0.5 * sweep, t + 0.5 * sweep, T_wl, packets, &returns);
    fired = t + 0.5 * sweep;
    KeyframeData kf;
    kf.id = id++;
    kf.stamp_ns = std::int64_t(t * 1e9);
    // The microbolometer's lag makes a frame show the scene about lag_tau earlier on average; a tracker that
    // aligns such frames recovers that pose, so the ground-truth stand-in uses it too.
    const double t_img = s.camera.lag ? t - s.camera.lag_tau_s : t;
    kf.T_world_cam = s.T_world_cam(t_img);
    kf.frame = camera.render(T_wc, t, std::uint64_t(kf.id));
    kf.frame.stamp_ns = kf.stamp_ns;
    const SE3 T_cw = kf.T_world_cam.inverse();
    kf.points_cam.reserve(returns.size());
    for (const auto& r : returns)
      if (r.range_m > 0) kf.points_cam.push_back((T_cw * (s.T_world_lidar(r.time_s) * r.point_lidar)).cast<float>());
    m.keyframe_times.push_back(t);
    m.keyframes.push_back(std::move(kf));
  }
  return m;
}

struct TemperatureErrors {
  std::size_t points = 0, with_temperature = 0, with_truth = 0;
  double median_abs_k = NAN, p90_abs_k = NAN, fraction_above_2k = NAN;
  double median_abs_true_surface_k = NAN;  // against the surface (not the apparent) temperature
};

// Truth per map point: the scene surface that the point's own LiDAR saw (ray from the anchor keyframe's
// LiDAR through the point); points farther than 10 cm from that hit are skipped (no reliable truth).
// With `emissivity` > 0, only points on surfaces of that emissivity count.
inline TemperatureErrors temperatureErrors(const SimMap& m, const MapBuilder& builder, const ThermoCloud& cloud,
                                           double emissivity = 0) {
  const MapBuilder::Geometry g = builder.geometry();
  TemperatureErrors e;
  e.points = cloud.size();
  std::vector<double> err, err_true;
  for (std::size_t i = 0; i < cloud.size() && i < g.xyz.size(); ++i) {
    if (!std::isfinite(cloud.temp_k[i])) continue;
    ++e.with_temperature;
    const double t = m.keyframe_times[std::size_t(std::max(0, g.anchor[i]))];
    const Vec3 o = m.setup.T_world_lidar(t).translation();
    const Vec3 p = cloud.xyz[i].cast<double>();
    const Vec3 d = (p - o).normalized();
    const sim::RayHit h = m.setup.scene.intersect(o, d, t, 0.0, (p - o).norm() + 1.0);
    if (!h.hit || std::abs(h.distance_m - (p - o).norm()) > 0.10) continue;
    if (emissivity > 0 && (h.material < 0 || h.material >= int(m.setup.scene.materials().size()) ||
                           std::abs(m.setup.scene.materials()[std::size_t(h.material)].emissivity - emissivity) > 1e-6))
      continue;
    ++e.with_truth;
    const double apparent = m.setup.scene.apparentTemperatureK(h.material, h.point_local, t, h.object);
    const double surface = m.setup.scene.temperatureK(h.material, h.point_local, t, h.object);
    err.push_back(std::abs(cloud.temp_k[i] - apparent));
    if (std::getenv("TM_DEBUG") && err.back() > 2.0)
      std::printf("bad p=(%.2f %.2f %.2f) est %.2f app %.2f views %d mat %d obj %d dist %.2f n=(%.2f %.2f %.2f) sp %.3f in %d\n", p.x(), p.y(), p.z(),
                  cloud.temp_k[i], apparent, cloud.views[i], h.material, h.object, (p - o).norm(), g.normals[i].x(),
                  g.normals[i].y(), g.normals[i].z(), g.spacing_m[i], int(g.inward[i].squaredNorm() > 0));
    err_true.push_back(std::abs(cloud.temp_k[i] - surface));
  }
  if (err.empty()) return e;
  const auto quant = [](std::vector<double> v, double q) {
    const std::size_t k = std::size_t(q * double(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[k];
  };
  e.median_abs_k = quant(err, 0.5);
  e.p90_abs_k = quant(err, 0.9);
  e.median_abs_true_surface_k = quant(err_true, 0.5);
  e.fraction_above_2k = double(std::count_if(err.begin(), err.end(), [](double x) { return x > 2.0; })) / double(err.size());
  return e;
}

// Distance from each mesh vertex (with a normal) to the true surface: rays along +-normal from the vertex,
// 1 m when nothing is hit within 1 m.
inline std::vector<double> vertexSurfaceDistances(const SimMap& m, const ThermoMesh& mesh, double t) {
  std::vector<double> d;
  for (std::size_t i = 0; i < mesh.vertexCount(); ++i) {
    const Vec3 p = mesh.vertices[i].cast<double>();
    Vec3 n = mesh.normals.empty() ? Vec3(0, 0, 1) : Vec3(mesh.normals[i].cast<double>());
    if (n.norm() < 1e-6) continue;
    n.normalize();
    double best = 1.0;
    for (int sgn : {1, -1}) {
      const sim::RayHit h = m.setup.scene.intersect(p, sgn * n, t, 0.0, 1.0);
      if (h.hit) best = std::min(best, h.distance_m);
    }
    d.push_back(best);
  }
  return d;
}

// Median distance from mesh vertices to the true surface.
inline double medianVertexDistance(const SimMap& m, const ThermoMesh& mesh, double t) {
  std::vector<double> d = vertexSurfaceDistances(m, mesh, t);
  if (d.empty()) return NAN;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

}  // namespace thermomap::simmap
