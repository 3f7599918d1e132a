#pragma once
// The half kick of velocity Verlet, shared by the step's first pass (kick + drift) and the
// force loop's last pass (reduction + second kick).
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "dem/particles/particle_skin.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem {

/// What a half kick needs besides the particle: h = Δt/2, gravity, and whether the store has
/// coupling arrays (implicit drag) and rolling torques (eq. (6)) to apply.
struct HalfKick {
  double h = 0.0;
  Vec3 g = Vec3::Zero();
  bool drag = false;
  /// With drag: whether the coupling's explicit extra force (p.extra_force) is applied. Off
  /// where the coupling never sets one (model B: no pressure-gradient force on the particles),
  /// so that the kick does not stream an array of zeros (0 added to F changes no bit).
  bool extra_force = true;
  bool rolling = false;
  /// Zero the forces, torques and rolling magnitudes once read (the step's first half kick:
  /// the force loop that follows then needs no pass of its own to clear them).
  bool clear_forces = false;
};

/// a b + c, rounded once where the machine has a fused multiply-add and twice elsewhere. Written
/// out, not left to the compiler: which products it fuses may differ between a loop's vector
/// body and its scalar remainder, and a particle's bits would then depend on where the range it
/// is kicked in starts (the blocks, the chunks: they must not).
[[gnu::always_inline]] inline double mul_add(double a, double b, double c) {
#ifdef __FP_FAST_FMA
  return std::fma(a, b, c);
#else
  return a * b + c;
#endif
}

/// Eq. (6)'s limit on the spin ω after a half kick, as half_kick_arrays applies it: the factor
/// that takes |ω| down by h/I M, never below zero; exactly 1 where M = 0 or ω = 0.
[[gnu::always_inline]] inline double rolling_limit(double w0, double w1, double w2,
                                                   double h_over_I, double M) {
  const double wn = std::sqrt(mul_add(w2, w2, mul_add(w1, w1, w0 * w0)));
  const bool limited = M > 0.0 && wn > 0.0;
  const double f_limited = std::max(0.0, mul_add(-h_over_I, M, wn)) / (limited ? wn : 1.0);
  return limited ? f_limited : 1.0;
}

/// ω += h/I T, then eq. (6)'s limit (Rolling), on a particle's spin held in registers.
template <bool Rolling>
[[gnu::always_inline]] inline void spin_half_kick(double& w0, double& w1, double& w2,
                                                  const double* T, double h_over_I, double M) {
  w0 = mul_add(h_over_I, T[0], w0);
  w1 = mul_add(h_over_I, T[1], w1);
  w2 = mul_add(h_over_I, T[2], w2);
  if constexpr (Rolling) {
    const double f = rolling_limit(w0, w1, w2, h_over_I, M);
    w0 *= f;
    w1 *= f;
    w2 *= f;
  }
}

/// Stores a kicked particle's velocity and spin (3 doubles each at v, w).
[[gnu::always_inline]] inline void store_kicked(double* v, double* w, double v0, double v1,
                                                double v2, double w0, double w1, double w2) {
  v[0] = v0;
  v[1] = v1;
  v[2] = v2;
  w[0] = w0;
  w[1] = w1;
  w[2] = w2;
}

/// The force, torque and rolling magnitude read by a first half kick, cleared for the
/// contacts that follow; the drift x += dt v.
[[gnu::always_inline]] inline void clear_forces_of(double* F, double* T, double* rolling) {
  F[0] = F[1] = F[2] = 0.0;
  T[0] = T[1] = T[2] = 0.0;
  *rolling = 0.0;
}
[[gnu::always_inline]] inline void drift_by(double* x, double dt, double v0, double v1,
                                            double v2) {
  x[0] = mul_add(dt, v0, x[0]);
  x[1] = mul_add(dt, v1, x[1]);
  x[2] = mul_add(dt, v2, x[2]);
}

/// 1 / mass and h / inertia of m <= 16 particles: a loop the compiler vectorises.
inline void inverses(const double* mass, const double* inertia, double h, std::size_t m,
                     double* inv_mass, double* h_inertia) {
  for (std::size_t b = 0; b < m; ++b) {
    inv_mass[b] = 1.0 / mass[b];
    h_inertia[b] = h / inertia[b];
  }
}

