#pragma once
// The contact force loops, instantiated once per combination of sub-models.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "dem/contact/contact_models.hpp"
#include "dem/neighbor/neighbor_list.hpp"
#include "dem/particles/particle_store.hpp"
#include "dem/simulation/integrator.hpp"
#include "dem/simulation/pair_table.hpp"
#include "dem/walls/wall_set.hpp"

namespace burden::dem {

/// Per-thread accumulators: a thread writes straight into the store for the particles of its
/// own rows, and into its own block for the others its pairs reach; the blocks are summed in
/// thread order afterwards (no atomics). With T threads the sum of a
/// particle's contact forces is grouped differently than with 1 thread, so trajectories agree
/// to round-off (not bitwise) across thread counts; for a fixed thread count they are
/// reproducible run to run (static schedule).
/// The pairs in contact of a chunk of rows, in row order, and what the contact law gives for
/// each (structure of arrays, so that the evaluation is one vector loop).
struct ContactBatch {
  /// Contacts per batch (a chunk ends before it would hold more; a row with more listed pairs
  /// than this makes a batch of its own): a few tens of kB, within the first-level cache.
  static constexpr std::size_t kSize = 256;
  std::vector<Index> i, j, e, s;  // owner row, partner, list entry, history slot
  std::vector<double> fx, fy, fz, tix, tiy, tiz, tjx, tjy, tjz, rolling_i, rolling_j;
  std::vector<double> hx, hy, hz;  // the updated tangential history (eq. (5))
  /// Room for n contacts.
  void reserve(std::size_t n) {
    if (i.size() >= n) return;
    const std::size_t size = std::max(n, kSize);
    for (auto* a : {&i, &j, &e, &s}) a->resize(size);
    for (auto* a : {&fx, &fy, &fz, &tix, &tiy, &tiz, &tjx, &tjy, &tjz, &rolling_i, &rolling_j,
                    &hx, &hy, &hz})
      a->resize(size);
  }
  std::size_t bytes() const { return i.capacity() * (4 * sizeof(Index) + 14 * sizeof(double)); }
};

struct ForceScratch {
  std::vector<std::vector<Vec3>> force, torque;
  std::vector<std::vector<double>> rolling;  // Σ 3/8 α b |F_n| of eq. (6) per particle
  // Rows of each thread in the contact loop: contiguous blocks of equal estimated work
  // (pairs, contacts at the list's build, wall candidates), recomputed when the lists change.
  // Deterministic for a given thread count, unlike a dynamic schedule, so runs stay
  // reproducible.
  std::vector<std::size_t> split;
  std::vector<double> row_cost;  // estimated work per row
  std::vector<ContactBatch> batch;  // one per thread
  std::size_t split_builds = 0, split_appends = 0, split_rows = 0;
  // The owner row of every listed pair, taken with the split: the contact loop runs over the
  // pairs as one flat array (a loop per row of a few pairs paid a mispredicted exit per row).
  std::vector<Index> owner;
  // Per thread, the range of particles outside its own rows that its pairs reach: only those
  // go to its block (force, torque, rolling) — its own rows are written in the store directly
  // — so only that range of the block is cleared and summed each step.
  std::vector<std::size_t> cross_lo, cross_hi;
  // Per thread, the contacts that began this step and the slots of those that parted
  // (NeighborList::give_slots after the loop).
  std::vector<std::vector<NeighborList::NewContact>> begun;
  std::vector<std::vector<Index>> parted;
  std::size_t bytes() const;
};

struct ForceLoopInput {
  ParticleStore& p;
  NeighborList& neighbors;
  WallSet& walls;
  const PairTable& pairs;
  double dt;
  /// The second half kick of velocity Verlet, applied to each particle as soon as its forces
  /// are summed (same parallel region); nullptr: forces only.
  const HalfKick* kick = nullptr;
  /// The store's forces, torques and rolling magnitudes are zero already (the step's first
  /// half kick cleared them): the loop then clears only the threads' blocks.
  bool forces_cleared = false;
};

/// Computes all contact forces/torques into p.force/p.torque (zeroed first) and the
/// rolling-torque magnitudes into p.rolling_torque, then applies `kick` when given. One
/// parallel region: zero (each thread its own rows), contacts (pairs and walls of a row
/// together), one barrier, reduction + kick.
/// Dispatch by name happens in make_force_loop.
using ForceLoopFn = void (*)(ForceLoopInput&, ForceScratch&);

/// Throws InputError (with the valid names) on unknown model names.
ForceLoopFn make_force_loop(const std::string& normal, const std::string& tangential,
                            const std::string& rolling);

}  // namespace burden::dem
