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
[[gnu::always_inline]] inline double compressive(double normal_force) {
  return std::max(normal_force, 0.0);
}

/// Cube root of a >= 0 without branches or calls, for the vectorised contact loop: exact to a
/// few ulp for 1e-280 <= a <= 1e290 and 0 for a <= 0 (tests/dem/test_contact_models.cpp); a
/// contact's 3 F R*/(4 E*) is above 1e-30 (F >= 1e-16 N at the smallest overlap a double
/// resolves). A bit-level first guess (within ~6 %) and three Halley steps (cubic convergence:
/// 6e-2 -> 1e-4 -> 1e-12 -> round-off). Faster than the C library's cbrt (17 against 27 ns
/// here, scalar), which was ~5 % of a charging run: eq. (6) on the physical modulus takes one
/// per contact and step.
[[gnu::always_inline]] inline double cube_root_nonnegative(double a) {
  // 0 -> 1e-300 keeps the guess and the steps finite; above 1e-280 the sum is a exactly. (Not a
  // select: GCC keeps a select feeding the bit copy as a branch, and the loop scalar.)
  const double s = a + 1e-300;
  std::uint64_t bits;
  std::memcpy(&bits, &s, sizeof bits);
  // Dividing the biased exponent (and mantissa) by three approximates the cube root; the
  // constant restores the bias (1023 - 1023/3 in the exponent field, tuned for the mantissa).
  // The division goes through a double (exact to 2^-53 of the bits, plenty for a guess) so
  // that it vectorises: there is no vector 64-bit integer division.
  // Signed: s > 0 leaves the sign bit clear, and the unsigned conversions are branches.
  const auto third = static_cast<std::int64_t>(
      static_cast<double>(static_cast<std::int64_t>(bits)) * (1.0 / 3.0));
  bits = static_cast<std::uint64_t>(third) + 0x2A9F7893782DA1CEull;
  double y;
  std::memcpy(&y, &bits, sizeof y);
  // Halley's step for y³ = s, three times (written out: a loop here would be a loop inside
  // the vectorised contact loop).
  const auto halley = [s](double y) {
    const double y3 = y * y * y;
    return y * ((y3 + 2.0 * s) / (2.0 * y3 + s));
  };
  y = halley(halley(halley(y)));
  // 0 · y, not 0: written so, GCC 12 if-converts the select (otherwise the loop stays scalar).
  return a > 0.0 ? y : 0.0 * y;
}

/// Cube root with the C library's meaning everywhere (negative, subnormal, inf, NaN), the
/// branch-free one where that is exact.
inline double cube_root(double a) {
  if (a > 1e-280 && a < 1e290) return cube_root_nonnegative(a);
  return std::cbrt(a);  // 0, subnormal-safe path, far ends, inf/NaN
}

/// Hertz contact radius at normal force F: b = (3 F R* / (4 E*))^(1/3) [m].
inline double hertz_contact_radius(double normal_force, double R_eff, double E_eff) {
  return cube_root_nonnegative(3.0 * compressive(normal_force) * R_eff / (4.0 * E_eff));
}

