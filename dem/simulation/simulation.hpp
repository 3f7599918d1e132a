#pragma once
// The DEM time loop. One step (DESIGN.md, data flow 2):
//   pre-step hooks (feed) -> inserted particles added to the neighbor and wall lists in place
//   -> half kick + drift (with the displacement check) -> move walls -> when a pair or wall
//   element left out of the lists could touch (NeighborList::Drift: the displacements spread
//   more than skin/2, or one went a skin with the walls' own motion): sinks mark their
//   particles, which the rebuild deletes while it re-sorts the store -> contact forces
//   (particle-particle, particle-wall), their reduction and the second half kick (gravity,
//   coupling drag) in one parallel region ->
//   post-step hooks (instruments).
// An insertion or a deletion never forces a rebuild by itself. Simulation::advance runs the
// steps up to the next hook call (the hooks' schedules) in one parallel region.
#include <functional>
#include <memory>
#include <vector>

#include "dem/contact/contact_settings.hpp"
#include "dem/core/types.hpp"
#include "dem/neighbor/neighbor_list.hpp"
#include "dem/particles/material.hpp"
#include "dem/particles/particle_store.hpp"
#include "dem/simulation/integrator.hpp"
#include "dem/simulation/stage_times.hpp"
#include "dem/walls/wall_set.hpp"

namespace burden::dem {

struct ForceScratch;  // dem/simulation/force_loop.hpp
class Domain;         // dem/simulation/domain.hpp

struct SimulationSettings {
  double time_step_s = 0.0;  // 0: computed, 1/25 of the shortest contact duration
  Vec3 gravity_m_per_s2 = Vec3(0, 0, -9.81);
  double skin_m = 0.0;               // 0: 10 % of the smallest diameter at first build
  int threads = 0;                   // 0: OpenMP default
  /// Radius range and impact speed the time-step check assumes (the case's particles).
  double min_radius_m = 0.0;
  double max_radius_m = 0.0;
  double impact_velocity_m_per_s = 5.0;
  double min_density_kg_per_m3 = 0.0;
  ContactSettings contact;
};

class Simulation {
 public:
  using Hook = std::function<void(Simulation&)>;

  Simulation(MaterialTable materials, SimulationSettings settings);
  ~Simulation();
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) = delete;

  /// The particles. Between steps their velocities and forces may be changed freely; a
  /// position moved by hand (not by the drift) must stay within the same budget
  /// (NeighborList::Drift) or be followed by a rebuild: the step's rebuild test bounds
  /// displacements by the drift speeds.
  ParticleStore& particles() { return particles_; }
  const ParticleStore& particles() const { return particles_; }
  WallSet& walls() { return walls_; }
  const WallSet& walls() const { return walls_; }
  const MaterialTable& materials() const { return materials_; }
  const SimulationSettings& settings() const { return settings_; }
  NeighborList& neighbors() { return neighbors_; }
  const NeighborList& neighbors() const { return neighbors_; }

  double time() const { return time_s_; }
  void set_time(double t_s) { time_s_ = t_s; }
  std::uint64_t step_count() const { return steps_; }
  void set_step_count(std::uint64_t n) { steps_ = n; }  // restart from a checkpoint
  double time_step() const;

  /// Shortest contact duration of the materials and radii in use [s] (the time-step check).
  double shortest_contact_duration() const;

  /// Prepares pair constants, the time step (computed or checked: a given step above 1/20 of
  /// the shortest contact duration is refused with an InputError naming both numbers) and the
  /// skin. Called by the constructor when the radius range is in the settings, otherwise by
  /// the first step() from the particles present then.
  void initialise();
  bool initialised() const { return initialised_; }

