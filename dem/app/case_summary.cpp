#include "dem/app/case_summary.hpp"

#include <sys/resource.h>

#include <algorithm>

#include "dem/app/version.hpp"

namespace burden::app {

void fill_case_summary(RunSummary& s, AssembledCase& a, const std::string& status,
                       const nlohmann::json& charging_pieces) {
  Simulation& sim = *a.sim;
  s.set("burden_version", kBurdenVersion);
  s.set("case", a.cf.file.string());
  s.set("case_name", a.case_name);
  s.set("overrides", a.cf.overrides);
  s.set("status", status);
  s.set("steps", sim.step_count());
  s.set("simulated_time_s", sim.time());
  s.set("end_time_s", a.end_time_s());
  s.set("time_step_s", sim.time_step());
  s.set("shortest_contact_duration_s", sim.initialised() ? sim.shortest_contact_duration() : 0.0);
  // The contact law the run used (what a comparison of runs must tell apart).
  const dem::ContactSettings& contact = sim.settings().contact;
  s.set("contact", {{"normal", contact.normal},
                    {"tangential", contact.tangential},
                    {"rolling", contact.rolling}});
  if (contact.normal == "linear")
    s.set("contact.normal_stiffness_N_per_m", contact.normal_stiffness_N_per_m);
  s.set("particles.in_system", sim.particles().size());
  s.set("particles.inserted", a.inserted_count());
  s.set("particles.deleted", a.deleted_count());
  s.set("mass_kg.inserted", a.inserted_mass_kg());
  s.set("mass_kg.in_system", MassLedger::in_system_kg(sim.particles()));
  s.set("mass_kg.deleted", a.deleted_mass_kg());
  s.set("mass_kg.out_of_domain", a.out_of_domain_mass_kg());
  s.set("energy_J.kinetic", sim.kinetic_energy());
  s.set("energy_J.potential", sim.potential_energy());
  s.set("energy_J.contact_elastic", sim.contact_elastic_energy());
  // Neighbor-list work, as LIGGGHTS reports "Neighbor list builds": full rebuilds (with the
  // re-sort and the sinks' deletions) and insertion batches added in place.
  s.set("neighbor.builds", sim.neighbors().builds());
  s.set("neighbor.appends", sim.neighbors().appends());
  s.set("neighbor.pairs", sim.neighbors().pairs());
  // As LIGGGHTS' "Per MPI rank memory usage", by part: bytes held (capacity) per particle.
  const double per = sim.particles().empty() ? 0.0 : 1.0 / double(sim.particles().size());
  const dem::Simulation::MemoryParts parts = sim.memory_parts();
  s.set("memory.bytes_per_particle", double(sim.bytes() + sim.particles_bytes()) * per);
  s.set("memory.by_part_bytes_per_particle",
        {{"particles", double(sim.particles_bytes()) * per},
         {"neighbor_list", double(parts.neighbor_list) * per},
         {"walls", double(parts.walls) * per},
         {"contact_scratch", double(parts.contact_scratch) * per}});
  // Beside it what the operating system counts: the process's peak resident set (libraries,
  // meshes, output buffers and the allocator's slack included), per particle at the most
  // particles in the system at once.
  rusage usage{};
  const double peak_rss =
      getrusage(RUSAGE_SELF, &usage) == 0 ? double(usage.ru_maxrss) * 1024.0 : 0.0;  // KiB
  const std::size_t most = std::max(a.peak_particles, sim.particles().size());
  s.set("memory.peak_rss_bytes", peak_rss);
  s.set("memory.peak_rss_bytes_per_particle", most > 0 ? peak_rss / double(most) : 0.0);
  if (a.charging) {
    // The charging run's own ledger replaces the one above (same numbers, more detail).
    const nlohmann::json pieces =
        charging_pieces.is_null() ? a.charging->summary() : charging_pieces;
    for (auto it = pieces.begin(); it != pieces.end(); ++it) s.data()[it.key()] = it.value();
  }
}

}  // namespace burden::app
