#pragma once
// Cell grid + half Verlet list with skin, contact history kept per list entry and carried
// across rebuilds by global id.
//
// Ownership rule (half list): the pair {i, j} is stored once, in the row of the particle with
// the larger radius; on equal radii, in the row of the smaller global id. Because ownership is
// decided by radius and id, never by position in the store, a pair keeps its owner (and its
// history its orientation) through re-sorts, insertions and deletions.
//
// Polydispersity without quadratic cost: a particle only searches for partners no larger than
// itself, so a small particle scans a short reach and only the (few) large ones scan wider.
// The cells are boxes: along x (the rows of CellIndex) of the *smallest* interaction range,
// 2 r_min + skin, so a search takes the x range it needs cell by cell at no cost; across
// (y, z) a few mean particle spacings (row_edge()), since each row visited costs far more
// than a candidate tested. Only occupied cells are stored (CellIndex), so the cells stay that
// fine however sparse the particles are.
//
// Insertion and deletion never force a rebuild by themselves (DESIGN.md, performance):
//  - particles appended to the store since the last build get rows of their own
//    (append(): their partners among the built particles found on the last build's grid with
//    the current positions and a cut-off widened by how far those have moved since the
//    build, among the particles appended since directly), so a feeder batch costs a search
//    of the batch only. Such a row may hold a pair the ownership rule would give to the
//    partner; the history is kept with its orientation and turned round at the next build.
//  - deletions are folded into the next build (build() with a removal mask): the store is
//    permuted into cell order and compacted in the same pass. Sinks therefore act at the
//    steps where the list is rebuilt anyway, as LIGGGHTS drops lost atoms when it re-neighbors.
// History is carried over a build by the index map of that build (new index -> the row the
// particle had), without sorting or searching by id; only a store changed behind the list's
// back (re-sorted or compacted by someone else) falls back to matching global ids.
#include <array>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "dem/core/types.hpp"
#include "dem/core/work_split.hpp"
#include "dem/neighbor/cell_index.hpp"
#include "dem/particles/particle_skin.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem {

class NeighborList {
 public:
  explicit NeighborList(double skin_m = 0.0);
  ~NeighborList();
  NeighborList(NeighborList&&) noexcept;
  NeighborList& operator=(NeighborList&&) noexcept;

  /// The base skin s_0 [m]; a particle's own is particle_skin(s_0, its skin_level).
  double skin() const { return skin_; }
  void set_skin(double skin_m) { skin_ = skin_m; }

  /// Re-sorts the particles in cell order (ParticleStore::permute) when `resort` is set, then
  /// builds the list of all owned pairs with centre distance < r_i + r_j + (s_i + s_j)/2 (the
  /// particles' skins, from p.skin_level: particle_skin.hpp), and moves the history of every
  /// pair that was in the old list to its new entry (new pairs start at 0).
  /// With `remove` (one flag per particle), the flagged particles are deleted from the store
  /// in the same permutation.
  void build(ParticleStore& p, bool resort = true, const std::vector<char>* remove = nullptr);

  /// True when the particles appended to the store since the last build (or append) can be
  /// added in place: the listed prefix of the store is unchanged.
  bool can_append(const ParticleStore& p) const {
    return built_ && rows() > 0 && p.layout() == layout_at_build_ && p.size() >= rows();
  }
  /// Adds rows for the particles [rows(), p.size()). `drift_m`: the largest displacement of a
  /// listed particle since the build (the step's displacement check). Requires can_append().
  /// New particles start without history; the list is valid until the next rebuild check.
  void append(const ParticleStore& p, double drift_m);

  /// For each particle of the last build (new index), the row it had in the list before that
  /// build, or kNoRow (inserted since, or no prior list): carries the wall-candidate history.
  static constexpr Index kNoRow = ~Index(0);
  const std::vector<Index>& previous_row() const { return previous_row_; }

  /// True when the store changed generation since the last build, or a pair left out of the
  /// list could touch (Drift::could_miss with walls at rest).
  bool needs_rebuild(const ParticleStore& p) const;

  /// True while the list was built for the store's current generation (no insertion, deletion
  /// or re-sort since): then positions_at_build() is index-aligned with the store.
  bool built_for(const ParticleStore& p) const {
    return p.generation() == generation_at_build_ && p.size() == x_at_build_.size();
  }
  /// Positions at the last build, for a displacement check fused into another pass.
  const std::vector<Vec3>& positions_at_build() const { return x_at_build_; }

