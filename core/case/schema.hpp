#pragma once
// The case schema: every key a case file may hold, with its type, unit, default, range
// and meaning. Modules add their own keys (each model registers what it reads), the
// loader checks a file against the union, and docs/user-guide.md is generated from it.
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "case/units.hpp"
#include "common/vec3.hpp"

namespace demvof {

enum class ValueType { real, integer, boolean, string, choice, vec3, int3, string_list, real_list };
std::string type_name(ValueType t);

using Value = std::variant<double, long, bool, std::string, Vec3, Index3, std::vector<std::string>, std::vector<double>>;
std::string value_to_string(const Value& v);

struct KeySpec {
  std::string key;  ///< "section.name"
  ValueType type = ValueType::real;
  Dimension dim = Dimension::none;
  std::string description;
  bool required = false;
  std::optional<Value> default_value;  ///< none and not required: the key is optional
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;
  bool max_exclusive = false;
  std::vector<std::string> choices;  ///< for choice and string_list

  std::string section() const { return key.substr(0, key.find('.')); }
  std::string name() const { return key.substr(key.find('.') + 1); }
  std::string range_text() const;
};

class CaseParameters;

/// Check of a combination of keys; throws InputError naming the key at fault.
using ConsistencyCheck = std::function<void(const CaseParameters&)>;

class Schema {
 public:
  void add(KeySpec spec);
  void add_section(const std::string& section, const std::string& description);
  void add_check(ConsistencyCheck check) { checks_.push_back(std::move(check)); }

  const KeySpec* find(const std::string& key) const;
  bool has_section(const std::string& section) const;
  const std::vector<KeySpec>& keys() const { return keys_; }
  const std::vector<ConsistencyCheck>& checks() const { return checks_; }
  const std::map<std::string, std::string>& sections() const { return sections_; }
  std::vector<std::string> section_order() const { return section_order_; }

  /// The key reference as Markdown (one table per section), for docs/user-guide.md.
  std::string markdown() const;

 private:
  std::vector<KeySpec> keys_;
  std::map<std::string, std::string> sections_;
  std::vector<std::string> section_order_;
  std::vector<ConsistencyCheck> checks_;
};

/// Where a value came from, for messages: file and line, or the --set argument.
struct Origin {
  std::string file;
  int line = 0;
  bool from_default = false;
};

/// Validated values of one case: every schema key with a value (given or default).
class CaseParameters {
 public:
  bool has(const std::string& key) const { return values_.count(key) != 0; }
  double real(const std::string& key) const;
  long integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::string& string(const std::string& key) const;
  const Vec3& vec3(const std::string& key) const;
  const Index3& int3(const std::string& key) const;
  const std::vector<std::string>& string_list(const std::string& key) const;
  /// An array of numbers (each in the key's unit and range).
  const std::vector<double>& real_list(const std::string& key) const;
  double real_or(const std::string& key, double fallback) const { return has(key) ? real(key) : fallback; }

  const Origin& origin(const std::string& key) const;
  /// An InputError at the place where `key` was set (or the file, for defaults).
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  /// The file named by the string key `key`, a relative path taken relative to the case
  /// file; fails at the key when no such file exists, with `hint` (where such a file
  /// comes from) in the message.
  std::string existing_file(const std::string& key, const std::string& hint = "") const;

  void set(const std::string& key, Value v, Origin o);
  const std::map<std::string, Value>& values() const { return values_; }
  const std::string& file() const { return file_; }
  void set_file(std::string f) { file_ = std::move(f); }

  /// The case as given (file text) and the overrides, kept for checkpoints and summary.
  std::string source_text;
  std::vector<std::string> overrides;

 private:
  const Value& at(const std::string& key) const;
  std::map<std::string, Value> values_;
  std::map<std::string, Origin> origins_;
  std::string file_;
};

}  // namespace demvof
