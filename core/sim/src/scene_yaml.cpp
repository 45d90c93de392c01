// Scene::fromYaml: materials, sky and ambient, geometry items and temperature anomalies from a scene file.
#include <cmath>

#include "internal.h"

namespace thermomap::sim {

namespace detail {

YAML::Node resolveSceneYaml(const std::string& path_or_yaml, const std::string& overrides_yaml,
                            const std::string& profile, std::string* source) {
  std::string src;
  YAML::Node root = loadYaml(path_or_yaml, &src);
  if (source) *source = src;
  Yaml y(src);
  y.requireMap(root, "");
  if (profile != "day" && profile != "night") y.failMsg("profile", "expected day or night, got '" + profile + "'");
  if (root["profiles"]) {
    y.requireMap(root["profiles"], "profiles");
    y.allowKeys(root["profiles"], "profiles", {"day", "night"});
    if (root["profiles"][profile]) root = merge(root, root["profiles"][profile]);
  }
  if (!overrides_yaml.empty()) {
    std::string osrc;
    YAML::Node over = loadYaml(overrides_yaml, &osrc);
    if (over && !over.IsNull()) {
      Yaml(osrc).requireMap(over, "");
      root = merge(root, over);
    }
  }
  return root;
}

int BuildContext::material(const YAML::Node& spec, const std::string& key, const std::string& path) const {
  const std::string name = y.str(spec, key, path, "");
  if (name.empty()) y.fail(Yaml::join(path, key), "a material name", spec[key]);
  const int id = scene.materialId(name);
  if (id < 0) y.failMsg(Yaml::join(path, key), "unknown material '" + name + "' (define it under 'materials')");
  return id;
}
int BuildContext::materialOr(const YAML::Node& spec, const std::string& key, const std::string& path,
                             const std::string& def) const {
  if (!y.has(spec, key)) {
    const int id = scene.materialId(def);
    if (id < 0) y.failMsg(Yaml::join(path, key), "missing, and the default material '" + def + "' is not defined");
    return id;
  }
  return material(spec, key, path);
}

Scene buildScene(const YAML::Node& root, const Yaml& y, std::uint64_t seed) {
  y.allowKeys(root, "", {"name", "description", "duration_s", "clock_origin_unix_s", "sky", "ambient_c", "ambient_k",
                         "materials", "geometry", "blobs", "lines", "random_blobs", "trajectory", "camera", "lidar",
                         "rig", "profiles", "fast", "anomalies", "facade_anomalies", "obscurants"});
  Scene scene;
  scene.setName(y.str(root, "name", "", "scene"));
  if (root["sky"]) {
    y.requireMap(root["sky"], "sky");
    y.allowKeys(root["sky"], "sky", {"zenith_c", "zenith_k", "horizon_c", "horizon_k"});
    scene.setSky(y.temperature(root["sky"], "zenith", "sky", 243.15), y.temperature(root["sky"], "horizon", "sky", 263.15));
  }
  scene.setAmbient(y.temperature(root, "ambient", "", 288.15));

  if (!root["materials"]) y.fail("materials", "a map of material name: {temp_c, ...}", YAML::Node());
  y.requireMap(root["materials"], "materials");
  for (const auto& kv : root["materials"]) {
    const std::string name = kv.first.as<std::string>();
    const std::string p = "materials." + name;
    const YAML::Node m = kv.second;
    y.requireMap(m, p);
    y.allowKeys(m, p, {"temp_c", "temp_k", "drift_k_per_min", "gradient_k_per_m", "gradient_origin", "texture_k",
                       "texture_scale_m", "emissivity", "reflectivity"});
    Material mat;
    mat.name = name;
    mat.temp_k = y.temperature(m, "temp", p, 293.15);
    mat.drift_k_per_min = y.numIn(m, "drift_k_per_min", p, 0.0, -100, 100);
    mat.gradient_k_per_m = y.vec3(m, "gradient_k_per_m", p, Vec3::Zero());
    mat.gradient_origin = y.vec3(m, "gradient_origin", p, Vec3::Zero());
    mat.texture_k = y.numIn(m, "texture_k", p, 0.0, 0, 100);
    mat.texture_scale_m = y.numIn(m, "texture_scale_m", p, 1.0, 1e-3, 1e4);
    mat.emissivity = y.numIn(m, "emissivity", p, 0.95, 0.01, 1.0);
    mat.reflectivity = y.numIn(m, "reflectivity", p, 40, 0, 255);
    scene.addMaterial(mat);
  }

  std::mt19937_64 rng(mixSeed(seed, 1));
  BuildContext ctx{scene, y, root, rng};
  if (root["geometry"]) {
    y.requireSeq(root["geometry"], "geometry");
    for (std::size_t i = 0; i < root["geometry"].size(); ++i)
      buildGeometryItem(ctx, root["geometry"][i], "geometry[" + std::to_string(i) + "]");
  }
  if (root["blobs"]) {
    y.requireSeq(root["blobs"], "blobs");
    for (std::size_t i = 0; i < root["blobs"].size(); ++i) {
      const std::string p = "blobs[" + std::to_string(i) + "]";
      const YAML::Node b = root["blobs"][i];
      y.requireMap(b, p);
      y.allowKeys(b, p, {"center", "radius_m", "delta_k", "material"});
      TemperatureBlob blob;
      blob.center = y.vec3(b, "center", p, Vec3::Zero());
      blob.radius_m = y.numIn(b, "radius_m", p, 0.5, 1e-3, 1e3);
      blob.delta_k = y.numIn(b, "delta_k", p, 2.0, -500, 500);
      blob.material = y.has(b, "material") ? ctx.material(b, "material", p) : -1;
      scene.addBlob(blob);
    }
  }
  if (root["lines"]) {
    y.requireSeq(root["lines"], "lines");
    for (std::size_t i = 0; i < root["lines"].size(); ++i) {
      const std::string p = "lines[" + std::to_string(i) + "]";
      const YAML::Node b = root["lines"][i];
      y.requireMap(b, p);
      y.allowKeys(b, p, {"a", "b", "radius_m", "delta_k", "material"});
      HotLine l;
      l.a = y.vec3(b, "a", p, Vec3::Zero());
      l.b = y.vec3(b, "b", p, Vec3::Zero());
      l.radius_m = y.numIn(b, "radius_m", p, 0.03, 1e-3, 1e3);
      l.delta_k = y.numIn(b, "delta_k", p, 5.0, -500, 500);
      l.material = y.has(b, "material") ? ctx.material(b, "material", p) : -1;
      scene.addLine(l);
    }
  }
  if (root["obscurants"]) {
    y.requireSeq(root["obscurants"], "obscurants");
    for (std::size_t i = 0; i < root["obscurants"].size(); ++i) {
      const std::string p = "obscurants[" + std::to_string(i) + "]";
      const YAML::Node b = root["obscurants"][i];
      y.requireMap(b, p);
      y.allowKeys(b, p, {"kind", "min", "max", "temp_c", "temp_k", "contrast_loss", "return_loss", "spurious", "fade_m"});
      Obscurant o;
      o.kind = y.oneOf(b, "kind", p, "steam", {"steam", "smoke"});
      o.lo = y.vec3(b, "min", p, Vec3::Zero());
      o.hi = y.vec3(b, "max", p, Vec3::Ones());
      if ((o.hi - o.lo).minCoeff() <= 0) y.failMsg(p, "max must be above min on every axis");
      o.temp_k = y.temperature(b, "temp", p, 300.0);
      o.contrast_loss = y.numIn(b, "contrast_loss", p, o.contrast_loss, 0, 1);
      o.return_loss = y.numIn(b, "return_loss", p, o.return_loss, 0, 1);
      o.spurious = y.numIn(b, "spurious", p, o.spurious, 0, 1);
      o.fade_m = y.numIn(b, "fade_m", p, o.fade_m, 0, 1000);
      scene.addObscurant(o);
    }
  }
  parsePlantedAnomalies(ctx, root);
  if (root["random_blobs"]) {
    y.requireSeq(root["random_blobs"], "random_blobs");
    for (std::size_t i = 0; i < root["random_blobs"].size(); ++i) {
      const std::string p = "random_blobs[" + std::to_string(i) + "]";
      const YAML::Node b = root["random_blobs"][i];
      y.requireMap(b, p);
      y.allowKeys(b, p, {"count", "min", "max", "radius_m", "delta_k", "material"});
      const int count = y.integer(b, "count", p, 10, 0, 100000);
      const Vec3 lo = y.vec3(b, "min", p, Vec3::Zero()), hi = y.vec3(b, "max", p, Vec3::Ones());
      const auto r = y.numbers(b, "radius_m", p, 2, {0.2, 1.0});
      const auto d = y.numbers(b, "delta_k", p, 2, {-1.0, 2.0});
      const int mat = y.has(b, "material") ? ctx.material(b, "material", p) : -1;
      for (int k = 0; k < count; ++k) {
        TemperatureBlob blob;
        for (int a = 0; a < 3; ++a) blob.center[a] = ctx.uniform(std::min(lo[a], hi[a]), std::max(lo[a], hi[a]) + 1e-9);
        blob.radius_m = ctx.uniform(r[0], r[1] + 1e-9);
        blob.delta_k = ctx.uniform(d[0], d[1] + 1e-9);
        blob.material = mat;
        scene.addBlob(blob);
      }
    }
  }
  scene.commit();
  return scene;
}

}  // namespace detail

Scene Scene::fromYaml(const std::string& path_or_yaml, const std::string& overrides_yaml, const std::string& profile,
                      std::uint64_t seed) {
  std::string source;
  const YAML::Node root = detail::resolveSceneYaml(path_or_yaml, overrides_yaml, profile, &source);
  return detail::buildScene(root, detail::Yaml(source), seed);
}

}  // namespace thermomap::sim