  /// Largest displacement of any particle since the last build [m]; +infinity when the store
  /// changed generation since then (indices no longer match) or was never built for.
  double max_displacement(const ParticleStore& p) const;

  /// How far the particles moved since the last build, as the rebuild test needs it.
  ///
  /// A pair left out was at least r_i + r_j + (s_i + s_j)/2 apart at the build (s: the
  /// particles' skins, particle_skin.hpp); it has come nearer by at most |D_i - D_j| (D:
  /// displacement since the build), and |D_i - D_j| <= |D_i - u| + |D_j - u| for any common
  /// vector u. So it cannot touch while every |D_i - u| < s_i/2: what counts is how far the
  /// displacements *spread*, not how far they go. A stream that moves as one (a chute's, a
  /// trough's) spreads far less than its fastest particle goes: about 1.7 times fewer
  /// rebuilds than the test max |D_i| < s/2 on the trough and the rig. A wall candidate list
  /// is kept for r_i + s_i, so against walls the absolute displacement counts, with the
  /// whole skin: |D_i| + the walls' own displacement < s_i. That also keeps the appended
  /// particles' search (the last build's cells, widened by max |D_i|) short.
  struct Drift {
    static constexpr int kLevels = kMaxSkinLevel + 1;
    double largest = 0.0;  // max |D_i| [m]
    // Per skin level L [m], 0 where no particle has it: max |D_i - u| (u the centre of the
    // D_i's box) and max |D_i| over the particles of that level.
    std::array<double, kLevels> spread{}, absolute{};
    Vec3 centre = Vec3::Zero();  // u [m]
    /// A left-out pair or wall element could touch by now (base skin `skin_m`, the walls
    /// moved `wall_moved_m` since the build).
    bool could_miss(double skin_m, double wall_moved_m) const {
      for (int L = 0; L < kLevels; ++L) {
        const double s = particle_skin(skin_m, static_cast<std::uint8_t>(L));
        if (spread[L] > 0.5 * s || absolute[L] + wall_moved_m > s) return true;
      }
      return false;
    }
  };
  /// The measures, exact (two passes over the positions); +infinity as max_displacement().
  Drift drift(const ParticleStore& p) const;
  /// drift() in parts, for a team whose threads each measure their own rows (the force loop's
  /// blocks, in its parallel region): over rows [lo, hi) the box of the displacements and
  /// their largest |D_i| per level (drift_box), then, given the whole box's centre, their
  /// largest |D_i - u| per level (drift_spread); drift_of combines the parts. Minima and
  /// maxima are exact in any order: the result is drift()'s bit for bit, for any split. Only
  /// while built_for(p).
  struct alignas(64) DriftPart {  // one cache line apart per thread
    std::array<double, 3> lo{}, hi{};
    std::array<double, Drift::kLevels> spread_sq{}, absolute_sq{};
  };
  void drift_box(const ParticleStore& p, std::size_t lo, std::size_t hi, DriftPart& part) const;
  static Vec3 drift_centre(const DriftPart* parts, std::size_t count);
  void drift_spread(const ParticleStore& p, std::size_t lo, std::size_t hi, const Vec3& centre,
                    DriftPart& part) const;
  static Drift drift_of(const DriftPart* parts, std::size_t count, const Vec3& centre);

  std::size_t rows() const { return offsets_.empty() ? 0 : offsets_.size() - 1; }
  /// Rows of the last build; the rows after them were appended since.
  std::size_t built_rows() const { return built_rows_; }
  std::size_t pairs() const { return partner_.size(); }
  std::size_t builds() const { return builds_; }
  /// Batches of inserted particles added in place (append) since construction.
  std::size_t appends() const { return appends_; }
  /// The counts a restarted run goes on from (its own first build is the stopped run's last).
  void restore_counters(std::size_t builds, std::size_t appends) {
    builds_ = builds;
    appends_ = appends;
  }
  /// Candidate pairs looked at (distance or ownership tested) by the last build: the search
  /// cost, which must grow linearly with the particle count at fixed density.
  std::uint64_t last_build_checks() const { return last_build_checks_; }
  /// Edges of the last build's cells [m]: along the rows (2 r_min + skin) and across.
  double cell_size() const { return built_ ? cells_.cell_edges()[cells_.row_axis()] : 0.0; }
  double row_cell_size() const { return built_ ? cells_.cell_edges()[cells_.slow_axis()] : 0.0; }

