#include "dem/feed/mass_flow_feeder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "dem/simulation/simulation.hpp"

namespace burden::dem {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
[[noreturn]] void refuse(const std::string& key, const std::string& expected, double found) {
  throw InputError(fmt::format("feeder: key 'feed.{}': expected {}, found {}", key, expected, found));
}
}  // namespace

FeederSettings FeederSettings::from_toml(const toml::table& t, const TomlContext& c) {
  reject_unknown_keys(t,
                      {"mass_flow_kg_per_s", "t_start_s", "t_end_s", "total_mass_kg", "region",
                       "initial_speed_m_per_s", "drop_height_m", "transverse_jitter_m_per_s",
                       "insert_every_steps", "max_attempts", "material", "seed", "sizes",
                       "size_schedule", "rolling_friction"},
                      c);
  FeederSettings s;
  s.mass_flow_kg_per_s = require_double_in(t, "mass_flow_kg_per_s", 0.0, kInf, c);
  if (!(s.mass_flow_kg_per_s > 0.0))
    throw_input_error(c, "mass_flow_kg_per_s", "a number > 0", "0");
  s.t_start_s = get_double(t, "t_start_s", 0.0, c);
  s.t_end_s = get_double(t, "t_end_s", kInf, c);
  if (!(s.t_end_s > s.t_start_s))
    throw_input_error(c, "t_end_s", fmt::format("a time > t_start_s = {}", s.t_start_s),
                      fmt::format("{}", s.t_end_s));
  s.total_mass_kg = get_double(t, "total_mass_kg", kInf, c);
  if (!(s.total_mass_kg > 0.0))
    throw_input_error(c, "total_mass_kg", "a number > 0", fmt::format("{}", s.total_mass_kg));
  s.initial_speed_m_per_s = get_double_in(t, "initial_speed_m_per_s", 0.0, 0.0, kInf, c);
  s.drop_height_m = get_double_in(t, "drop_height_m", 0.0, 0.0, kInf, c);
  s.transverse_jitter_m_per_s = get_double_in(t, "transverse_jitter_m_per_s", 0.0, 0.0, kInf, c);
  s.insert_every_steps = static_cast<int>(get_int(t, "insert_every_steps", 10, c));
  if (s.insert_every_steps < 1)
    throw_input_error(c, "insert_every_steps", "an integer >= 1",
                      fmt::format("{}", s.insert_every_steps));
  s.max_attempts = static_cast<int>(get_int(t, "max_attempts", 100, c));
  if (s.max_attempts < 1)
    throw_input_error(c, "max_attempts", "an integer >= 1", fmt::format("{}", s.max_attempts));
  const long long seed = get_int(t, "seed", 1, c);
  if (seed < 0) throw_input_error(c, "seed", "an integer >= 0", fmt::format("{}", seed));
  s.seed = static_cast<std::uint64_t>(seed);
  s.material_name = require_string(t, "material", c);

  const TomlContext cr = c.child("region");
  const toml::table& r = require_table(t, "region", c);
  reject_unknown_keys(r, {"centre_m", "radius_m", "normal", "height_range_m"}, cr);
  s.region.centre_m = require_vec3(r, "centre_m", cr);
  s.region.radius_m = require_double(r, "radius_m", cr);
  if (!(s.region.radius_m > 0.0))
    throw_input_error(cr, "radius_m", "a number > 0", fmt::format("{}", s.region.radius_m));
  const Vec3 n = get_vec3(r, "normal", Vec3(0, 0, -1), cr);
  if (!(n.norm() > 0.0)) throw_input_error(cr, "normal", "a non-zero vector", "[0, 0, 0]");
  s.region.normal = n.normalized();
  const std::vector<double> h = get_doubles(r, "height_range_m", cr);
  if (h.size() != 2 || !(h[1] >= h[0]))
    throw_input_error(cr, "height_range_m", "[min, max] with max >= min (metres along normal)",
                      fmt::format("[{}]", fmt::join(h, ", ")));
  s.region.height_min_m = h[0];
  s.region.height_max_m = h[1];

  s.sizes = SizeSchedule::from_toml(t, c);
  if (!(s.region.radius_m > 0.5 * s.sizes.max_diameter_m()))
    throw_input_error(cr, "radius_m",
                      fmt::format("a radius > the largest particle radius {} m",
                                  0.5 * s.sizes.max_diameter_m()),
                      fmt::format("{}", s.region.radius_m));
  if (const toml::table* rf = find_table(t, "rolling_friction", c))
    s.rolling_friction = RollingFrictionDistribution::from_toml(*rf, c.child("rolling_friction"));
  return s;
}

