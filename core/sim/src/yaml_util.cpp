#include "yaml_util.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

namespace thermomap::sim::detail {

YAML::Node clone(const YAML::Node& n) { return YAML::Clone(n); }

YAML::Node merge(const YAML::Node& base, const YAML::Node& over) {
  if (!over || over.IsNull()) return YAML::Clone(base);
  if (!base || !base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : over) {
    const std::string key = kv.first.as<std::string>();
    if (out[key]) {
      out[key] = merge(out[key], kv.second);
    } else {
      out[key] = YAML::Clone(kv.second);
    }
  }
  return out;
}

namespace {
std::string describe(const YAML::Node& n) {
  if (!n || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "something else";
}
}  // namespace

void Yaml::fail(const std::string& path, const std::string& expected, const YAML::Node& got) const {
  throw InputError(source_ + ": key '" + path + "': expected " + expected + ", got " + describe(got));
}
void Yaml::failMsg(const std::string& path, const std::string& msg) const {
  throw InputError(source_ + ": key '" + path + "': " + msg);
}

double Yaml::num(const YAML::Node& map, const std::string& key, const std::string& path, double def) const {
  if (!has(map, key)) return def;
  return num(map, key, path);
}
double Yaml::num(const YAML::Node& map, const std::string& key, const std::string& path) const {
  const std::string p = join(path, key);
  if (!has(map, key)) fail(p, "a number", YAML::Node());
  const YAML::Node n = map[key];
  if (!n.IsScalar()) fail(p, "a number", n);
  try {
    std::size_t used = 0;
    const std::string s = n.Scalar();
    const double v = std::stod(s, &used);
    if (used != s.size() || !std::isfinite(v)) fail(p, "a number", n);
    return v;
  } catch (const std::logic_error&) {
    fail(p, "a number", n);
  }
}
double Yaml::numIn(const YAML::Node& map, const std::string& key, const std::string& path, double def, double lo,
                   double hi) const {
  const double v = num(map, key, path, def);
  if (v < lo || v > hi) {
    std::ostringstream e;
    e << "a number in [" << lo << ", " << hi << "]";
    fail(join(path, key), e.str(), map[key]);
  }
  return v;
}
int Yaml::integer(const YAML::Node& map, const std::string& key, const std::string& path, int def, int lo,
                  int hi) const {
  const double v = num(map, key, path, def);
  if (v != std::floor(v) || v < lo || v > hi) {
    std::ostringstream e;
    e << "an integer in [" << lo << ", " << hi << "]";
    fail(join(path, key), e.str(), map[key]);
  }
  return int(v);
}
bool Yaml::boolean(const YAML::Node& map, const std::string& key, const std::string& path, bool def) const {
  if (!has(map, key)) return def;
  const YAML::Node n = map[key];
  if (!n.IsScalar()) fail(join(path, key), "true or false", n);
  const std::string s = n.Scalar();
  if (s == "true" || s == "True" || s == "on" || s == "yes") return true;
  if (s == "false" || s == "False" || s == "off" || s == "no") return false;
  fail(join(path, key), "true or false", n);
}
std::string Yaml::str(const YAML::Node& map, const std::string& key, const std::string& path,
                      const std::string& def) const {
  if (!has(map, key)) return def;
  const YAML::Node n = map[key];
  if (!n.IsScalar()) fail(join(path, key), "a string", n);
  return n.Scalar();
}
std::string Yaml::oneOf(const YAML::Node& map, const std::string& key, const std::string& path,
                        const std::string& def, std::initializer_list<const char*> allowed) const {
  const std::string v = str(map, key, path, def);
  std::string list;
  for (const char* a : allowed) {
    if (v == a) return v;
    list += (list.empty() ? "" : ", ") + std::string(a);
  }
  fail(join(path, key), "one of " + list, map[key]);
}
Vec3 Yaml::vec3(const YAML::Node& n, const std::string& path) const {
  if (!n.IsSequence() || n.size() != 3) fail(path, "a list of 3 numbers [x, y, z]", n);
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    try {
      if (!n[i].IsScalar()) fail(path, "a list of 3 numbers [x, y, z]", n);
      v[i] = std::stod(n[i].Scalar());
    } catch (const std::logic_error&) {
      fail(path + "[" + std::to_string(i) + "]", "a number", n[i]);
    }
  }
  return v;
}
Vec3 Yaml::vec3(const YAML::Node& map, const std::string& key, const std::string& path, const Vec3& def) const {
  if (!has(map, key)) return def;
  const std::string p = join(path, key);
  const YAML::Node n = map[key];
  if (!n.IsSequence() || n.size() != 3) fail(p, "a list of 3 numbers [x, y, z]", n);
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    if (!n[i].IsScalar()) fail(p, "a list of 3 numbers [x, y, z]", n);
    try {
      v[i] = std::stod(n[i].Scalar());
    } catch (const std::logic_error&) {
      fail(p + "[" + std::to_string(i) + "]", "a number", n[i]);
    }
  }
  return v;
}
std::vector<double> Yaml::numbers(const YAML::Node& map, const std::string& key, const std::string& path,
                                  std::size_t count, const std::vector<double>& def) const {
  if (!has(map, key)) return def;
  const std::string p = join(path, key);
  const YAML::Node n = map[key];
  const std::string what = "a list of " + std::to_string(count) + " numbers";
  if (!n.IsSequence() || n.size() != count) fail(p, what, n);
  std::vector<double> out;
  for (std::size_t i = 0; i < count; ++i) {
    try {
      if (!n[i].IsScalar()) fail(p, what, n);
      out.push_back(std::stod(n[i].Scalar()));
    } catch (const std::logic_error&) {
      fail(p + "[" + std::to_string(i) + "]", "a number", n[i]);
    }
  }
  return out;
}
double Yaml::temperature(const YAML::Node& map, const std::string& prefix, const std::string& path,
                         double def_k) const {
  if (has(map, prefix + "_k")) return numIn(map, prefix + "_k", path, def_k, 1.0, 2000.0);
  if (has(map, prefix + "_c")) return numIn(map, prefix + "_c", path, 0.0, -272.0, 1700.0) + 273.15;
  return def_k;
}
SE3 Yaml::pose(const YAML::Node& map, const std::string& key, const std::string& path, const SE3& def) const {
  if (!has(map, key)) return def;
  const std::string p = join(path, key);
  const YAML::Node n = map[key];
  requireMap(n, p);
  allowKeys(n, p, {"xyz_m", "rpy_deg"});
  const Vec3 xyz = vec3(n, "xyz_m", p, def.translation());
  const Vec3 rpy = vec3(n, "rpy_deg", p, def.so3().toRPY() * 180.0 / M_PI) * M_PI / 180.0;
  return SE3(SO3::fromRPY(rpy.x(), rpy.y(), rpy.z()), xyz);
}
void Yaml::requireMap(const YAML::Node& n, const std::string& path) const {
  if (!n.IsMap()) fail(path.empty() ? "(top level)" : path, "a map of key: value", n);
}
void Yaml::requireSeq(const YAML::Node& n, const std::string& path) const {
  if (!n.IsSequence()) fail(path, "a list", n);
}
void Yaml::allowKeys(const YAML::Node& map, const std::string& path, std::initializer_list<const char*> allowed) const {
  std::set<std::string> s;
  for (const char* a : allowed) s.insert(a);
  allowKeys(map, path, s);
}
void Yaml::allowKeys(const YAML::Node& map, const std::string& path, const std::set<std::string>& allowed) const {
  if (!map.IsMap()) return;
  for (const auto& kv : map) {
    const std::string k = kv.first.as<std::string>();
    if (!allowed.count(k)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      failMsg(join(path, k), "unknown key (expected one of: " + list + ")");
    }
  }
}

YAML::Node loadYaml(const std::string& s, std::string* source_name) {
  struct stat st;
  const bool is_file = s.find('\n') == std::string::npos && !s.empty() && ::stat(s.c_str(), &st) == 0;
  const std::string name = is_file ? s : std::string("(inline YAML)");
  if (source_name) *source_name = name;
  try {
    if (is_file) return YAML::LoadFile(s);
    return YAML::Load(s);
  } catch (const YAML::ParserException& e) {
    throw InputError(name + ": line " + std::to_string(e.mark.line + 1) + ", column " +
                     std::to_string(e.mark.column + 1) + ": malformed YAML: " + e.msg);
  } catch (const YAML::BadFile&) {
    throw InputError(name + ": cannot read the file");
  }
}

}  // namespace thermomap::sim::detail