  void step() { advance(1); }
  void run(std::uint64_t n_steps);
  /// What advance() ran: its steps, and the particles in the system during all of them but
  /// the last (after its insertions; the last step's rebuild may delete some).
  struct Advanced {
    std::uint64_t steps = 0;
    std::size_t particles = 0;
  };
  /// Runs up to `max_steps` steps (at least one) with the hooks called as step() calls them
  /// wherever their schedules say they act: the pre-step hooks before the first step, the
  /// post-step hooks after the last. A batch stops after a step that rebuilt the lists or took
  /// the exact drift passes. Between its steps nothing may look at or change the state; the
  /// steps where the lists are current then run in one parallel region. The results are
  /// bitwise those of as many step() calls.
  Advanced advance(std::uint64_t max_steps);
  /// The steps, from the next one, that can run before the time reaches t_s at the end of a
  /// step but the last (at least 1): a hook acting once time() + Δt/2 >= t_s, as the run loop's
  /// writes and the instruments' samples do, can wait that many steps. With a margin of a step.
  std::uint64_t steps_to_reach(double t_s) const;
  /// Runs the steps on the ranks of `domain` (dem/parallel/domain_decomposition.hpp): the
  /// particles here are this rank's own, every step is collective (each rank calls advance()
  /// alike), the rebuild test decides on the measures of all ranks, a rebuild migrates and
  /// exchanges ghosts, the ghosts' contact forces join the owned ones before the second half
  /// kick. One step per advance(), outside the fused region. nullptr: one process, as before.
  void set_domain(std::shared_ptr<Domain> domain) { domain_ = std::move(domain); }
  const Domain* domain() const { return domain_.get(); }
  Domain* domain() { return domain_.get(); }
  /// Inserts particles: `place` appends them to the store it is given. Alone, that store is
  /// particles(); with a domain, a store of every rank's particles for which `near` holds, and
  /// each new particle is then kept by one rank (Domain::insert): what `place` does must
  /// depend only on those particles and its own state, the same on every rank. Collective
  /// with a domain.
  void insert_particles(const std::function<bool(const ParticleStore&, std::size_t)>& near,
                        const std::function<void(ParticleStore&)>& place);
  /// Wall seconds by stage since the start of the run (the caller charges its output).
  StageTimes& stage_times() { return stage_times_; }
  const StageTimes& stage_times() const { return stage_times_; }

  /// Whether the coupled kicks apply the particles' extra force (ParticleStore::extra_force;
  /// default yes). The coupling turns it off where it never sets one (model B).
  void set_coupling_extra_force(bool applied) { coupling_extra_force_ = applied; }

  /// How many steps, from the next one, may run before a hook must be called again (>= 1): a
  /// pre-step hook is called before the first of them, a post-step hook after the last. A
  /// hook's schedule only lets advance() skip calls where the hook would do nothing.
  using HookSchedule = std::function<std::uint64_t(const Simulation&)>;
  /// Called at the start of every step (insertion) and at its end (sampling); with a schedule,
  /// only where it says (advance()).
  void add_pre_step(Hook h, HookSchedule every = nullptr) {
    pre_step_.push_back({std::move(h), std::move(every)});
  }
  void add_post_step(Hook h, HookSchedule every = nullptr) {
    post_step_.push_back({std::move(h), std::move(every)});
  }
  /// The most steps the hooks let advance() run at once.
  std::uint64_t steps_between_hooks() const;

  /// A sink flags (remove[i] = 1) the particles it takes out, records them and books their
  /// mass; it must skip particles already flagged. Sinks run at the steps where the neighbor
  /// list is rebuilt (the deletion is folded into that rebuild's permutation), so a particle
  /// stays in the store for up to one rebuild interval after it passed a sink — with no
  /// partner that matters there — and the step it is taken out is recorded with it.
  using Sink = std::function<void(const ParticleStore&, double t_s, std::vector<char>& remove)>;
  void add_sink(Sink s) { sinks_.push_back(std::move(s)); }
  bool has_sinks() const { return !sinks_.empty(); }
  /// Runs the sinks now and deletes what they flag (end of a run, checkpoints). Returns the
  /// number deleted.
  std::size_t flush_sinks();

  /// Total kinetic energy (translation + rotation) [J], for tests and logs.
  double kinetic_energy() const;
  /// Gravitational potential energy −Σ m g·x [J].
  double potential_energy() const;
  /// Elastic energy stored in the current contacts [J] (linear normal model only, else 0).
  double contact_elastic_energy();
  /// Bytes held by neighbor list, wall candidates and force scratch (not the particle store).
  std::size_t bytes() const;
  /// Bytes held by the particle store's arrays (capacity).
  std::size_t particles_bytes() const;
  /// The bytes of bytes() by part: neighbor list (pairs, histories, cells), wall candidates
  /// (and meshes), contact-loop scratch (per-thread blocks, batches, the split).
  struct MemoryParts {
    std::size_t neighbor_list = 0, walls = 0, contact_scratch = 0;
  };
  MemoryParts memory_parts() const;
  /// The contact loop's chunks, blocks and their dependencies (diagnostics and tests).
  const ForceScratch& force_scratch() const;

