// YAML helpers shared by calibration.yaml and session.yaml parsing.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "calibration_yaml_util.h"

namespace thermomap::yamlutil {

std::string shortest(double v) {
  char buf[40];
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", v);  // 30, not 3e+01
    return buf;
  }
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

Doc load(const std::string& path, const std::string& shown_name) {
  Doc d;
  d.file = shown_name;
  std::ifstream f(path);
  if (!f) throw InputError(shown_name + ": cannot open");
  try {
    d.root = YAML::Load(f);
  } catch (const YAML::ParserException& e) {
    throw InputError(shown_name + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) + ", column " +
                     std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (!d.root.IsMap()) throw InputError(shown_name + ": expected a YAML mapping at the top level");
  return d;
}

void fail(const Doc& d, const std::string& key, const std::string& what) {
  throw InputError(d.file + ": " + key + ": " + what);
}

YAML::Node child(const YAML::Node& node, const std::string& name) {
  if (!node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  return node[name];
}

bool has(const YAML::Node& parent, const std::string& name) {
  if (!parent.IsMap()) return false;
  YAML::Node n = parent[name];
  return n.IsDefined() && !n.IsNull();
}

YAML::Node required(const Doc& d, const YAML::Node& parent, const std::string& base, const std::string& name) {
  if (!has(parent, name)) fail(d, join(base, name), "missing");
  return parent[name];
}

namespace {
std::string shown(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "nothing";
}
}  // namespace

double number(const Doc& d, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) fail(d, key, "expected a number, found " + shown(n));
  double v = 0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(d, key, "expected a number, found " + shown(n));
  }
  if (!std::isfinite(v)) fail(d, key, "expected a finite number, found " + shown(n));
  return v;
}

long long integer(const Doc& d, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) fail(d, key, "expected an integer, found " + shown(n));
  try {
    return n.as<long long>();
  } catch (const YAML::Exception&) {
    fail(d, key, "expected an integer, found " + shown(n));
  }
}

std::string text(const Doc& d, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) fail(d, key, "expected a string, found " + shown(n));
  return n.Scalar();
}

double requiredNumber(const Doc& d, const YAML::Node& parent, const std::string& base, const std::string& name) {
  return number(d, required(d, parent, base, name), join(base, name));
}

double optionalNumber(const Doc& d, const YAML::Node& parent, const std::string& base, const std::string& name,
                      double fallback) {
  if (!has(parent, name)) return fallback;
  return number(d, parent[name], join(base, name));
}

long long requiredInteger(const Doc& d, const YAML::Node& parent, const std::string& base, const std::string& name) {
  return integer(d, required(d, parent, base, name), join(base, name));
}

std::string requiredText(const Doc& d, const YAML::Node& parent, const std::string& base, const std::string& name) {
  return text(d, required(d, parent, base, name), join(base, name));
}

}  // namespace thermomap::yamlutil