/// Calls body(i, 1 / m_i, h / I_i) for each i in [begin, end), in order, the divisions taken a
/// block of 16 at a time as a vector loop (inverses): one at a time, they were what the kicks
/// waited for; a vector division gives the same correctly rounded quotients.
template <class Body>
[[gnu::always_inline]] inline void for_each_with_inverses(const double* mass, const double* inertia,
                                                          double h, std::size_t begin,
                                                          std::size_t end, Body&& body) {
  constexpr std::size_t kBlock = 16;
  double inv_mass[kBlock], h_inertia[kBlock];
  for (std::size_t i0 = begin; i0 < end; i0 += kBlock) {
    const std::size_t m = std::min(kBlock, end - i0);
    inverses(mass + i0, inertia + i0, h, m, inv_mass, h_inertia);
    for (std::size_t b = 0; b < m; ++b) body(i0 + b, inv_mass[b], h_inertia[b]);
  }
}

/// The store's arrays a half kick reads and writes, as plain doubles (three per Vec3), and
/// the kick's constants: what half_kick_arrays and two_half_kicks_arrays start from.
struct KickArrays {
  KickArrays(ParticleStore& p, const HalfKick& k)
      : V(p.v.front().data()), W(p.omega.front().data()), X(p.x.front().data()),
        F(p.force.front().data()), T(p.torque.front().data()), rolling(p.rolling_torque.data()),
        mass(p.mass.data()), inertia(p.inertia.data()), per_skin(kInverseSquaredSkinMultiple.data()),
        level(p.skin_level.data()), h(k.h), g0(k.g[0]), g1(k.g[1]), g2(k.g[2]) {}
  double *V, *W, *X, *F, *T, *rolling;  // F, T, rolling: read, then cleared by a first kick
  const double *mass, *inertia, *per_skin;
  const std::uint8_t* level;
  double h, g0, g1, g2;
};

/// The half kick of the particles [begin, end) on plain arrays, then with `dt` > 0 the drift
/// x += dt v: v += h (F/m + g), ω += h T/I, then eq. (6)'s limit (Rolling) is computed for
/// every particle and selected where it applies (M > 0, ω ≠ 0); elsewhere the factor is exactly
/// 1, so the bits are those of a branch around it. Particle by particle, its square root and
/// division sat behind a branch that the contacts make unpredictable.
/// The loop runs one particle at a time: GCC 12 does not vectorise it (a store under a
/// condition to every third double has no vector form), and a version that does (the flags as
/// template arguments, 512-bit vectors) was no faster in a microbenchmark over arrays beyond
/// the cache, 3.0-3.3 ns a particle either way. In the step, on data the contacts left in
/// cache, the two scalar divisions were what it waited for: they are taken a block at a time
/// as a vector loop (inverses; trough, one thread: forces stage -3 %, docs/performance.md).
template <bool Rolling>
double half_kick_arrays(ParticleStore& p, std::size_t begin, std::size_t end, const HalfKick& k,
                        double dt) {
  const KickArrays a(p, k);
  double *V = a.V, *W = a.W, *X = a.X, *F = a.F, *T = a.T, *rolling = a.rolling;
  const double *mass = a.mass, *inertia = a.inertia, *per_skin = a.per_skin;
  const std::uint8_t* level = a.level;
  const double h = a.h, g0 = a.g0, g1 = a.g1, g2 = a.g2;
  const bool drift = dt > 0.0, clear = k.clear_forces;
  double max_v2 = 0.0;
  for_each_with_inverses(mass, inertia, h, begin, end, [&](std::size_t i, double inv_m,
                                                          double h_over_I) {
    const std::size_t i3 = 3 * i;
    const double v0 = mul_add(h, mul_add(F[i3], inv_m, g0), V[i3]);
    const double v1 = mul_add(h, mul_add(F[i3 + 1], inv_m, g1), V[i3 + 1]);
    const double v2 = mul_add(h, mul_add(F[i3 + 2], inv_m, g2), V[i3 + 2]);
    double w0 = W[i3], w1 = W[i3 + 1], w2 = W[i3 + 2];
    spin_half_kick<Rolling>(w0, w1, w2, T + i3, h_over_I, rolling[i]);
    store_kicked(V + i3, W + i3, v0, v1, v2, w0, w1, w2);
    if (clear) clear_forces_of(F + i3, T + i3, rolling + i);
    if (drift) drift_by(X + i3, dt, v0, v1, v2);
    max_v2 = std::max(max_v2, mul_add(v2, v2, mul_add(v1, v1, v0 * v0)) * per_skin[level[i]]);
  });
  return max_v2;
}

