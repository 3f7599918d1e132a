#include "dem/parallel/domain_decomposition.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "dem/core/state_stream.hpp"
#include "dem/parallel/exchange_plan.hpp"
#include "dem/parallel/particle_packing.hpp"
#include "dem/particles/particle_skin.hpp"
#include "dem/simulation/force_loop.hpp"

namespace burden::dem::parallel {
namespace {

/// A pair's history as it travels with a migrating particle: seen by `a`.
struct SentHistory {
  ParticleId a = 0, b = 0;
  Vec3 history = Vec3::Zero();
};

std::string source_name(int rank, const char* what) {
  return fmt::format("rank {} ({})", rank, what);
}

}  // namespace

DomainDecomposition::DomainDecomposition(std::shared_ptr<const Communicator> comm,
                                         const std::string& normal,
                                         const std::string& tangential,
                                         const std::string& rolling)
    : comm_(std::move(comm)), contacts_(make_ghost_contacts(normal, tangential, rolling)) {
  if (!comm_) throw InputError("domain decomposition: no communicator");
}

Vec3 DomainDecomposition::held_history(ParticleId a, ParticleId b) const {
  if (auto it = held_.find({a, b}); it != held_.end()) return it->second;
  // The same spring seen from the other particle: the tangential displacement turned round.
  if (auto it = held_.find({b, a}); it != held_.end()) return -it->second;
  return Vec3::Zero();
}

std::vector<double> DomainDecomposition::particle_work(const ParticleStore& p,
                                                        const NeighborList& list,
                                                        const WallSet& walls,
                                                        const std::vector<char>& remove) const {
  // The force loop's estimate of each row (its kicks, listed pairs, contacts and wall
  // candidates at the list's build: row_cost), plus its pairs with ghosts, which this rank
  // evaluates for its own side. A particle the list does not hold yet (inserted since the
  // build) counts as a bare row. On the trough, counts alone left the downstream rank (the
  // dense layer on the bottom: contacts, wall candidates) with twice the work of the other.
  const std::size_t n = p.size(), rows = std::min(list.rows(), n);
  std::vector<double> work;
  estimate_row_costs(list, walls, p, 0, rows, work);
  work.resize(n, row_cost::kRow);
  if (ghost_pairs_) {
    const std::vector<Index>& off = ghost_pairs_->offsets();
    const std::vector<Index>& partner = ghost_pairs_->partner();
    for (std::size_t i = 0; i + 1 < off.size() && i < n; ++i)
      for (Index e = off[i]; e < off[i + 1]; ++e) {
        const Index j = partner[e];
        const double sum_r = p.radius[i] + ghosts_.radius[j];
        const bool touching = (p.x[i] - ghosts_.x[j]).squaredNorm() < sum_r * sum_r;
        work[i] += row_cost::kPair + (touching ? row_cost::kContact : 0.0);
      }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (remove[i]) work[i] = 0.0;
  return work;
}

void DomainDecomposition::cut_if_unbalanced(const ParticleStore& p, const NeighborList& list,
                                            const WallSet& walls,
                                            const std::vector<char>& remove,
                                            const WorkSoFar& done) {
  const Timed timed(counters_.seconds.balance);
  // Weighed once a window of steps (kWindowSteps), at its first rebuild: the estimate's pass
  // over the rows and the reductions cost a tenth of a rebuild's time on the trough when
  // they ran at every one.
  if (cut_ && done.steps - steps_at_window_ < kWindowSteps) return;
  std::vector<double> work = particle_work(p, list, walls, remove);
  double estimated = 0.0;
  for (const double w : work) estimated += w;
  // The window's seconds, and the seconds per estimated unit and step, this rank's against
  // all ranks' (the estimate now standing for the window's rows). The estimate misses what
  // differs between a rank's particles and its coefficients (on the trough the dense layer's
  // wall contacts cost more than it says, and one vCPU may run slower); the measured ratio
  // corrects it rank by rank, as LAMMPS' balancing by time does. The cuts then depend on
  // the timing: runs on ranks agree to round-off, not bit for bit.
  const double steps = static_cast<double>(done.steps - steps_at_window_);
  const double busy = done.busy_s - busy_at_window_s_;
  const double per_unit = estimated > 0 && steps > 0 ? busy / (estimated * steps) : 0.0;
  std::vector<double> total{busy, per_unit, per_unit > 0 ? 1.0 : 0.0}, most{busy};
  comm_->sum(total);
  comm_->max(most);
  const bool measured = cut_ && total[0] > 0 && total[1] > 0;
  if (measured) {
    counters_.measured_imbalance = most[0] * comm_->size() / total[0];
    calibration_ = per_unit > 0 ? per_unit * total[2] / total[1] : 1.0;
  }
  steps_at_window_ = done.steps;
  busy_at_window_s_ = done.busy_s;
  for (double& w : work) w *= calibration_;
  if (cut_) {
    counters_.last_imbalance = imbalance(cells_, p.x.data(), work.data(), p.size(), *comm_);
    const bool measured_over = measured && counters_.measured_imbalance > kRecutImbalance;
    if (counters_.last_imbalance <= kRecutImbalance && !measured_over) return;
  }
  cells_ = Bisection::build(p.x.data(), work.data(), p.size(), comm_->size(), *comm_);
  cut_ = true;
  ++counters_.cuts;
  counters_.last_imbalance = imbalance(cells_, p.x.data(), work.data(), p.size(), *comm_);
}

void DomainDecomposition::migrate(ParticleStore& p, const NeighborList& list,
                                  const WallSet& walls, std::vector<char>& remove,
                                  const WorkSoFar& done) {
  const Timed timed(counters_.seconds.migration);
  const int self = comm_->rank(), ranks = comm_->size();
  const std::size_t n = p.size();
  remove.resize(n, 0);
  held_.clear();
  departed_.clear();
  arrived_walls_.clear();
  ++counters_.rebuilds;

  cut_if_unbalanced(p, list, walls, remove, done);
  // Where each particle goes (a particle a sink took stays, to be deleted here).
  std::vector<std::vector<Index>> leaving(static_cast<std::size_t>(ranks));
  std::unordered_map<ParticleId, int> going_to;
  std::vector<char> leaves(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (remove[i]) continue;
    const int to = cells_.owner(p.x[i]);
    if (to == self) continue;
    leaving[static_cast<std::size_t>(to)].push_back(static_cast<Index>(i));
    going_to[p.id[i]] = to;
    leaves[i] = 1;
  }

  // The histories that may change sides, by the pairs' ids: the owned list's pairs with a
  // particle that leaves (seen by the row's particle; it goes with the leaver, and comes back
  // to the partner that stays if the leaver is its ghost now) and every ghost pair's (seen by
  // the owned one; the ghost may arrive here). The owned list carries the others itself.
  // Rows are store indices: nothing re-sorted the store since the last build.
  const std::vector<Index>& off = list.offsets();
  const std::vector<Index>& partner = list.partner();
  if (!going_to.empty())
    for (std::size_t i = 0; i < std::min(list.rows(), n); ++i)
      for (Index k = off[i]; k < off[i + 1]; ++k)
        if (leaves[i] || leaves[partner[k]])
          if (const Vec3 h = list.history_at(k); h != Vec3::Zero())
            held_[{p.id[i], p.id[partner[k]]}] = h;
  if (ghost_pairs_) {
    const std::vector<Index>& g_off = ghost_pairs_->offsets();
    const std::vector<Index>& g_partner = ghost_pairs_->partner();
    const std::vector<Vec3>& g_history = ghost_pairs_->history();
    for (std::size_t i = 0; i + 1 < g_off.size() && i < n; ++i)
      for (Index e = g_off[i]; e < g_off[i + 1]; ++e)
        if (g_history[e] != Vec3::Zero()) held_[{p.id[i], ghosts_.id[g_partner[e]]}] = g_history[e];
  }
  std::vector<std::vector<SentHistory>> histories(static_cast<std::size_t>(ranks));
  for (const auto& [key, h] : held_) {
    const auto a = going_to.find(key.a), b = going_to.find(key.b);
    if (a != going_to.end()) histories[static_cast<std::size_t>(a->second)].push_back({key.a, key.b, h});
    if (b != going_to.end() && (a == going_to.end() || a->second != b->second))
      histories[static_cast<std::size_t>(b->second)].push_back({key.a, key.b, h});
  }
  std::vector<std::vector<WallContactHistory>> wall_histories(static_cast<std::size_t>(ranks));
  if (!going_to.empty())
    for (const WallContactHistory& w : walls.contact_history())
      if (const auto to = going_to.find(w.particle); to != going_to.end())
        wall_histories[static_cast<std::size_t>(to->second)].push_back(w);

  std::vector<std::string> send(static_cast<std::size_t>(ranks));
  for (int r = 0; r < ranks; ++r) {
    if (r == self) continue;
    const auto u = static_cast<std::size_t>(r);
    StateWriter w;
    w.text(pack_particles(p, leaving[u]));
    w.array(histories[u]);
    w.array(wall_histories[u]);
    send[u] = w.release();
    counters_.migrated += leaving[u].size();
    counters_.migration_bytes += send[u].size();
    for (const Index i : leaving[u]) {
      remove[i] = 1;
      departed_.insert(p.id[i]);
    }
  }
  const std::vector<std::string> received = comm_->exchange(send);
  for (int r = 0; r < ranks; ++r) {
    const auto u = static_cast<std::size_t>(r);
    if (r == self || received[u].empty()) continue;
    const std::string source = source_name(r, "migration");
    StateReader in(received[u], source);
    const std::string particles = in.text();
    std::vector<SentHistory> h;
    std::vector<WallContactHistory> wh;
    in.array(h);
    in.array(wh);
    unpack_particles(particles, p, source);
    for (const SentHistory& s : h) held_[{s.a, s.b}] = s.history;
    arrived_walls_.insert(arrived_walls_.end(), wh.begin(), wh.end());
  }
  remove.resize(p.size(), 0);
}

void DomainDecomposition::send_ghosts(const ParticleStore& p, double skin_m, double list_extra,
                                      double pair_extra) {
  const int self = comm_->rank(), ranks = comm_->size();
  const std::size_t n = p.size();
  skin_m_ = skin_m;
  if (!ghost_pairs_) ghost_pairs_ = std::make_unique<GhostPairs>(skin_m);
  // The reach of any listed pair beyond a particle's own radius: the largest radius and the
  // largest skin over all ranks.
  std::vector<double> largest{0.0, 0.0};
  for (std::size_t i = 0; i < n; ++i) {
    largest[0] = std::max(largest[0], p.radius[i]);
    largest[1] = std::max(largest[1], particle_skin(skin_m, p.skin_level[i]));
  }
  comm_->max(largest);
  ghost_reach_ = largest[0] + largest[1];
  ghost_send_ = ghost_lists(p, n, cells_, self, ghost_reach_ + list_extra);
  std::vector<std::string> send(static_cast<std::size_t>(ranks));
  for (int r = 0; r < ranks; ++r)
    if (r != self) {
      send[static_cast<std::size_t>(r)] = pack_particles(p, ghost_send_[static_cast<std::size_t>(r)]);
      counters_.ghost_bytes += send[static_cast<std::size_t>(r)].size();
    }
  const std::vector<std::string> received = comm_->exchange(send);
  ghosts_ = ParticleStore();
  if (p.coupled()) ghosts_.enable_coupling();
  ghost_first_.assign(static_cast<std::size_t>(ranks), 0);
  ghost_count_.assign(static_cast<std::size_t>(ranks), 0);
  for (int r = 0; r < ranks; ++r) {
    const auto u = static_cast<std::size_t>(r);
    ghost_first_[u] = ghosts_.size();
    if (r != self && !received[u].empty())
      ghost_count_[u] = unpack_particles(received[u], ghosts_, source_name(r, "ghosts"));
  }
  ghost_pairs_->build(p, ghosts_, pair_extra);
}

void DomainDecomposition::exchange_ghosts(const ParticleStore& p, NeighborList& list,
                                          WallSet& walls) {
  const Timed timed(counters_.seconds.ghosts);
  const std::size_t n = p.size();
  send_ghosts(p, list.skin(), 0.0, 0.0);

  // The pairs that changed sides: their new entries (zero after the lists' own carry) take
  // the history held by ids, where a particle of the pair arrived or a ghost left from here.
  if (!held_.empty()) {
    const std::vector<Index>& previous = list.previous_row();
    const auto arrived = [&](Index i) {
      return i >= previous.size() || previous[i] == NeighborList::kNoRow;
    };
    const std::vector<Index>& off = list.offsets();
    const std::vector<Index>& partner = list.partner();
    for (std::size_t i = 0; i < std::min(list.rows(), n); ++i)
      for (Index k = off[i]; k < off[i + 1]; ++k) {
        const Index j = partner[k];
        if (!arrived(static_cast<Index>(i)) && !arrived(j)) continue;
        if (list.history_at(k) != Vec3::Zero()) continue;
        if (const Vec3 h = held_history(p.id[i], p.id[j]); h != Vec3::Zero()) list.set_history(k, h);
      }
    const std::vector<Index>& g_off = ghost_pairs_->offsets();
    const std::vector<Index>& g_partner = ghost_pairs_->partner();
    std::vector<Vec3>& g_history = ghost_pairs_->history();
    for (std::size_t i = 0; i + 1 < g_off.size(); ++i)
      for (Index e = g_off[i]; e < g_off[i + 1]; ++e) {
        const ParticleId ghost = ghosts_.id[g_partner[e]];
        if (g_history[e] != Vec3::Zero()) continue;
        if (!arrived(static_cast<Index>(i)) && departed_.count(ghost) == 0) continue;
        g_history[e] = held_history(p.id[i], ghost);
      }
  }
  if (!arrived_walls_.empty()) walls.restore_contact_history(arrived_walls_);
  held_.clear();
  departed_.clear();
  arrived_walls_.clear();
}

void DomainDecomposition::move_ghosts(const ParticleStore& p) {
  const Timed timed(counters_.seconds.motion);
  const int self = comm_->rank(), ranks = comm_->size();
  if (ranks == 1 || ghost_send_.empty()) return;  // no rebuild yet: no ghosts
  // Both sides know the sizes from the rebuild: a list of none sends nothing, and a rank
  // expects 3 vectors for each ghost it took from another.
  std::vector<std::string> send(static_cast<std::size_t>(ranks));
  std::vector<std::size_t> expected(static_cast<std::size_t>(ranks), 0);
  for (int r = 0; r < ranks; ++r) {
    const auto u = static_cast<std::size_t>(r);
    if (r == self) continue;
    if (!ghost_send_[u].empty()) send[u] = pack_ghost_motion(p, ghost_send_[u]);
    if (ghost_count_[u] > 0) expected[u] = ghost_motion_bytes(ghost_count_[u]);
    counters_.motion_bytes += send[u].size();
  }
  const std::vector<std::string> received = comm_->exchange_known(send, expected);
  for (int r = 0; r < ranks; ++r) {
    const auto u = static_cast<std::size_t>(r);
    if (r != self && !received[u].empty())
      unpack_ghost_motion(received[u], ghosts_, ghost_first_[u], ghost_count_[u],
                          source_name(r, "ghost motion"));
  }
}

Domain::Inserted DomainDecomposition::insert(ParticleStore& p, const Near& near,
                                             const std::function<void(ParticleStore&)>& place,
                                             double drift_m) {
  const Timed timed(counters_.seconds.insertion);
  const int self = comm_->rank(), ranks = comm_->size();
  std::vector<Index> shared;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (near(p, i)) shared.push_back(static_cast<Index>(i));
  // Every rank's near particles to every rank (its own included, so that all stores alike
  // hold them in rank order).
  const std::string mine = pack_particles(p, shared);
  const std::vector<std::string> received =
      comm_->exchange(std::vector<std::string>(static_cast<std::size_t>(ranks), mine));
  ParticleStore region;
  if (p.coupled()) region.enable_coupling();
  for (int r = 0; r < ranks; ++r)
    unpack_particles(r == self ? mine : received[static_cast<std::size_t>(r)], region,
                     source_name(r, "insertion"));
  const std::size_t known = region.size();
  region.set_next_id(p.next_id());
  place(region);
  // Every rank sees the same new particles, so all decide alike whether the ghosts must be
  // sent anew: not when every new particle k lies farther than r_k + the ghosts' reach + three
  // drifts from the cells but its owner's. Then no rank needs it as a ghost (the rule of a
  // resend, below), and a particle j of another cell, which has moved at most one drift out
  // of it since the last rebuild, lies farther than r_k + r_j + their skins + two drifts from
  // it (the ghosts' reach is the largest radius and skin, so also for a k larger than any
  // before): out of the lists' reach, as an append leaves out a pair (NeighborList::append).
  const double drift = std::isfinite(drift_m) ? std::max(0.0, drift_m) : 0.0;
  std::vector<Index> kept;
  std::vector<int> near_parts;
  bool near_a_face = false;
  for (std::size_t k = known; k < region.size(); ++k) {
    const int owner = cut_ ? cells_.owner(region.x[k]) : 0;
    if (owner == self) kept.push_back(static_cast<Index>(k));
    near_parts.clear();
    if (!near_a_face)
      cells_.parts_within(region.x[k], region.radius[k] + ghost_reach_ + 3.0 * drift, owner,
                          near_parts);
    near_a_face = near_a_face || !near_parts.empty();
  }
  // (Nothing kept, the store is left alone: an empty unpack would still mark it changed, and
  // its lists stale.)
  if (!kept.empty()) unpack_particles(pack_particles(region, kept), p, "insertion");
  p.set_next_id(region.next_id());
  if (region.size() == known) return Inserted::none;
  if (!(ghost_reach_ > 0.0) || !ghost_pairs_) return Inserted::rebuild;  // no ghosts yet
  if (near_a_face) {
    // The ghosts sent anew from where every particle is now, the owned lists left as they
    // are: the reach of the ghost lists grows by three drifts and the pairs' cut-off by two,
    // so that whatever they leave out was out of reach at the last rebuild as well (an owned
    // particle may have drifted out of its cell, and both partners moved since), which is
    // what the rebuild test assumes of every pair it does not list. A rebuild costs the
    // rig's ranks a list build each (feed batches every ~20 steps, the cut through the
    // feeder pipe: rebuilds 851 -> ~1 500 to 0.5 s); this costs the ghosts' part of one.
    send_ghosts(p, skin_m_, 3.0 * drift, 2.0 * drift);
    ++counters_.ghost_refreshes;
  }
  return Inserted::in_place;
}

void DomainDecomposition::add_ghost_forces(ParticleStore& p, const PairTable& pairs, double dt) {
  if (ghost_pairs_ && !ghosts_.empty()) contacts_(p, ghosts_, *ghost_pairs_, pairs, dt);
}

std::vector<double> DomainDecomposition::gather_all(const std::vector<double>& mine) {
  const Timed timed(counters_.seconds.votes);
  StateWriter w;
  w.array(mine);
  const std::vector<std::string> got =
      comm_->exchange(std::vector<std::string>(static_cast<std::size_t>(comm_->size()), w.release()));
  std::vector<double> all;
  for (int r = 0; r < comm_->size(); ++r) {
    StateReader in(got[static_cast<std::size_t>(r)], source_name(r, "skin rates"));
    std::vector<double> theirs;
    in.array(theirs);
    all.insert(all.end(), theirs.begin(), theirs.end());
  }
  return all;
}

std::vector<std::string> DomainDecomposition::gather_to_root(const std::string& mine) {
  std::vector<std::string> send(static_cast<std::size_t>(comm_->size()));
  send[0] = mine;
  std::vector<std::string> got = comm_->exchange(send);
  if (!root()) got.clear();
  return got;
}

std::vector<Domain::FaceHistory> DomainDecomposition::face_histories(const ParticleStore& p) const {
  std::vector<FaceHistory> out;
  if (!ghost_pairs_) return out;
  const std::vector<Index>& off = ghost_pairs_->offsets();
  const std::vector<Index>& partner = ghost_pairs_->partner();
  const std::vector<Vec3>& h = ghost_pairs_->history();
  for (const Index i : ghost_pairs_->rows())
    for (Index e = off[i]; e < off[i + 1]; ++e)
      if (h[e] != Vec3::Zero()) out.push_back({p.id[i], ghosts_.id[partner[e]], h[e]});
  return out;
}

void DomainDecomposition::restore_face_histories(
    const ParticleStore& p, const std::function<Vec3(ParticleId, ParticleId)>& held) {
  if (!ghost_pairs_) return;
  const std::vector<Index>& off = ghost_pairs_->offsets();
  const std::vector<Index>& partner = ghost_pairs_->partner();
  std::vector<Vec3>& h = ghost_pairs_->history();
  for (const Index i : ghost_pairs_->rows())
    for (Index e = off[i]; e < off[i + 1]; ++e) h[e] = held(p.id[i], ghosts_.id[partner[e]]);
}

}  // namespace burden::dem::parallel
