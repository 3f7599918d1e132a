#include "dem/liggghts/liggghts_feed.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace burden::dem::liggghts {

namespace {

constexpr double kPourBatchInterval_s = 0.01;     // a [pour] batch every 10 ms of simulated time
constexpr double kMaxBatchVolumeFraction = 0.1;   // ... filling at most 10 % of the region

bool is_prime(std::uint64_t n) {
  if (n < 2) return false;
  for (std::uint64_t d = 2; d * d <= n; ++d)
    if (n % d == 0) return false;
  return true;
}

/// The LIGGGHTS cylinder: axis letter, the two other coordinates, and the axial range that
/// holds every centre burden could place (offsets height_min..max along the normal), widened
/// by the largest radius because LIGGGHTS keeps the whole sphere inside (all_in yes).
struct CylinderRegion {
  int axis = 2;
  double c1 = 0, c2 = 0, radius = 0, lo = 0, hi = 0;
};

CylinderRegion cylinder_region(const ParticleSource& s) {
  const InsertionRegion& r = s.region;
  int axis = -1;
  for (int k = 0; k < 3; ++k)
    if (std::abs(std::abs(r.normal[k]) - 1.0) < 1e-12) axis = k;
  if (axis < 0)
    throw_input_error(s.where.child("region"), "normal",
                      "an insertion cylinder along x, y or z (LIGGGHTS' cylinder regions are "
                      "axis-aligned)",
                      fmt::format("[{:g}, {:g}, {:g}]", r.normal.x(), r.normal.y(), r.normal.z()));
  CylinderRegion c;
  c.axis = axis;
  c.c1 = r.centre_m[axis == 0 ? 1 : 0];
  c.c2 = r.centre_m[axis == 2 ? 1 : 2];
  c.radius = r.radius_m;
  const double a = r.centre_m[axis] + r.height_min_m * r.normal[axis];
  const double b = r.centre_m[axis] + r.height_max_m * r.normal[axis];
  const double r_max = 0.5 * s.sizes.max_diameter_m();
  c.lo = std::min(a, b) - r_max;
  c.hi = std::max(a, b) + r_max;
  return c;
}

double mean_particle_volume_m3(const SizeDistribution& d) {
  double v = 0.0;
  for (std::size_t k = 0; k < d.size(); ++k)
    v += d.number_fraction(k) * kPi / 6.0 * std::pow(d.diameter_m(k), 3);
  return v;
}

/// Steps between batches for a source without its own setting.
int chosen_insert_every(const ParticleSource& s, const CylinderRegion& c, double dt) {
  const double volume_rate = s.mass_rate_kg_per_s > 0
                                 ? s.mass_rate_kg_per_s / s.density_kg_per_m3
                                 : s.rate_per_s * mean_particle_volume_m3(s.sizes);
  const double region_volume = kPi * c.radius * c.radius * (c.hi - c.lo);
  int n = std::max(1, static_cast<int>(std::lround(kPourBatchInterval_s / dt)));
  while (n > 1 && volume_rate * n * dt > kMaxBatchVolumeFraction * region_volume) n /= 2;
  return n;
}

}  // namespace

std::uint64_t prime_seed(std::uint64_t seed, std::uint64_t salt) {
  std::uint64_t n = 10007 + (seed * 2654435761ULL + salt * 40503ULL) % 2000000000ULL;
  while (!is_prime(n)) ++n;
  return n;
}

FeedDeck feed_deck(const ParticleSource& s, const std::vector<int>& types, double dt,
                   std::uint64_t seed) {
  FeedDeck d;
  const CylinderRegion c = cylinder_region(s);
  const char* axis = c.axis == 0 ? "x" : c.axis == 1 ? "y" : "z";
  std::string dist;
  for (std::size_t k = 0; k < types.size(); ++k) {
    d.commands.push_back(fmt::format(
        "fix pt{} all particletemplate/sphere {} atom_type {} density constant {:.9g} radius "
        "constant {:.9g}",
        types[k], prime_seed(seed, 100 + types[k]), types[k], s.density_kg_per_m3,
        0.5 * s.sizes.diameter_m(k)));
    dist += fmt::format(" pt{} {:.9g}", types[k], s.sizes.mass_fraction(k));
  }
  const std::string pdd = "pdd_" + s.name, region = "ins_" + s.name;
  d.commands.push_back(fmt::format("fix {} all particledistribution/discrete {} {}{}", pdd,
                                   prime_seed(seed, 1), types.size(), dist));
  d.commands.push_back(fmt::format("region {} cylinder {} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} units box",
                                   region, axis, c.c1, c.c2, c.radius, c.lo, c.hi));
  const Vec3& v = s.velocity_m_per_s;
  // LIGGGHTS parses the keywords of every insertion fix first, then its own (region ...).
  const std::string base = fmt::format(
      "seed {} distributiontemplate {} maxattempt {}", prime_seed(seed, 2), pdd, s.max_attempts);
  const std::string placement = fmt::format(
      "overlapcheck yes all_in yes vel constant {:.9g} {:.9g} {:.9g}", v.x(), v.y(), v.z());
  const std::string amount = s.total_count > 0 ? fmt::format("nparticles {}", s.total_count)
                             : std::isfinite(s.total_mass_kg) ? fmt::format("mass {:.9g}", s.total_mass_kg)
                                                              : std::string("nparticles INF");
  const long long start_step = std::llround(s.start_time_s / dt);
  const std::string start = start_step > 0 ? fmt::format(" start {}", start_step) : "";
  if (s.mass_rate_kg_per_s > 0 || s.rate_per_s > 0) {
    const int every = s.insert_every_steps > 0 ? s.insert_every_steps : chosen_insert_every(s, c, dt);
    const std::string rate = s.mass_rate_kg_per_s > 0
                                 ? fmt::format("massrate {:.9g}", s.mass_rate_kg_per_s)
                                 : fmt::format("particlerate {:.9g}", s.rate_per_s);
    d.commands.push_back(fmt::format(
        "fix {} all insert/rate/region {} {} {} insert_every {}{} {} region {} ntry_mc 10000",
        region, base, amount, rate, every, start, placement, region));
    if (s.insert_every_steps <= 0)
      d.notes.push_back(fmt::format(
          "[{}] inserts in every step in burden; here a batch every {} steps ({:g} s; a batch "
          "fills at most {:g} % of the region).",
          s.name, every, every * dt, 100 * kMaxBatchVolumeFraction));
  } else {
    const std::string in_region = s.total_count > 0
                                      ? fmt::format("particles_in_region {}", s.total_count)
                                      : fmt::format("mass_in_region {:.9g}", s.total_mass_kg);
    d.commands.push_back(fmt::format(
        "fix {} all insert/pack {} insert_every once{} {} region {} {} ntry_mc 10000", region,
        base, start, placement, region, in_region));
  }
  d.notes.push_back(fmt::format(
      "[{}] region: LIGGGHTS cylinder {} ... {} m along {} (burden's centre range widened by "
      "the largest radius: all_in yes keeps whole spheres inside, so small particles may start "
      "up to r_max - r further out than in burden); positions and sizes are drawn by "
      "LIGGGHTS' own generator.",
      s.name, fmt::format("{:.4g}", c.lo), fmt::format("{:.4g}", c.hi), axis));
  return d;
}

}  // namespace burden::dem::liggghts
