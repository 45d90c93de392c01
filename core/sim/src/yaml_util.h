#pragma once
// YAML helpers for the simulator's scene files: typed reads that name the key path and what was expected,
// deep merge for profiles and overrides, unknown-key detection (typos in a scene file are errors).
#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <set>
#include <string>
#include <vector>

#include "thermomap/geometry/se3.h"
#include "thermomap/io/types.h"

namespace thermomap::sim::detail {

// Deep merge: maps merge key by key, anything else in `over` replaces `base`. Returns a new tree.
YAML::Node merge(const YAML::Node& base, const YAML::Node& over);
YAML::Node clone(const YAML::Node& n);

class Yaml {
 public:
  Yaml(std::string source) : source_(std::move(source)) {}
  [[noreturn]] void fail(const std::string& path, const std::string& expected, const YAML::Node& got) const;
  [[noreturn]] void failMsg(const std::string& path, const std::string& msg) const;

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  bool has(const YAML::Node& map, const std::string& key) const { return map.IsMap() && map[key]; }
  double num(const YAML::Node& map, const std::string& key, const std::string& path, double def) const;
  double num(const YAML::Node& map, const std::string& key, const std::string& path) const;  // required
  // Positive (> 0) / within range.
  double numIn(const YAML::Node& map, const std::string& key, const std::string& path, double def, double lo,
               double hi) const;
  int integer(const YAML::Node& map, const std::string& key, const std::string& path, int def, int lo, int hi) const;
  bool boolean(const YAML::Node& map, const std::string& key, const std::string& path, bool def) const;
  std::string str(const YAML::Node& map, const std::string& key, const std::string& path,
                  const std::string& def) const;
  std::string oneOf(const YAML::Node& map, const std::string& key, const std::string& path, const std::string& def,
                    std::initializer_list<const char*> allowed) const;
  Vec3 vec3(const YAML::Node& map, const std::string& key, const std::string& path, const Vec3& def) const;
  Vec3 vec3(const YAML::Node& node, const std::string& path) const;  // node itself is [x, y, z]
  std::vector<double> numbers(const YAML::Node& map, const std::string& key, const std::string& path,
                              std::size_t n, const std::vector<double>& def) const;
  // temp_c or temp_k (or <prefix>_c / <prefix>_k); kelvin.
  double temperature(const YAML::Node& map, const std::string& prefix, const std::string& path, double def_k) const;
  // {xyz_m: [..], rpy_deg: [..]}
  SE3 pose(const YAML::Node& map, const std::string& key, const std::string& path, const SE3& def) const;
  void requireMap(const YAML::Node& n, const std::string& path) const;
  void requireSeq(const YAML::Node& n, const std::string& path) const;
  // Unknown keys are errors (they are almost always typos).
  void allowKeys(const YAML::Node& map, const std::string& path, std::initializer_list<const char*> allowed) const;
  void allowKeys(const YAML::Node& map, const std::string& path, const std::set<std::string>& allowed) const;
  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

// Loads YAML text or a file (a string without a newline naming an existing file). Throws InputError.
YAML::Node loadYaml(const std::string& path_or_text, std::string* source_name = nullptr);

}  // namespace thermomap::sim::detail
