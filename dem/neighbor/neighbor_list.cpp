#include "dem/neighbor/neighbor_list.hpp"

#include "dem/core/capacity.hpp"
#include "dem/core/work_split.hpp"
#include "dem/neighbor/partner_filter.hpp"
#include "dem/particles/particle_skin.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>

namespace burden::dem {
namespace {

// Relative padding of the search reach: the cell range only has to contain every partner;
// the exact decision is the distance test, shared with the brute-force reference.
constexpr double kReachPad = 1e-9;

}  // namespace

double NeighborList::row_edge(const ParticleStore& p, const std::vector<char>* mask, double h_x,
                              double reach_max) {
  // A search pays tens of ns for each (y, z) row it visits (the row's lookup, and a loop of
  // unpredictable length: a mispredicted branch) and about a ns per candidate it tests. Rows
  // of edge H cost per particle ~ a (2R/H + 1)² + b n (2R + H)² (2R + h_x), R the reach and
  // n the number density, least near H³ ≈ 2a / (b n) whatever R: a few mean spacings.
  // kRowEdgePerSpacing was timed on bench/cases/trough (n ≈ 7e5 /m³) and the rig's stream at
  // its plateau (n ≈ 1.2e6 /m³): 2.3 while candidates were tested one at a time; since they
  // are tested eight at a time (take_partners) a candidate costs less against a row, and the
  // trough's neighbor stage is flat from 3.6 to 5 (11 % below 2.3), the rig's 6 % below.
  constexpr double kRowEdgePerSpacing = 3.6;
  // The density from how many share cubes of twice the x edge: large enough to hold a few.
  const double density = local_number_density(p, mask, 2.0 * h_x);
  const double upper = std::max(h_x, 2.0 * reach_max);
  if (!(density > 0.0)) return upper;
  return std::clamp(kRowEdgePerSpacing * std::cbrt(1.0 / density), h_x, upper);
}

NeighborList::NeighborList(double skin_m) : skin_(skin_m) {}
NeighborList::~NeighborList() = default;
NeighborList::NeighborList(NeighborList&&) noexcept = default;
NeighborList& NeighborList::operator=(NeighborList&&) noexcept = default;

void NeighborList::map_previous_rows(const ParticleStore& p,
                                     const std::vector<Index>& old_index,
                                     std::size_t old_rows, bool layout_known) {
  const std::size_t n = p.size();
  previous_row_.assign(n, kNoRow);
  if (old_rows == 0) return;
  if (layout_known) {
    // The store before this build was the listed rows plus appended particles, in order.
    const auto rows = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) if (rows >= 4096)
    for (std::int64_t k = 0; k < rows; ++k)
      if (old_index[k] < old_rows) previous_row_[k] = old_index[k];
    return;
  }
  // The store was re-sorted or compacted behind the list's back: match the global ids.
  std::vector<std::pair<ParticleId, Index>> rows;
  rows.reserve(old_rows);
  for (std::size_t r = 0; r < old_rows; ++r) rows.push_back({id_at_build_[r], Index(r)});
  std::sort(rows.begin(), rows.end());
  for (std::size_t k = 0; k < n; ++k) {
    const auto it =
        std::lower_bound(rows.begin(), rows.end(), std::pair<ParticleId, Index>{p.id[k], 0});
    if (it != rows.end() && it->first == p.id[k]) previous_row_[k] = it->second;
  }
}

