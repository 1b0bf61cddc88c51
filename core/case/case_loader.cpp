#include "case/case_loader.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "common/error.hpp"

namespace demvof {

namespace {

const char* kOverrideFile = "command line --set";

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string suggestion(const Schema& schema, const std::string& key) {
  std::string best;
  std::size_t best_d = 4;  // only suggest close matches
  for (const auto& k : schema.keys()) {
    const std::size_t d = edit_distance(key, k.key);
    if (d < best_d) best_d = d, best = k.key;
  }
  return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

struct Ctx {
  std::string file;
  int line;
  const KeySpec& spec;
  [[noreturn]] void fail(const std::string& msg) const { throw InputError(file, line, spec.key, msg); }
};

std::string node_type(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}

void check_range(const Ctx& c, double x) {
  const KeySpec& s = c.spec;
  const bool below = s.min_exclusive ? !(x > s.min) : !(x >= s.min);
  const bool above = s.max_exclusive ? !(x < s.max) : !(x <= s.max);
  if (below || above) {
    std::ostringstream m;
    m.precision(12);
    m << "value " << x << (s.dim != Dimension::none ? " " + si_unit(s.dim) : std::string()) << " is out of range ("
      << s.range_text() << ")";
    c.fail(m.str());
  }
}

double to_real(const Ctx& c, const toml::node& n) {
  if (auto v = n.as_floating_point()) {
    if (!std::isfinite(v->get())) c.fail("must be a finite number");
    return v->get();
  }
  if (auto v = n.as_integer()) return static_cast<double>(v->get());
  if (auto v = n.as_string()) {
    if (c.spec.dim == Dimension::none) c.fail("expects a number, got the string \"" + v->get() + "\"");
    try {
      return parse_quantity(v->get(), c.spec.dim);
    } catch (const std::invalid_argument& e) {
      c.fail(e.what());
    }
  }
  c.fail("expects a number" + (c.spec.dim != Dimension::none ? " in " + si_unit(c.spec.dim) + " or a string with a unit" : std::string()) +
         ", got " + node_type(n));
}

long to_integer(const Ctx& c, const toml::node& n) {
  if (auto v = n.as_integer()) return static_cast<long>(v->get());
  c.fail("expects an integer, got " + node_type(n));
}

Value convert(const Ctx& c, const toml::node& n) {
  const KeySpec& s = c.spec;
  switch (s.type) {
    case ValueType::real: {
      const double x = to_real(c, n);
      check_range(c, x);
      return x;
    }
    case ValueType::integer: {
      const long x = to_integer(c, n);
      check_range(c, static_cast<double>(x));
      return x;
    }
    case ValueType::boolean:
      if (auto v = n.as_boolean()) return v->get();
      c.fail("expects true or false, got " + node_type(n));
    case ValueType::string:
      if (auto v = n.as_string()) return v->get();
      c.fail("expects a string, got " + node_type(n));
    case ValueType::choice: {
      auto v = n.as_string();
      if (!v) c.fail("expects one of " + s.range_text() + ", got " + node_type(n));
      if (std::find(s.choices.begin(), s.choices.end(), v->get()) == s.choices.end())
        c.fail("\"" + v->get() + "\" is not one of " + s.range_text());
      return v->get();
    }
    case ValueType::vec3:
    case ValueType::int3: {
      auto a = n.as_array();
      if (!a || a->size() != 3) c.fail("expects an array of 3 " + std::string(s.type == ValueType::vec3 ? "numbers" : "integers") +
                                       ", got " + (a ? "an array of " + std::to_string(a->size()) : node_type(n)));
      if (s.type == ValueType::vec3) {
        Vec3 v;
        for (int i = 0; i < 3; ++i) {
          v[i] = to_real(c, *a->get(static_cast<std::size_t>(i)));
          check_range(c, v[i]);
        }
        return v;
      }
      Index3 v;
      for (int i = 0; i < 3; ++i) {
        const long x = to_integer(c, *a->get(static_cast<std::size_t>(i)));
        check_range(c, static_cast<double>(x));
        v[static_cast<std::size_t>(i)] = static_cast<int>(x);
      }
      return v;
    }
    case ValueType::real_list: {
      auto a = n.as_array();
      if (!a || a->empty()) c.fail("expects a non-empty array of numbers, got " + (a ? std::string("an empty array") : node_type(n)));
      std::vector<double> out;
      for (const auto& e : *a) {
        out.push_back(to_real(c, e));
        check_range(c, out.back());
      }
      return out;
    }
    case ValueType::string_list: {
      auto a = n.as_array();
      if (!a) c.fail("expects an array of strings, got " + node_type(n));
      std::vector<std::string> out;
      for (const auto& e : *a) {
        auto sv = e.as_string();
        if (!sv) c.fail("expects an array of strings, found " + node_type(e));
        if (!s.choices.empty() && std::find(s.choices.begin(), s.choices.end(), sv->get()) == s.choices.end())
          c.fail("\"" + sv->get() + "\" is not one of " + s.range_text());
        out.push_back(sv->get());
      }
      return out;
    }
  }
  c.fail("internal: unhandled type");
}

// Parse the value part of "--set key=value". TOML syntax first (numbers, booleans,
// arrays, quoted strings); a bare word that is not TOML is taken as a string.
toml::table parse_override_value(const std::string& value) {
  try {
    return toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    toml::table t;
    t.insert("v", value);
    return t;
  }
}

}  // namespace

CaseParameters load_case_file(const Schema& schema, const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open the case file");
  std::stringstream ss;
  ss << in.rdbuf();
  return load_case_text(schema, ss.str(), path, overrides);
}

CaseParameters load_case_text(const Schema& schema, const std::string& text, const std::string& name,
                              const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw InputError(name, static_cast<int>(e.source().begin.line), "",
                     "TOML syntax error: " + std::string(e.description()));
  }

