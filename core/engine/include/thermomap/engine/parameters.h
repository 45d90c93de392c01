#pragma once
// One registry of parameters (name, type, default, range, description). The YAML config, the CLI options,
// the GUI preferences and the saved session all read and write it, so each parameter is declared once.
// Names are dotted paths ("tracking.window_size"); in YAML they are nested maps.
#include <string>
#include <variant>
#include <vector>

namespace thermomap {

enum class ParamType { Bool, Int, Double, String };
const char* toString(ParamType t);

using ParamValue = std::variant<bool, long long, double, std::string>;

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Double;
  ParamValue default_value;
  double min = 0, max = 0;             // Int / Double (inclusive); min > max: unbounded
  std::vector<std::string> choices;    // String: allowed values (empty: any)
  std::string description;
  std::string group() const;           // text before the first '.'
};

class ParameterRegistry {
 public:
  void declareBool(const std::string& name, bool def, const std::string& description);
  void declareInt(const std::string& name, long long def, long long min, long long max, const std::string& description);
  void declareDouble(const std::string& name, double def, double min, double max, const std::string& description);
  void declareString(const std::string& name, const std::string& def, const std::string& description,
                     std::vector<std::string> choices = {});

  const std::vector<ParamSpec>& specs() const { return specs_; }
  const ParamSpec* find(const std::string& name) const;
  bool has(const std::string& name) const { return find(name) != nullptr; }

  // Parses and validates text for the parameter; throws InputError "<origin>: parameter 'x': expected ...".
  void set(const std::string& name, const std::string& text, const std::string& origin = "option");
  void setValue(const std::string& name, const ParamValue& v, const std::string& origin = "value");
  // "name=value"
  void setAssignment(const std::string& assignment, const std::string& origin = "--set");
  void reset(const std::string& name);
  void resetAll();

  bool getBool(const std::string& name) const;
  long long getInt(const std::string& name) const;
  double getDouble(const std::string& name) const;
  const std::string& getString(const std::string& name) const;
  std::string text(const std::string& name) const;
  bool isDefault(const std::string& name) const;
  // Given a value by set/setValue (a file, --set, preferences), even the default one; reset() clears it.
  bool isAssigned(const std::string& name) const;

  // Nested YAML maps; unknown keys and bad values are InputErrors naming the file and the key.
  void loadYamlFile(const std::string& path);
  void loadYamlText(const std::string& yaml, const std::string& origin = "yaml");
  // Every parameter with its description as a comment (onlyChanged: those differing from the default).
  std::string toYaml(bool only_changed = false) const;

 private:
  std::size_t indexOf(const std::string& name, const std::string& origin) const;
  std::vector<ParamSpec> specs_;
  std::vector<ParamValue> values_;
  std::vector<bool> assigned_;
};

}  // namespace thermomap
