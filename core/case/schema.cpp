#include "case/schema.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "common/error.hpp"

namespace demvof {

std::string type_name(ValueType t) {
  switch (t) {
    case ValueType::real: return "number";
    case ValueType::integer: return "integer";
    case ValueType::boolean: return "boolean";
    case ValueType::string: return "string";
    case ValueType::choice: return "choice";
    case ValueType::vec3: return "array of 3 numbers";
    case ValueType::int3: return "array of 3 integers";
    case ValueType::string_list: return "array of strings";
    case ValueType::real_list: return "array of numbers";
  }
  return "?";
}

namespace {
std::string fmt(double x) {
  std::ostringstream s;
  s.precision(12);
  s << x;
  return s.str();
}
}  // namespace

std::string value_to_string(const Value& v) {
  struct V {
    std::string operator()(double x) const { return fmt(x); }
    std::string operator()(long x) const { return std::to_string(x); }
    std::string operator()(bool x) const { return x ? "true" : "false"; }
    std::string operator()(const std::string& x) const { return "\"" + x + "\""; }
    std::string operator()(const Vec3& x) const { return "[" + fmt(x[0]) + ", " + fmt(x[1]) + ", " + fmt(x[2]) + "]"; }
    std::string operator()(const Index3& x) const {
      return "[" + std::to_string(x[0]) + ", " + std::to_string(x[1]) + ", " + std::to_string(x[2]) + "]";
    }
    std::string operator()(const std::vector<double>& x) const {
      std::string s = "[";
      for (std::size_t i = 0; i < x.size(); ++i) s += (i ? ", " : "") + fmt(x[i]);
      return s + "]";
    }
    std::string operator()(const std::vector<std::string>& x) const {
      std::string s = "[";
      for (std::size_t i = 0; i < x.size(); ++i) s += (i ? ", \"" : "\"") + x[i] + "\"";
      return s + "]";
    }
  };
  return std::visit(V{}, v);
}

std::string KeySpec::range_text() const {
  if (!choices.empty()) {
    std::string s;
    for (const auto& c : choices) s += (s.empty() ? "" : ", ") + ("`" + c + "`");
    return s;
  }
  const bool lo = std::isfinite(min), hi = std::isfinite(max);
  if (!lo && !hi) return "";
  std::string s;
  if (lo) s += (min_exclusive ? "> " : ">= ") + fmt(min);
  if (lo && hi) s += ", ";
  if (hi) s += (max_exclusive ? "< " : "<= ") + fmt(max);
  return s;
}

void Schema::add_section(const std::string& section, const std::string& description) {
  if (!sections_.count(section)) section_order_.push_back(section);
  sections_[section] = description;
}

void Schema::add(KeySpec spec) {
  if (spec.key.find('.') == std::string::npos) throw std::logic_error("schema key without section: " + spec.key);
  if (find(spec.key)) throw std::logic_error("schema key registered twice: " + spec.key);
  if (!has_section(spec.section())) add_section(spec.section(), "");
  keys_.push_back(std::move(spec));
}

const KeySpec* Schema::find(const std::string& key) const {
  for (const auto& k : keys_)
    if (k.key == key) return &k;
  return nullptr;
}

bool Schema::has_section(const std::string& section) const { return sections_.count(section) != 0; }

std::string Schema::markdown() const {
  std::ostringstream md;
  for (const auto& sec : section_order_) {
    md << "### `[" << sec << "]`\n\n";
    const auto& d = sections_.at(sec);
    if (!d.empty()) md << d << "\n\n";
    md << "| key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n";
    for (const auto& k : keys_) {
      if (k.section() != sec) continue;
      std::string def = k.required ? "**required**" : (k.default_value ? "`" + value_to_string(*k.default_value) + "`" : "(unset)");
      md << "| `" << k.name() << "` | " << type_name(k.type) << " | " << si_unit(k.dim) << " | " << def << " | "
         << k.range_text() << " | " << k.description << " |\n";
    }
    md << "\n";
  }
  return md.str();
}

// ---- CaseParameters ----

const Value& CaseParameters::at(const std::string& key) const {
  auto it = values_.find(key);
  if (it == values_.end()) throw std::logic_error("case key not set and without default: " + key);
  return it->second;
}

double CaseParameters::real(const std::string& key) const { return std::get<double>(at(key)); }
long CaseParameters::integer(const std::string& key) const { return std::get<long>(at(key)); }
bool CaseParameters::boolean(const std::string& key) const { return std::get<bool>(at(key)); }
const std::string& CaseParameters::string(const std::string& key) const { return std::get<std::string>(at(key)); }
const Vec3& CaseParameters::vec3(const std::string& key) const { return std::get<Vec3>(at(key)); }
const Index3& CaseParameters::int3(const std::string& key) const { return std::get<Index3>(at(key)); }
const std::vector<double>& CaseParameters::real_list(const std::string& key) const {
  return std::get<std::vector<double>>(at(key));
}

const std::vector<std::string>& CaseParameters::string_list(const std::string& key) const {
  return std::get<std::vector<std::string>>(at(key));
}

const Origin& CaseParameters::origin(const std::string& key) const {
  static const Origin none{};
  auto it = origins_.find(key);
  return it == origins_.end() ? none : it->second;
}

std::string CaseParameters::existing_file(const std::string& key, const std::string& hint) const {
  std::filesystem::path path = string(key);
  const Origin& o = origin(key);
  if (path.is_relative() && !o.file.empty() && std::filesystem::exists(o.file))
    path = std::filesystem::path(o.file).parent_path() / path;
  if (!std::filesystem::exists(path))
    fail(key, "no such file: " + path.string() + " (a relative path is relative to the case file" +
                  (hint.empty() ? "" : "; " + hint) + ")");
  return path.string();
}

void CaseParameters::fail(const std::string& key, const std::string& message) const {
  const Origin& o = origin(key);
  const std::string file = o.file.empty() ? file_ : o.file;
  throw InputError(file, o.from_default ? 0 : o.line, key,
                   message + (o.from_default ? " (the default value; set the key to change it)" : ""));
}

void CaseParameters::set(const std::string& key, Value v, Origin o) {
  values_[key] = std::move(v);
  origins_[key] = std::move(o);
}

}  // namespace demvof
