#include "dem/io/case_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>

namespace burden::dem {

namespace {

constexpr double kUnbounded = std::numeric_limits<double>::max();
constexpr double kDefaultGravityZ_m_per_s2 = -9.81;

// Plausible ranges: generous bounds that no real case reaches but that catch a unit mistake or
// a typed exponent (1e300) before it becomes a run of 0 or 1e300 steps.
constexpr double kMaxEndTime_s = 1e5;        // 28 h of simulated charging; DEM runs minutes
constexpr double kMinTimeStep_s = 1e-9;      // a 1 mm steel sphere's contact lasts ~1e-6 s
constexpr double kMaxTimeStep_s = 1.0;       // the contact check refuses far less already
constexpr double kMaxGravity_m_per_s2 = 1e3; // 100 g per component
constexpr double kMaxSkin_m = 1.0;           // skins are a fraction of a diameter
constexpr double kMaxSpeed_m_per_s = 1e3;    // charged burden moves at a few m/s
constexpr double kMaxDensity_kg_per_m3 = 1e5;  // osmium, the densest element: 22 590
constexpr double kMaxModulus_Pa = 1e13;        // diamond: 1.2e12
constexpr double kMaxStiffness_N_per_m = 1e12; // a linear K_n is 1e3-1e8 in practice

const std::vector<std::string>& simulation_keys() {
  static const std::vector<std::string> k{
      "end_time_s",         "time_step_s",           "gravity_m_per_s2",
      "skin_m",             "threads",               "seed",
      "write_interval_s",   "checkpoint_interval_s", "checkpoint_every_steps",
      "impact_velocity_m_per_s", "domain_min_m",     "domain_max_m"};
  return k;
}

const std::vector<std::string>& material_keys() {
  static const std::vector<std::string> k{
      "name",        "density_kg_per_m3", "youngs_modulus_Pa", "youngs_modulus_reduced",
      "physical_youngs_modulus_Pa", "poisson_ratio", "restitution", "friction",
      "friction_wall", "is_wall"};
  return k;
}

const std::vector<std::string>& contact_keys() {
  static const std::vector<std::string> k{"normal", "tangential", "rolling",
                                          "normal_stiffness_N_per_m",
                                          "tangential_stiffness_ratio",
                                          "tangential_damping_ratio"};
  return k;
}

/// One step of an override path: a key and, for "rods[1]", the array index.
struct PathPart {
  std::string key;
  long long index = -1;
};

std::vector<PathPart> split_path(const std::string& dotted, const std::string& where) {
  std::vector<PathPart> parts;
  std::size_t start = 0;
  while (start <= dotted.size()) {
    const std::size_t dot = dotted.find('.', start);
    std::string piece = dotted.substr(start, dot == std::string::npos ? dot : dot - start);
    PathPart part;
    const std::size_t bracket = piece.find('[');
    if (bracket != std::string::npos) {
      if (piece.back() != ']')
        throw InputError(fmt::format("{}: expected key[index], found '{}'", where, piece));
      const std::string digits = piece.substr(bracket + 1, piece.size() - bracket - 2);
      if (digits.empty() || !std::all_of(digits.begin(), digits.end(), ::isdigit))
        throw InputError(fmt::format("{}: expected a non-negative index in '{}'", where, piece));
      // More digits than a long long holds: no array has that entry (std::stoll would throw
      // std::out_of_range, an internal error instead of bad input).
      if (digits.size() > 18)
        throw InputError(fmt::format("{}: expected the index of an existing entry, found '{}'",
                                     where, piece));
      part.index = std::stoll(digits);
      piece = piece.substr(0, bracket);
    }
    if (piece.empty()) throw InputError(fmt::format("{}: empty key in '{}'", where, dotted));
    part.key = piece;
    parts.push_back(part);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

/// Stores an override's value under `key`: "0.5", "true", "[1, 2, 3]", "\"text\"" parse as
/// TOML; anything else (a bare word such as hertz) is taken as a string.
void assign_override_value(toml::table& node, const std::string& key, const std::string& text) {
  try {
    const toml::table t = toml::parse("v = " + text);
    if (const toml::node* n = t.get("v")) {
      n->visit([&](const auto& x) { node.insert_or_assign(key, x); });
      return;
    }
  } catch (const toml::parse_error&) {
  }
  node.insert_or_assign(key, text);
}

SimulationSettings simulation_from_toml(const toml::table& s, const TomlContext& c,
                                        RunSettings& run) {
  reject_unknown_keys(s, simulation_keys(), c);
  SimulationSettings out;
  run.end_time_s = require_double_in(s, "end_time_s", 0.0, kMaxEndTime_s, c);
  if (!(run.end_time_s > 0)) throw_input_error(c, "end_time_s", "a time > 0 s", "0");
  out.time_step_s = get_double_in(s, "time_step_s", 0.0, 0.0, kMaxTimeStep_s, c);
  if (out.time_step_s != 0.0 && out.time_step_s < kMinTimeStep_s)
    throw_input_error(c, "time_step_s",
                      fmt::format("0 (automatic) or a step in [{:g}, {:g}] s", kMinTimeStep_s,
                                  kMaxTimeStep_s),
                      fmt::format("{:g} s", out.time_step_s));
  out.gravity_m_per_s2 =
      get_vec3(s, "gravity_m_per_s2", Vec3(0, 0, kDefaultGravityZ_m_per_s2), c);
  if (!(out.gravity_m_per_s2.cwiseAbs().maxCoeff() <= kMaxGravity_m_per_s2))
    throw_input_error(c, "gravity_m_per_s2",
                      fmt::format("components within +-{:g} m/s^2", kMaxGravity_m_per_s2),
                      fmt::format("[{}, {}, {}]", out.gravity_m_per_s2.x(),
                                  out.gravity_m_per_s2.y(), out.gravity_m_per_s2.z()));
  out.skin_m = get_double_in(s, "skin_m", 0.0, 0.0, kMaxSkin_m, c);
  const long long threads = get_int(s, "threads", 0, c);
  if (threads < 0)
    throw_input_error(c, "threads", "an integer >= 0 (0: all cores)", std::to_string(threads));
  out.threads = static_cast<int>(threads);
  out.impact_velocity_m_per_s =
      get_double_in(s, "impact_velocity_m_per_s", out.impact_velocity_m_per_s, 0.0, kMaxSpeed_m_per_s, c);
  const long long seed = get_int(s, "seed", 1, c);
  if (seed < 0) throw_input_error(c, "seed", "an integer >= 0", std::to_string(seed));
  run.seed = static_cast<std::uint64_t>(seed);
  run.write_interval_s = get_double_in(s, "write_interval_s", 0.0, 0.0, kMaxEndTime_s, c);
  run.checkpoint_interval_s =
      get_double_in(s, "checkpoint_interval_s", 0.0, 0.0, kMaxEndTime_s, c);
  const long long every = get_int(s, "checkpoint_every_steps", 0, c);
  if (every < 0)
    throw_input_error(c, "checkpoint_every_steps", "an integer >= 0", std::to_string(every));
  run.checkpoint_every_steps = static_cast<std::uint64_t>(every);
  const bool has_min = s.contains("domain_min_m"), has_max = s.contains("domain_max_m");
  if (has_min != has_max)
    throw_input_error(c, has_min ? "domain_max_m" : "domain_min_m",
                      "domain_min_m and domain_max_m given together", "only one of them");
  if (has_min) {
    run.has_domain = true;
    run.domain_min_m = require_vec3(s, "domain_min_m", c);
    run.domain_max_m = require_vec3(s, "domain_max_m", c);
    if (!(run.domain_min_m.array() < run.domain_max_m.array()).all())
      throw_input_error(c, "domain_max_m", "every component > domain_min_m's",
                        fmt::format("[{}, {}, {}]", run.domain_max_m.x(), run.domain_max_m.y(),
                                    run.domain_max_m.z()));
  }
  return out;
}

/// A reduced modulus sets the stiffness only; eq. (6)'s contact radius needs the real one.
void read_physical_modulus(const toml::table& t, const TomlContext& c, Material& m) {
  const char* key = "physical_youngs_modulus_Pa";
  if (!m.youngs_modulus_reduced) {
    if (t.contains(key))
      throw_input_error(c, key,
                        "no such key while youngs_modulus_reduced = false (youngs_modulus_Pa is "
                        "then the physical modulus): remove it, or set youngs_modulus_reduced = "
                        "true",
                        "the key");
    return;
  }
  if (!t.contains(key))
    throw_input_error(c, key,
                      "the physical (unreduced) Young's modulus in Pa, required with "
                      "youngs_modulus_reduced = true because eq. (6)'s contact radius comes "
                      "from it (the report's sinter: physical_youngs_modulus_Pa = 3.5e9)",
                      "nothing (the key is missing)");
  m.physical_youngs_modulus_Pa = require_double_in(t, key, 0.0, kUnbounded, c);
  if (!(m.physical_youngs_modulus_Pa > 0)) throw_input_error(c, key, "a modulus > 0 Pa", "0");
}

}  // namespace

const std::vector<std::string>& known_case_sections() {
  static const std::vector<std::string> k{
      "simulation", "materials", "contact", "walls",  "pour",    "feed",     "furnace",
      "chute",      "charging",  "rods",    "instruments", "outlet", "landing", "coupling"};
  return k;
}

std::filesystem::path CaseFile::resolve(const std::string& path) const {
  const std::filesystem::path p(path);
  return p.is_absolute() ? p : directory / p;
}

std::filesystem::path case_file_path(const std::string& path) {
  const std::filesystem::path p(path);
  if (std::filesystem::is_directory(p)) return p / "case.toml";
  return p;
}

Material material_from_toml(const toml::table& t, const TomlContext& c) {
  reject_unknown_keys(t, material_keys(), c);
  Material m;
  m.name = require_string(t, "name", c);
  m.is_wall = get_bool(t, "is_wall", false, c);
  if (m.is_wall)
    m.density_kg_per_m3 =
        get_double_in(t, "density_kg_per_m3", 0.0, 0.0, kMaxDensity_kg_per_m3, c);
  else
    m.density_kg_per_m3 =
        require_double_in(t, "density_kg_per_m3", 0.0, kMaxDensity_kg_per_m3, c);
  if (!m.is_wall && !(m.density_kg_per_m3 > 0))
    throw_input_error(c, "density_kg_per_m3", "a density > 0 kg/m^3", "0");
  m.youngs_modulus_Pa = require_double_in(t, "youngs_modulus_Pa", 0.0, kMaxModulus_Pa, c);
  if (!(m.youngs_modulus_Pa > 0))
    throw_input_error(c, "youngs_modulus_Pa", "a modulus > 0 Pa", "0");
  // A softened modulus buys a larger time step but changes the physics: the case must say it.
  if (!m.is_wall && !t.contains("youngs_modulus_reduced"))
    throw_input_error(c, "youngs_modulus_reduced",
                      "true or false, stating whether youngs_modulus_Pa is a reduced (softened) "
                      "modulus (the report's sinter: 3.5e9 Pa, not reduced)",
                      "nothing (the key is missing)");
  m.youngs_modulus_reduced = get_bool(t, "youngs_modulus_reduced", false, c);
  read_physical_modulus(t, c, m);
  m.poisson_ratio = get_double_in(t, "poisson_ratio", m.poisson_ratio, -1.0, 0.5, c);
  if (!(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5))
    throw_input_error(c, "poisson_ratio", "a ratio in (-1, 0.5)", fmt::format("{}", m.poisson_ratio));
  m.restitution = get_double_in(t, "restitution", m.restitution, 0.0, 1.0, c);
  if (!(m.restitution > 0))
    throw_input_error(c, "restitution", "a coefficient in (0, 1]", "0");
  m.friction = get_double_in(t, "friction", m.friction, 0.0, kUnbounded, c);
  m.friction_wall = get_double_in(t, "friction_wall", m.friction_wall, 0.0, kUnbounded, c);
  return m;
}

ContactSettings contact_from_toml(const toml::table* t, const TomlContext& c) {
  ContactSettings s;
  if (!t) return s;
  reject_unknown_keys(*t, contact_keys(), c);
  s.normal = get_string(*t, "normal", s.normal, c);
  s.tangential = get_string(*t, "tangential", s.tangential, c);
  s.rolling = get_string(*t, "rolling", s.rolling, c);
  s.normal_stiffness_N_per_m =
      get_double_in(*t, "normal_stiffness_N_per_m", s.normal_stiffness_N_per_m, 0.0,
                    kMaxStiffness_N_per_m, c);
  s.tangential_stiffness_ratio =
      get_double(*t, "tangential_stiffness_ratio", s.tangential_stiffness_ratio, c);
  s.tangential_damping_ratio =
      get_double(*t, "tangential_damping_ratio", s.tangential_damping_ratio, c);
  s.validate(c.file);
  if (s.normal == "linear" && !(s.normal_stiffness_N_per_m > 0))
    throw_input_error(c, "normal_stiffness_N_per_m",
                      "a stiffness > 0 N/m (the linear normal model has a constant K_n)",
                      fmt::format("{}", s.normal_stiffness_N_per_m));
  return s;
}

void apply_override(toml::table& t, const std::string& assignment, const std::string& file) {
  const std::string where = fmt::format("{}: --set '{}'", file, assignment);
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(fmt::format("{}: expected key=value (e.g. simulation.end_time_s=0.5)", where));
  const auto parts = split_path(assignment.substr(0, eq), where);
  toml::table* node = &t;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const PathPart& part = parts[k];
    const bool last = k + 1 == parts.size();
    if (part.index >= 0) {
      toml::array* a = node->get_as<toml::array>(part.key);
      if (!a || part.index >= static_cast<long long>(a->size()))
        throw InputError(fmt::format("{}: '{}' has no entry [{}] ({} entries)", where, part.key,
                                     part.index, a ? a->size() : 0));
      toml::node* e = a->get(static_cast<std::size_t>(part.index));
      if (last)
        throw InputError(fmt::format("{}: cannot replace a whole array entry; set one of its keys",
                                     where));
      node = e->as_table();
      if (!node) throw InputError(fmt::format("{}: '{}' is not an array of tables", where, part.key));
      continue;
    }
    if (last) {
      assign_override_value(*node, part.key, assignment.substr(eq + 1));
      return;
    }
    if (!node->contains(part.key)) node->insert(part.key, toml::table{});
    toml::table* next = node->get_as<toml::table>(part.key);
    if (!next) throw InputError(fmt::format("{}: '{}' is not a table", where, part.key));
    node = next;
  }
}

CaseFile read_case(const std::string& path, const std::vector<std::string>& overrides) {
  CaseFile cf;
  cf.file = case_file_path(path);
  cf.directory = cf.file.has_parent_path() ? cf.file.parent_path() : std::filesystem::path(".");
  cf.table = parse_toml_file(cf.file.string());
  cf.overrides = overrides;
  for (const auto& o : overrides) apply_override(cf.table, o, cf.file.string());
  const TomlContext root = cf.context();
  for (const auto& [k, v] : cf.table) {
    const std::string key(k.str());
    const auto& known = known_case_sections();
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw InputError(fmt::format("{}: unknown top-level section '{}'; known sections: {}",
                                   cf.file.string(), key, fmt::join(known, ", ")));
  }
  cf.simulation = simulation_from_toml(require_table(cf.table, "simulation", root),
                                       root.child("simulation"), cf.run);
  const auto mats = get_table_array(cf.table, "materials", root);
  if (mats.empty())
    throw_input_error(root, "materials", "at least one [[materials]] table", "none");
  for (std::size_t i = 0; i < mats.size(); ++i) {
    const TomlContext c = root.child(fmt::format("materials[{}]", i));
    const Material m = material_from_toml(*mats[i], c);
    if (cf.materials.find(m.name) >= 0)
      throw_input_error(c, "name", "a material name not used before", fmt::format("'{}'", m.name));
    try {
      cf.materials.add(m);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{}: {}", c.where("name"), e.what()));
    }
  }
  cf.simulation.contact = contact_from_toml(find_table(cf.table, "contact", root),
                                            root.child("contact"));
  return cf;
}

}  // namespace burden::dem
