#pragma once
// What the time loop asks of a decomposition over ranks (issue 10; docs/parallel.md, "The step
// with ranks"). Simulation holds at most one Domain; without one it runs the step of one
// process, bit for bit as before. The implementation (dem/parallel/domain_decomposition.hpp)
// owns the ghosts, their pairs with the owned particles and the talk between ranks; the
// physics files see only this interface, with no MPI in it.
//
// Every method is collective: each rank calls it at the same point of the same step.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dem/neighbor/neighbor_list.hpp"
#include "dem/particles/particle_store.hpp"
#include "dem/simulation/pair_table.hpp"
#include "dem/walls/wall_set.hpp"

namespace burden::dem {

class Domain {
 public:
  virtual ~Domain() = default;

  /// Element-wise maxima over ranks, in place (the rebuild test's drift measures and speeds).
  virtual void max(std::vector<double>& values) = 0;
  /// Every rank's `mine`, one after the other in rank order: the same on every rank (the
  /// sampled rates the skins are chosen from).
  virtual std::vector<double> gather_all(const std::vector<double>& mine) = 0;
  virtual int rank_count() const = 0;

  /// At a rebuild, before the lists are built: the particles whose cell now belongs to another
  /// rank are sent there with their contact histories (pairs and walls) and flagged in
  /// `remove` (one flag per particle, the sinks' flags already in it: a particle a sink took is
  /// not sent); the particles that arrived are appended to `p`, and `remove` grows with them.
  /// `list` and `walls` are the lists of the last build, read for the histories.
  /// `done`: this rank's own work so far (it only grows): the cuts weigh each rank's
  /// particles by what they took.
  struct WorkSoFar {
    double busy_s = 0.0;       // seconds of the step's own work (kicks, drift, contacts)
    std::uint64_t steps = 0;
  };
  virtual void migrate(ParticleStore& p, const NeighborList& list, const WallSet& walls,
                       std::vector<char>& remove, const WorkSoFar& done) = 0;

  /// After the lists are built: the ghosts (copies of the other ranks' particles within reach)
  /// are exchanged, their pairs with the owned particles listed, and the histories of pairs
  /// that changed sides at this rebuild (a partner arrived, or left and came back as a ghost)
  /// given back to their new entries in `list`, the ghost pairs and `walls`.
  virtual void exchange_ghosts(const ParticleStore& p, NeighborList& list, WallSet& walls) = 0;

  /// Every step between rebuilds, after the drift: the ghosts take their owners' new positions
  /// and velocities.
  virtual void move_ghosts(const ParticleStore& p) = 0;

  /// An insertion whose outcome does not depend on the rank count: the particles for which
  /// `near(p, i)` holds, from every rank, are copied into one store on every rank, `place`
  /// appends the new particles to it (the same on every rank: the same random stream against
  /// the same neighbours), and each new particle is kept by the one rank whose cell holds it,
  /// with the global id it was given there; every rank's id counter moves past all of them.
  /// Returns what the owned lists need, the same on every rank: `none` (nothing was placed),
  /// `in_place` (each rank adds its own new particles to its lists as one process does, with
  /// no rebuild: issue 7's rule that an insertion does not force one; where a new particle
  /// comes near another rank's cell the ghosts are sent anew first, every rank alike), or
  /// `rebuild` (before the first rebuild, when there are no ghosts to go on from).
  /// `drift_m`: how far any particle may have moved since the last rebuild.
  using Near = std::function<bool(const ParticleStore&, std::size_t)>;
  enum class Inserted { none, in_place, rebuild };
  virtual Inserted insert(ParticleStore& p, const Near& near,
                          const std::function<void(ParticleStore&)>& place, double drift_m) = 0;

  /// Adds to p.force, .torque and .rolling_torque what the ghosts in contact exert on the owned
  /// particles (newton off: each rank keeps the force on its own particle of a pair).
  virtual void add_ghost_forces(ParticleStore& p, const PairTable& pairs, double dt) = 0;
  /// Rank 0 receives every rank's `mine`, in rank order (its own first); the other ranks get
  /// nothing. What one rank alone writes is gathered so: the particles the charging
  /// instruments read, the sinks' records.
  virtual std::vector<std::string> gather_to_root(const std::string& mine) = 0;
  /// Whether this rank is rank 0, the one that writes the run's outputs.
  virtual bool root() const = 0;
  /// A pair across a face with its tangential history as the owned particle `owned` sees it.
  struct FaceHistory {
    ParticleId owned = 0, ghost = 0;
    Vec3 displacement = Vec3::Zero();
  };
  /// The non-zero histories of this rank's pairs with ghosts (a checkpoint keeps them: each
  /// such pair is held by both of its ranks).
  virtual std::vector<FaceHistory> face_histories(const ParticleStore& p) const = 0;
  /// After the first rebuild of a restart: every pair with a ghost takes the history
  /// `held(owned id, ghost id)` gives (zero where the pair held none). Local, not collective.
  virtual void restore_face_histories(
      const ParticleStore& p, const std::function<Vec3(ParticleId, ParticleId)>& held) = 0;
};

}  // namespace burden::dem