void FeederSettings::resolve_material(const MaterialTable& materials, const TomlContext& c) {
  const int m = materials.find(material_name);
  if (m < 0) {
    std::vector<std::string> names;
    for (std::size_t k = 0; k < materials.size(); ++k) names.push_back(materials[k].name);
    throw_input_error(c, "material", fmt::format("one of the materials ({})", fmt::join(names, ", ")),
                      fmt::format("'{}'", material_name));
  }
  if (materials[m].is_wall)
    throw_input_error(c, "material", "a particle material", fmt::format("wall material '{}'", material_name));
  material = m;
  density_kg_per_m3 = materials[m].density_kg_per_m3;
}

MassFlowFeeder::MassFlowFeeder(FeederSettings settings) : s_(std::move(settings)), rng_(s_.seed) {
  if (!(s_.mass_flow_kg_per_s > 0.0)) refuse("mass_flow_kg_per_s", "a number > 0", s_.mass_flow_kg_per_s);
  if (!(s_.t_end_s > s_.t_start_s)) refuse("t_end_s", "a time > t_start_s", s_.t_end_s);
  if (!(s_.total_mass_kg > 0.0)) refuse("total_mass_kg", "a number > 0", s_.total_mass_kg);
  if (s_.sizes.empty())
    throw InputError("feeder: key 'feed.sizes': expected a size distribution, found none");
  if (s_.material < 0 || !(s_.density_kg_per_m3 > 0.0))
    throw InputError(fmt::format("feeder: key 'feed.material': material '{}' not resolved to a "
                                 "particle material with a density", s_.material_name));
  if (!(s_.region.radius_m > 0.5 * s_.sizes.max_diameter_m()))
    refuse("region.radius_m", "a radius > the largest particle radius", s_.region.radius_m);
  if (!(s_.region.height_max_m >= s_.region.height_min_m))
    refuse("region.height_range_m", "max >= min", s_.region.height_max_m);
  if (!(std::abs(s_.region.normal.norm() - 1.0) < 1e-9))
    refuse("region.normal", "a unit vector", s_.region.normal.norm());
  if (s_.insert_every_steps < 1) refuse("insert_every_steps", "an integer >= 1", s_.insert_every_steps);
  if (s_.max_attempts < 1) refuse("max_attempts", "an integer >= 1", s_.max_attempts);
}

void MassFlowFeeder::attach(Simulation& sim) {
  const auto every = static_cast<std::uint64_t>(s_.insert_every_steps);
  sim.add_pre_step(
      [this, every](Simulation& s) {
        if (s.step_count() % every != 0) return;
        // Through the simulation: on MPI ranks the particles near the region are gathered
        // from every rank first, so the placement is the one of one process (docs/parallel.md).
        const double max_new_radius = 0.5 * s_.sizes.max_diameter_m();
        const double t = s.time(), g = s.settings().gravity_m_per_s2.norm();
        s.insert_particles(
            [this, max_new_radius](const ParticleStore& p, std::size_t i) {
              return may_touch_region(s_.region, p.x[i], p.radius[i], max_new_radius);
            },
            [this, t, g](ParticleStore& p) { insert(p, t, g); });
      },
      [every](const Simulation& s) { return every - s.step_count() % every; });
}