/// b of eq. (6): under a reduced modulus the Hertz radius of the physical modulus at the
/// current normal force, whatever sets the stiffness; otherwise the stiffness contact's own
/// radius sqrt(R* δ) (unchanged from the unreduced model).
inline double eq6_contact_radius(const PairParams& p, double normal_force, double R_eff,
                                 double stiffness_contact_radius) {
  // Both evaluated, then selected (no conditional division: see tangential_force).
  const bool physical = p.rolling_E_eff_Pa > 0;
  const double hertz =
      hertz_contact_radius(normal_force, R_eff, physical ? p.rolling_E_eff_Pa : 1.0);
  return physical ? hertz : stiffness_contact_radius;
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

/// A tangential law's constants for one contact and step: spring k_t, dashpot η_t and the
/// Coulomb cap μ max(F_n, 0) of eq. (5).
struct TangentialLaw {
  double k_t = 0.0;
  double eta_t = 0.0;
  double mu_Fn = 0.0;
};

/// Three components by value (no address taken: inside a vector loop an addressed local
/// becomes a per-lane array in memory).
struct Components {
  double x, y, z;
};

/// What eq. (5) gives for one contact and step: the force on i and the updated displacement.
struct TangentialResult {
  Components force;
  Components history;
};

/// Eq. (5) in components, for one contact: the stored displacement ξ (h) is first turned onto
/// the current tangent plane keeping its length, then the spring–dashpot force −k_t ξ − η_t v_t
/// is capped by the Coulomb slider; while sliding, the spring is reset so that it alone carries
/// the capped force (the dashpot does no work in the slider). Plain doubles with selects, no
/// branches or loops, so that the batch of contacts in dem/simulation/force_loop.cpp
/// vectorises (a factor of exactly 1 leaves the bits as they were); the Vec3 form below is the
/// same arithmetic.
[[gnu::always_inline]] inline TangentialResult tangential_force(const TangentialLaw& law,
                                                                Components n, Components v_t,
                                                                Components h, double dt) {
  const double before = h.x * h.x + h.y * h.y + h.z * h.z;
  const double h_n = h.x * n.x + h.y * n.y + h.z * n.z;
  double h0 = h.x - h_n * n.x, h1 = h.y - h_n * n.y, h2 = h.z - h_n * n.z;
  const double after = h0 * h0 + h1 * h1 + h2 * h2;  // a zero history stays zero
  // Every operation runs whatever the selects pick: a division that runs only under a
  // condition is one the compiler may not hoist into the vector loop (it could trap).
  const bool turned = after > 0.0;
  const double keep_turned = std::sqrt(before / (turned ? after : 1.0));
  const double keep = turned ? keep_turned : 1.0;
  h0 = h0 * keep + v_t.x * dt;
  h1 = h1 * keep + v_t.y * dt;
  h2 = h2 * keep + v_t.z * dt;
  double f0 = -law.k_t * h0 - law.eta_t * v_t.x;
  double f1 = -law.k_t * h1 - law.eta_t * v_t.y;
  double f2 = -law.k_t * h2 - law.eta_t * v_t.z;
  const double f_sq = f0 * f0 + f1 * f1 + f2 * f2;
  const bool sliding = f_sq > law.mu_Fn * law.mu_Fn;  // then f_sq > 0
  const double cap_sliding = law.mu_Fn / std::sqrt(sliding ? f_sq : 1.0);
  const double cap = sliding ? cap_sliding : 1.0;
  f0 *= cap;
  f1 *= cap;
  f2 *= cap;
  const double inv_k_t = 1.0 / (law.k_t != 0.0 ? law.k_t : 1.0);
  const double s0 = -f0 * inv_k_t, s1 = -f1 * inv_k_t, s2 = -f2 * inv_k_t;
  return {{f0, f1, f2}, {sliding ? s0 : h0, sliding ? s1 : h1, sliding ? s2 : h2}};
}

namespace detail {
/// tangential_force on Eigen vectors (wall contacts, tests).
inline Vec3 tangential_force(const TangentialLaw& law, const Vec3& n, const Vec3& v_t, Vec3& xi,
                             double dt) {
  const TangentialResult r = contact::tangential_force(law, {n[0], n[1], n[2]},
                                                       {v_t[0], v_t[1], v_t[2]},
                                                       {xi[0], xi[1], xi[2]}, dt);
  xi = Vec3(r.history.x, r.history.y, r.history.z);
  return Vec3(r.force.x, r.force.y, r.force.z);
}
}  // namespace detail

/// Linear tangential spring K_t = ratio · K_n and dashpot, with history, eq. (5).
struct LinearHistoryTangential {
  static constexpr bool has_history = true;
  [[gnu::always_inline]] static TangentialLaw law(const PairParams& p, const NormalResult& nr,
                                                  double m_eff) {
    const double k_t = p.kt_over_kn * nr.k_n;
    return {k_t, p.tangential_damping_ratio * 2.0 * p.damping_ratio * std::sqrt(m_eff * k_t),
            p.friction * compressive(nr.force)};
  }
  static Vec3 eval(const PairParams& p, const NormalResult& nr, const Vec3& n, const Vec3& v_t,
                   Vec3& xi, double m_eff, double dt) {
    return detail::tangential_force(law(p, nr, m_eff), n, v_t, xi, dt);
  }
};

/// Mindlin no-slip stiffness S_t = 8 G* sqrt(R* δ) with the Tsuji-type dashpot and the slider.
struct MindlinTangential {
  static constexpr bool has_history = true;
  [[gnu::always_inline]] static TangentialLaw law(const PairParams& p, const NormalResult& nr,
                                                  double m_eff) {
    const double S_t = 8.0 * p.G_eff * nr.contact_radius;
    return {S_t, -2.0 * std::sqrt(5.0 / 6.0) * p.beta * std::sqrt(S_t * m_eff),
            p.friction * compressive(nr.force)};
  }
  static Vec3 eval(const PairParams& p, const NormalResult& nr, const Vec3& n, const Vec3& v_t,
                   Vec3& xi, double m_eff, double dt) {
    return detail::tangential_force(law(p, nr, m_eff), n, v_t, xi, dt);
  }
};

/// Frictionless contact.
struct NoTangential {
  static constexpr bool has_history = false;
  static TangentialLaw law(const PairParams&, const NormalResult&, double) { return {}; }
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
  [[gnu::always_inline]] static double magnitude(double alpha, const NormalResult& nr) {
    return 0.375 * alpha * nr.rolling_contact_radius * compressive(nr.force);
  }
};
struct NoRolling {
  static constexpr bool enabled = false;
  static double magnitude(double, const NormalResult&) { return 0.0; }
};

}  // namespace burden::dem::contact
