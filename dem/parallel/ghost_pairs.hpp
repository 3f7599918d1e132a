#pragma once
// The contacts across a subdomain face (docs/parallel.md, "The step with ranks"): each owned
// particle's partners among the ghosts, the copies of the neighbouring ranks' particles within
// reach. Kept apart from the owned store's NeighborList, so that a run on one rank (no ghosts)
// is the step of today, bit for bit. A pair across a face is listed on both ranks, each
// keeping the force on its own particle (newton off across ranks, as LIGGGHTS runs granular
// pair styles) and its own copy of the pair's tangential history; a ghost's index changes at
// every exchange, so the history is carried from build to build by the pair's global ids.
#include <cstddef>
#include <vector>

#include "dem/core/types.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem {

class GhostPairs {
 public:
  explicit GhostPairs(double skin_m) : skin_(skin_m) {}

  /// Lists for every particle i of `owned` the ghosts j with centre distance below
  /// r_i + r_j + (s_i + s_j)/2 (each particle's skin from its skin level, particle_skin.hpp:
  /// the rule of NeighborList, without its ownership test: j has no row here), in ghost
  /// order; moves the history of every pair listed before (matched by the two ids) to its new
  /// entry, new pairs start at zero. `extra` widens the cut-off (a build between rebuilds: twice
  /// the drift since the last one, so that a pair it leaves out was out of reach at that
  /// rebuild too, as the rebuild test assumes).
  void build(const ParticleStore& owned, const ParticleStore& ghosts, double extra = 0.0);

  /// CSR: the ghosts of owned particle i are partner()[offsets()[i] .. offsets()[i + 1]).
  const std::vector<Index>& offsets() const { return offsets_; }
  const std::vector<Index>& partner() const { return partner_; }
  /// The owned rows with at least one ghost partner, ascending: most rows have none, and the
  /// loops of every step go over these alone.
  const std::vector<Index>& rows() const { return rows_; }
  /// The tangential spring of each listed pair as seen by the owned particle [m].
  std::vector<Vec3>& history() { return history_; }
  const std::vector<Vec3>& history() const { return history_; }
  std::size_t pairs() const { return partner_.size(); }
  double skin() const { return skin_; }

 private:
  double skin_;
  std::vector<Index> offsets_{0};
  std::vector<Index> partner_;
  std::vector<Index> rows_;
  std::vector<Vec3> history_;
  // Per entry of the last build: the pair's ids (owned, ghost), to carry the histories.
  std::vector<ParticleId> owned_id_, ghost_id_;
};

}  // namespace burden::dem