void NeighborList::keep_held_history() {
  // Only pairs in contact hold a slot: ~10 % of the listed pairs in the rig's stream. Keeping
  // just those (instead of the whole old list beside the new one) is all the build carries.
  // Counted per row, then written per row, both threaded (serial, this pass was one of the
  // rebuild's largest serial parts on the rig).
  const auto n_old = static_cast<std::int64_t>(rows());
  kept_offsets_.assign(std::size_t(n_old) + 1, 0);
#pragma omp parallel for schedule(static) if (n_old >= 4096)
  for (std::int64_t r = 0; r < n_old; ++r) {
    Index kept = 0;
    for (Index e = offsets_[r]; e < offsets_[r + 1]; ++e) kept += slot_[e] != 0;
    kept_offsets_[r + 1] = kept;
  }
  std::partial_sum(kept_offsets_.begin(), kept_offsets_.end(), kept_offsets_.begin());
  kept_partner_.resize(kept_offsets_.back());
  kept_slot_.resize(kept_offsets_.back());
#pragma omp parallel for schedule(static) if (n_old >= 4096)
  for (std::int64_t r = 0; r < n_old; ++r) {
    Index k = kept_offsets_[r];
    for (Index e = offsets_[r]; e < offsets_[r + 1]; ++e)
      if (slot_[e] != 0) {
        kept_partner_[k] = partner_[e];
        kept_slot_[k] = slot_[e];
        ++k;
      }
  }
}

void NeighborList::carry_history() {
  // Turned round: the slot's history is seen by the other particle (high bit of the entry
  // while the slots are renumbered below).
  constexpr Index kTurned = Index(1) << 31;
  grow_exactly(slot_, partner_.size());
  slot_.assign(partner_.size(), 0);
  std::vector<Vec3> old_history;
  old_history.swap(slot_history_);
  slot_history_.assign(1, Vec3::Zero());
  free_slots_.clear();
  if (kept_partner_.empty()) return;
  const auto n = static_cast<std::int64_t>(rows());
  // The kept slot of the old row `row` with partner `partner`, or 0.
  const auto old_slot = [&](Index row, Index partner) -> Index {
    for (Index e = kept_offsets_[row]; e < kept_offsets_[row + 1]; ++e)
      if (kept_partner_[e] == partner) return kept_slot_[e];
    return 0;
  };
#pragma omp parallel for schedule(static) if (n >= 4096)
  for (std::int64_t i = 0; i < n; ++i) {
    const Index oi = previous_row_[i];
    if (oi == kNoRow) continue;
    for (Index e = offsets_[i]; e < offsets_[i + 1]; ++e) {
      const Index oj = previous_row_[partner_[e]];
      if (oj == kNoRow) continue;
      // The pair was listed in the row of either particle (an appended particle's row may
      // hold a pair the ownership rule gives to its partner): ξ seen by j is −ξ seen by i.
      if (const Index s = old_slot(oi, oj))
        slot_[e] = s;
      else if (const Index s_ji = old_slot(oj, oi))
        slot_[e] = s_ji | kTurned;
    }
  }
  // New slots in list order (compact, and the same whatever the thread count): the pairs
  // that left the list or lost a particle give theirs back here.
  const std::size_t entries = slot_.size();
  for (std::size_t e = 0; e < entries; ++e)
    if (const Index s = slot_[e]) {
      const Vec3& h = old_history[s & ~kTurned];
      slot_history_.push_back(s & kTurned ? Vec3(-h) : h);
      slot_[e] = static_cast<Index>(slot_history_.size() - 1);
    }
}

void NeighborList::set_history(std::size_t e, const Vec3& h) {
  Index& s = slot_[e];
  if (all_bits_zero(h)) {
    if (s != 0) free_slots_.push_back(s);
    s = 0;
    return;
  }
  if (s == 0) s = take_slot();
  slot_history_[s] = h;
}

Index NeighborList::take_slot() {
  if (free_slots_.empty()) {
    slot_history_.push_back(Vec3::Zero());
    return static_cast<Index>(slot_history_.size() - 1);
  }
  const Index s = free_slots_.back();
  free_slots_.pop_back();
  return s;
}

std::vector<Vec3> NeighborList::history() const {
  std::vector<Vec3> out(slot_.size());
  for (std::size_t e = 0; e < slot_.size(); ++e) out[e] = slot_history_[slot_[e]];
  return out;
}

void NeighborList::give_slots(const std::vector<NewContact>& begun,
                              const std::vector<Index>& freed) {
  free_slots_.insert(free_slots_.end(), freed.begin(), freed.end());
  for (const NewContact& c : begun) {
    const Index s = take_slot();
    slot_[c.entry] = s;
    slot_history_[s] = c.history;
  }
}

