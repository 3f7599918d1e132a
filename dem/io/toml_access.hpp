#pragma once
// Reading case-file values with errors that name the file, the key, what was expected and
// what was found. Every module that reads its own section of the case file uses these.
#include <toml++/toml.h>

#include <optional>
#include <string>
#include <vector>

#include "dem/core/types.hpp"

namespace burden::dem {

/// Where a value comes from: the file and the dotted path of its table ("feed", "rods[1]").
struct TomlContext {
  std::string file;
  std::string path;
  TomlContext child(const std::string& key) const {
    return {file, path.empty() ? key : path + "." + key};
  }
  /// "<file>: key '<path.key>': <what>"
  std::string where(const std::string& key) const;
};

[[noreturn]] void throw_input_error(const TomlContext& c, const std::string& key,
                                    const std::string& expected, const std::string& found);

/// "a number in [lo, hi]", or "a finite number >= lo" when hi is unbounded (max or inf).
std::string describe_range(double lo, double hi);

/// A number (integer or float); inf and nan are refused.
double require_double(const toml::table& t, const std::string& key, const TomlContext& c);
double get_double(const toml::table& t, const std::string& key, double fallback,
                  const TomlContext& c);
/// As require_double/get_double, and checks lo <= value <= hi (inclusive).
double require_double_in(const toml::table& t, const std::string& key, double lo, double hi,
                         const TomlContext& c);
double get_double_in(const toml::table& t, const std::string& key, double fallback, double lo,
                     double hi, const TomlContext& c);
long long require_int(const toml::table& t, const std::string& key, const TomlContext& c);
long long get_int(const toml::table& t, const std::string& key, long long fallback,
                  const TomlContext& c);
bool get_bool(const toml::table& t, const std::string& key, bool fallback, const TomlContext& c);
std::string require_string(const toml::table& t, const std::string& key, const TomlContext& c);
std::string get_string(const toml::table& t, const std::string& key, const std::string& fallback,
                       const TomlContext& c);
/// A string that must be one of `valid`; the error lists the valid names.
std::string get_choice(const toml::table& t, const std::string& key, const std::string& fallback,
                       const std::vector<std::string>& valid, const TomlContext& c);
Vec3 require_vec3(const toml::table& t, const std::string& key, const TomlContext& c);
Vec3 get_vec3(const toml::table& t, const std::string& key, const Vec3& fallback,
              const TomlContext& c);
std::vector<double> get_doubles(const toml::table& t, const std::string& key,
                                const TomlContext& c);  // empty if absent
const toml::table& require_table(const toml::table& t, const std::string& key,
                                 const TomlContext& c);
const toml::table* find_table(const toml::table& t, const std::string& key, const TomlContext& c);
/// Array of tables ([[rods]]); empty if absent.
std::vector<const toml::table*> get_table_array(const toml::table& t, const std::string& key,
                                                const TomlContext& c);
/// Refuses keys of `t` not in `known` (a typo must not be silently ignored).
void reject_unknown_keys(const toml::table& t, const std::vector<std::string>& known,
                         const TomlContext& c);

/// Parses a TOML file; a syntax error names the file, line and column.
toml::table parse_toml_file(const std::string& path);

}  // namespace burden::dem
