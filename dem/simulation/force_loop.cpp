#include "dem/simulation/force_loop.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>

#include "dem/contact/contact_settings.hpp"
#include "dem/core/work_split.hpp"

namespace burden::dem {

std::size_t ForceScratch::bytes() const {
  std::size_t b = 0;
  for (const auto& v : force) b += v.capacity() * sizeof(Vec3);
  for (const auto& v : torque) b += v.capacity() * sizeof(Vec3);
  for (const auto& v : rolling) b += v.capacity() * sizeof(double);
  return b + row_cost.capacity() * sizeof(double) + split.capacity() * sizeof(std::size_t);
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
  cost.resize(last);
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
  if (threads == 1) {
    s.split = {0, n};
    s.row_cost.clear();
    return;
  }
  // After appends only, the rows before them keep their costs.
  const std::size_t first = same_build && s.row_cost.size() <= n ? s.row_cost.size() : 0;
  estimate_row_costs(list, walls, p, first, n, s.row_cost);
  split_by_cost(n, threads, [&](std::size_t i) { return s.row_cost[i]; }, s.split);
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
  for (int u = 1; u < threads; ++u) {
    s.force[u].resize(n);
    s.torque[u].resize(n);
    if constexpr (Rolling::enabled) s.rolling[u].resize(n);
  }
  const auto& off = in.neighbors.offsets();
  const auto& partner = in.neighbors.partner();
  auto& history = in.neighbors.history();
  const double dt = in.dt;
  const bool walls = in.walls.size() > 0;
  const HalfKick* kick = in.kick;
  const bool list_current = in.neighbors.rows() == n;
  if (list_current) balance_rows(in.neighbors, in.walls, p, n, threads, s);

#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    Vec3* F = t == 0 ? p.force.data() : s.force[t].data();
    Vec3* T = t == 0 ? p.torque.data() : s.torque[t].data();
    double* R = t == 0 ? p.rolling_torque.data() : s.rolling[t].data();
    // Every thread zeroes a slice of every accumulator (the store's and the per-thread
    // blocks), so no thread waits while another clears a whole block.
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      p.force[i].setZero();
      p.torque[i].setZero();
      p.rolling_torque[i] = 0.0;
      for (int u = 1; u < threads; ++u) {
        s.force[u][i].setZero();
        s.torque[u][i].setZero();
        if constexpr (Rolling::enabled) s.rolling[u][i] = 0.0;
      }
    }
    // Contacts of row i: its half-list pairs, then its walls (which touch only i), over the
    // thread's block of rows of equal work; each thread writes only its own accumulators.
    WallTouch touch[kMaxWallTouches];
    const std::size_t row_begin = list_current ? s.split[t] : n * t / threads;
    const std::size_t row_end = list_current ? s.split[t + 1] : n * (t + 1) / threads;
    // Raw pointers: the stores into F, T, R and the history would otherwise make the
    // compiler reload every array's data pointer for each pair.
    const Vec3* X = p.x.data();
    const Vec3* V = p.v.data();
    const Vec3* W = p.omega.data();
    const double* Rad = p.radius.data();
    const double* M = p.mass.data();
    const double* Alpha = p.alpha.data();
    const int* Mat = p.material.data();
    const Index* Partner = partner.data();
    const Index* Off = off.data();
    Vec3* Hist = history.data();
    for (std::size_t i = row_begin; i < row_end; ++i) {
      const Vec3 xi = X[i];
      const double ri = Rad[i];
      for (Index e = Off[i]; e < Off[i + 1]; ++e) {
        const Index j = Partner[e];
        const Vec3 d = xi - X[j];
        const double rj = Rad[j];
        const double sum_r = ri + rj;
        const double d2 = d.squaredNorm();
        if (d2 >= sum_r * sum_r) {
          // The contact ended (or never began): clear its history, writing only if it holds
          // one (most listed pairs are apart and already zero).
          if constexpr (Tangential::has_history)
            if (!all_bits_zero(Hist[e])) Hist[e].setZero();
          continue;
        }
        const double dist = std::sqrt(d2);
        const Vec3 nrm = d * (1.0 / dist);
        const double overlap = sum_r - dist;
        // Contact point splits the overlap in proportion to the radii.
        const double inv_sum_r = 1.0 / sum_r;
        const double ri_c = ri - overlap * ri * inv_sum_r;
        const double rj_c = rj - overlap * rj * inv_sum_r;
        const Vec3 v_rel = V[i] - V[j] - (ri_c * W[i] + rj_c * W[j]).cross(nrm);
        const double v_n = v_rel.dot(nrm);
        const double m_eff = M[i] * M[j] / (M[i] + M[j]);
        const double R_eff = ri * rj * inv_sum_r;
        const auto& pp = in.pairs(Mat[i], Mat[j]);
        const contact::NormalResult nr = Normal::eval(pp, overlap, v_n, m_eff, R_eff);
        const Vec3 v_t = v_rel - v_n * nrm;
        const Vec3 Ft = Tangential::eval(pp, nr, nrm, v_t, Hist[e], m_eff, dt);
        const Vec3 Fij = nr.force * nrm + Ft;
        F[i] += Fij;
        F[j] -= Fij;
        const Vec3 nxF = nrm.cross(Ft);
        T[i] -= ri_c * nxF;
        T[j] -= rj_c * nxF;
        if constexpr (Rolling::enabled) {
          R[i] += Rolling::magnitude(Alpha[i], nr);
          R[j] += Rolling::magnitude(Alpha[j], nr);
        }
      }
      if (!walls) continue;
      const int k = in.walls.touches(static_cast<Index>(i), p, touch, kMaxWallTouches);
      for (int c = 0; c < k; ++c) {
        const WallTouch& w = touch[c];
        const double ri_c = p.radius[i] - w.overlap_m;
        const Vec3 v_rel = p.v[i] - ri_c * p.omega[i].cross(w.normal) - w.wall_velocity;
        const double v_n = v_rel.dot(w.normal);
        const auto& pp = in.pairs(p.material[i], w.material);
        const contact::NormalResult nr = Normal::eval(pp, w.overlap_m, v_n, p.mass[i], p.radius[i]);
        const Vec3 v_t = v_rel - v_n * w.normal;
        const Vec3 Ft = Tangential::eval(pp, nr, w.normal, v_t, *w.history, p.mass[i], dt);
        F[i] += nr.force * w.normal + Ft;
        T[i] -= ri_c * w.normal.cross(Ft);
        if constexpr (Rolling::enabled) R[i] += Rolling::magnitude(p.alpha[i], nr);
      }
    }
    // Reduction of the per-thread blocks in thread order (deterministic for fixed threads),
    // then the second half kick of the particle, once every block is complete.
#pragma omp barrier
    if (threads > 1 || kick) {
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < n; ++i) {
        for (int u = 1; u < threads; ++u) {
          p.force[i] += s.force[u][i];
          p.torque[i] += s.torque[u][i];
          if constexpr (Rolling::enabled) p.rolling_torque[i] += s.rolling[u][i];
        }
        if (kick) half_kick_one(p, i, *kick);
      }
    }
  }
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
