#include "dem/app/run_limits.hpp"

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace burden::app {

namespace {

// A particle charged into a furnace passes the feeder pipe, slides down the chute and falls to
// the stock line in 1-3 s in every shipped case; 10 s bounds the time it is in the system.
constexpr double kResidenceBound_s = 10.0;

double physical_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key, unit;
  double kb = 0.0;
  while (meminfo >> key >> kb >> unit)
    if (key == "MemTotal:") return kb * 1024.0;
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  if (pages > 0 && page > 0) return static_cast<double>(pages) * static_cast<double>(page);
  return std::numeric_limits<double>::infinity();
}

double rlimit_bytes(int resource) {
  rlimit r{};
  if (::getrlimit(resource, &r) != 0 || r.rlim_cur == RLIM_INFINITY)
    return std::numeric_limits<double>::infinity();
  return static_cast<double>(r.rlim_cur);
}

std::string particle_sizes(const AssembledCase& a) {
  if (a.pour) {
    const auto& s = a.pour->settings().sizes;
    return fmt::format("[pour] diameters {:g}-{:g} mm", 1e3 * s.min_diameter_m(),
                       1e3 * s.max_diameter_m());
  }
  if (a.charging) {
    const auto& s = a.charging->settings().feeder.sizes;
    return fmt::format("[feed] diameters {:g}-{:g} mm at {:g} kg/s", 1e3 * s.min_diameter_m(),
                       1e3 * s.max_diameter_m(),
                       a.charging->settings().feeder.mass_flow_kg_per_s);
  }
  return "the particle sources";
}

}  // namespace

double usable_memory_bytes() {
  return std::min({physical_memory_bytes(), rlimit_bytes(RLIMIT_AS), rlimit_bytes(RLIMIT_DATA)});
}

double particle_capacity(double memory_bytes) {
  return std::min(memory_bytes / kBytesPerParticleEstimate, kMaxParticlesByIndex);
}

double expected_peak_particles(const AssembledCase& a) {
  double peak = a.pour ? a.pour->settings().expected_count() : 0.0;
  if (a.charging) {
    // estimated_particles() counts the feed over the charging matrix; the run may end sooner
    // (--set simulation.end_time_s) or later.
    const double window_s = a.charging->end_time_s();
    const double fed = a.charging->estimated_particles();
    const double rate = window_s > 0 ? fed / window_s : fed;
    peak += rate * std::min(a.end_time_s(), kResidenceBound_s);
  }
  return peak;
}

void check_particles_fit(const AssembledCase& a, double memory_bytes) {
  const double peak = expected_peak_particles(a);
  const double capacity = particle_capacity(memory_bytes);
  if (!(peak > capacity)) return;
  throw dem::InputError(fmt::format(
      "{}: this case would hold about {:.3g} particles ({}), {} at ~{:.0f} B each; this machine "
      "lets the run use {} ({:.3g} particles). Check the sizes' units (diameters_mm are "
      "millimetres), the mass or count to insert, and the end time",
      a.cf.file.string(), peak, particle_sizes(a), format_bytes(peak * kBytesPerParticleEstimate),
      kBytesPerParticleEstimate, format_bytes(memory_bytes), capacity));
}

void check_steps(const AssembledCase& a) {
  const Simulation& sim = *a.sim;
  if (!sim.initialised()) return;
  const double dt = sim.time_step(), end = a.end_time_s();
  // The run loop stops within half a step of the end time.
  if (end - sim.time() >= 0.5 * dt) return;
  throw dem::InputError(fmt::format(
      "{}: key 'simulation.end_time_s': expected an end time that leaves at least one time step "
      "({:.4g} s), found {:g} s: the run would take no step. Raise end_time_s, or check what "
      "sets the time step (time_step_s, the densities, moduli and smallest diameter)",
      a.cf.file.string(), dt, end));
}

std::string format_bytes(double bytes) {
  if (!std::isfinite(bytes)) return "unlimited memory";
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (bytes >= 1000.0 && u < 6) {
    bytes /= 1000.0;
    ++u;
  }
  if (bytes >= 1000.0) return fmt::format("{:.3g} EB", bytes);
  return fmt::format("{:.3g} {}", bytes, units[u]);
}

}  // namespace burden::app
