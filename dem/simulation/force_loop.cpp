#include "dem/simulation/force_loop.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "dem/contact/contact_settings.hpp"
#include "dem/core/capacity.hpp"
#include "dem/core/work_split.hpp"

namespace burden::dem {

std::size_t ForceScratch::bytes() const {
  std::size_t b = 0;
  for (const auto& v : force) b += v.capacity() * sizeof(Vec3);
  for (const auto& v : torque) b += v.capacity() * sizeof(Vec3);
  for (const auto& v : rolling) b += v.capacity() * sizeof(double);
  for (const auto& c : batch) b += c.bytes();
  for (const auto& v : begun) b += v.capacity() * sizeof(NeighborList::NewContact);
  for (const auto& v : parted) b += v.capacity() * sizeof(Index);
  return b + row_cost.capacity() * sizeof(double) + split.capacity() * sizeof(std::size_t) +
         owner.capacity() * sizeof(Index);
}

namespace {

constexpr int kMaxWallTouches = 16;

// Relative cost of a row in the contact loop: a base for the row (its loads, the wall call),
// per listed pair, per pair in contact (model, history, accumulation), per wall candidate (a
// closest-point test on a triangle). Fitted on the rig's plateau (docs/performance.md): with
// the row at 1 and no contact term the second of two threads did 37 % more than the first.
constexpr double kRowCost = 8.0, kPairCost = 1.0, kContactCost = 10.0, kWallCandidateCost = 3.0;

/// Estimated work of rows [first, last): the contacts counted at the positions of the list's
/// build (each row's insertion position for an appended one), so that the blocks are a
/// function of the run's state alone: the same after a restart as in the uninterrupted run.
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
    double c = kRowCost + kPairCost * double(off[i + 1] - off[i]) + kContactCost * touching;
    if (have_walls) c += kWallCandidateCost * double(wall_off[i + 1] - wall_off[i]);
    cost[i] = c;
  }
}

/// The owner row of each listed pair of rows [0, n).
void list_owners(const NeighborList& list, std::size_t n, std::vector<Index>& owner) {
  const auto& off = list.offsets();
  resize_by_little(owner, list.pairs());
  const auto rows = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static) if (rows >= 4096)
  for (std::int64_t i = 0; i < rows; ++i)
    for (Index e = off[i]; e < off[i + 1]; ++e) owner[e] = static_cast<Index>(i);
}

/// Per thread, the partners of its rows' pairs that lie outside its rows: [cross_lo, cross_hi).
void cross_ranges(const NeighborList& list, int threads, ForceScratch& s) {
  const auto& off = list.offsets();
  const auto& partner = list.partner();
  s.cross_lo.assign(threads, 0);
  s.cross_hi.assign(threads, 0);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int t = 0; t < threads; ++t) {
    const std::size_t own_lo = s.split[t], own_hi = s.split[t + 1];
    std::size_t lo = std::numeric_limits<std::size_t>::max(), hi = 0;
    for (Index e = off[own_lo]; e < off[own_hi]; ++e) {
      const std::size_t j = partner[e];
      if (j >= own_lo && j < own_hi) continue;
      lo = std::min(lo, j);
      hi = std::max(hi, j + 1);
    }
    s.cross_lo[t] = hi > 0 ? lo : 0;
    s.cross_hi[t] = hi;
  }
}

/// Splits the rows into `threads` contiguous blocks of about equal work (see ForceScratch).
void balance_rows(const NeighborList& list, const WallSet& walls, const ParticleStore& p,
                  std::size_t n, int threads, ForceScratch& s) {
  const bool same_build = s.split_builds == list.builds();
  if (s.split.size() == static_cast<std::size_t>(threads) + 1 && s.split_rows == n &&
      same_build && s.split_appends == list.appends())
    return;
  s.split_rows = n;
  s.split_builds = list.builds();
  s.split_appends = list.appends();
  list_owners(list, n, s.owner);
  if (threads == 1) {
    s.split = {0, n};
    s.row_cost.clear();
    return;
  }
  // After appends only, the rows before them keep their costs.
  const std::size_t first = same_build && s.row_cost.size() <= n ? s.row_cost.size() : 0;
  estimate_row_costs(list, walls, p, first, n, s.row_cost);
  split_by_cost(n, threads, [&](std::size_t i) { return s.row_cost[i]; }, s.split);
  cross_ranges(list, threads, s);
}

