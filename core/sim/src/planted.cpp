// Planted anomalies: read from a scene file's `anomalies:` list, placed on the campus's road-facing facades
// where the scene's own trajectory sees them (`facade_anomalies:`), and written with their visibility along
// the session as anomalies_truth.yaml.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "internal.h"
#include "thermomap/sim/session_sim.h"

namespace thermomap::sim {

namespace detail {

namespace {

Vec3 defaultAxisU(const Vec3& n) {
  // Walls: horizontal along the wall; floors and ceilings: world x.
  const Vec3 h = Vec3::UnitZ().cross(n);
  return h.norm() > 0.3 ? h.normalized() : Vec3::UnitX();
}

}  // namespace

void parsePlantedAnomalies(BuildContext& ctx, const YAML::Node& root) {
  const Yaml& y = ctx.y;
  const YAML::Node list = root["anomalies"];
  if (!list) return;
  y.requireSeq(list, "anomalies");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string p = "anomalies[" + std::to_string(i) + "]";
    const YAML::Node a = list[i];
    y.requireMap(a, p);
    y.allowKeys(a, p, {"id", "kind", "shape", "center", "normal", "axis_u", "size_m", "frame_width_m", "delta_k",
                       "thickness_m", "material"});
    PlantedAnomaly pa;
    pa.id = y.str(a, "id", p, "P" + std::to_string(i + 1));
    pa.kind = y.str(a, "kind", p, "anomaly");
    pa.shape = y.oneOf(a, "shape", p, "rect", {"rect", "disc", "frame"});
    if (!y.has(a, "center")) y.fail(Yaml::join(p, "center"), "a point [x, y, z] on the surface", a["center"]);
    pa.center = y.vec3(a, "center", p, Vec3::Zero());
    const Vec3 n = y.vec3(a, "normal", p, Vec3::Zero());
    if (n.norm() < 1e-6) y.fail(Yaml::join(p, "normal"), "the surface normal [x, y, z] (not zero)", a["normal"]);
    pa.normal = n.normalized();
    Vec3 u = y.vec3(a, "axis_u", p, defaultAxisU(pa.normal));
    u -= pa.normal * u.dot(pa.normal);
    if (u.norm() < 1e-6) y.failMsg(Yaml::join(p, "axis_u"), "must not be parallel to the normal");
    pa.axis_u = u.normalized();
    if (pa.shape == "disc") {
      const auto d = y.numbers(a, "size_m", p, 1, {0.3});
      pa.size_u_m = pa.size_v_m = d[0];
    } else {
      const auto d = y.numbers(a, "size_m", p, 2, {0.5, 0.5});
      pa.size_u_m = d[0];
      pa.size_v_m = d[1];
    }
    if (!(pa.size_u_m > 0.005 && pa.size_u_m < 100 && pa.size_v_m > 0.005 && pa.size_v_m < 100))
      y.fail(Yaml::join(p, "size_m"), "sizes between 0.005 and 100 m", a["size_m"]);
    pa.frame_width_m = y.numIn(a, "frame_width_m", p, 0.1, 0.005, 10);
    pa.delta_k = y.numIn(a, "delta_k", p, 3.0, -500, 500);
    pa.thickness_m = y.numIn(a, "thickness_m", p, 0.05, 0.001, 1);
    pa.material = y.has(a, "material") ? ctx.material(a, "material", p) : -1;
    ctx.scene.addPlanted(pa);
  }
}

namespace {

// What the camera sees of a point at time t: in the image (pinhole, a margin), within range, not too grazing,
// not hidden. Returns the range (or -1) and the incidence angle.
double viewOf(const SimSetup& s, const Vec3& p, const Vec3& n, double t, double range_m, double max_incidence_deg,
              double* incidence_deg) {
  const SE3 T = s.T_world_cam(t);
  const Vec3 c = T.translation();
  const Vec3 pc = T.inverse() * p;
  if (pc.z() < 0.3) return -1;
  const auto& K = s.camera.intrinsics;
  const double u = K.fx * pc.x() / pc.z() + K.cx, v = K.fy * pc.y() / pc.z() + K.cy;
  if (u < 0.01 * K.width || v < 0.01 * K.height || u > 0.99 * K.width || v > 0.99 * K.height) return -1;
  const Vec3 d = p - c;
  const double dist = d.norm();
  if (dist > range_m) return -1;
  const double inc = std::acos(std::min(1.0, std::abs(d.dot(n)) / dist)) * 180.0 / M_PI;
  if (inc > max_incidence_deg) return -1;
  const RayHit h = s.scene.intersect(c, d / dist, t, 0.05, dist + 1.0);
  if (h.hit && h.distance_m < dist - 0.06) return -1;
  if (incidence_deg) *incidence_deg = inc;
  return dist;
}

struct Template {
  const char* kind;
  const char* shape;
  int where;  // 0 on the pier between two windows, above the row; 1 on the pier, in the row; 2 the window
  double z, su, sv, dk;
};
// Cycled over the chosen facades: areas 0.05..1.2 m2, contrasts 0.8..10 K, hot and cold.
const Template kFacadeTemplates[] = {
    {"thermal_bridge", "rect", 0, 3.1, 4.0, 0.2, 2.5},       // slab edge between storeys, 0.8 m2
    {"missing_insulation", "rect", 1, 1.7, 1.0, 1.2, 3.5},   // panel between windows, 1.2 m2
    {"warm_window_frame", "frame", 2, 1.7, 1.7, 1.7, 2.0},   // ring round a window, 0.76 m2
    {"thermal_bridge", "rect", 0, 3.1, 1.5, 0.15, 1.5},      // short slab edge, 0.225 m2
    {"damp_patch", "rect", 1, 0.5, 0.4, 0.4, -2.0},          // below the sill, 0.16 m2
    {"heat_leak", "disc", 1, 1.7, 0.36, 0.36, 6.0},          // 0.10 m2
    {"vent", "rect", 1, 1.7, 0.25, 0.2, 10.0},               // 0.05 m2
    {"weak_patch", "rect", 1, 1.7, 1.0, 0.8, 0.8},           // below the detection threshold, 0.8 m2
    {"cold_bridge", "rect", 1, 1.7, 0.6, 1.0, -1.5},         // 0.6 m2
    {"thermal_bridge", "rect", 1, 2.2, 0.15, 3.0, 1.2},      // a column behind the render, 0.45 m2
};

}  // namespace

void plantOnFacades(SimSetup& s, const YAML::Node& root, const Yaml& y) {
  const YAML::Node f = root["facade_anomalies"];
  if (!f) return;
  y.requireMap(f, "facade_anomalies");
  y.allowKeys(f, "facade_anomalies", {"count", "range_m", "min_separation_m"});
  const int count = y.integer(f, "count", "facade_anomalies", 10, 0, 1000);
  const double range = y.numIn(f, "range_m", "facade_anomalies", 45, 1, 1000);
  const double sep = y.numIn(f, "min_separation_m", "facade_anomalies", 15, 0, 1000);
  const double duration = y.numIn(root, "duration_s", "", 60, 0.01, 1e5);  // the scene's, not the session's
  struct Cand {
    std::size_t site;
    double first_t;
    int seen;
  };
  std::vector<Cand> cands;
  const auto& sites = s.scene.anomalySites();
  for (std::size_t i = 0; i < sites.size(); ++i) {
    const AnomalySite& a = sites[i];
    if (a.length_m < 8 || a.height_m < 4.5) continue;
    const Vec3 p = a.corner + a.along * (0.5 * a.length_m) + Vec3(0, 0, 2.0) + a.normal * 0.05;
    Cand c{i, -1, 0};
    for (double t = 0; t < duration; t += 0.5) {
      if (viewOf(s, p, a.normal, t, range, 75, nullptr) < 0) continue;
      if (c.first_t < 0) c.first_t = t;
      ++c.seen;
    }
    if (c.seen >= 4) cands.push_back(c);
  }
  std::stable_sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.first_t < b.first_t; });
  std::vector<Vec3> chosen;
  int k = 0;
  for (const auto& c : cands) {
    if (k >= count) break;
    const AnomalySite& a = sites[c.site];
    const Vec3 mid = a.corner + a.along * (0.5 * a.length_m);
    bool near = false;
    for (const auto& q : chosen) near |= (q - mid).norm() < sep;
    if (near) continue;
    const Template& tp = kFacadeTemplates[k % (sizeof kFacadeTemplates / sizeof kFacadeTemplates[0])];
    // The window grid of the face (scene_builders.cpp): windows at u0 + j * step while they fit.
    int nw = 0;
    while (a.window_u0_m + nw * a.window_step_m + 1.2 < a.length_m - 0.5) ++nw;
    if (nw < 2) continue;
    const int jm = std::min(nw / 2, nw - 2);
    const double uc = a.window_u0_m + jm * a.window_step_m + 0.5 * a.window_size_m;
    const double u = tp.where == 2 ? uc : uc + 0.5 * a.window_step_m;
    PlantedAnomaly pa;
    pa.id = "F" + std::to_string(k + 1);
    pa.kind = tp.kind;
    pa.shape = tp.shape;
    pa.center = a.corner + a.along * u + Vec3(0, 0, tp.z);
    pa.normal = a.normal;
    pa.axis_u = a.along;
    pa.size_u_m = tp.su;
    pa.size_v_m = tp.sv;
    pa.frame_width_m = 0.12;
    pa.delta_k = tp.dk;
    pa.material = a.material;
    s.scene.addPlanted(pa);
    chosen.push_back(mid);
    ++k;
  }
  s.scene.reindexAnomalies();
}

}  // namespace detail

