#include "dem/app/case_summary.hpp"

#include <sys/resource.h>

#include <algorithm>

#include "dem/app/ranks.hpp"
#include "dem/app/version.hpp"
#include "dem/parallel/domain_decomposition.hpp"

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
  // The DEM's wall time by stage (this rank's), in burdenFoam's summary as in burden run's:
  // there the DEM part of the coupled step split the same way as the gas-off run's.
  nlohmann::json stages = nlohmann::json::object();
  for (int k = 0; k < static_cast<int>(dem::Stage::count); ++k)
    stages[std::string(dem::kStageNames[k])] =
        sim.stage_times().seconds(static_cast<dem::Stage>(k));
  s.set("wall_time_by_stage_s", stages);
  // The contact law the run used (what a comparison of runs must tell apart).
  const dem::ContactSettings& contact = sim.settings().contact;
  s.set("contact", {{"normal", contact.normal},
                    {"tangential", contact.tangential},
                    {"rolling", contact.rolling}});
  if (contact.normal == "linear")
    s.set("contact.normal_stiffness_N_per_m", contact.normal_stiffness_N_per_m);
  // What each rank holds of the particles, summed over the ranks (on one rank: as it is). The
  // insertions are every rank's alike (each places the whole batch and keeps its share).
  rusage usage{};
  const double peak_rss =
      getrusage(RUSAGE_SELF, &usage) == 0 ? double(usage.ru_maxrss) * 1024.0 : 0.0;  // KiB
  const dem::Simulation::MemoryParts parts = sim.memory_parts();
  std::vector<double> t{double(sim.particles().size()),
                        double(a.deleted_count()),
                        MassLedger::in_system_kg(sim.particles()),
                        a.deleted_mass_kg(),
                        a.out_of_domain_mass_kg(),
                        sim.kinetic_energy(),
                        sim.potential_energy(),
                        sim.contact_elastic_energy(),
                        double(sim.neighbors().pairs()),
                        double(sim.particles_bytes()),
                        double(parts.neighbor_list),
                        double(parts.walls),
                        double(parts.contact_scratch),
                        peak_rss,
                        double(std::max(a.peak_particles, sim.particles().size()))};
  ranks().sum(t);
  s.set("particles.in_system", static_cast<std::uint64_t>(t[0]));
  s.set("particles.inserted", a.inserted_count());
  s.set("particles.deleted", static_cast<std::uint64_t>(t[1]));
  s.set("mass_kg.inserted", a.inserted_mass_kg());
  s.set("mass_kg.in_system", t[2]);
  s.set("mass_kg.deleted", t[3]);
  s.set("mass_kg.out_of_domain", t[4]);
  s.set("energy_J.kinetic", t[5]);
  s.set("energy_J.potential", t[6]);
  s.set("energy_J.contact_elastic", t[7]);
  // Neighbor-list work, as LIGGGHTS reports "Neighbor list builds": full rebuilds (with the
  // re-sort and the sinks' deletions) and insertion batches added in place.
  s.set("neighbor.builds", sim.neighbors().builds());
  s.set("neighbor.appends", sim.neighbors().appends());
  s.set("neighbor.pairs", static_cast<std::uint64_t>(t[8]));
  // As LIGGGHTS' "Per MPI rank memory usage", by part: bytes held (capacity) per particle.
  const double per = t[0] > 0 ? 1.0 / t[0] : 0.0;
  s.set("memory.bytes_per_particle", (t[9] + t[10] + t[11] + t[12]) * per);
  s.set("memory.by_part_bytes_per_particle",
        {{"particles", t[9] * per},
         {"neighbor_list", t[10] * per},
         {"walls", t[11] * per},
         {"contact_scratch", t[12] * per}});
  // Beside it what the operating system counts: the processes' peak resident sets (libraries,
  // meshes, output buffers and the allocator's slack included), per particle at the most
  // particles in the system at once.
  s.set("memory.peak_rss_bytes", t[13]);
  s.set("memory.peak_rss_bytes_per_particle", t[14] > 0 ? t[13] / t[14] : 0.0);
  if (ranks().many()) {
    // The decomposition's own figures (docs/parallel.md): migrations, bytes sent, balance.
    const auto* d = dynamic_cast<const dem::parallel::DomainDecomposition*>(sim.domain());
    const dem::parallel::DomainDecomposition::Counters c = d ? d->counters()
                                                             : dem::parallel::DomainDecomposition::Counters{};
    std::vector<double> m{double(c.migrated), double(c.migration_bytes), double(c.ghost_bytes),
                          double(c.motion_bytes), double(d ? d->ghosts().size() : 0)};
    ranks().sum(m);
    // The balance as it was, beside the estimate the cuts follow: each stage's seconds, the
    // largest and the mean over the ranks, and the imbalance of the ranks' own work (every
    // stage but comm, where a rank waits for the others).
    const dem::StageTimes& clock = sim.stage_times();
    nlohmann::json by_stage;
    double busy = 0.0;
    std::vector<double> stage_sum;
    for (int k = 0; k < static_cast<int>(dem::Stage::count); ++k) {
      stage_sum.push_back(clock.seconds(static_cast<dem::Stage>(k)));
      if (static_cast<dem::Stage>(k) != dem::Stage::comm) busy += stage_sum.back();
    }
    stage_sum.push_back(busy);
    std::vector<double> stage_max;
    for (const double v : stage_sum) stage_max.push_back(ranks().max(v));
    ranks().sum(stage_sum);
    for (int k = 0; k < static_cast<int>(dem::Stage::count); ++k)
      by_stage[std::string(dem::kStageNames[k])] = {
          {"max", stage_max[k]}, {"mean", stage_sum[k] / ranks().size()}};
    const double busy_max = stage_max.back(), busy_mean = stage_sum.back() / ranks().size();
    // The comm stage by call, the largest and the mean over ranks.
    nlohmann::json by_call;
    for (const auto& [name, v] : {std::pair{"ghost_motion", c.seconds.motion},
                                  {"migration", c.seconds.migration},
                                  {"balance", c.seconds.balance},
                                  {"ghost_exchange", c.seconds.ghosts},
                                  {"votes", c.seconds.votes},
                                  {"insertion", c.seconds.insertion}}) {
      std::vector<double> sum{v};
      ranks().sum(sum);
      by_call[name] = {{"max", ranks().max(v)}, {"mean", sum[0] / ranks().size()}};
    }
    s.set("mpi", {{"ranks", ranks().size()},
                  {"cuts", c.cuts},
                  // Insertions near a face: the ghosts sent anew instead of a rebuild.
                  {"ghost_refreshes", c.ghost_refreshes},
                  // The estimate the cuts follow (calibrated by the measured time) at the
                  // last rebuild, the ranks' measured work over the last window of about
                  // half a second, and over the whole run (below, from the stages).
                  {"imbalance", c.last_imbalance},
                  {"imbalance_last_window", c.measured_imbalance},
                  {"wall_time_by_stage_s", by_stage},
                  {"comm_s_by_call", by_call},
                  {"busy_s", {{"max", busy_max}, {"mean", busy_mean}}},
                  {"measured_imbalance", busy_mean > 0 ? busy_max / busy_mean : 1.0},
                  {"migrated", m[0]},
                  {"bytes_sent", {{"migration", m[1]}, {"ghosts", m[2]}, {"ghost_motion", m[3]}}},
                  {"ghosts", m[4]}});
  }
  if (a.charging) {
    // The charging run's own ledger replaces the one above (same numbers, more detail).
    const nlohmann::json pieces =
        charging_pieces.is_null() ? a.charging->summary() : charging_pieces;
    for (auto it = pieces.begin(); it != pieces.end(); ++it) s.data()[it.key()] = it.value();
  }
}

}  // namespace burden::app
