#pragma once
// Contact sub-models composed at compile time (no virtual call per contact). A contact law is
// Normal x Tangential x Rolling; the Simulation chooses the combination by name once, at set-up.
//
// Conventions for a contact between i and j (j may be a wall):
//   n        unit normal from j towards i; overlap δ = r_i + r_j - d > 0 (eq. (3))
//   v_rel    velocity of i's contact point relative to j's
//   history  tangential spring displacement ξ, oriented as seen by i
// The force returned acts on i; j receives its negative.
// A normal force below zero (the damped end of a contact, eq. (4)) is kept in the force, but
// what it bounds, the Coulomb slider of eq. (5) and the rolling torque of eq. (6), sees only
// its compressive part max(F_n, 0): an attractive force presses nothing together.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "dem/core/types.hpp"

namespace burden::dem::contact {

/// Per-pair constants prepared at set-up (material pair and model dependent).
struct PairParams {
  double k_n = 0.0;           // linear: spring K_n of eq. (4) [N/m]
  double damping_ratio = 0.0; // ζ from the restitution coefficient (linear)
  double beta = 0.0;          // ln e / sqrt(ln² e + π²) (Hertz-Mindlin dashpot)
  double E_eff = 0.0;         // E* [Pa]
  double G_eff = 0.0;         // G* [Pa]
  double friction = 0.0;      // μ of the Coulomb slider, eq. (5)
  double kt_over_kn = 2.0 / 7.0;
  double tangential_damping_ratio = 1.0;
  /// E* of the physical moduli [Pa] when a modulus of the pair is reduced: eq. (6)'s contact
  /// radius then comes from it, not from the softened overlap. 0: b is the stiffness model's.
  double rolling_E_eff_Pa = 0.0;
};

/// What a normal sub-model hands to the tangential one.
struct NormalResult {
  double force = 0.0;       // normal force along n [N]; may turn slightly attractive at the
                            // very end of a damped contact, as eq. (4) implies (not clamped)
  double elastic = 0.0;     // the spring part only (for the energy check) [N]
  double k_n = 0.0;         // current normal stiffness (dF/dδ of the spring) [N/m]
  double eta_n = 0.0;       // current normal dashpot [N s/m]
  double contact_radius = 0.0;  // sqrt(R* δ) of the stiffness contact (Mindlin's S_t) [m]
  double rolling_contact_radius = 0.0;  // b of eq. (6) [m], see eq6_contact_radius
};

/// The part of a normal force that presses the bodies together [N].
inline double compressive(double normal_force) { return std::max(normal_force, 0.0); }

/// Cube root of a >= 0 to a few ulp (tests/dem/test_contact_models.cpp): a bit-level first
/// guess (within ~6 %) and three Halley steps (cubic convergence: 6e-2 -> 1e-4 -> 1e-12 ->
/// round-off). Faster than the C library's cbrt (17 against 27 ns here), which was ~5 % of a
/// charging run: eq. (6) on the physical modulus takes one per contact and step.
inline double cube_root(double a) {
  if (!(a > 0.0) || !std::isfinite(a)) return std::cbrt(a);  // 0, subnormal-safe path, inf/NaN
  if (a < 1e-290 || a > 1e290) return std::cbrt(a);          // far ends: no overflow in y³
  std::uint64_t bits;
  std::memcpy(&bits, &a, sizeof bits);
  // Dividing the biased exponent (and mantissa) by three approximates the cube root; the
  // constant restores the bias (1023 - 1023/3 in the exponent field, tuned for the mantissa).
  bits = bits / 3 + 0x2A9F7893782DA1CEull;
  double y;
  std::memcpy(&y, &bits, sizeof y);
  for (int k = 0; k < 3; ++k) {
    const double y3 = y * y * y;
    y *= (y3 + 2.0 * a) / (2.0 * y3 + a);  // Halley's step for y³ = a
  }
  return y;
}

/// Hertz contact radius at normal force F: b = (3 F R* / (4 E*))^(1/3) [m].
inline double hertz_contact_radius(double normal_force, double R_eff, double E_eff) {
  return cube_root(3.0 * compressive(normal_force) * R_eff / (4.0 * E_eff));
}

/// b of eq. (6): under a reduced modulus the Hertz radius of the physical modulus at the
/// current normal force, whatever sets the stiffness; otherwise the stiffness contact's own
/// radius sqrt(R* δ) (unchanged from the unreduced model).
inline double eq6_contact_radius(const PairParams& p, double normal_force, double R_eff,
                                 double stiffness_contact_radius) {
  return p.rolling_E_eff_Pa > 0 ? hertz_contact_radius(normal_force, R_eff, p.rolling_E_eff_Pa)
                                : stiffness_contact_radius;
}

// --- normal sub-models ---------------------------------------------------------------------

/// Eq. (4): Voigt spring–dashpot with constant K_n; η_n = 2 ζ sqrt(m* K_n) gives restitution e
/// exactly for a binary collision. The contact radius sqrt(R* δ) is the geometric one.
struct LinearNormal {
  [[gnu::always_inline]] static NormalResult eval(const PairParams& p, double overlap, double v_n,
                                                  double m_eff, double R_eff) {
    NormalResult r;
    r.k_n = p.k_n;
    r.eta_n = 2.0 * p.damping_ratio * std::sqrt(m_eff * p.k_n);
    r.elastic = p.k_n * overlap;
    // v_n = v_rel · n < 0 while approaching: the dashpot then pushes apart.
    r.force = r.elastic - r.eta_n * v_n;
    r.contact_radius = std::sqrt(R_eff * overlap);
    r.rolling_contact_radius = eq6_contact_radius(p, r.force, R_eff, r.contact_radius);
    return r;
  }
};

/// Hertz with the dashpot of Tsuji et al. as used by LIGGGHTS/EDEM:
/// F = 4/3 E* sqrt(R*) δ^1.5 − 2 sqrt(5/6) β sqrt(S_n m*) v_n, S_n = 2 E* sqrt(R* δ).
struct HertzNormal {
  [[gnu::always_inline]] static NormalResult eval(const PairParams& p, double overlap, double v_n,
                                                  double m_eff, double R_eff) {
    NormalResult r;
    const double a = std::sqrt(R_eff * overlap);  // contact radius
    const double S_n = 2.0 * p.E_eff * a;
    r.k_n = S_n;
    r.eta_n = -2.0 * std::sqrt(5.0 / 6.0) * p.beta * std::sqrt(S_n * m_eff);
    r.elastic = 4.0 / 3.0 * p.E_eff * a * overlap;
    r.force = r.elastic - r.eta_n * v_n;
    r.contact_radius = a;
    r.rolling_contact_radius = eq6_contact_radius(p, r.force, R_eff, a);
    return r;
  }
};

// --- tangential sub-models -----------------------------------------------------------------

namespace detail {
/// Rotates the stored displacement onto the current tangent plane, keeping its length.
inline void project_history(Vec3& xi, const Vec3& n) {
  const double before = xi.squaredNorm();
  if (before == 0.0) return;
  xi -= xi.dot(n) * n;
  const double after = xi.squaredNorm();
  if (after > 0.0) xi *= std::sqrt(before / after);
}
/// Eq. (5): spring–dashpot, capped by the Coulomb slider mu_Fn = μ max(F_n, 0). While sliding,
/// the spring is reset so that it alone carries the capped force (the dashpot does no work in
/// the slider).
inline Vec3 spring_dashpot_slider(Vec3& xi, const Vec3& v_t, double k_t, double eta_t,
                                  double mu_Fn, double dt) {
  xi += v_t * dt;
  Vec3 F = -k_t * xi - eta_t * v_t;
  const double F2 = F.squaredNorm();
  if (F2 > mu_Fn * mu_Fn) {
    F *= mu_Fn / std::sqrt(F2);
    xi = -F / k_t;
  }
  return F;
}
}  // namespace detail

/// Linear tangential spring K_t = ratio · K_n and dashpot, with history, eq. (5).
struct LinearHistoryTangential {
  static constexpr bool has_history = true;
  static Vec3 eval(const PairParams& p, const NormalResult& nr, const Vec3& n, const Vec3& v_t,
                   Vec3& xi, double m_eff, double dt) {
    detail::project_history(xi, n);
    const double k_t = p.kt_over_kn * nr.k_n;
    const double eta_t = p.tangential_damping_ratio * 2.0 * p.damping_ratio * std::sqrt(m_eff * k_t);
    const double mu_Fn = p.friction * compressive(nr.force);
    return detail::spring_dashpot_slider(xi, v_t, k_t, eta_t, mu_Fn, dt);
  }
};

/// Mindlin no-slip stiffness S_t = 8 G* sqrt(R* δ) with the Tsuji-type dashpot and the slider.
struct MindlinTangential {
  static constexpr bool has_history = true;
  static Vec3 eval(const PairParams& p, const NormalResult& nr, const Vec3& n, const Vec3& v_t,
                   Vec3& xi, double m_eff, double dt) {
    detail::project_history(xi, n);
    const double S_t = 8.0 * p.G_eff * nr.contact_radius;
    const double eta_t = -2.0 * std::sqrt(5.0 / 6.0) * p.beta * std::sqrt(S_t * m_eff);
    const double mu_Fn = p.friction * compressive(nr.force);
    return detail::spring_dashpot_slider(xi, v_t, S_t, eta_t, mu_Fn, dt);
  }
};

/// Frictionless contact.
struct NoTangential {
  static constexpr bool has_history = false;
  static Vec3 eval(const PairParams&, const NormalResult&, const Vec3&, const Vec3&, Vec3&,
                   double, double) {
    return Vec3::Zero();
  }
};

// --- rolling sub-models --------------------------------------------------------------------

/// Eq. (6): M_r,i = −3/8 α_i b |F_n| ω_i/|ω_i|. Returned is the magnitude 3/8 α b max(F_n, 0),
/// b = NormalResult::rolling_contact_radius; the direction −ω̂_i is applied at integration,
/// where the total is limited so that it can stop the particle's spin within a step but never
/// reverse it (eq. (6) is a constant-magnitude torque; without that limit it makes a resting
/// sphere jitter).
struct Eq6Rolling {
  static constexpr bool enabled = true;
  static double magnitude(double alpha, const NormalResult& nr) {
    return 0.375 * alpha * nr.rolling_contact_radius * compressive(nr.force);
  }
};
struct NoRolling {
  static constexpr bool enabled = false;
  static double magnitude(double, const NormalResult&) { return 0.0; }
};

}  // namespace burden::dem::contact