void NeighborList::search(const ParticleStore& p) {
  const std::size_t n = p.size();
  // Each particle's reach, r + s/2 (particle_skin.hpp): a build's scratch, as plain doubles
  // for the vector loads of take_partners.
  std::vector<double> reach_of(n);
  const auto n_signed = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) if (n_signed >= 4096)
  for (std::int64_t i = 0; i < n_signed; ++i)
    reach_of[i] = particle_reach(p, static_cast<std::size_t>(i), skin_);
  const double half_widest = 0.5 * widest_skin(p, skin_);
  grow_exactly(offsets_, n + 1);
  offsets_.assign(n + 1, 0);
  partner_.clear();
  const int threads = std::max(1, omp_get_max_threads());
  thread_partner_.resize(threads);
  thread_segments_.resize(threads);
  // Chunks of rows of about equal work, estimated by the pairs each particle had in the list
  // before this build (the stream is very uneven: a dense chute, a sparse jet), claimed by
  // the threads as they go (ChunkQueue: a slower core takes fewer). A row's partners do not
  // depend on who searched it, and the chunks are put together in row order, so the list
  // depends on neither the schedule nor the thread count.
  constexpr std::size_t kMinRowsPerChunk = 256;
  const std::size_t chunks = chunk_count(threads, n, kMinRowsPerChunk);
  split_by_cost(n, static_cast<int>(chunks), [&](std::size_t i) {
    const Index r = previous_row_[i];
    constexpr double kRowCost = 2.0, kNewRowCost = 6.0;
    return r == kNoRow || r + 1 >= old_offsets_.size()
               ? kNewRowCost
               : kRowCost + double(old_offsets_[r + 1] - old_offsets_[r]);
  }, search_split_);
  search_queue_.reset(threads, chunks);
  std::uint64_t checks = 0;
  bool overflow = false;  // more pairs than the 32-bit CSR offsets can count