  // CSR access: partners of owner i are partner()[offsets()[i] .. offsets()[i+1]).
  const std::vector<Index>& offsets() const { return offsets_; }
  const std::vector<Index>& partner() const { return partner_; }
  /// Tangential displacement of the contact of list entry e, oriented as seen by the owner
  /// (eq. (5) history); zero for a pair without one.
  Vec3 history_at(std::size_t e) const { return slot_history_[slot_[e]]; }
  /// Sets it (a zero value gives the slot back).
  void set_history(std::size_t e, const Vec3& h);
  /// Every entry's history, in list order (a copy: checkpoints and tests).
  std::vector<Vec3> history() const;
  /// Slots in use: the listed pairs that hold a history (in the contact loop: those that
  /// touched at its last distance test).
  std::size_t histories_held() const { return slot_history_.size() - 1 - free_slots_.size(); }

  /// The contact loop's access. Only pairs in contact hold a history (on the rig's plateau
  /// 11 % of the listed pairs): each list entry has a slot, 0 for none, and the histories are
  /// kept by slot, slot 0 being a zero that is never written. A listed pair costs 4 bytes of
  /// slot instead of 24 of history and a flag. The loop reads the slot of each pair it tests,
  /// clears it when the pair parts and, after the loop, hands the parted pairs' slots back and
  /// has slots given to the pairs that came into contact (give_slots).
  struct ContactHistory {
    Vec3* history;  // by slot
    Index* slot;    // by list entry
  };
  ContactHistory contact_history() { return {slot_history_.data(), slot_.data()}; }
  /// A contact that began this step: list entry and its history after the step.
  struct NewContact {
    Index entry;
    Vec3 history;
  };
  /// Slots for the contacts that began (in the order given), and the slots of the pairs that
  /// parted back to the free ones.
  void give_slots(const std::vector<NewContact>& begun, const std::vector<Index>& freed);

  /// Bytes held by the list and its history (for the benchmark's bytes/particle).
  std::size_t bytes() const;

 private:
  double skin_;
  bool built_ = false;
  std::uint64_t layout_at_build_ = 0;
  double r_max_ = 0.0;  // largest radius listed
  double reach_max_ = 0.0;  // largest r + s/2 listed (the reach of an appended particle's search)
  std::vector<Index> offsets_;
  std::vector<Index> partner_;
  std::vector<Index> slot_;  // per list entry, see contact_history()
  std::vector<Vec3> slot_history_{Vec3::Zero()};  // by slot; [0] is the zero of "none"
  std::vector<Index> free_slots_;
  std::vector<Vec3> x_at_build_;
  std::uint64_t generation_at_build_ = ~std::uint64_t(0);
  std::size_t builds_ = 0;
  std::size_t built_rows_ = 0;  // rows of the last build; those after were appended
  std::size_t appends_ = 0;
  std::uint64_t last_build_checks_ = 0;
  // Global ids of the rows: the old list's rows refer to these particles.
  std::vector<ParticleId> id_at_build_;
  // The last build's cells (appended particles search them too).
  CellIndex cells_;
  std::vector<Index> previous_row_;
  // Pair counts of the rows before the current build (the search's work estimate).
  std::vector<Index> old_offsets_;
  // The pairs of the list before the current build that hold a history, by old row, with
  // their slots: all that the build carries over (keep_held_history); released at the end
  // of the build.
  std::vector<Index> kept_offsets_, kept_partner_, kept_slot_;
  // Per-thread partner buffers of the search (thread 0 writes straight into partner_).
  std::vector<std::vector<Index>> thread_partner_;
  std::vector<std::size_t> search_split_;  // the search's chunks of rows (split_by_cost)
  // Per thread, its claims' first rows and where each begins in its buffer.
  std::vector<std::vector<std::pair<std::size_t, std::size_t>>> thread_segments_;
  ChunkQueue search_queue_;

  void map_previous_rows(const ParticleStore& p, const std::vector<Index>& old_index,
                         std::size_t old_rows, bool layout_known);
  void keep_held_history();
  /// A free history slot (a new one when none is free).
  Index take_slot();
  void carry_history();
  void search(const ParticleStore& p);
  /// Cell edge across the rows for this build: from the particles' local number density,
  /// between h_x and twice the largest reach (a function of the state alone: restart-exact).
  static double row_edge(const ParticleStore& p, const std::vector<char>* mask, double h_x,
                         double reach_max);
};

/// All owned pairs with centre distance < r_i + r_j + (s_i + s_j)/2 by brute force, the skins
/// from the base `skin_m` and p.skin_level (tests only).
std::vector<std::pair<ParticleId, ParticleId>> brute_force_pairs(const ParticleStore& p,
                                                                 double skin_m);

}  // namespace burden::dem
