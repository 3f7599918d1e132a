#include "dem/simulation/force_loop.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <thread>

#include "dem/simulation/contact_eval.hpp"
#include "dem/core/capacity.hpp"
#include "dem/core/work_split.hpp"

namespace burden::dem {

std::size_t ForceScratch::bytes() const {
  std::size_t b = 0;
  for (const auto& c : batch) b += c.bytes();
  for (const auto& v : spill) b += v.capacity() * sizeof(Spill);
  for (const auto& v : unsorted) b += v.capacity() * sizeof(Spill);
  for (const auto& v : spill_to) b += v.capacity() * sizeof(Index);
  for (const auto& v : begun) b += v.capacity() * sizeof(NeighborList::NewContact);
  for (const auto& v : parted) b += v.capacity() * sizeof(Index);
  for (const auto& v : order) b += v.capacity() * sizeof(std::size_t);
  b += (wait_lo.capacity() + wait_hi.capacity()) * sizeof(std::size_t) +
       done_size * sizeof(ChunkDone) + speed.capacity() * sizeof(PaddedDouble);
  return b + row_cost.capacity() * sizeof(double) +
         chunk.capacity() * sizeof(std::size_t) +
         owner.capacity() * sizeof(Index);
}

void estimate_row_costs(const NeighborList& list, const WallSet& walls, const ParticleStore& p,
                        std::size_t first, std::size_t last, std::vector<double>& cost) {
  const auto& off = list.offsets();
  const auto& partner = list.partner();
  const auto& wall_off = walls.candidate_offsets();
  const bool have_walls = wall_off.size() == last + 1;
  const Vec3* X = list.positions_at_build().data();
  const double* R = p.radius.data();
  resize_by_little(cost, last);
  const auto lo = static_cast<std::int64_t>(first), hi = static_cast<std::int64_t>(last);
#pragma omp parallel for schedule(static) if (hi - lo >= 4096)
  for (std::int64_t i = lo; i < hi; ++i) {
    int touching = 0;
    for (Index e = off[i]; e < off[i + 1]; ++e) {
      const Index j = partner[e];
      const double sum_r = R[i] + R[j];
      touching += (X[i] - X[j]).squaredNorm() < sum_r * sum_r;
    }
    double c = row_cost::kRow + row_cost::kPair * double(off[i + 1] - off[i]) + row_cost::kContact * touching;
    if (have_walls && wall_off[i + 1] != wall_off[i]) {
      const auto triangles = static_cast<double>(walls.triangle_candidates(static_cast<Index>(i)));
      c += row_cost::kPrimitiveCandidate * (double(wall_off[i + 1] - wall_off[i]) - triangles) +
           row_cost::kTriangleCandidate * triangles;
    }
    cost[i] = c;
  }
}

namespace {

constexpr int kMaxWallTouches = 16;

/// The owner row of each listed pair of rows [0, n).
void list_owners(const NeighborList& list, std::size_t n, std::vector<Index>& owner) {
  const auto& off = list.offsets();
  resize_by_little(owner, list.pairs());
  const auto rows = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) if (rows >= 4096)
  for (std::int64_t i = 0; i < rows; ++i)
    for (Index e = off[i]; e < off[i + 1]; ++e) owner[e] = static_cast<Index>(i);
}

// A chunk holds at least this many rows: below it most of its contacts would spill (the
// pairs across chunk borders must stay a small part of the contacts).
constexpr std::size_t kMinRowsPerChunk = 512;

/// ForceScratch::wait_lo/wait_hi for the chunks just cut: the chunks each chunk's rows have
/// listed partners in, then widened by the chunks that have partners in it.
void chunk_reach(const NeighborList& list, ForceScratch& s) {
  const std::size_t chunks = s.chunk.size() - 1;
  const auto& off = list.offsets();
  const auto& partner = list.partner();
  std::vector<std::size_t> lo(chunks), hi(chunks);
  const auto n_chunks = static_cast<std::int64_t>(chunks);
#pragma omp parallel for schedule(static) if (off.back() >= 16384)
  for (std::int64_t c = 0; c < n_chunks; ++c) {
    const auto first = s.chunk.begin() + 1, last = s.chunk.end();
    const auto own = static_cast<std::size_t>(c);
    std::size_t a = own, z = own;
    for (Index e = off[s.chunk[own]]; e < off[s.chunk[own + 1]]; ++e) {
      const auto d = static_cast<std::size_t>(std::upper_bound(first, last, partner[e]) - first);
      a = std::min(a, d);
      z = std::max(z, d);
    }
    lo[c] = a;
    hi[c] = z;
  }
  s.wait_lo = lo;
  s.wait_hi = hi;
  for (std::size_t c = 0; c < chunks; ++c)
    for (std::size_t d = lo[c]; d <= hi[c]; ++d) {  // c may touch d: d waits for c too
      s.wait_lo[d] = std::min(s.wait_lo[d], c);
      s.wait_hi[d] = std::max(s.wait_hi[d], c);
    }
}

/// Cuts the rows into chunks of about equal work, with the chunks each one shares pairs with
/// (chunk_reach); recomputed only when the list changed.
void balance_rows(const NeighborList& list, const WallSet& walls, const ParticleStore& p,
                  std::size_t n, int threads, ForceScratch& s) {
  const bool same_build = s.chunk_builds == list.builds();
  if (!s.chunk.empty() && s.chunk.back() == n && s.chunk_rows == n && same_build &&
      s.chunk_appends == list.appends() && s.chunk_threads == threads)
    return;
  s.chunk_rows = n;
  s.chunk_builds = list.builds();
  s.chunk_appends = list.appends();
  s.chunk_threads = threads;
  list_owners(list, n, s.owner);
  const std::size_t chunks = chunk_count(threads, n, kMinRowsPerChunk);
  if (chunks == 1) {
    s.chunk = {0, n};
    s.row_cost.clear();
    s.wait_lo.assign(1, 0);
    s.wait_hi.assign(1, 0);
    return;
  }
  // After appends only, the rows before them keep their costs.
  const std::size_t first = same_build && s.row_cost.size() <= n ? s.row_cost.size() : 0;
  estimate_row_costs(list, walls, p, first, n, s.row_cost);
  split_by_cost(n, static_cast<int>(chunks), [&](std::size_t i) { return s.row_cost[i]; },
                s.chunk);
  chunk_reach(list, s);
}

/// The distance test over the listed pairs [first, last) (at most a batch), run as one flat
/// loop: the pairs in contact are appended to the batch (m counts them) with their history
/// slots, branch-free; a pair that has parted gives its slot back (into `parted`: see
/// NeighborList::contact_history).
template <class Tangential>
void collect_pairs(const Vec3* X, const double* Rad, const Index* Owner, const Index* Partner,
                   Index* Slot, Index first, Index last, ContactBatch& b, std::size_t& m,
                   std::vector<Index>& parted) {
  b.reserve(ContactBatch::kSize);
  Index* bi = b.i.data();
  Index* bj = b.j.data();
  Index* be = b.e.data();
  Index* bs = b.s.data();
  // The count in a register: through the reference it went to memory and back every pair.
  std::size_t count = m;
  for (Index e = first; e < last; ++e) {
    const Index i = Owner[e], j = Partner[e];
    const double sum_r = Rad[i] + Rad[j];
    const bool touching = (X[i] - X[j]).squaredNorm() < sum_r * sum_r;
    Index slot = 0;
    if constexpr (Tangential::has_history) {
      slot = Slot[e];
      // One rarely taken branch (a pair that has just come apart), not one on `touching`,
      // which is as unpredictable as the flow.
      if (slot != 0 && !touching) {
        parted.push_back(slot);
        Slot[e] = 0;
      }
    }
    bi[count] = i;
    bj[count] = j;
    be[count] = e;
    bs[count] = slot;
    count += touching;
  }
  m = count;
}

/// Where a chunk's pairs add forces, torques and rolling magnitudes: the store for the
/// chunk's rows [lo, hi), a spill entry for any other particle.
struct Accumulators {
  Vec3* F;
  Vec3* T;
  double* R;
  std::size_t lo, hi;
  std::vector<Spill>* spills;
  bool holds(std::size_t k) const { return k - lo < hi - lo; }  // lo <= k < hi
};

/// Adds the batch's results to the chunk's accumulators, in batch order, and stores the
/// updated histories.
template <class Tangential, class Rolling>
void add_batch(const ContactBatch& b, std::size_t m, const Accumulators& own, Vec3* Hist,
               std::vector<NeighborList::NewContact>& begun) {
  for (std::size_t c = 0; c < m; ++c) {
    const Index i = b.i[c], j = b.j[c];  // i is always one of the chunk's rows
    const Vec3 Fij(b.fx[c], b.fy[c], b.fz[c]);
    const Vec3 Tj(b.tjx[c], b.tjy[c], b.tjz[c]);
    own.F[i] += Fij;
    own.T[i] += Vec3(b.tix[c], b.tiy[c], b.tiz[c]);
    if constexpr (Rolling::enabled) own.R[i] += b.rolling_i[c];
    if (own.holds(j)) {
      own.F[j] -= Fij;
      own.T[j] += Tj;
      if constexpr (Rolling::enabled) own.R[j] += b.rolling_j[c];
    } else {
      own.spills->push_back({-Fij, Tj, Rolling::enabled ? b.rolling_j[c] : 0.0, j});
    }
    if constexpr (Tangential::has_history) {
      const Vec3 h(b.hx[c], b.hy[c], b.hz[c]);
      if (b.s[c] != 0)
        Hist[b.s[c]] = h;
      else  // begun this step: a slot is given after the loop (NeighborList::give_slots)
        begun.push_back({b.e[c], h});
    }
  }
}

/// A chunk's spills ordered by the chunk they go to, in the order they came within each
/// (a counting sort: spill_to gives each target chunk's range).
void sort_spills(const std::vector<Spill>& unsorted, const std::vector<std::size_t>& chunk,
                 std::vector<Spill>& sorted, std::vector<Index>& to) {
  const std::size_t chunks = chunk.size() - 1;
  to.assign(chunks + 1, 0);
  const auto target = [&](Index j) {
    return static_cast<std::size_t>(std::upper_bound(chunk.begin() + 1, chunk.end(), j) -
                                    chunk.begin() - 1);
  };
  for (const Spill& e : unsorted) ++to[target(e.j) + 1];
  for (std::size_t d = 0; d < chunks; ++d) to[d + 1] += to[d];
  resize_by_little(sorted, unsorted.size());
  for (const Spill& e : unsorted) sorted[to[target(e.j)]++] = e;  // to[d]: end of d now
  for (std::size_t d = chunks; d > 0; --d) to[d] = to[d - 1];
  to[0] = 0;
}

/// The wall contacts of one particle (they touch only it), one at a time.
template <class Normal, class Tangential, class Rolling>
void wall_contacts(ForceLoopInput& in, std::size_t i, WallTouch* touch, Vec3* F, Vec3* T,
                   double* R) {
  const ParticleStore& p = in.p;
  const int k = in.walls.touches(static_cast<Index>(i), p, touch, kMaxWallTouches);
  for (int c = 0; c < k; ++c) {
    const WallTouch& w = touch[c];
    const double ri_c = p.radius[i] - w.overlap_m;
    const Vec3 v_rel = p.v[i] - ri_c * p.omega[i].cross(w.normal) - w.wall_velocity;
    const double v_n = v_rel.dot(w.normal);
    const auto& pp = in.pairs(p.material[i], w.material);
    const contact::NormalResult nr = Normal::eval(pp, w.overlap_m, v_n, p.mass[i], p.radius[i]);
    const Vec3 v_t = v_rel - v_n * w.normal;
    const Vec3 Ft = Tangential::eval(pp, nr, w.normal, v_t, *w.history, p.mass[i], in.dt);
    F[i] += nr.force * w.normal + Ft;
    T[i] -= ri_c * w.normal.cross(Ft);
    if constexpr (Rolling::enabled) R[i] += Rolling::magnitude(p.alpha[i], nr);
  }
}

/// Waits until chunk c's contacts of call `stamp` are done (spins briefly, then yields: the
/// other thread may be off its core).
inline void wait_for(const ChunkDone& c, std::uint64_t stamp) {
  for (int spins = 0; c.step.load(std::memory_order_acquire) != stamp; ++spins) {
    if (spins < 4096) {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    } else {
      std::this_thread::yield();
    }
  }
}

/// Thread t's chunks [first, last) of a team of `team` in the order its contacts run: those
/// next to another thread's block first (that thread's chunks wait for them), so that the
/// spills and kicks, which run in the reverse order, seldom wait.
void contact_order(std::size_t t, std::size_t team, std::size_t first, std::size_t last,
                   std::vector<std::size_t>& order) {
  order.clear();
  std::size_t a = first, z = last;
  const bool low_border = t > 0, high_border = t + 1 < team;
  for (bool from_top = high_border; a < z; from_top = low_border && high_border ? !from_top
                                                                                 : from_top)
    order.push_back(from_top ? --z : a++);
}

/// A step's bookkeeping once its contacts, spills and kicks are all done, on one thread: the
/// contacts that began and parted, in chunk order (their slots' numbers follow the chunks; the
/// histories do not), and the step counted for the blocks' shares.
void finish_step(ForceLoopInput& in, ForceScratch& s, std::size_t chunks) {
  s.blocks.end_step();
  for (std::size_t c = 0; c < chunks; ++c) in.neighbors.give_slots(s.begun[c], s.parted[c]);
}

template <class Normal, class Tangential, class Rolling>
std::uint64_t force_loop(ForceLoopInput& in, ForceScratch& s) {
  ParticleStore& p = in.p;
  const std::size_t n = p.size();
  // Small systems run on one thread: starting threads would cost more than the loop.
  constexpr std::size_t kMinParticlesForThreads = 256;
  const int threads = n < kMinParticlesForThreads ? 1 : omp_get_max_threads();
  s.batch.resize(threads);
  s.unsorted.resize(threads);
  const auto& off = in.neighbors.offsets();
  const auto& partner = in.neighbors.partner();
  const double dt = in.dt;
  const bool walls = in.walls.size() > 0;
  const HalfKick* kick = in.kick;
  // The step rebuilds or extends the list before its forces (Simulation::step): a list with
  // other rows than the store is a caller's error, not a case to compute around.
  if (in.neighbors.rows() != n)
    throw std::logic_error("force loop: the neighbor list does not match the store");
  balance_rows(in.neighbors, in.walls, p, n, threads, s);
  const std::size_t chunks = s.chunk.size() - 1;
  s.blocks.fit(threads, chunks);
  s.spill.resize(chunks);
  s.spill_to.resize(chunks);
  s.begun.resize(chunks);
  s.parted.resize(chunks);
  if (s.done_size < chunks) {
    s.done = std::make_unique<ChunkDone[]>(chunks);
    s.done_size = chunks;
  }
  s.order.resize(threads);
  s.speed.resize(threads);
  s.drift_parts.resize(threads);
  s.drift_seconds = 0.0;
  const HalfKick* first_kick = in.first_kick;
  // Several steps only with the first half kick and go_on (each step's start) and the second
  // half kick (the next step's first follows it on the same rows).
  const std::uint64_t steps = first_kick && kick && in.go_on ? std::max<std::uint64_t>(1, in.steps)
                                                             : 1;
  const std::uint64_t base = s.calls;  // step k of this call stamps its chunks base + k + 1
  std::uint64_t completed = 0;         // steps whose contacts and kicks are done
  bool go = true;
  StepStart verdict = StepStart::go;
  Vec3 drift_centre = Vec3::Zero();
  std::exception_ptr failed;  // from go_on or drift_holds: rethrown outside the region
  s.first_kick_seconds = 0.0;
  ++s.regions;

#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    const auto team = static_cast<std::size_t>(omp_get_num_threads());
    const double region_from = omp_get_wtime();
    double busy_from = region_from;
    if (first_kick) {
      // The first step's first half kick and drift over the rows this thread holds (it gave
      // them their second half kick in the last call); the later steps' follow their second
      // half kick, chunk by chunk, below.
      const auto [lo, hi] = s.block_rows(t, n);
      s.speed[t].value = half_kick_range(p, lo, hi, *first_kick, in.drift_dt);
    }
    // Raw pointers: the stores into F, T, R and the history would otherwise make the
    // compiler reload every array's data pointer for each pair.
    const Vec3* X = p.x.data();
    const double* Rad = p.radius.data();
    const Index* Partner = partner.data();
    const Index* Off = off.data();
    const Index* Owner = s.owner.data();
    const Index* WallOff = in.walls.candidate_offsets().data();
    const std::size_t wall_rows = in.walls.candidate_offsets().size();
    // The histories by slot move when a step's new contacts take slots (finish_step): taken
    // afresh at each step.
    Vec3* Hist = nullptr;
    Index* Slot = nullptr;
    ContactBatch& b = s.batch[t];
    std::vector<Spill>& unsorted = s.unsorted[t];
    ContactInputs c_in{as_doubles(p.x), as_doubles(p.v), as_doubles(p.omega), Rad,
                       p.mass.data(), p.alpha.data(), p.material.data(), &in.pairs,
                       nullptr, dt};
    WallTouch touch[kMaxWallTouches];
    // One chunk: clear the store over its rows (unless the first half kick did; no other
    // chunk writes them before its spills are summed), then its pairs a batch at a time: the
    // batch's pairs in contact gathered (the distance test for every listed pair,
    // branch-free), evaluated in one loop the compiler vectorises (the contact law across
    // contacts, see ContactBatch), added in batch order; after each batch the walls of the
    // rows it completed (a wall touches only its row's particle). The order of the sums
    // depends on the rows and chunks alone (deterministic).
    const auto run_chunk = [&](std::size_t c) {
      const std::size_t row_begin = s.chunk[c], row_end = s.chunk[c + 1];
      unsorted.clear();
      const Accumulators own{p.force.data(), p.torque.data(), p.rolling_torque.data(),
                             row_begin, row_end, &unsorted};
      for (std::size_t i = row_begin; i < row_end && !in.forces_cleared; ++i) {
        p.force[i].setZero();
        p.torque[i].setZero();
        p.rolling_torque[i] = 0.0;
      }
      std::vector<NeighborList::NewContact>& begun = s.begun[c];
      std::vector<Index>& parted = s.parted[c];
      begun.clear();
      parted.clear();
      const auto walls_of = [&](std::size_t first, std::size_t last) {
        if (walls)
          for (std::size_t row = first; row < last; ++row)
            if (row + 1 < wall_rows && WallOff[row] != WallOff[row + 1])  // else no call at all
              wall_contacts<Normal, Tangential, Rolling>(in, row, touch, own.F, own.T, own.R);
      };
      const Index e_end = Off[row_end];
      std::size_t walls_done = row_begin;
      for (Index e = Off[row_begin]; e < e_end;) {
        const Index e_next = std::min<Index>(e_end, e + Index(ContactBatch::kSize));
        std::size_t m = 0;
        collect_pairs<Tangential>(X, Rad, Owner, Partner, Slot, e, e_next, b, m, parted);
        evaluate_contacts<Normal, Tangential, Rolling>(c_in, b, m);
        add_batch<Tangential, Rolling>(b, m, own, Hist, begun);
        const std::size_t rows_done = e_next < e_end ? Owner[e_next] : row_end;
        walls_of(walls_done, rows_done);
        walls_done = rows_done;
        e = e_next;
      }
      walls_of(walls_done, row_end);
      sort_spills(unsorted, s.chunk, s.spill[c], s.spill_to[c]);
    };
    for (std::uint64_t k = 0; k < steps; ++k) {
      const std::uint64_t stamp = base + k + 1;
      if (first_kick) {
        // Every thread's rows kicked and drifted; then, on one thread, the last step's
        // bookkeeping and this step's start: the rebuild test (go_on).
        s.blocks.add_busy(t, omp_get_wtime() - busy_from);
#pragma omp barrier
#pragma omp single
        {
          double max_v2 = 0.0;
          for (std::size_t u = 0; u < team; ++u) max_v2 = std::max(max_v2, s.speed[u].value);
          try {
            if (k > 0) finish_step(in, s, chunks);
            completed = k;
            verdict = in.go_on(std::sqrt(max_v2));
            go = verdict == StepStart::go || (verdict == StepStart::measure_drift && in.drift_holds);
          } catch (...) {
            failed = std::current_exception();
            go = false;
          }
          if (k == 0) s.first_kick_seconds = omp_get_wtime() - region_from;
        }
        busy_from = omp_get_wtime();
        if (go && verdict == StepStart::measure_drift) {
          // The exact drift measures, each thread over its block (NeighborList::drift_box).
          const auto [lo, hi] = s.block_rows(t, n);
          NeighborList::DriftPart& part = s.drift_parts[t];
          in.neighbors.drift_box(p, lo, hi, part);
#pragma omp barrier
#pragma omp single
          drift_centre = NeighborList::drift_centre(s.drift_parts.data(), team);
          in.neighbors.drift_spread(p, lo, hi, drift_centre, part);
#pragma omp barrier
#pragma omp single
          {
            try {
              go = in.drift_holds(NeighborList::drift_of(s.drift_parts.data(), team, drift_centre));
            } catch (...) {
              failed = std::current_exception();
              go = false;
            }
            s.drift_seconds += omp_get_wtime() - busy_from;
          }
        }
        if (!go) break;  // the same on every thread (read after the single's barrier)
      }
      const NeighborList::ContactHistory history = in.neighbors.contact_history();
      Hist = history.history;
      Slot = history.slot;
      c_in.history = Hist ? Hist->data() : nullptr;
      // This step's blocks (finish_step may have re-shared them).
      const std::size_t first = s.blocks.first(t), last = s.blocks.first(t + 1);
      std::vector<std::size_t>& order = s.order[t];
      contact_order(static_cast<std::size_t>(t), team, first, last, order);
      for (const std::size_t c : order) {
        run_chunk(c);
        s.done[c].step.store(stamp, std::memory_order_release);
      }
      // Then, in the reverse order, each chunk once the chunks it shares pairs with are done:
      // the other chunks' spills for its rows, in chunk order (the sums do not depend on which
      // thread adds them), then their half kick (half_kick_range) and, when another step
      // follows in this call, that step's first half kick and drift: no chunk reads these rows
      // again in this step (those that share pairs with them are done).
      const bool next_in_call = k + 1 < steps;
      double next_v2 = 0.0;
      for (auto it = order.rbegin(); it != order.rend(); ++it) {
        const std::size_t d = *it;
        for (std::size_t c = s.wait_lo[d]; c <= s.wait_hi[d]; ++c) wait_for(s.done[c], stamp);
        for (std::size_t c = s.wait_lo[d]; c <= s.wait_hi[d]; ++c) {
          const std::vector<Spill>& from = s.spill[c];
          const Index* to = s.spill_to[c].data();
          for (Index k2 = to[d]; k2 < to[d + 1]; ++k2) {
            const Spill& e = from[k2];
            p.force[e.j] += e.force;
            p.torque[e.j] += e.torque;
            if constexpr (Rolling::enabled) p.rolling_torque[e.j] += e.rolling;
          }
        }
        if (next_in_call)
          next_v2 = std::max(next_v2, half_kicks_across_steps(p, s.chunk[d], s.chunk[d + 1], *kick,
                                                              *first_kick, in.drift_dt));
        else if (kick)
          half_kick_range(p, s.chunk[d], s.chunk[d + 1], *kick, 0.0);
      }
      if (next_in_call) s.speed[t].value = next_v2;
    }
    s.blocks.add_busy(t, omp_get_wtime() - busy_from);
  }
  s.calls = base + steps;  // no stamp is reused
  if (failed) std::rethrow_exception(failed);
  if (!go) return completed;
  finish_step(in, s, chunks);
  return steps;
}

template <class Normal, class Tangential, class Rolling>
struct ForceLoopOf {
  static constexpr ForceLoopFn fn = &force_loop<Normal, Tangential, Rolling>;
};

}  // namespace

ForceLoopFn make_force_loop(const std::string& normal, const std::string& tangential,
                            const std::string& rolling) {
  return pick_contact_models<ForceLoopOf>(normal, tangential, rolling);
}

}  // namespace burden::dem