double MassFlowFeeder::target_mass_kg(double t_s) const {
  const double t = std::min(t_s, s_.t_end_s) - s_.t_start_s;
  if (t <= 0.0) return 0.0;
  return std::min(s_.mass_flow_kg_per_s * t, s_.total_mass_kg);
}

double MassFlowFeeder::entry_speed_m_per_s(double g_m_per_s2) const {
  return std::sqrt(s_.initial_speed_m_per_s * s_.initial_speed_m_per_s +
                   2.0 * g_m_per_s2 * s_.drop_height_m);
}

MassFlowFeeder::Pending MassFlowFeeder::draw(double t_s) {
  if (current_sizes_.empty()) current_sizes_ = s_.sizes.at(t_s);
  const double r = 0.5 * current_sizes_.sample_diameter_m(rng_);
  const double alpha = s_.rolling_friction.sample(rng_);
  return {r, s_.density_kg_per_m3 * 4.0 / 3.0 * kPi * r * r * r, alpha};
}

std::size_t MassFlowFeeder::insert(ParticleStore& p, double t_s, double g_m_per_s2) {
  const double target = target_mass_kg(t_s);
  if (s_.sizes.knots() > 1 || current_sizes_.empty()) current_sizes_ = s_.sizes.at(t_s);
  if (!pending_) pending_ = draw(t_s);
  std::size_t added = 0;
  if (inserted_.value() + 0.5 * pending_->mass_kg <= target) {
    RegionOccupancy occupancy(s_.region, p, 0.5 * s_.sizes.max_diameter_m());
    const double speed = entry_speed_m_per_s(g_m_per_s2);
    const Vec3& n = s_.region.normal;
    const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    const Vec3 e1 = n.cross(helper).normalized(), e2 = n.cross(e1);
    while (inserted_.value() + 0.5 * pending_->mass_kg <= target) {
      NewParticle np;
      if (!occupancy.place(pending_->radius_m, s_.max_attempts, rng_, np.position)) {
        ++failed_placements_;  // the region is full for now: the particle waits, its mass is owed
        break;
      }
      np.velocity = speed * n;
      if (s_.transverse_jitter_m_per_s > 0.0) {
        const double v = s_.transverse_jitter_m_per_s * rng_.uniform01();
        const double phi = 2.0 * kPi * rng_.uniform01();
        np.velocity += v * (std::cos(phi) * e1 + std::sin(phi) * e2);
      }
      np.radius_m = pending_->radius_m;
      np.material = s_.material;
      np.rolling_friction = pending_->alpha;
      np.density_kg_per_m3 = s_.density_kg_per_m3;
      p.add(np);
      inserted_.add(p.mass.back());  // the particle's own mass: the ledger balances exactly
      ++inserted_count_;
      ++added;
      pending_ = draw(t_s);
    }
  }
  deficit_kg_ = std::max(0.0, target - inserted_.value());
  max_deficit_kg_ = std::max(max_deficit_kg_, deficit_kg_);
  return added;
}

void MassFlowFeeder::save_state(StateWriter& w) const {
  rng_.save(w);
  w.pod(static_cast<std::uint8_t>(pending_.has_value()));
  if (pending_) w.pod(*pending_);
  inserted_.save(w);
  w.pod(static_cast<std::uint64_t>(inserted_count_));
  w.pod(static_cast<std::uint64_t>(failed_placements_));
  w.pod(deficit_kg_);
  w.pod(max_deficit_kg_);
}

void MassFlowFeeder::load_state(StateReader& r) {
  rng_.load(r);
  pending_.reset();
  if (r.pod<std::uint8_t>() != 0) pending_ = r.pod<Pending>();
  inserted_.load(r);
  inserted_count_ = r.pod<std::uint64_t>();
  failed_placements_ = r.pod<std::uint64_t>();
  r.pod(deficit_kg_);
  r.pod(max_deficit_kg_);
}

}  // namespace burden::dem
