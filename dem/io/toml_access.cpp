#include "dem/io/toml_access.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <filesystem>
#include <sstream>

namespace burden::dem {

namespace {
std::string type_name(const toml::node& n) {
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
std::string shown(const toml::node& n) {
  std::ostringstream s;
  n.visit([&](const auto& x) { s << x; });
  std::string v = s.str();
  if (v.size() > 60) v = v.substr(0, 57) + "...";
  return type_name(n) + " (" + v + ")";
}
std::optional<double> as_number(const toml::node& n) {
  if (auto d = n.value_exact<double>()) return d;
  if (auto i = n.value_exact<long long>()) return static_cast<double>(*i);
  return std::nullopt;
}
}  // namespace

std::string describe_range(double lo, double hi) {
  // An open end is no bound at all: "[0, inf]" or "[0, 1.79769e+308]" tells the user nothing.
  const bool open_lo = !(lo > std::numeric_limits<double>::lowest());
  const bool open_hi = !(hi < std::numeric_limits<double>::max());
  if (open_lo && open_hi) return "a finite number";
  if (open_hi) return fmt::format("a finite number >= {:g}", lo);
  if (open_lo) return fmt::format("a number <= {:g}", hi);
  return fmt::format("a number in [{:g}, {:g}]", lo, hi);
}

std::string TomlContext::where(const std::string& key) const {
  const std::string full = path.empty() ? key : path + "." + key;
  return fmt::format("{}: key '{}'", file, full);
}

void throw_input_error(const TomlContext& c, const std::string& key, const std::string& expected,
                       const std::string& found) {
  throw InputError(fmt::format("{}: expected {}, found {}", c.where(key), expected, found));
}

double require_double(const toml::table& t, const std::string& key, const TomlContext& c) {
  const toml::node* n = t.get(key);
  if (!n) throw_input_error(c, key, "a number", "nothing (the key is missing)");
  auto v = as_number(*n);
  if (!v) throw_input_error(c, key, "a number", shown(*n));
  // TOML admits inf and nan; no case-file quantity is infinite, and a range check with
  // comparisons would let nan through.
  if (!std::isfinite(*v)) throw_input_error(c, key, "a finite number", fmt::format("{}", *v));
  return *v;
}

double get_double(const toml::table& t, const std::string& key, double fallback,
                  const TomlContext& c) {
  return t.contains(key) ? require_double(t, key, c) : fallback;
}

double require_double_in(const toml::table& t, const std::string& key, double lo, double hi,
                         const TomlContext& c) {
  const double v = require_double(t, key, c);
  if (!(v >= lo && v <= hi)) throw_input_error(c, key, describe_range(lo, hi), fmt::format("{}", v));
  return v;
}

double get_double_in(const toml::table& t, const std::string& key, double fallback, double lo,
                     double hi, const TomlContext& c) {
  return t.contains(key) ? require_double_in(t, key, lo, hi, c) : fallback;
}

long long require_int(const toml::table& t, const std::string& key, const TomlContext& c) {
  const toml::node* n = t.get(key);
  if (!n) throw_input_error(c, key, "an integer", "nothing (the key is missing)");
  auto v = n->value_exact<long long>();
  if (!v) throw_input_error(c, key, "an integer", shown(*n));
  return *v;
}

long long get_int(const toml::table& t, const std::string& key, long long fallback,
                  const TomlContext& c) {
  return t.contains(key) ? require_int(t, key, c) : fallback;
}

bool get_bool(const toml::table& t, const std::string& key, bool fallback, const TomlContext& c) {
  const toml::node* n = t.get(key);
  if (!n) return fallback;
  auto v = n->value_exact<bool>();
  if (!v) throw_input_error(c, key, "true or false", shown(*n));
  return *v;
}

std::string require_string(const toml::table& t, const std::string& key, const TomlContext& c) {
  const toml::node* n = t.get(key);
  if (!n) throw_input_error(c, key, "a string", "nothing (the key is missing)");
  auto v = n->value_exact<std::string>();
  if (!v) throw_input_error(c, key, "a string", shown(*n));
  return *v;
}

std::string get_string(const toml::table& t, const std::string& key, const std::string& fallback,
                       const TomlContext& c) {
  return t.contains(key) ? require_string(t, key, c) : fallback;
}

std::string get_choice(const toml::table& t, const std::string& key, const std::string& fallback,
                       const std::vector<std::string>& valid, const TomlContext& c) {
  const std::string v = get_string(t, key, fallback, c);
  if (std::find(valid.begin(), valid.end(), v) == valid.end())
    throw_input_error(c, key, fmt::format("one of: {}", fmt::join(valid, ", ")),
                      fmt::format("'{}'", v));
  return v;
}

Vec3 require_vec3(const toml::table& t, const std::string& key, const TomlContext& c) {
  const toml::node* n = t.get(key);
  if (!n) throw_input_error(c, key, "an array of 3 numbers", "nothing (the key is missing)");
  const toml::array* a = n->as_array();
  if (!a || a->size() != 3) throw_input_error(c, key, "an array of 3 numbers", shown(*n));
  Vec3 v;
  for (int k = 0; k < 3; ++k) {
    auto x = as_number(*a->get(k));
    if (!x || !std::isfinite(*x)) throw_input_error(c, key, "an array of 3 finite numbers", shown(*n));
    v[k] = *x;
  }
  return v;
}

Vec3 get_vec3(const toml::table& t, const std::string& key, const Vec3& fallback,
              const TomlContext& c) {
  return t.contains(key) ? require_vec3(t, key, c) : fallback;
}

std::vector<double> get_doubles(const toml::table& t, const std::string& key,
                                const TomlContext& c) {
  std::vector<double> out;
  const toml::node* n = t.get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) throw_input_error(c, key, "an array of numbers", shown(*n));
  for (const auto& e : *a) {
    auto x = as_number(e);
    if (!x || !std::isfinite(*x)) throw_input_error(c, key, "an array of finite numbers", shown(*n));
    out.push_back(*x);
  }
  return out;
}

const toml::table& require_table(const toml::table& t, const std::string& key,
                                 const TomlContext& c) {
  const toml::table* p = find_table(t, key, c);
  if (!p) throw_input_error(c, key, "a table [" + c.child(key).path + "]", "nothing (missing)");
  return *p;
}

const toml::table* find_table(const toml::table& t, const std::string& key, const TomlContext& c) {
  const toml::node* n = t.get(key);
  if (!n) return nullptr;
  const toml::table* p = n->as_table();
  if (!p) throw_input_error(c, key, "a table", shown(*n));
  return p;
}

std::vector<const toml::table*> get_table_array(const toml::table& t, const std::string& key,
                                                const TomlContext& c) {
  std::vector<const toml::table*> out;
  const toml::node* n = t.get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) throw_input_error(c, key, "an array of tables [[" + key + "]]", shown(*n));
  for (const auto& e : *a) {
    const toml::table* p = e.as_table();
    if (!p) throw_input_error(c, key, "an array of tables [[" + key + "]]", shown(e));
    out.push_back(p);
  }
  return out;
}

void reject_unknown_keys(const toml::table& t, const std::vector<std::string>& known,
                         const TomlContext& c) {
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw_input_error(c, key, fmt::format("one of the known keys ({})", fmt::join(known, ", ")),
                        "an unknown key (a typo?)");
  }
}

toml::table parse_toml_file(const std::string& path) {
  if (!std::filesystem::exists(path))
    throw InputError(fmt::format("{}: file not found", path));
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: TOML syntax error: {}", path, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
}

}  // namespace burden::dem