namespace {

std::string v3(const Vec3& v) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(4) << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return o.str();
}

// Area of the shape on its own surface, not covered by other elements (doors, pipes, radiators): 2 cm samples
// of the shape, each checked by a ray from the open side.
double visibleArea(const Scene& scene, const PlantedAnomaly& a) {
  const double step = 0.02;
  const Vec3 v = a.axisV();
  int inside = 0, visible = 0;
  for (double du = -0.5 * a.size_u_m + step / 2; du < 0.5 * a.size_u_m; du += step)
    for (double dv = -0.5 * a.size_v_m + step / 2; dv < 0.5 * a.size_v_m; dv += step) {
      const Vec3 q = a.center + a.axis_u * du + v * dv;
      if (!a.contains(q)) continue;
      ++inside;
      for (double side : {1.0, -1.0}) {
        const Vec3 o = q + a.normal * (0.3 * side);
        const RayHit h = scene.intersect(o, -a.normal * side, 0.0, 0.0, 0.6);
        if (h.hit && std::abs(h.distance_m - 0.3) <= a.thickness_m && (a.material < 0 || h.material == a.material)) {
          ++visible;
          break;
        }
      }
    }
  return inside > 0 ? a.areaM2() * visible / inside : 0.0;
}

}  // namespace

std::string plantedAnomaliesYaml(const SimSetup& s, double range_m) {
  std::ostringstream o;
  o << std::setprecision(6);
  o << "# Planted thermal anomalies of this simulated session (thermomap-cli simulate), the ground truth of\n"
       "# `thermomap-cli anomalies RESULT --truth anomalies_truth.yaml`. delta_k is the true surface offset,\n"
       "# apparent_delta_k what the camera sees (times the emissivity); visible_area_m2 leaves out what other\n"
       "# elements cover; observed_s is the time the camera had the centre in view within range_m, unhidden.\n"
       "# features: other scene elements with their own temperature (windows, radiators, lamps, blobs...),\n"
       "# so an evaluation can tell a detection of a real element from a false alarm.\n";
  o << "scene: " << s.scene_name << "\nseed: " << s.seed << "\nduration_s: " << s.duration_s << "\n";
  double path = 0;
  Vec3 last = s.T_world_cam(0).translation();
  for (double t = 0.1; t <= s.duration_s + 1e-9; t += 0.1) {
    const Vec3 p = s.T_world_cam(t).translation();
    path += (p - last).norm();
    last = p;
  }
  o << "path_length_m: " << path << "\nrange_m: " << range_m << "\nanomalies:\n";
  const auto& mats = s.scene.materials();
  for (const auto& a : s.scene.planted()) {
    int views = 0;
    double min_range = -1, min_inc = 90;
    for (double t = 0; t < s.duration_s; t += 0.2) {
      double inc = 90;
      const double d = detail::viewOf(s, a.center + a.normal * 0.01, a.normal, t, range_m, 80, &inc);
      if (d < 0) continue;
      ++views;
      if (min_range < 0 || d < min_range) min_range = d;
      min_inc = std::min(min_inc, inc);
    }
    const double e = a.material >= 0 ? mats[a.material].emissivity : 0.95;
    const std::string surface = a.normal.z() > 0.7 ? "floor" : a.normal.z() < -0.7 ? "ceiling" : "wall";
    o << "  - id: " << a.id << "\n    kind: " << a.kind << "\n    shape: " << a.shape << "\n    center: " << v3(a.center)
      << "\n    normal: " << v3(a.normal) << "\n    axis_u: " << v3(a.axis_u) << "\n    size_m: [" << a.size_u_m << ", "
      << a.size_v_m << "]\n";
    if (a.shape == "frame") o << "    frame_width_m: " << a.frame_width_m << "\n";
    o << "    area_m2: " << a.areaM2() << "\n    visible_area_m2: " << visibleArea(s.scene, a) << "\n    delta_k: "
      << a.delta_k << "\n    apparent_delta_k: " << e * a.delta_k << "\n    surface: " << surface
      << "\n    material: " << (a.material >= 0 ? mats[a.material].name : std::string("any"))
      << "\n    observed_s: " << views * 0.2 << "\n    min_range_m: " << min_range
      << "\n    min_incidence_deg: " << min_inc << "\n";
  }
  if (s.scene.planted().empty()) o << "  []\n";
  const auto feats = s.scene.features();
  o << "features:\n";
  for (const auto& f : feats) o << "  - {kind: " << f.kind << ", lo: " << v3(f.lo) << ", hi: " << v3(f.hi) << "}\n";
  if (feats.empty()) o << "  []\n";
  return o.str();
}

}  // namespace thermomap::sim