/// The Vec3 array as plain doubles, three per entry (no padding): an index 3 i + d is what a
/// vector gather takes. Null for an empty array (no Vec3 to ask for its data).
inline const double* as_doubles(const std::vector<Vec3>& a) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  return a.empty() ? nullptr : a.front().data();
}

/// What the batch evaluation reads: the store's arrays, the pair table, the pair histories.
struct ContactInputs {
  const double* x;      // positions, 3 per particle (as_doubles)
  const double* v;      // velocities
  const double* omega;  // angular velocities
  const double* radius;
  const double* mass;
  const double* alpha;
  const int* material;
  const PairTable* pairs;
  const double* history;  // tangential displacements, 3 per history slot
  double dt;
};

/// Eqs. (3)-(6) for the m contacts of a batch: normal and tangential force on i, the torques
/// on i and j, eq. (6)'s rolling magnitudes, and the pair's updated history. One iteration per
/// contact without calls or branches the compiler cannot turn into selects (the contact laws
/// are written so), so that the loop runs several contacts per vector instruction; the
/// contacts of a batch are distinct pairs, so no iteration reads what another writes.
template <class Normal, class Tangential, class Rolling>
void evaluate_contacts(const ContactInputs& in, ContactBatch& b, std::size_t m) {
  const Index* bi = b.i.data();
  const Index* bj = b.j.data();
  const Index* bs = b.s.data();
  double* fx = b.fx.data();
  double* fy = b.fy.data();
  double* fz = b.fz.data();
  double* tix = b.tix.data();
  double* tiy = b.tiy.data();
  double* tiz = b.tiz.data();
  double* tjx = b.tjx.data();
  double* tjy = b.tjy.data();
  double* tjz = b.tjz.data();
  double* rolling_i = b.rolling_i.data();
  double* rolling_j = b.rolling_j.data();
  double* hx = b.hx.data();
  double* hy = b.hy.data();
  double* hz = b.hz.data();
  const double* X = in.x;
  const double* V = in.v;
  const double* W = in.omega;
  const double* Hist = in.history;
  const double* Rad = in.radius;
  const double* M = in.mass;
  const double* Alpha = in.alpha;
  const int* Mat = in.material;
  const PairTable& pairs = *in.pairs;
  const double dt = in.dt;
#pragma omp simd
  for (std::size_t c = 0; c < m; ++c) {
    const Index i = bi[c], j = bj[c];
    const std::size_t i3 = 3 * std::size_t(i), j3 = 3 * std::size_t(j);
    // Plain scalars throughout: an array (or anything whose address is taken) would be kept
    // per lane in memory.
    const double dx = X[i3] - X[j3], dy = X[i3 + 1] - X[j3 + 1], dz = X[i3 + 2] - X[j3 + 2];
    const double ri = Rad[i], rj = Rad[j];
    const double sum_r = ri + rj;
    const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inv_dist = 1.0 / dist;
    const double nx = dx * inv_dist, ny = dy * inv_dist, nz = dz * inv_dist;
    const double overlap = sum_r - dist;
    // Contact point splits the overlap in proportion to the radii.
    const double inv_sum_r = 1.0 / sum_r;
    const double ri_c = ri - overlap * ri * inv_sum_r;
    const double rj_c = rj - overlap * rj * inv_sum_r;
    // v_rel = v_i - v_j - (r_i,c ω_i + r_j,c ω_j) × n
    const double sx = ri_c * W[i3] + rj_c * W[j3];
    const double sy = ri_c * W[i3 + 1] + rj_c * W[j3 + 1];
    const double sz = ri_c * W[i3 + 2] + rj_c * W[j3 + 2];
    const double vx = V[i3] - V[j3] - (sy * nz - sz * ny);
    const double vy = V[i3 + 1] - V[j3 + 1] - (sz * nx - sx * nz);
    const double vz = V[i3 + 2] - V[j3 + 2] - (sx * ny - sy * nx);
    const double v_n = vx * nx + vy * ny + vz * nz;
    const double m_eff = M[i] * M[j] / (M[i] + M[j]);
    const double R_eff = ri * rj * inv_sum_r;
    const contact::PairParams& pp = pairs(Mat[i], Mat[j]);
    const contact::NormalResult nr = Normal::eval(pp, overlap, v_n, m_eff, R_eff);
    double ftx = 0.0, fty = 0.0, ftz = 0.0;
    if constexpr (Tangential::has_history) {
      const std::size_t e3 = 3 * std::size_t(bs[c]);  // slot 0: a contact just begun
      const contact::TangentialResult t = contact::tangential_force(
          Tangential::law(pp, nr, m_eff), {nx, ny, nz},
          {vx - v_n * nx, vy - v_n * ny, vz - v_n * nz}, {Hist[e3], Hist[e3 + 1], Hist[e3 + 2]},
          dt);
      // Stored by the accumulation loop: a scatter here would keep the loop scalar.
      hx[c] = t.history.x;
      hy[c] = t.history.y;
      hz[c] = t.history.z;
      ftx = t.force.x;
      fty = t.force.y;
      ftz = t.force.z;
    }
    fx[c] = nr.force * nx + ftx;
    fy[c] = nr.force * ny + fty;
    fz[c] = nr.force * nz + ftz;
    // Torques −r_c n × F_t on both (the normal force has no arm).
    const double cx = ny * ftz - nz * fty, cy = nz * ftx - nx * ftz, cz = nx * fty - ny * ftx;
    tix[c] = -ri_c * cx;
    tiy[c] = -ri_c * cy;
    tiz[c] = -ri_c * cz;
    tjx[c] = -rj_c * cx;
    tjy[c] = -rj_c * cy;
    tjz[c] = -rj_c * cz;
    if constexpr (Rolling::enabled) {
      rolling_i[c] = Rolling::magnitude(Alpha[i], nr);
      rolling_j[c] = Rolling::magnitude(Alpha[j], nr);
    }
  }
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

/// Where a thread adds forces, torques and rolling magnitudes: the store for its own rows
/// [lo, hi), its block for the particles beyond them (ForceScratch::cross_lo/hi), which
/// holds particle k at k − first.
struct Accumulators {
  Vec3* F;
  Vec3* T;
  double* R;
  std::size_t lo, hi;
  std::size_t first = 0;
  bool holds(std::size_t k) const { return k - lo < hi - lo; }  // lo <= k < hi
  Vec3& f(std::size_t k) const { return F[k - first]; }
  Vec3& t(std::size_t k) const { return T[k - first]; }
  double& r(std::size_t k) const { return R[k - first]; }
};

/// Adds the batch's results to the thread's accumulators, in batch order, and stores the
/// updated histories.
template <class Tangential, class Rolling>
void add_batch(const ContactBatch& b, std::size_t m, const Accumulators& own,
               const Accumulators& other, Vec3* Hist,
               std::vector<NeighborList::NewContact>& begun) {
  for (std::size_t c = 0; c < m; ++c) {
    const Index i = b.i[c], j = b.j[c];  // i is always one of the thread's own rows
    const Accumulators& to_j = own.holds(j) ? own : other;
    const Vec3 Fij(b.fx[c], b.fy[c], b.fz[c]);
    own.f(i) += Fij;
    to_j.f(j) -= Fij;
    own.t(i) += Vec3(b.tix[c], b.tiy[c], b.tiz[c]);
    to_j.t(j) += Vec3(b.tjx[c], b.tjy[c], b.tjz[c]);
    if constexpr (Rolling::enabled) {
      own.r(i) += b.rolling_i[c];
      to_j.r(j) += b.rolling_j[c];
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

template <class Normal, class Tangential, class Rolling>
void force_loop(ForceLoopInput& in, ForceScratch& s) {
  ParticleStore& p = in.p;
  const std::size_t n = p.size();
  // Small systems run on one thread: starting threads would cost more than the loop.
  constexpr std::size_t kMinParticlesForThreads = 256;
  const int threads = n < kMinParticlesForThreads ? 1 : omp_get_max_threads();
  s.force.resize(threads);
  s.torque.resize(threads);
  s.rolling.resize(threads);
  s.batch.resize(threads);
  s.begun.resize(threads);
  s.parted.resize(threads);
  const auto& off = in.neighbors.offsets();
  const auto& partner = in.neighbors.partner();
  const NeighborList::ContactHistory history = in.neighbors.contact_history();
  const double dt = in.dt;
  const bool walls = in.walls.size() > 0;
  const HalfKick* kick = in.kick;
  // The step rebuilds or extends the list before its forces (Simulation::step): a list with
  // other rows than the store is a caller's error, not a case to compute around.
  if (in.neighbors.rows() != n)
    throw std::logic_error("force loop: the neighbor list does not match the store");
  balance_rows(in.neighbors, in.walls, p, n, threads, s);
  if (threads == 1) {  // one thread: everything goes to the store
    s.cross_lo.assign(1, 0);
    s.cross_hi.assign(1, 0);
  }
  // A thread's block spans only the particles beyond its rows that its pairs reach: a band
  // of a few rows of cells at each end of its block, not the whole store.
  for (int u = 0; u < threads && threads > 1; ++u) {
    const std::size_t band = s.cross_hi[u] - s.cross_lo[u];
    resize_by_little(s.force[u], band);
    resize_by_little(s.torque[u], band);
    if constexpr (Rolling::enabled) resize_by_little(s.rolling[u], band);
  }

#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    const std::size_t row_begin = s.split[t], row_end = s.split[t + 1];
    const std::size_t cross_lo = s.cross_lo[t], cross_hi = s.cross_hi[t];
    const Accumulators own{p.force.data(), p.torque.data(), p.rolling_torque.data(), row_begin,
                           row_end};
    const Accumulators other =
        threads > 1 ? Accumulators{s.force[t].data(), s.torque[t].data(),
                                   Rolling::enabled ? s.rolling[t].data() : nullptr, 0, 0,
                                   cross_lo}
                    : own;
    // Each thread clears the store over its own rows (unless the first half kick did), the
    // only entries of the store it writes before the barrier below (so no barrier is needed
    // here), and its block only over the range its pairs reach beyond its rows.
    for (std::size_t i = row_begin; i < row_end && !in.forces_cleared; ++i) {
      p.force[i].setZero();
      p.torque[i].setZero();
      p.rolling_torque[i] = 0.0;
    }
    if (threads > 1)
      for (std::size_t i = cross_lo; i < cross_hi; ++i) {
        other.f(i).setZero();
        other.t(i).setZero();
        if constexpr (Rolling::enabled) other.r(i) = 0.0;
      }
    // The thread's block of rows of equal work, in chunks: the chunk's pairs in contact are
    // gathered into a batch (the distance test for every listed pair, branch-free), the batch
    // is evaluated in one loop the compiler vectorises (the contact law across contacts, see
    // ContactBatch), the results are added to the accumulators in batch order, then the
    // chunk's walls (which touch only their row's particle). Each thread writes only its own
    // accumulators; the order of the sums depends on the rows alone (deterministic).
    WallTouch touch[kMaxWallTouches];
    // Raw pointers: the stores into F, T, R and the history would otherwise make the
    // compiler reload every array's data pointer for each pair.
    const Vec3* X = p.x.data();
    const double* Rad = p.radius.data();
    const Index* Partner = partner.data();
    const Index* Off = off.data();
    const Index* WallOff = in.walls.candidate_offsets().data();
    const std::size_t wall_rows = in.walls.candidate_offsets().size();
    Vec3* Hist = history.history;
    Index* Slot = history.slot;
    std::vector<NeighborList::NewContact>& begun = s.begun[t];
    std::vector<Index>& parted = s.parted[t];
    begun.clear();
    parted.clear();
    ContactBatch& b = s.batch[t];
    const ContactInputs c_in{as_doubles(p.x), as_doubles(p.v), as_doubles(p.omega), Rad,
                             p.mass.data(), p.alpha.data(), p.material.data(), &in.pairs,
                             Hist ? Hist->data() : nullptr, dt};
    const auto walls_of = [&](std::size_t first, std::size_t last) {
      if (walls)
        for (std::size_t row = first; row < last; ++row)
          if (row + 1 < wall_rows && WallOff[row] != WallOff[row + 1])  // else no call at all
            wall_contacts<Normal, Tangential, Rolling>(in, row, touch, own.F, own.T, own.R);
    };
    // The block's pairs a batch at a time; after each, the walls of the rows it completed.
    const Index* Owner = s.owner.data();
    const Index e_end = Off[row_end];
    std::size_t walls_done = row_begin;
    for (Index e = Off[row_begin]; e < e_end;) {
      const Index e_next = std::min<Index>(e_end, e + Index(ContactBatch::kSize));
      std::size_t m = 0;
      collect_pairs<Tangential>(X, Rad, Owner, Partner, Slot, e, e_next, b, m, parted);
      evaluate_contacts<Normal, Tangential, Rolling>(c_in, b, m);
      add_batch<Tangential, Rolling>(b, m, own, other, Hist, begun);
      const std::size_t rows_done = e_next < e_end ? Owner[e_next] : row_end;
      walls_of(walls_done, rows_done);
      walls_done = rows_done;
      e = e_next;
    }
    walls_of(walls_done, row_end);
    // Reduction of the per-thread blocks in thread order (deterministic for fixed threads),
    // then the second half kick of the particle, once every block is complete.
#pragma omp barrier
    // Each thread its own rows: the other blocks' entries for them added in thread order
    // (the sums do not depend on which thread adds them), then their half kick
    // (half_kick_range). Its own rows, not an equal slice of the store: the cross bands lie
    // about the blocks' borders, and an equal slice could hold both of them (on the rig's
    // plateau, 17.2 against 12.5 s of reduction and kick; 13.5 and 14.7 on the own rows).
    const std::size_t lo = row_begin, hi = row_end;
    for (int u = 0; u < threads && threads > 1; ++u) {
      const std::size_t a = std::max(lo, s.cross_lo[u]), z = std::min(hi, s.cross_hi[u]);
      for (std::size_t i = a; i < z; ++i) {
        const std::size_t k = i - s.cross_lo[u];
        p.force[i] += s.force[u][k];
        p.torque[i] += s.torque[u][k];
        if constexpr (Rolling::enabled) p.rolling_torque[i] += s.rolling[u][k];
      }
    }
    if (kick) half_kick_range(p, lo, hi, *kick, 0.0);
  }
  // The contacts that began and parted, in thread order (their slots' numbers follow the
  // thread count; the histories do not).
  for (int t = 0; t < threads; ++t) in.neighbors.give_slots(s.begun[t], s.parted[t]);
}

template <class Normal, class Tangential>
ForceLoopFn pick_rolling(const std::string& rolling) {
  if (rolling == "eq6") return &force_loop<Normal, Tangential, contact::Eq6Rolling>;
  return &force_loop<Normal, Tangential, contact::NoRolling>;
}

template <class Normal>
ForceLoopFn pick_tangential(const std::string& tangential, const std::string& rolling) {
  if (tangential == "linear_history")
    return pick_rolling<Normal, contact::LinearHistoryTangential>(rolling);
  if (tangential == "mindlin") return pick_rolling<Normal, contact::MindlinTangential>(rolling);
  return pick_rolling<Normal, contact::NoTangential>(rolling);
}

}  // namespace

ForceLoopFn make_force_loop(const std::string& normal, const std::string& tangential,
                            const std::string& rolling) {
  ContactSettings c;
  c.normal = normal;
  c.tangential = tangential;
  c.rolling = rolling;
  c.validate("contact model");
  if (normal == "hertz") return pick_tangential<contact::HertzNormal>(tangential, rolling);
  return pick_tangential<contact::LinearNormal>(tangential, rolling);
}

}  // namespace burden::dem
