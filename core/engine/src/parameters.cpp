#include "thermomap/engine/parameters.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <sstream>

#include "thermomap/io/types.h"

namespace thermomap {

const char* toString(ParamType t) {
  switch (t) {
    case ParamType::Bool: return "bool";
    case ParamType::Int: return "int";
    case ParamType::Double: return "double";
    case ParamType::String: return "string";
  }
  return "?";
}

std::string ParamSpec::group() const {
  const auto p = name.find('.');
  return p == std::string::npos ? std::string() : name.substr(0, p);
}

namespace {
std::string formatDouble(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}
std::string valueText(const ParamValue& v) {
  if (std::holds_alternative<bool>(v)) return std::get<bool>(v) ? "true" : "false";
  if (std::holds_alternative<long long>(v)) return std::to_string(std::get<long long>(v));
  if (std::holds_alternative<double>(v)) return formatDouble(std::get<double>(v));
  return std::get<std::string>(v);
}
std::string rangeText(const ParamSpec& s) {
  if (s.type == ParamType::Int) return "[" + std::to_string((long long)s.min) + ", " + std::to_string((long long)s.max) + "]";
  return "[" + formatDouble(s.min) + ", " + formatDouble(s.max) + "]";
}
}  // namespace

void ParameterRegistry::declareBool(const std::string& name, bool def, const std::string& description) {
  if (find(name)) throw std::logic_error("parameter declared twice: " + name);
  specs_.push_back({name, ParamType::Bool, def, 1, 0, {}, description});
  values_.push_back(def);
  assigned_.push_back(false);
}
void ParameterRegistry::declareInt(const std::string& name, long long def, long long min, long long max,
                                   const std::string& description) {
  if (find(name)) throw std::logic_error("parameter declared twice: " + name);
  specs_.push_back({name, ParamType::Int, def, double(min), double(max), {}, description});
  values_.push_back(def);
  assigned_.push_back(false);
}
void ParameterRegistry::declareDouble(const std::string& name, double def, double min, double max,
                                      const std::string& description) {
  if (find(name)) throw std::logic_error("parameter declared twice: " + name);
  specs_.push_back({name, ParamType::Double, def, min, max, {}, description});
  values_.push_back(def);
  assigned_.push_back(false);
}
void ParameterRegistry::declareString(const std::string& name, const std::string& def, const std::string& description,
                                      std::vector<std::string> choices) {
  if (find(name)) throw std::logic_error("parameter declared twice: " + name);
  specs_.push_back({name, ParamType::String, def, 1, 0, std::move(choices), description});
  values_.push_back(def);
  assigned_.push_back(false);
}

const ParamSpec* ParameterRegistry::find(const std::string& name) const {
  for (const auto& s : specs_)
    if (s.name == name) return &s;
  return nullptr;
}

std::size_t ParameterRegistry::indexOf(const std::string& name, const std::string& origin) const {
  for (std::size_t i = 0; i < specs_.size(); ++i)
    if (specs_[i].name == name) return i;
  throw InputError(origin + ": unknown parameter '" + name + "'");
}

void ParameterRegistry::set(const std::string& name, const std::string& text, const std::string& origin) {
  const std::size_t i = indexOf(name, origin);
  const ParamSpec& s = specs_[i];
  auto bad = [&](const std::string& what) {
    return InputError(origin + ": parameter '" + name + "': expected " + what + ", got '" + text + "'");
  };
  switch (s.type) {
    case ParamType::Bool: {
      if (text == "true" || text == "1" || text == "yes" || text == "on") setValue(name, true, origin);
      else if (text == "false" || text == "0" || text == "no" || text == "off") setValue(name, false, origin);
      else throw bad("true or false");
      return;
    }
    case ParamType::Int: {
      char* end = nullptr;
      const long long v = std::strtoll(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0') throw bad("an integer in " + rangeText(s));
      setValue(name, v, origin);
      return;
    }
    case ParamType::Double: {
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(v)) throw bad("a number in " + rangeText(s));
      setValue(name, v, origin);
      return;
    }
    case ParamType::String: setValue(name, text, origin); return;
  }
}

void ParameterRegistry::setValue(const std::string& name, const ParamValue& v, const std::string& origin) {
  const std::size_t i = indexOf(name, origin);
  const ParamSpec& s = specs_[i];
  auto bad = [&](const std::string& what) {
    return InputError(origin + ": parameter '" + name + "': expected " + what + ", got '" + valueText(v) + "'");
  };
  ParamValue out = v;
  switch (s.type) {
    case ParamType::Bool:
      if (!std::holds_alternative<bool>(v)) throw bad("true or false");
      break;
    case ParamType::Int: {
      long long x;
      if (std::holds_alternative<long long>(v)) x = std::get<long long>(v);
      else if (std::holds_alternative<double>(v) && std::get<double>(v) == std::floor(std::get<double>(v)))
        x = (long long)std::get<double>(v);
      else throw bad("an integer in " + rangeText(s));
      if (s.min <= s.max && (double(x) < s.min || double(x) > s.max)) throw bad("an integer in " + rangeText(s));
      out = x;
      break;
    }
    case ParamType::Double: {
      double x;
      if (std::holds_alternative<double>(v)) x = std::get<double>(v);
      else if (std::holds_alternative<long long>(v)) x = double(std::get<long long>(v));
      else throw bad("a number in " + rangeText(s));
      if (s.min <= s.max && (x < s.min || x > s.max)) throw bad("a number in " + rangeText(s));
      out = x;
      break;
    }
    case ParamType::String: {
      if (!std::holds_alternative<std::string>(v)) throw bad("a string");
      if (!s.choices.empty()) {
        bool ok = false;
        std::string list;
        for (const auto& c : s.choices) {
          ok |= c == std::get<std::string>(v);
          list += (list.empty() ? "" : "|") + c;
        }
        if (!ok) throw bad("one of " + list);
      }
      break;
    }
  }
  values_[i] = out;
  assigned_[i] = true;
}

void ParameterRegistry::setAssignment(const std::string& a, const std::string& origin) {
  const auto eq = a.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(origin + ": expected name=value, got '" + a + "'");
  set(a.substr(0, eq), a.substr(eq + 1), origin);
}

void ParameterRegistry::reset(const std::string& name) {
  const std::size_t i = indexOf(name, "reset");
  values_[i] = specs_[i].default_value;
  assigned_[i] = false;
}
void ParameterRegistry::resetAll() {
  for (std::size_t i = 0; i < specs_.size(); ++i) values_[i] = specs_[i].default_value;
  assigned_.assign(specs_.size(), false);
}
bool ParameterRegistry::isAssigned(const std::string& name) const { return assigned_[indexOf(name, "isAssigned")]; }

bool ParameterRegistry::getBool(const std::string& name) const {
  return std::get<bool>(values_[indexOf(name, "getBool")]);
}
long long ParameterRegistry::getInt(const std::string& name) const {
  return std::get<long long>(values_[indexOf(name, "getInt")]);
}
double ParameterRegistry::getDouble(const std::string& name) const {
  return std::get<double>(values_[indexOf(name, "getDouble")]);
}
const std::string& ParameterRegistry::getString(const std::string& name) const {
  return std::get<std::string>(values_[indexOf(name, "getString")]);
}
std::string ParameterRegistry::text(const std::string& name) const { return valueText(values_[indexOf(name, "text")]); }
bool ParameterRegistry::isDefault(const std::string& name) const {
  const std::size_t i = indexOf(name, "isDefault");
  return values_[i] == specs_[i].default_value;
}

void ParameterRegistry::loadYamlFile(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ": cannot read the file");
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": line " + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  std::stringstream ss;
  ss << root;
  loadYamlText(ss.str(), path);
}

