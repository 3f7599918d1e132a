#pragma once
// The contact force loops, instantiated once per combination of sub-models.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "dem/contact/contact_models.hpp"
#include "dem/core/work_split.hpp"
#include "dem/neighbor/neighbor_list.hpp"
#include "dem/particles/particle_store.hpp"
#include "dem/simulation/integrator.hpp"
#include "dem/simulation/pair_table.hpp"
#include "dem/walls/wall_set.hpp"

namespace burden::dem {

/// How the contact forces are summed with several threads: the rows are cut into chunks
/// (ForceScratch::chunk), and a chunk's pairs add straight into the store for the particles
/// of its own rows and leave a spill entry for any other; once the chunks it shares pairs with
/// are done, each chunk's rows take the spills meant for them, chunk by chunk in chunk order.
/// A particle's sum is thus grouped by the chunks alone, not by which thread ran them, so the
/// blocks of chunks the threads run may follow their measured speed (BlockShares): a thread on
/// a slower core, or one the host holds up, takes fewer. With T threads the grouping differs
/// from one thread's (one chunk), so trajectories agree to round-off (not bitwise) across
/// thread counts; for a fixed thread count they are reproducible run to run.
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

/// What a chunk's pair adds to a particle outside the chunk's rows (see above).
struct Spill {
  Vec3 force, torque;
  double rolling;  // Σ 3/8 α b |F_n| of eq. (6)
  Index j;         // the particle
};

/// A chunk's contacts done in the force loop's call `step` (one cache line each: the threads
/// wait on their neighbours' chunks, not on one another's).
struct alignas(64) ChunkDone {
  std::atomic<std::uint64_t> step{0};
};

/// A thread's figure on a cache line of its own.
struct alignas(64) PaddedDouble {
  double value = 0.0;
};

struct ForceScratch {
  // The chunks of rows (borders chunk[c], chunk[c + 1]): contiguous blocks of equal estimated
  // work (pairs, contacts at the list's build, wall candidates), chunk_count of them,
  // recomputed when the lists change; a function of the run's state and the thread count.
  std::vector<std::size_t> chunk;
  std::vector<double> row_cost;  // estimated work per row
  int chunk_threads = 0;  // the thread count the chunks are for
  std::vector<ContactBatch> batch;  // one per thread
  std::size_t chunk_builds = 0, chunk_appends = 0, chunk_rows = 0;  // what they were cut for
  // The owner row of every listed pair, taken with the chunks: the contact loop runs over the
  // pairs as one flat array (a loop per row of a few pairs paid a mispredicted exit per row).
  std::vector<Index> owner;
  // Per chunk, its spills ordered by the chunk they go to: those for chunk d are
  // spill[c][spill_to[c][d] .. spill_to[c][d + 1]).
  std::vector<std::vector<Spill>> spill;
  std::vector<std::vector<Index>> spill_to;
  std::vector<std::vector<Spill>> unsorted;  // per thread, a chunk's spills as they come
  // Which thread runs which chunks: thread t the block [blocks.first(t), blocks.first(t + 1)),
  // the same for the contacts, the spills, the second half kick and the next step's first
  // half kick (Simulation::kick_and_drift), so that each thread streams the rows it has just
  // written and a particle's data stays in one core's cache from step to step. The blocks
  // follow the threads' measured rates (BlockShares); the sums do not depend on them.
  BlockShares blocks;
  /// The rows [first, second) of thread t's block in a store of n rows: rows appended since
  /// the chunks were cut go with the last block.
  std::pair<std::size_t, std::size_t> block_rows(int t, std::size_t n) const {
    const std::size_t lo = chunk[blocks.first(t)];
    return {lo, t + 1 == blocks.threads() ? n : chunk[blocks.first(t + 1)]};
  }
  // Per chunk, the contacts that began this step and the slots of those that parted
  // (NeighborList::give_slots after the loop, in chunk order).
  std::vector<std::vector<NeighborList::NewContact>> begun;
  std::vector<std::vector<Index>> parted;
  // Per chunk d, the chunks [wait_lo[d], wait_hi[d]] that share a listed pair with it either
  // way (set with the chunks): d's spills and second half kick wait until their contacts are
  // done (they read d's positions and velocities and leave spills for its rows), not for a
  // barrier, so a thread goes on with the rows it alone touches.
  std::vector<std::size_t> wait_lo, wait_hi;
  std::unique_ptr<ChunkDone[]> done;  // per chunk
  std::size_t done_size = 0;
  std::uint64_t calls = 0;  // the steps the loop ran, the stamp in `done`
  std::uint64_t regions = 0;  // the loop's calls (parallel regions), for diagnostics
  std::vector<std::vector<std::size_t>> order;  // per thread, its chunks in contact order
  std::vector<PaddedDouble> speed;  // per thread, its largest speed per skin (first kick)
  double first_kick_seconds = 0.0;  // the last call's first step's first half kick and drift
  // Per thread, its rows' part of the exact drift measures (go_on's measure_drift), and the
  // seconds the last call spent on them (the neighbor stage's, in the caller's accounting).
  std::vector<NeighborList::DriftPart> drift_parts;
  double drift_seconds = 0.0;
  std::size_t bytes() const;
};

/// What the rebuild test says at a step's start (ForceLoopInput::go_on): the lists hold for
/// this step; the cheap bounds cannot tell, so the team takes the exact measures of the drift
/// (then drift_holds decides); or the lists must be rebuilt (leave the loop).
enum class StepStart { go, measure_drift, stop };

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
  /// The step's first half kick and the drift over `drift_dt`, in the same parallel region
  /// before the contacts (each thread its block, ForceScratch::blocks; it clears the forces);
  /// then `go_on(largest speed per skin)` on one thread: stop leaves the loop before any
  /// contact, for the caller to rebuild the lists and call it again without a first kick;
  /// measure_drift has every thread measure its block's drift since the build (the rows it
  /// has just drifted, in its cache) and then calls `drift_holds` with the exact measures on
  /// one thread: false leaves as stop does. (Those measures between two regions ended the
  /// region at a quarter of the trough's steps.)
  const HalfKick* first_kick = nullptr;
  double drift_dt = 0.0;
  std::function<StepStart(double)> go_on = nullptr;
  std::function<bool(const NeighborList::Drift&)> drift_holds = nullptr;
  /// With first_kick, go_on and kick: the steps to run in this one region. Each step after the
  /// first starts with go_on (after the last one's bookkeeping: new contacts' slots, the
  /// blocks' shares); its first half kick and drift follow the last step's second half kick
  /// chunk by chunk (half_kicks_across_steps). The caller makes sure nothing else needs to
  /// see the state between these steps.
  std::uint64_t steps = 1;
};