 private:
  /// Rebuilds when a listed pair or wall element could be missed; `max_speed_per_skin` is the
  /// largest |v| / m of this step's drift (m: the particle's skin in base skins).
  void rebuild_if_needed(double max_speed_per_skin);
  /// The cheap half of rebuild_if_needed: advances the drift bounds by this step's drift and
  /// says whether they show that nothing can be missed (holds), cannot tell (measure: the
  /// exact passes decide, take_exact_drift), or the lists are not the store's (stale).
  enum class DriftCheck { holds, measure, stale };
  DriftCheck check_drift_bound(double max_speed_per_skin);
  /// The exact measures replace the bounds; false when a pair or wall element could be missed
  /// (the rebuild is then due: settle_drift does it).
  bool take_exact_drift(const NeighborList::Drift& exact);
  /// The exact passes and, where they say so (or take_exact_drift did), the rebuild.
  void settle_drift();
  /// Up to `steps` steps in one parallel region (the force loop's first_kick and steps): each
  /// step's first half kick and drift, the rebuild test, contacts, second half kick. Returns
  /// the steps done; fewer where a rebuild was due: that step is kicked and drifted, the
  /// bounds advanced (or the exact measures taken), its forces not computed yet.
  std::uint64_t fused_steps(std::uint64_t steps);
  /// Rebuilds the neighbor list and wall candidates, deleting what the sinks flag.
  void rebuild(StageTimes* clock = nullptr);
  /// The same with the sinks' flags (or nullptr) given: with a domain, the migration before
  /// the build and the ghosts after it, charged to the clock's comm stage when one is given.
  void rebuild_with(const std::vector<char>* sink_flags, StageTimes* clock = nullptr);
  /// `steps` steps on the ranks of domain_ (set_domain), nothing between them needing the
  /// state (advance's batch): the first half kick and drift, then per step the ghost motion,
  /// the rebuild test over all ranks, a collective rebuild where due, the contacts across the
  /// faces and the owned ones, and the kicks across steps. Returns `steps`.
  std::uint64_t domain_steps(std::uint64_t steps);
  /// NeighborList::drift over all ranks' particles, bit for bit what one rank holding them
  /// all would measure (minima and maxima are exact in any order).
  NeighborList::Drift drift_over_ranks();
  /// Runs the sinks: their flags (one per particle), or nullptr without sinks.
  const std::vector<char>* mark_for_sinks();
  /// Neighbor list (re-sorting the store, deleting the flagged) and wall candidates.
  void build_lists(const std::vector<char>* remove);
  /// Adds the particles inserted since the last step to the lists in place, when they can be.
  void absorb_insertions();
  /// The drift bounds after an insertion (the new particles have not moved yet).
  void widen_drift_bound_for_insertion();
  /// First half kick and drift in one pass; returns the largest |v| / m it drifted with (m:
  /// the particle's skin in base skins).
  double kick_and_drift();
  /// Which half kicks a pass over the store gives: a step's first (and the drift), its
  /// second, or the second and the next step's first and drift together.
  enum class KickPass { first, second, across_steps };
  /// That pass over every row, threaded; returns the largest |v| / m after it (0 for second).
  double kick_pass(KickPass pass);
  HalfKick half_kick() const;
  /// Contact forces, their reduction and (with `kick`) the second half kick; `cleared`: the
  /// first half kick has zeroed the accumulators (otherwise the force loop does).
  void compute_forces(bool kick, bool cleared);
  bool initialised_ = false;
  bool coupling_extra_force_ = true;
  MaterialTable materials_;
  SimulationSettings settings_;
  ParticleStore particles_;
  WallSet walls_;
  NeighborList neighbors_;
  double dt_ = 0.0;
  double time_s_ = 0.0;
  std::uint64_t steps_ = 0;
  struct ScheduledHook {
    Hook call;
    HookSchedule every;  // null: every step
  };
  std::vector<ScheduledHook> pre_step_, post_step_;
  std::vector<Sink> sinks_;
  std::vector<char> remove_;  // the sinks' flags, scratch
  double drift_m_ = 0.0;  // bound on the largest displacement since the last build, this step
  // Bounds on NeighborList::Drift since the last build: its value at the last exact pass plus
  // Σ dt × the largest |v| / m since, times the level's multiple m (no particle of a level
  // moved farther, and none spread farther from that pass's centre), so the exact passes are
  // only taken where a bound could cross a threshold.
  NeighborList::Drift drift_bound_;
  bool rebuild_due_ = false;  // take_exact_drift found the lists could miss a contact
  StageTimes stage_times_;
  struct ForceKernel;
  std::unique_ptr<ForceKernel> kernel_;
  std::shared_ptr<Domain> domain_;
};

}  // namespace burden::dem