/// One particle's half kick with the coupling drag: v += h (F/m + g), the drag K (u − v)
/// taken implicitly (v at the end of the half kick), so any K is stable, and the impulse it
/// applied recorded; ω += h T/I, then eq. (6)'s rolling torque −M ω̂ (M = p.rolling_torque),
/// limited so that it stops the spin but never reverses it. Then the forces cleared where `k`
/// says so, and with `dt` > 0 the drift; returns its (|v| / m)² (half_kick_range). inv_m = 1 / m
/// and h_over_I = h / I given (computed a block at a time: for_each_with_inverses).
/// Each multiply-add written out (mul_add): left to the compiler, which of them it fused
/// depended on the loop the function was inlined into, and a particle's bits on the path.
/// No branch on the particle: K = 0 (outside the gas mesh) gives c = 0, so the implicit update
/// is v + h a exactly (0·u + x = x, x / 1 = x) and the impulse stays as it is, and eq. (6)'s
/// limit is selected as in half_kick_arrays — the bits of the branches it replaces (on K, on
/// M, on |ω|), which particles in and out of the mesh and of contact made unpredictable.
template <bool Rolling, bool Extra>
[[gnu::always_inline]] inline double coupled_kick(ParticleStore& p, std::size_t i,
                                                  const HalfKick& k, double inv_m,
                                                  double h_over_I, double dt) {
  const double h = k.h;
  double* v = p.v[i].data();
  double* F = p.force[i].data();
  const double* E = Extra ? p.extra_force[i].data() : nullptr;
  const double* u = p.drag_u[i].data();
  double* impulse = p.drag_impulse[i].data();
  const double K = p.drag_K[i];
  const double c = h * K * inv_m, hK = h * K, one_c = 1.0 + c;
  double v_new[3];
  for (int d = 0; d < 3; ++d) {
    const double a = mul_add(Extra ? F[d] + E[d] : F[d], inv_m, k.g[d]);
    v_new[d] = mul_add(c, u[d], mul_add(h, a, v[d])) / one_c;
    impulse[d] = mul_add(hK, u[d] - v_new[d], impulse[d]);
  }
  double* w = p.omega[i].data();
  double* T = p.torque[i].data();
  double w0 = w[0], w1 = w[1], w2 = w[2];
  spin_half_kick<Rolling>(w0, w1, w2, T, h_over_I, Rolling ? p.rolling_torque[i] : 0.0);
  store_kicked(v, w, v_new[0], v_new[1], v_new[2], w0, w1, w2);
  if (k.clear_forces) clear_forces_of(F, T, &p.rolling_torque[i]);
  if (dt > 0.0) drift_by(p.x[i].data(), dt, v_new[0], v_new[1], v_new[2]);
  return mul_add(v_new[2], v_new[2], mul_add(v_new[1], v_new[1], v_new[0] * v_new[0])) *
         kInverseSquaredSkinMultiple[p.skin_level[i]];
}

/// coupled_kick over [begin, end); returns the largest (|v| / m)².
template <bool Rolling, bool Extra>
double coupled_kick_range(ParticleStore& p, std::size_t begin, std::size_t end, const HalfKick& k,
                          double dt) {
  double max_v2 = 0.0;
  for_each_with_inverses(p.mass.data(), p.inertia.data(), k.h, begin, end,
                         [&](std::size_t i, double inv_m, double h_over_I) {
                           max_v2 = std::max(max_v2, coupled_kick<Rolling, Extra>(
                                                         p, i, k, inv_m, h_over_I, dt));
                         });
  return max_v2;
}

/// Both coupled half kicks of a step boundary, particle by particle (half_kicks_across_steps).
template <bool Rolling, bool Extra>
double two_coupled_kicks_range(ParticleStore& p, std::size_t begin, std::size_t end,
                               const HalfKick& second, const HalfKick& next, double dt) {
  double max_v2 = 0.0;
  for_each_with_inverses(
      p.mass.data(), p.inertia.data(), second.h, begin, end,
      [&](std::size_t i, double inv_m, double h_over_I) {
        coupled_kick<Rolling, Extra>(p, i, second, inv_m, h_over_I, 0.0);
        max_v2 =
            std::max(max_v2, coupled_kick<Rolling, Extra>(p, i, next, inv_m, h_over_I, dt));
      });
  return max_v2;
}

/// `pass(rolling, extra)` with the kick's flags as std::bool_constant arguments, so that the
/// pass can name its template instance: decltype(rolling)::value.
template <class Pass>
double with_coupled_flags(const HalfKick& k, Pass&& pass) {
  using Yes = std::true_type;
  using No = std::false_type;
  if (k.rolling) return k.extra_force ? pass(Yes{}, Yes{}) : pass(Yes{}, No{});
  return k.extra_force ? pass(No{}, Yes{}) : pass(No{}, No{});
}