/// Relative cost of a row in the contact loop: a base for the row (its loads, the wall call),
/// per listed pair (the distance test), per pair in contact (model, history, accumulation),
/// per wall candidate: a plane, cylinder or cone test, or a closest point on a triangle with
/// its vertex loads. Fitted to the contact loop's time per thread and step on both bench
/// cases (the trough's planes, the rig's mesh chute; docs/performance.md, "Threads of unequal
/// speed"). It places the chunks' borders (the threads' blocks of chunks then follow their
/// measured rates, BlockShares) and weighs the particles for the domain decomposition's cuts
/// (dem/parallel). The two half kicks of a row stream its arrays twice, ~20 units: on the
/// trough the kicks took more of a step than the contacts (perf: 31 against 27 thousand
/// samples).
namespace row_cost {
constexpr double kRow = 0.5 + 20.0, kPair = 1.0, kContact = 13.0;
constexpr double kPrimitiveCandidate = 4.0, kTriangleCandidate = 10.0;
}  // namespace row_cost

/// Estimated work (row_cost units) of rows [first, last) into cost[first, last) (cost is
/// resized to last): the contacts counted at the positions of the list's build (each row's
/// insertion position for an appended one), so that it is a function of the run's state
/// alone: the same after a restart as in the uninterrupted run. The wall candidates count
/// where the walls' candidate rows are `last`.
void estimate_row_costs(const NeighborList& list, const WallSet& walls, const ParticleStore& p,
                        std::size_t first, std::size_t last, std::vector<double>& cost);

/// Computes all contact forces/torques into p.force/p.torque (zeroed first) and the
/// rolling-torque magnitudes into p.rolling_torque, then applies `kick` when given. One
/// parallel region: with `first_kick`, the first half kick and drift of each thread's block,
/// a barrier and `go_on`; then each thread's chunks (zero the chunk's rows, its pairs and
/// walls row by row), then per chunk, once the chunks it shares pairs with are done, the
/// spills for it and the kick; with `steps` > 1, that again from go_on for each further step.
/// Returns the steps whose forces and kicks were done: fewer than asked where `go_on` or
/// `drift_holds` said no (that step is kicked and drifted, its forces not computed). Dispatch by name happens in
/// make_force_loop.
using ForceLoopFn = std::uint64_t (*)(ForceLoopInput&, ForceScratch&);

/// Throws InputError (with the valid names) on unknown model names.
ForceLoopFn make_force_loop(const std::string& normal, const std::string& tangential,
                            const std::string& rolling);

}  // namespace burden::dem
