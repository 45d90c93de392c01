#pragma once
// Internals shared by the simulator's sources (not installed).
#include <cmath>
#include <random>
#include <string>

#include "thermomap/sim/scene.h"
#include "yaml_util.h"

namespace thermomap::sim::detail {

// Scene YAML (file or text) with the profile's overrides and the caller's overrides merged in.
YAML::Node resolveSceneYaml(const std::string& path_or_yaml, const std::string& overrides_yaml,
                            const std::string& profile, std::string* source);

// Builds the scene part of a resolved scene YAML (materials, geometry, anomalies). Committed.
Scene buildScene(const YAML::Node& root, const Yaml& y, std::uint64_t seed);

struct BuildContext {
  Scene& scene;
  const Yaml& y;
  const YAML::Node& root;
  std::mt19937_64& rng;
  int material(const YAML::Node& spec, const std::string& key, const std::string& path) const;
  int materialOr(const YAML::Node& spec, const std::string& key, const std::string& path, const std::string& def) const;
  double uniform(double lo, double hi) const { return std::uniform_real_distribution<double>(lo, hi)(rng); }
};

void buildGeometryItem(BuildContext& ctx, const YAML::Node& spec, const std::string& path);
// `type: lined_tunnel` (scene_lined_tunnel.cpp).
void buildLinedTunnel(BuildContext& ctx, const YAML::Node& spec, const std::string& path);
// The scene file's `anomalies:` list (planted.cpp).
void parsePlantedAnomalies(BuildContext& ctx, const YAML::Node& root);

// Temperature-field noise used for deterministic per-seed streams.
inline std::uint64_t mixSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + stream * 0xBF58476D1CE4E5B9ull + 0x94D049BB133111EBull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace thermomap::sim::detail

namespace thermomap::sim::detail {

// Small, fast, platform-independent generator (splitmix64) with Box-Muller normals, so the same seed gives the
// same bytes everywhere (std::normal_distribution is implementation-defined).
struct Rng {
  std::uint64_t s;
  explicit Rng(std::uint64_t seed) : s(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return (next() >> 11) * (1.0 / 9007199254740992.0); }
  double normal() {
    if (has_spare) {
      has_spare = false;
      return spare;
    }
    double u1 = uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare = r * std::sin(2 * M_PI * u2);
    has_spare = true;
    return r * std::cos(2 * M_PI * u2);
  }
  bool has_spare = false;
  double spare = 0;
};

}  // namespace thermomap::sim::detail