void ParameterRegistry::loadYamlText(const std::string& yaml, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw InputError(origin + ": line " + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root || root.IsNull()) return;
  if (!root.IsMap()) throw InputError(origin + ": expected a map of parameters at the top level");
  std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& n, const std::string& prefix) {
    for (const auto& kv : n) {
      const std::string key = prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>();
      if (kv.second.IsMap()) {
        walk(kv.second, key);
      } else if (kv.second.IsScalar()) {
        set(key, kv.second.Scalar(), origin + ": key '" + key + "' (line " + std::to_string(kv.second.Mark().line + 1) + ")");
      } else {
        throw InputError(origin + ": key '" + key + "': expected a scalar value");
      }
    }
  };
  walk(root, "");
}

std::string ParameterRegistry::toYaml(bool only_changed) const {
  // Grouped by the dotted prefix, one level deep per segment.
  std::ostringstream os;
  std::vector<std::string> open;
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    const ParamSpec& s = specs_[i];
    if (only_changed && values_[i] == s.default_value) continue;
    std::vector<std::string> parts;
    std::stringstream ss(s.name);
    for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
    std::size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common]) ++common;
    open.resize(common);
    for (std::size_t d = common; d + 1 < parts.size(); ++d) {
      os << std::string(2 * d, ' ') << parts[d] << ":\n";
      open.push_back(parts[d]);
    }
    const std::string ind(2 * (parts.size() - 1), ' ');
    os << ind << "# " << s.description << " (" << toString(s.type);
    if ((s.type == ParamType::Int || s.type == ParamType::Double) && s.min <= s.max) os << " " << rangeText(s);
    os << ")\n" << ind << parts.back() << ": " << valueText(values_[i]) << "\n";
  }
  return os.str();
}

}  // namespace thermomap