/// The half kick of the particles [begin, end), then with `dt` > 0 the drift x += dt v;
/// returns the largest (|v| / m)² after the kick, m = s / s_0 the particle's skin in base
/// skins (particle_skin.hpp): how fast a particle uses up its skin, for the rebuild test.
/// With coupling arrays (k.drag) coupled_kick_range, otherwise half_kick_arrays.
inline double half_kick_range(ParticleStore& p, std::size_t begin, std::size_t end,
                              const HalfKick& k, double dt) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  if (begin >= end) return 0.0;
  if (!k.drag)
    return k.rolling ? half_kick_arrays<true>(p, begin, end, k, dt)
                     : half_kick_arrays<false>(p, begin, end, k, dt);
  return with_coupled_flags(k, [&](auto rolling, auto extra) {
    return coupled_kick_range<decltype(rolling)::value, decltype(extra)::value>(p, begin, end, k,
                                                                                 dt);
  });
}

/// One step's second half kick of the particles [begin, end) and the next step's first half
/// kick and drift over `dt`, in one pass: between the two the forces do not change, so each
/// particle's acceleration, 1/m and h/I are computed once and its data read and written
/// once (the two passes were a third of a one-thread run on the trough). The second kick
/// keeps the forces, the first clears them (`next.clear_forces`). Returns the largest
/// (|v| / m)² after both, as half_kick_range. The bits are those of half_kick_range(second)
/// then half_kick_range(next, dt) over the same rows.
template <bool Rolling>
double two_half_kicks_arrays(ParticleStore& p, std::size_t begin, std::size_t end,
                             const HalfKick& k, double dt) {
  const KickArrays a(p, k);
  double *V = a.V, *W = a.W, *X = a.X, *F = a.F, *T = a.T, *rolling = a.rolling;
  const double *mass = a.mass, *inertia = a.inertia, *per_skin = a.per_skin;
  const std::uint8_t* level = a.level;
  const double h = a.h, g0 = a.g0, g1 = a.g1, g2 = a.g2;
  double max_v2 = 0.0;
  for_each_with_inverses(mass, inertia, h, begin, end, [&](std::size_t i, double inv_m,
                                                          double h_over_I) {
    const std::size_t i3 = 3 * i;
    const double a0 = mul_add(F[i3], inv_m, g0);
    const double a1 = mul_add(F[i3 + 1], inv_m, g1);
    const double a2 = mul_add(F[i3 + 2], inv_m, g2);
    const double v0 = mul_add(h, a0, mul_add(h, a0, V[i3]));
    const double v1 = mul_add(h, a1, mul_add(h, a1, V[i3 + 1]));
    const double v2 = mul_add(h, a2, mul_add(h, a2, V[i3 + 2]));
    double w0 = W[i3], w1 = W[i3 + 1], w2 = W[i3 + 2];
    spin_half_kick<Rolling>(w0, w1, w2, T + i3, h_over_I, rolling[i]);  // this step's
    spin_half_kick<Rolling>(w0, w1, w2, T + i3, h_over_I, rolling[i]);  // the next step's
    store_kicked(V + i3, W + i3, v0, v1, v2, w0, w1, w2);
    clear_forces_of(F + i3, T + i3, rolling + i);
    drift_by(X + i3, dt, v0, v1, v2);
    max_v2 = std::max(max_v2, mul_add(v2, v2, mul_add(v1, v1, v0 * v0)) * per_skin[level[i]]);
  });
  return max_v2;
}

/// The second half kick of [begin, end) and the next step's first half kick and drift
/// (`next`: the same h, g and terms, clearing the forces): two_half_kicks_arrays, or with
/// coupling arrays half_kick_range twice, particle by particle.
inline double half_kicks_across_steps(ParticleStore& p, std::size_t begin, std::size_t end,
                                      const HalfKick& second, const HalfKick& next, double dt) {
  if (!second.drag && next.clear_forces && !second.clear_forces && dt > 0.0)
    return second.rolling ? two_half_kicks_arrays<true>(p, begin, end, second, dt)
                          : two_half_kicks_arrays<false>(p, begin, end, second, dt);
  if (!second.drag || !next.drag || second.h != next.h || second.rolling != next.rolling ||
      second.extra_force != next.extra_force) {
    double max_v2 = 0.0;
    for (std::size_t i = begin; i < end; ++i) {
      half_kick_range(p, i, i + 1, second, 0.0);
      max_v2 = std::max(max_v2, half_kick_range(p, i, i + 1, next, dt));
    }
    return max_v2;
  }
  // With the coupling drag (and one h, as the step has it): particle by particle, both kicks,
  // on the same 1/m and h/I.
  return with_coupled_flags(second, [&](auto rolling, auto extra) {
    return two_coupled_kicks_range<decltype(rolling)::value, decltype(extra)::value>(
        p, begin, end, second, next, dt);
  });
}

}  // namespace burden::dem