#pragma omp parallel num_threads(threads) reduction(+ : checks)
  {
    // Thread 0 climbs from row 0 (ChunkQueue), so its first rows are the list's prefix and go
    // straight into it; any other claim (the other threads', and thread 0's once it helps
    // another pair) fills the thread's buffer, a segment per claim, copied into place. A team
    // smaller than asked for still runs every chunk (ChunkQueue::claim).
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    std::vector<Index>* out = t == 0 ? &partner_ : &thread_partner_[t];
    std::vector<std::pair<std::size_t, std::size_t>>& segments = thread_segments_[t];
    thread_partner_[t].clear();  // partner_ was cleared above
    segments.clear();
    std::size_t m = 0;  // entries of `*out` in use: the vector serves as a buffer grown ahead
    std::size_t prefix_rows = t == 0 ? 0 : n + 1;  // rows of the prefix so far (thread 0)
    std::size_t prefix_m = 0;                        // and its entries
    // Raw pointers: the writes into `out` would otherwise make the compiler reload the
    // arrays' data pointers for every candidate.
    const Vec3* X = p.x.data();
    const double* R = p.radius.data();
    const double* Rho = reach_of.data();
    const ParticleId* ids = p.id.data();
    const Index* sorted = cells_.order().data();
    const bool in_store_order = cells_.order_is_identity();
    const auto search_rows = [&](std::size_t begin, std::size_t end) {
      if (begin == prefix_rows) {
        prefix_rows = end;  // goes on with the prefix, in place
      } else {
        if (out == &partner_) {  // thread 0 leaves the prefix: its buffer from here on
          prefix_m = m;
          prefix_rows = n + 1;
          out = &thread_partner_[t];
          m = 0;
        }
        segments.push_back({begin, m});
      }
      for (std::size_t i = begin; i < end; ++i) {
        const Vec3 xi = X[i];
        const double ri = R[i], rho_i = Rho[i];
        const ParticleId idi = ids[i];
        // Partners are no larger than i, so none lies beyond rho_i + r_i + the widest skin / 2.
        const double reach = (rho_i + ri + half_widest) * (1.0 + kReachPad);
        const std::size_t before = m;
        cells_.for_each_cell_near(xi, reach, [&](Index k0, Index k1) {
          checks += k1 - k0;
          constexpr std::size_t kVectorSlack = 8;  // take_partners stores eight at a time
          if (out->size() < m + (k1 - k0) + kVectorSlack) {
            const std::size_t need =
                std::max(out->size() + out->size() / 8, m + (k1 - k0) + kVectorSlack);
            resize_by_little(*out, need);
          }
          Index* o = out->data();
          if (in_store_order) {  // the cells' runs are runs of the store: vector loads
            m = take_partners(X->data(), R, Rho, ids, k0, k1, xi, ri, rho_i, idi, o, m);
            return;
          }
          // Without branches (whether a candidate is taken is unpredictable): every candidate
          // is written, and the count advances over the taken ones only.
          for (Index k = k0; k < k1; ++k) {
            const Index j = sorted[k];
            const double rj = R[j];
            o[m] = j;
            m += owns(ri, idi, rj, ids[j]) & within_reach(xi, X[j], rho_i, Rho[j]);
          }
        });
        offsets_[i + 1] = static_cast<Index>(m - before);
      }
    };
    std::size_t lo = 0, hi = 0;
    while (search_queue_.claim(static_cast<int>(t), lo, hi))
      search_rows(search_split_[lo], search_split_[hi]);
    out->resize(m);
    if (out != &partner_ && t == 0) partner_.resize(prefix_m);
#pragma omp barrier
#pragma omp single
    {
      std::uint64_t total = 0;
      for (std::size_t i = 1; i <= n; ++i) total += offsets_[i];
      overflow = total > std::numeric_limits<Index>::max();
      if (!overflow) {
        std::partial_sum(offsets_.begin(), offsets_.end(), offsets_.begin());
        partner_.resize(offsets_[n]);  // keeps thread 0's rows, which are the prefix
        trim_slack(partner_);
      }
    }
    // Each segment: the rows from its first one to the next segment's (in the buffer's order).
    const std::vector<Index>& buffer = thread_partner_[t];
    for (std::size_t k = 0; !overflow && k < segments.size(); ++k) {
      const std::size_t from = segments[k].second;
      const std::size_t to = k + 1 < segments.size() ? segments[k + 1].second : buffer.size();
      std::copy(buffer.begin() + from, buffer.begin() + to,
                partner_.begin() + offsets_[segments[k].first]);
    }
  }
  last_build_checks_ = checks;
  if (overflow)
    throw InputError(fmt::format("neighbor list of {} particles exceeds {} pairs; use a smaller "
                                 "skin or fewer particles",
                                 n, std::numeric_limits<Index>::max()));
}