  CaseParameters params;
  params.set_file(name);
  params.source_text = text;
  params.overrides = overrides;

  // 1. Values from the file, key by key.
  std::set<std::string> given;
  for (const auto& [sec_key, sec_node] : root) {
    const std::string sec(sec_key.str());
    if (!sec_node.is_table()) {
      const std::string hint = suggestion(schema, sec);
      throw InputError(name, line_of(sec_node), sec,
                       "keys must be inside a [section]; no top-level key '" + sec + "' exists" + hint);
    }
    if (!schema.has_section(sec)) {
      std::string known;
      for (const auto& s : schema.section_order()) known += (known.empty() ? "" : ", ") + s;
      throw InputError(name, line_of(sec_node), sec, "unknown section [" + sec + "] (known: " + known + ")");
    }
    for (const auto& [k, node] : *sec_node.as_table()) {
      const std::string key = sec + "." + std::string(k.str());
      const KeySpec* spec = schema.find(key);
      if (!spec) throw InputError(name, line_of(node), key, "unknown key" + suggestion(schema, key));
      Ctx c{name, line_of(node), *spec};
      params.set(key, convert(c, node), Origin{name, line_of(node), false});
      given.insert(key);
    }
  }

  // 2. Command-line overrides, with the same checks.
  for (const auto& ov : overrides) {
    const auto eq = ov.find('=');
    const std::string key = ov.substr(0, eq);
    if (eq == std::string::npos || key.find('.') == std::string::npos)
      throw InputError(kOverrideFile, 0, key, "expected section.key=value, got '" + ov + "'");
    const KeySpec* spec = schema.find(key);
    if (!spec) throw InputError(kOverrideFile, 0, key, "unknown key" + suggestion(schema, key));
    const toml::table t = parse_override_value(ov.substr(eq + 1));
    Ctx c{kOverrideFile, 0, *spec};
    params.set(key, convert(c, *t.get("v")), Origin{kOverrideFile, 0, false});
    given.insert(key);
  }

  // 3. Required keys and defaults.
  for (const auto& spec : schema.keys()) {
    if (given.count(spec.key)) continue;
    if (spec.required) {
      int line = 0;
      if (auto sec = root.get(spec.section())) line = line_of(*sec);
      throw InputError(name, line, spec.key,
                       "missing required key (" + type_name(spec.type) +
                           (spec.dim != Dimension::none ? " in " + si_unit(spec.dim) : std::string()) + ": " +
                           spec.description + ")");
    }
    if (spec.default_value) params.set(spec.key, *spec.default_value, Origin{name, 0, true});
  }

  // 3b. Keys that say the same as another in other terms.
  if (given.count("geometry.radius")) {
    if (given.count("geometry.diameter"))
      params.fail("geometry.radius", "give the vessel's radius or its diameter, not both");
    params.set("geometry.diameter", Value{2.0 * params.real("geometry.radius")}, params.origin("geometry.radius"));
  }

  // 4. Combinations.
  for (const auto& check : schema.checks()) check(params);
  return params;
}

}  // namespace demvof
