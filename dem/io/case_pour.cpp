#include "dem/io/case_pour.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "dem/simulation/simulation.hpp"

namespace burden::dem {

namespace {
constexpr double kUnbounded = std::numeric_limits<double>::max();
constexpr int kDefaultMaxAttempts = 100;
}  // namespace

double PourSettings::expected_count() const {
  if (count > 0) return static_cast<double>(count);
  return mass_kg / sizes.mean_particle_mass_kg(density_kg_per_m3);
}

bool read_pour(const CaseFile& cf, PourSettings& s) {
  const TomlContext root = cf.context();
  const toml::table* t = find_table(cf.table, "pour", root);
  if (!t) return false;
  const TomlContext c = root.child("pour");
  reject_unknown_keys(*t, {"material", "count", "mass_kg", "rate_per_s", "mass_rate_kg_per_s",
                           "start_time_s", "velocity_m_per_s", "max_attempts", "insert_every_steps", "region",
                           "sizes", "rolling_friction"}, c);
  const std::string material = require_string(*t, "material", c);
  s.material = cf.materials.find(material);
  if (s.material < 0)
    throw_input_error(c, "material", "the name of one of the [[materials]]",
                      fmt::format("'{}'", material));
  const Material& m = cf.materials[s.material];
  if (m.is_wall)
    throw_input_error(c, "material", "a particle material (is_wall = false)",
                      fmt::format("wall material '{}'", material));
  s.density_kg_per_m3 = m.density_kg_per_m3;

  const bool has_count = t->contains("count"), has_mass = t->contains("mass_kg");
  if (has_count == has_mass)
    throw_input_error(c, "count", "exactly one of 'count' and 'mass_kg'",
                      has_count ? "both" : "neither");
  if (has_count) {
    const long long n = require_int(*t, "count", c);
    if (n <= 0) throw_input_error(c, "count", "an integer > 0", std::to_string(n));
    s.count = static_cast<std::uint64_t>(n);
  } else {
    s.mass_kg = require_double_in(*t, "mass_kg", 0.0, kUnbounded, c);
    if (!(s.mass_kg > 0)) throw_input_error(c, "mass_kg", "a mass > 0 kg", "0");
  }
  if (t->contains("rate_per_s") && t->contains("mass_rate_kg_per_s"))
    throw_input_error(c, "rate_per_s", "at most one of 'rate_per_s' and 'mass_rate_kg_per_s'",
                      "both");
  s.rate_per_s = get_double_in(*t, "rate_per_s", 0.0, 0.0, kUnbounded, c);
  s.mass_rate_kg_per_s = get_double_in(*t, "mass_rate_kg_per_s", 0.0, 0.0, kUnbounded, c);
  s.start_time_s = get_double_in(*t, "start_time_s", 0.0, 0.0, kUnbounded, c);
  s.velocity_m_per_s = get_vec3(*t, "velocity_m_per_s", Vec3::Zero(), c);
  const long long attempts = get_int(*t, "max_attempts", kDefaultMaxAttempts, c);
  if (attempts <= 0)
    throw_input_error(c, "max_attempts", "an integer > 0", std::to_string(attempts));
  s.max_attempts = static_cast<int>(attempts);
  const long long every = get_int(*t, "insert_every_steps", 1, c);
  if (every <= 0 || every > 1000000000)
    throw_input_error(c, "insert_every_steps", "an integer in [1, 1e9]", std::to_string(every));
  s.insert_every_steps = static_cast<int>(every);

  const TomlContext rc = c.child("region");
  const toml::table& r = require_table(*t, "region", c);
  reject_unknown_keys(r, {"centre_m", "radius_m", "normal", "height_min_m", "height_max_m"}, rc);
  s.region.centre_m = require_vec3(r, "centre_m", rc);
  s.region.radius_m = require_double_in(r, "radius_m", 0.0, kUnbounded, rc);
  if (!(s.region.radius_m > 0)) throw_input_error(rc, "radius_m", "a radius > 0 m", "0");
  const Vec3 n = get_vec3(r, "normal", Vec3(0, 0, -1), rc);
  if (!(n.norm() > 0)) throw_input_error(rc, "normal", "a non-zero direction", "[0, 0, 0]");
  s.region.normal = n.normalized();
  s.region.height_min_m = get_double(r, "height_min_m", 0.0, rc);
  s.region.height_max_m = require_double(r, "height_max_m", rc);
  if (!(s.region.height_max_m > s.region.height_min_m))
    throw_input_error(rc, "height_max_m", "a height > height_min_m",
                      fmt::format("{}", s.region.height_max_m));

  s.sizes = SizeDistribution::from_toml(require_table(*t, "sizes", c), c.child("sizes"));
  if (s.sizes.max_diameter_m() > 2.0 * s.region.radius_m)
    throw_input_error(c, "sizes", "particles that fit in the region (diameter <= 2 radius_m)",
                      fmt::format("a largest diameter of {} m", s.sizes.max_diameter_m()));
  if (const toml::table* rf = find_table(*t, "rolling_friction", c))
    s.rolling_friction = RollingFrictionDistribution::from_toml(*rf, c.child("rolling_friction"));
  return true;
}

Pour::Pour(PourSettings s, std::uint64_t seed) : s_(std::move(s)), rng_(seed) {}

void Pour::attach(Simulation& sim) {
  // Each batch gathers the particles near the region (one pass over the store), so batching
  // saves that pass in the steps between; the rate decides the mass, not the batch size.
  const auto every = static_cast<std::uint64_t>(s_.insert_every_steps);
  sim.add_pre_step(
      [this, every](Simulation& sm) {
        if (sm.step_count() % every != 0) return;
        const double max_new_radius = 0.5 * s_.sizes.max_diameter_m();
        const double t = sm.time();
        sm.insert_particles(
            [this, max_new_radius](const ParticleStore& p, std::size_t i) {
              return may_touch_region(s_.region, p.x[i], p.radius[i], max_new_radius);
            },
            [this, t](ParticleStore& p) { insert_due(p, t); });
      },
      [every](const Simulation& sm) { return every - sm.step_count() % every; });
}

bool Pour::finished() const {
  return s_.count > 0 ? inserted_ >= s_.count : inserted_mass_.value() >= s_.mass_kg;
}

void Pour::insert_due(ParticleStore& p, double t_s) {
  if (finished() || t_s < s_.start_time_s) return;
  const double elapsed = t_s - s_.start_time_s;
  // What is due by now: everything at once without a rate, else rate x elapsed time.
  auto due = [&]() {
    if (finished()) return false;
    if (s_.rate_per_s > 0) return static_cast<double>(inserted_) < s_.rate_per_s * elapsed + 1.0;
    if (s_.mass_rate_kg_per_s > 0) return inserted_mass_.value() < s_.mass_rate_kg_per_s * elapsed;
    return true;
  };
  if (!due()) return;
  RegionOccupancy occupancy(s_.region, p, 0.5 * s_.sizes.max_diameter_m());
  while (due()) {
    if (pending_radius_m_ == 0.0) {
      pending_radius_m_ = 0.5 * s_.sizes.sample_diameter_m(rng_);
      pending_alpha_ = s_.rolling_friction.sample(rng_);
    }
    Vec3 centre;
    if (!occupancy.place(pending_radius_m_, s_.max_attempts, rng_, centre)) return;  // full
    NewParticle np;
    np.position = centre;
    np.velocity = s_.velocity_m_per_s;
    np.radius_m = pending_radius_m_;
    np.material = s_.material;
    np.rolling_friction = pending_alpha_;
    np.density_kg_per_m3 = s_.density_kg_per_m3;
    p.add(np);
    inserted_mass_.add(p.mass.back());
    ++inserted_;
    pending_radius_m_ = 0.0;
  }
}

void Pour::save_state(StateWriter& w) const {
  rng_.save(w);
  w.pod(inserted_);
  inserted_mass_.save(w);
  w.pod(pending_radius_m_);
  w.pod(pending_alpha_);
}

void Pour::load_state(StateReader& r) {
  rng_.load(r);
  r.pod(inserted_);
  inserted_mass_.load(r);
  r.pod(pending_radius_m_);
  r.pod(pending_alpha_);
}

}  // namespace burden::dem