void NeighborList::build(ParticleStore& p, bool resort, const std::vector<char>* remove) {
  if (!(skin_ >= 0.0) || !std::isfinite(skin_))
    throw InputError(fmt::format("neighbor-list skin must be a finite length >= 0 m, got {}",
                                 skin_));
  if (p.size() >= std::numeric_limits<Index>::max())
    throw InputError(fmt::format("neighbor list supports fewer than {} particles, got {}",
                                 std::numeric_limits<Index>::max(), p.size()));
  if (remove && remove->size() != p.size())
    throw std::logic_error("NeighborList::build: removal mask does not match the store");
  const bool layout_known = can_append(p);
  const std::size_t old_rows = built_ ? rows() : 0;
  const bool removing = remove && std::find(remove->begin(), remove->end(), char(1)) != remove->end();

  // old_index[k]: the index, before this build, of the particle now at k.
  std::vector<Index> old_index;
  if (removing && !resort) {
    // Compact in store order first; the grid is then binned over the survivors.
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!(*remove)[i]) old_index.push_back(static_cast<Index>(i));
    p.permute(old_index);
  }
  const std::vector<char>* mask = removing && resort ? remove : nullptr;
  // Cells of the smallest interaction range along x, coarser across (see the header).
  double r_min = std::numeric_limits<double>::infinity(), r_max = 0.0;
  const auto n_store = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static) if (n_store >= 4096) reduction(min : r_min) \
    reduction(max : r_max)
  for (std::int64_t i = 0; i < n_store; ++i)
    if (!mask || !(*mask)[i]) {
      r_min = std::min(r_min, p.radius[i]);
      r_max = std::max(r_max, p.radius[i]);
    }
  const double h_x = std::isfinite(r_min) ? 2.0 * r_min + skin_ : 1.0;
  cells_.build(p, h_x, row_edge(p, mask, h_x, 2.0 * r_max + skin_), mask);

  if (resort) {
    const std::vector<Index>& order = cells_.order();
    bool identity = order.size() == p.size();
    for (std::size_t k = 0; k < order.size() && identity; ++k) identity = order[k] == k;
    if (!identity) {
      old_index = order;
      p.permute(old_index);
    }
    // The store is now in cell order, so the cells' ranges of order() index it directly.
    cells_.order_became_identity();
  }
  if (old_index.empty()) {
    old_index.resize(p.size());
    std::iota(old_index.begin(), old_index.end(), Index(0));
  }
  map_previous_rows(p, old_index, old_rows, layout_known);

  keep_held_history();
  offsets_.swap(old_offsets_);  // the old rows' pair counts estimate the search's work
  search(p);
  carry_history();
  // Scratch of this build only (a few % of the list in a flowing stream): not kept.
  release(kept_offsets_);
  release(kept_partner_);
  release(kept_slot_);

  // The positions and ids at the build, the largest radius and reach: one threaded pass.
  const auto n = static_cast<std::int64_t>(p.size());
  grow_exactly(x_at_build_, p.size());
  x_at_build_.resize(p.size());
  grow_exactly(id_at_build_, p.size());
  id_at_build_.resize(p.size());
  double radius_max = 0.0, reach_max = 0.0;
#pragma omp parallel for schedule(static) if (n >= 4096) reduction(max : radius_max, reach_max)
  for (std::int64_t i = 0; i < n; ++i) {
    x_at_build_[i] = p.x[i];
    id_at_build_[i] = p.id[i];
    radius_max = std::max(radius_max, p.radius[i]);
    reach_max = std::max(reach_max, particle_reach(p, static_cast<std::size_t>(i), skin_));
  }
  generation_at_build_ = p.generation();
  layout_at_build_ = p.layout();
  built_rows_ = p.size();
  r_max_ = radius_max;
  reach_max_ = reach_max;
  built_ = true;
  ++builds_;
}

