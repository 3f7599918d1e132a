#pragma once
// The DEM decomposed over ranks (issue 10; docs/parallel.md, "The step with ranks"): the
// Domain the time loop calls. Each rank owns the particles of its recursive-bisection cell;
// at a rebuild the particles that left it migrate with their contact histories and the
// ghosts (copies of the particles within contact reach of another cell) are sent anew, between
// rebuilds only the ghosts' motion travels; the contacts across a face are evaluated on both
// sides, each keeping the force on its own particle (newton off).
//
// Histories across a change of side: the pair entries that hold a history (the owned list's,
// the ghost pairs') are kept by their particles' global ids over the rebuild, those of a
// particle that leaves travel with it, and each new entry that the lists' own carry left at
// zero and that involves a particle that arrived or left looks its pair up there. A
// particle's wall histories travel with it.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "dem/parallel/bisection.hpp"
#include "dem/parallel/communicator.hpp"
#include "dem/parallel/ghost_contacts.hpp"
#include "dem/parallel/ghost_pairs.hpp"
#include "dem/simulation/domain.hpp"

namespace burden::dem::parallel {

class DomainDecomposition final : public Domain {
 public:
  /// The ranks of `comm`; the contact models by name (as make_force_loop takes them).
  DomainDecomposition(std::shared_ptr<const Communicator> comm, const std::string& normal,
                      const std::string& tangential, const std::string& rolling);

  void max(std::vector<double>& values) override {
    const Timed timed(counters_.seconds.votes);
    comm_->max(values);
  }
  std::vector<double> gather_all(const std::vector<double>& mine) override;
  int rank_count() const override { return comm_->size(); }
  void migrate(ParticleStore& p, const NeighborList& list, const WallSet& walls,
               std::vector<char>& remove, const WorkSoFar& done) override;
  void exchange_ghosts(const ParticleStore& p, NeighborList& list, WallSet& walls) override;
  void move_ghosts(const ParticleStore& p) override;
  Inserted insert(ParticleStore& p, const Near& near,
                  const std::function<void(ParticleStore&)>& place, double drift_m) override;
  void add_ghost_forces(ParticleStore& p, const PairTable& pairs, double dt) override;
  std::vector<std::string> gather_to_root(const std::string& mine) override;
  bool root() const override { return comm_->rank() == 0; }
  std::vector<FaceHistory> face_histories(const ParticleStore& p) const override;
  void restore_face_histories(const ParticleStore& p,
                              const std::function<Vec3(ParticleId, ParticleId)>& held) override;

  /// Re-cut when max/mean work exceeds this at a rebuild (the target is 1.2), by the
  /// estimate or as measured since the last cut.
  static constexpr double kRecutImbalance = 1.1;
  /// The balance is weighed (estimated, measured, re-cut where due) at the first rebuild
  /// after this many steps since it was last (a third of a second of a trough run here:
  /// long against the host's noise, short against the flow's changes).
  static constexpr std::uint64_t kWindowSteps = 2000;

  const Communicator& communicator() const { return *comm_; }
  const Bisection& cells() const { return cells_; }
  const ParticleStore& ghosts() const { return ghosts_; }
  const GhostPairs* ghost_pairs() const { return ghost_pairs_.get(); }
  /// Counters over the run: rebuilds with a migration, cuts, particles sent away, and the
  /// bytes this rank sent (migration, ghosts at rebuilds, ghost motion between them).
  struct Counters {
    std::uint64_t rebuilds = 0, cuts = 0, migrated = 0;
    std::uint64_t ghost_refreshes = 0;  // ghosts sent anew between rebuilds (insertions)
    std::uint64_t migration_bytes = 0, ghost_bytes = 0, motion_bytes = 0;
    double last_imbalance = 1.0;      // the estimate's, at the last window's end
    double measured_imbalance = 1.0;  // the ranks' seconds over the last window
    /// Wall seconds in each collective call, the wait for the other ranks included (the
    /// migration's include the balance: the estimate, the measured window and any re-cut).
    struct Seconds {
      double motion = 0.0, migration = 0.0, balance = 0.0, ghosts = 0.0, votes = 0.0,
             insertion = 0.0;
    } seconds;
  };
  const Counters& counters() const { return counters_; }

 private:
  /// Adds the seconds of its own lifetime to a counter.
  class Timed {
   public:
    explicit Timed(double& to) : to_(to), from_(std::chrono::steady_clock::now()) {}
    ~Timed() {
      to_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - from_).count();
    }
    Timed(const Timed&) = delete;
    Timed& operator=(const Timed&) = delete;

   private:
    double& to_;
    std::chrono::steady_clock::time_point from_;
  };
  /// A pair's tangential history as seen by its first particle.
  struct PairKey {
    ParticleId a, b;
    bool operator==(const PairKey& o) const { return a == o.a && b == o.b; }
  };
  struct PairKeyHash {
    std::size_t operator()(const PairKey& k) const {
      return std::hash<ParticleId>()(k.a) * 0x9E3779B97F4A7C15ull ^ std::hash<ParticleId>()(k.b);
    }
  };
  /// Sends every other rank the ghosts it needs (within the largest radius and skin, plus
  /// `list_extra`, of its cell) and lists their pairs with the owned particles (cut-off
  /// widened by `pair_extra`): the ghost part of a rebuild, and of an insertion near a face.
  void send_ghosts(const ParticleStore& p, double skin_m, double list_extra, double pair_extra);
  /// The history of pair {a, b} seen by a, from held_: zero when not held.
  Vec3 held_history(ParticleId a, ParticleId b) const;
  /// Estimated work of each owned particle for the cuts (row_cost units; 0 where removed).
  std::vector<double> particle_work(const ParticleStore& p, const NeighborList& list,
                                    const WallSet& walls, const std::vector<char>& remove) const;
  void cut_if_unbalanced(const ParticleStore& p, const NeighborList& list, const WallSet& walls,
                         const std::vector<char>& remove, const WorkSoFar& done);

  std::shared_ptr<const Communicator> comm_;
  // The window (kWindowSteps) began at this rank's seconds of work and step count; the
  // measured seconds per estimated unit against the mean over ranks calibrates the estimate
  // to what this rank's particles cost (`calibration_`, 1 until measured).
  double busy_at_window_s_ = 0.0, calibration_ = 1.0;
  std::uint64_t steps_at_window_ = 0;
  GhostContactFn contacts_;
  Bisection cells_;
  bool cut_ = false;
  ParticleStore ghosts_;
  std::unique_ptr<GhostPairs> ghost_pairs_;
  // Per rank, the owned particles sent to it as ghosts at the last rebuild (the motion lists),
  // and where the ghosts it sent sit in ghosts_.
  std::vector<std::vector<Index>> ghost_send_;
  std::vector<std::size_t> ghost_first_, ghost_count_;
  // The reach beyond its radius within which a particle was sent as a ghost at the last
  // exchange (the largest radius and skin over all ranks); 0 before the first.
  double ghost_reach_ = 0.0;
  double skin_m_ = 0.0;  // the lists' base skin, from the first exchange
  // From migrate() to exchange_ghosts(): the histories by pair, the walls' of the particles
  // that arrived, the ids of those that left.
  std::unordered_map<PairKey, Vec3, PairKeyHash> held_;
  std::vector<WallContactHistory> arrived_walls_;
  std::unordered_set<ParticleId> departed_;
  Counters counters_;
};

}  // namespace burden::dem::parallel
