#pragma once
// Small helpers for reading YAML with errors that name the file and the key path
// ("calibration.yaml: camera.fx: missing"). Private to core/io.
#include <yaml-cpp/yaml.h>

#include <string>

#include "thermomap/io/types.h"

namespace thermomap::yamlutil {

struct Doc {
  std::string file;  // as shown in messages
  YAML::Node root;
};

// Parses the file; syntax errors name file, line and column.
Doc load(const std::string& path, const std::string& shown_name);

[[noreturn]] void fail(const Doc& d, const std::string& key, const std::string& what);

// The node at a dotted key path under `node` (whose own path is `base`). Undefined if absent.
YAML::Node child(const YAML::Node& node, const std::string& name);

YAML::Node required(const Doc& d, const YAML::Node& parent, const std::string& base, const std::string& name);
bool has(const YAML::Node& parent, const std::string& name);

double number(const Doc& d, const YAML::Node& n, const std::string& key);
long long integer(const Doc& d, const YAML::Node& n, const std::string& key);
std::string text(const Doc& d, const YAML::Node& n, const std::string& key);

double requiredNumber(const Doc& d, const YAML::Node& parent, const std::string& base, const std::string& name);
double optionalNumber(const Doc& d, const YAML::Node& parent, const std::string& base, const std::string& name,
                      double fallback);
long long requiredInteger(const Doc& d, const YAML::Node& parent, const std::string& base, const std::string& name);
std::string requiredText(const Doc& d, const YAML::Node& parent, const std::string& base, const std::string& name);

// Shortest decimal text that reads back as exactly `v` (0.95 rather than 0.94999999999999996).
std::string shortest(double v);

inline std::string join(const std::string& base, const std::string& name) {
  return base.empty() ? name : base + "." + name;
}

}  // namespace thermomap::yamlutil