void NeighborList::append(const ParticleStore& p, double drift_m) {
  if (!can_append(p)) throw std::logic_error("NeighborList::append: the list is stale");
  const std::size_t first = rows(), last = p.size();
  if (first == last) return;
  const double drift = std::isfinite(drift_m) ? std::max(0.0, drift_m) : 0.0;
  const auto reach_of = [&](std::size_t j) { return particle_reach(p, j, skin_); };
  double r_max_new = 0.0, reach_max_new = 0.0;
  for (std::size_t n = first; n < last; ++n) {
    r_max_new = std::max(r_max_new, p.radius[n]);
    reach_max_new = std::max(reach_max_new, reach_of(n));
  }
  grow_by_little(offsets_, offsets_.size() + (last - first));
  grow_by_little(x_at_build_, last);
  grow_by_little(id_at_build_, last);
  const Index* sorted = cells_.order().data();
  for (std::size_t n = first; n < last; ++n) {
    const Vec3& xn = p.x[n];
    const double rho_n = reach_of(n);
    const std::size_t before = partner_.size();
    grow_by_little(partner_, before + 64);
    // A listed particle j has moved up to `drift` since the build (or its own insertion): a
    // pair farther than r_n + r_j + skin + drift now was farther than r_n + r_j + skin apart
    // from where the list knows them, as a pair left out at a build (see Drift).
    const double reach = (rho_n + reach_max_ + drift) * (1.0 + kReachPad) + drift;
    cells_.for_each_cell_near(xn, reach, [&](Index k0, Index k1) {
      for (Index k = k0; k < k1; ++k) {
        const Index j = sorted[k];
        if (within_reach(xn, p.x[j], rho_n, reach_of(j), drift)) partner_.push_back(j);
      }
    });
    // The particles appended since the build (not in its cells) and the rest of this batch:
    // few, so directly.
    const auto direct = [&](std::size_t m) {
      if (within_reach(xn, p.x[m], rho_n, reach_of(m), drift))
        partner_.push_back(static_cast<Index>(m));
    };
    for (std::size_t m = built_rows_; m < first; ++m) direct(m);
    for (std::size_t m = n + 1; m < last; ++m) direct(m);
    offsets_.push_back(offsets_.back() + static_cast<Index>(partner_.size() - before));
  }
  resize_by_little(slot_, partner_.size(), Index(0));
  x_at_build_.insert(x_at_build_.end(), p.x.begin() + first, p.x.end());
  id_at_build_.insert(id_at_build_.end(), p.id.begin() + first, p.id.end());
  r_max_ = std::max(r_max_, r_max_new);
  reach_max_ = std::max(reach_max_, reach_max_new);
  generation_at_build_ = p.generation();
  ++appends_;
}

bool NeighborList::needs_rebuild(const ParticleStore& p) const {
  if (p.generation() != generation_at_build_ || p.size() != x_at_build_.size()) return true;
  return drift(p).could_miss(skin_, 0.0);
}

double NeighborList::max_displacement(const ParticleStore& p) const {
  if (p.generation() != generation_at_build_ || p.size() != x_at_build_.size())
    return std::numeric_limits<double>::infinity();
  const auto n = static_cast<std::int64_t>(p.size());
  double max_sq = 0.0;
#pragma omp parallel for reduction(max : max_sq) schedule(static)
  for (std::int64_t i = 0; i < n; ++i)
    max_sq = std::max(max_sq, (p.x[i] - x_at_build_[i]).squaredNorm());
  return std::sqrt(max_sq);
}

NeighborList::Drift NeighborList::drift(const ParticleStore& p) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Drift d;
  if (!built_for(p)) {
    d.largest = kInf;
    d.spread.fill(kInf);
    d.absolute.fill(kInf);
    return d;
  }
  const std::size_t n = p.size();
  const int threads = n >= 4096 ? omp_get_max_threads() : 1;
  std::vector<DriftPart> parts(static_cast<std::size_t>(threads));
  Vec3 centre = Vec3::Zero();
#pragma omp parallel num_threads(threads)
  {
    const auto team = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t lo = n * t / team, hi = n * (t + 1) / team;
    drift_box(p, lo, hi, parts[t]);
#pragma omp barrier
#pragma omp single
    centre = drift_centre(parts.data(), team);
    drift_spread(p, lo, hi, centre, parts[t]);
  }
  return drift_of(parts.data(), parts.size(), centre);
}

namespace {

/// Per skin level, the largest of the values a row adds. Four interleaved sets: with one, each
/// update waits for the store of the last (most rows share level 0: a chain through memory
/// that took three quarters of the measure's time); four chains overlap.
class MaxByLevel {
 public:
  void add(std::size_t row, std::uint8_t level, double value) {
    double& m = sets_[row & 3][level];
    m = std::max(m, value);
  }
  std::array<double, NeighborList::Drift::kLevels> result() const {
    std::array<double, NeighborList::Drift::kLevels> r{};
    for (const auto& set : sets_)
      for (std::size_t L = 0; L < r.size(); ++L) r[L] = std::max(r[L], set[L]);
    return r;
  }

 private:
  std::array<std::array<double, NeighborList::Drift::kLevels>, 4> sets_{};
};

}  // namespace

