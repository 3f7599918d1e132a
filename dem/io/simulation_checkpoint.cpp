// The Simulation's part of a checkpoint and its exact restoration (docs/restart.md).
//
// Why checkpoints are taken only at the end of a step that rebuilt the neighbor list: the
// restored run must rebuild its lists (they are not in the file), and a rebuild re-sorts the
// store and lists the pairs in the order it finds them; the force sums, and so every bit of
// the results, follow that order. Right after a rebuild the store is in the rebuild's cell
// order and every particle is where the rebuild saw it (the second half kick changes only
// velocities), so rebuilding the restored store finds the same grid, sorts it to itself
// (the counting sort is stable) and lists the same pairs in the same order; the positions at
// the build, from which the next rebuild is decided, are the same too. A checkpoint taken
// anywhere else would hand the restarted run another order than the stopped one had.
#include <fmt/format.h>

#include "dem/io/checkpoint.hpp"
#include "dem/simulation/simulation.hpp"

namespace burden::dem {

bool at_exact_restart_point(const Simulation& sim, std::size_t builds_before) {
  return sim.initialised() && sim.neighbors().builds() != builds_before &&
         sim.neighbors().built_for(sim.particles()) &&
         sim.walls().candidate_rows() == sim.particles().size();
}

Checkpoint capture_simulation(const Simulation& sim) {
  Checkpoint c;
  c.time_s = sim.time();
  c.step_count = sim.step_count();
  c.time_step_s = sim.time_step();
  c.neighbor_builds = sim.neighbors().builds();
  c.neighbor_appends = sim.neighbors().appends();
  c.particles = sim.particles();
  c.history = capture_history(sim.particles(), sim.neighbors());
  c.wall_history = sim.walls().contact_history();
  return c;
}

void check_time_step(const Simulation& sim, const Checkpoint& c, const std::string& source) {
  // Compared bit for bit: a time step computed from other particles or settings would give
  // another run.
  if (c.time_step_s != sim.time_step())
    throw InputError(fmt::format(
        "{}: the checkpoint's time step {:.17g} s differs from the case's {:.17g} s; restart "
        "the run folder the checkpoint came from, with the settings it ran with",
        source, c.time_step_s, sim.time_step()));
}

bool restore_simulation(Simulation& sim, const Checkpoint& c, const std::string& source) {
  ParticleStore& p = sim.particles();
  p = c.particles;
  sim.set_time(c.time_s);
  sim.set_step_count(c.step_count);
  if (!sim.initialised()) sim.initialise();
  check_time_step(sim, c, source);
  sim.walls().update(c.time_s);
  sim.neighbors().build(p, true);
  const bool same_order = p.id == c.particles.id;
  sim.walls().build_candidates(p, sim.neighbors().skin());
  restore_history(p, sim.neighbors(), c.history);
  sim.walls().restore_contact_history(c.wall_history);
  sim.neighbors().restore_counters(c.neighbor_builds, c.neighbor_appends);
  return same_order;
}

}  // namespace burden::dem