void NeighborList::drift_box(const ParticleStore& p, std::size_t lo, std::size_t hi,
                             DriftPart& part) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double lo0 = kInf, lo1 = kInf, lo2 = kInf, hi0 = -kInf, hi1 = -kInf, hi2 = -kInf;
  MaxByLevel absolute_sq;
  const std::uint8_t* level = p.skin_level.data();
  for (std::size_t i = lo; i < hi; ++i) {
    const Vec3 D = p.x[i] - x_at_build_[i];
    lo0 = std::min(lo0, D[0]), hi0 = std::max(hi0, D[0]);
    lo1 = std::min(lo1, D[1]), hi1 = std::max(hi1, D[1]);
    lo2 = std::min(lo2, D[2]), hi2 = std::max(hi2, D[2]);
    absolute_sq.add(i, level[i], D.squaredNorm());
  }
  part.lo = {lo0, lo1, lo2};
  part.hi = {hi0, hi1, hi2};
  part.absolute_sq = absolute_sq.result();
}

Vec3 NeighborList::drift_centre(const DriftPart* parts, std::size_t count) {
  // The centre of the box of the D_i (0 without particles: no row in any part).
  Vec3 centre = Vec3::Zero();
  for (int d = 0; d < 3; ++d) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t u = 0; u < count; ++u) {
      lo = std::min(lo, parts[u].lo[d]);
      hi = std::max(hi, parts[u].hi[d]);
    }
    if (lo <= hi) centre[d] = 0.5 * (lo + hi);
  }
  return centre;
}

void NeighborList::drift_spread(const ParticleStore& p, std::size_t lo, std::size_t hi,
                                const Vec3& centre, DriftPart& part) const {
  MaxByLevel spread_sq;
  const std::uint8_t* level = p.skin_level.data();
  for (std::size_t i = lo; i < hi; ++i) {
    const Vec3 D = p.x[i] - x_at_build_[i];
    spread_sq.add(i, level[i], (D - centre).squaredNorm());
  }
  part.spread_sq = spread_sq.result();
}

NeighborList::Drift NeighborList::drift_of(const DriftPart* parts, std::size_t count,
                                           const Vec3& centre) {
  // 0 for a level no particle has: it then never decides (every level's threshold and bound
  // grow in proportion to its skin), and no infinity meets the walls' displacement.
  Drift d;
  d.centre = centre;
  for (int L = 0; L < Drift::kLevels; ++L) {
    double spread_sq = 0.0, absolute_sq = 0.0;
    for (std::size_t u = 0; u < count; ++u) {
      spread_sq = std::max(spread_sq, parts[u].spread_sq[L]);
      absolute_sq = std::max(absolute_sq, parts[u].absolute_sq[L]);
    }
    d.spread[L] = std::sqrt(spread_sq);
    d.absolute[L] = std::sqrt(absolute_sq);
  }
  d.largest = *std::max_element(d.absolute.begin(), d.absolute.end());
  return d;
}

std::size_t NeighborList::bytes() const {
  const auto held = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t total = held(offsets_) + held(partner_) + held(slot_) + held(slot_history_) +
                      held(free_slots_) + held(x_at_build_) + held(id_at_build_) +
                      cells_.bytes() + held(previous_row_) + held(old_offsets_) +
                      held(kept_offsets_) + held(kept_partner_) + held(kept_slot_) +
                      held(thread_partner_);
  for (const auto& buffer : thread_partner_) total += held(buffer);
  return total;
}

std::vector<std::pair<ParticleId, ParticleId>> brute_force_pairs(const ParticleStore& p,
                                                                 double skin_m) {
  std::vector<std::pair<ParticleId, ParticleId>> out;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = 0; j < p.size(); ++j)
      if (i != j && owns(p.radius[i], p.id[i], p.radius[j], p.id[j]) &&
          within_reach(p.x[i], p.x[j], particle_reach(p, i, skin_m), particle_reach(p, j, skin_m)))
        out.emplace_back(p.id[i], p.id[j]);
  return out;
}

}  // namespace burden::dem
