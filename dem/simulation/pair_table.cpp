#include "dem/simulation/pair_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace burden::dem {

double equivalent_linear_stiffness(double E_eff, double R_eff, double m_eff, double v_impact) {
  const double s = std::sqrt(R_eff);
  return 16.0 / 15.0 * s * E_eff * std::pow(15.0 * m_eff * v_impact * v_impact / (16.0 * s * E_eff), 0.2);
}

PairTable::PairTable(const MaterialTable& materials, const ContactSettings& contact,
                     const ParticleScale& scale)
    : n_(static_cast<int>(materials.size())) {
  if (!(scale.min_radius_m > 0) || !(scale.max_radius_m >= scale.min_radius_m))
    throw InputError(fmt::format("particle radius range [{}, {}] m is invalid: the smallest radius "
                                 "must be > 0 and not above the largest",
                                 scale.min_radius_m, scale.max_radius_m));
  const bool linear = contact.normal == "linear";
  params_.resize(n_ * n_);
  shortest_duration_ = std::numeric_limits<double>::infinity();
  auto sphere_mass = [](double r, double rho) { return rho * 4.0 / 3.0 * kPi * r * r * r; };
  for (int a = 0; a < n_; ++a)
    for (int b = 0; b < n_; ++b) {
      const Material& A = materials[a];
      const Material& B = materials[b];
      if (A.is_wall && B.is_wall) continue;
      const PairCoefficients& c = materials.pair(a, b);
      contact::PairParams& p = params_[a * n_ + b];
      p.E_eff = c.effective_modulus_Pa;
      p.G_eff = c.effective_shear_modulus_Pa;
      // Eq. (6)'s b from the physical moduli when one is reduced (DESIGN.md: a reduced modulus
      // changes the contact stiffness only).
      p.rolling_E_eff_Pa = c.modulus_reduced ? c.physical_effective_modulus_Pa : 0.0;
      p.friction = c.friction;
      p.damping_ratio = damping_ratio_from_restitution(c.restitution);
      const double le = std::log(c.restitution);
      p.beta = c.restitution == 1.0 ? 0.0 : le / std::sqrt(le * le + kPi * kPi);
      p.kt_over_kn = contact.tangential_stiffness_ratio;
      p.tangential_damping_ratio = contact.tangential_damping_ratio;
      const bool wall = A.is_wall || B.is_wall;
      // Density of the particle material(s) of this pair.
      const double rho = wall ? (A.is_wall ? B : A).density_kg_per_m3
                              : 0.5 * (A.density_kg_per_m3 + B.density_kg_per_m3);
      // Reference (largest) and critical (smallest) pair of this material combination.
      auto pair_mass = [&](double r) {
        const double m = sphere_mass(r, rho);
        return wall ? m : 0.5 * m;
      };
      auto pair_radius = [&](double r) { return wall ? r : 0.5 * r; };
      if (linear) {
        p.k_n = contact.normal_stiffness_N_per_m > 0
                    ? contact.normal_stiffness_N_per_m
                    : equivalent_linear_stiffness(p.E_eff, pair_radius(scale.max_radius_m),
                                                  pair_mass(scale.max_radius_m),
                                                  scale.impact_velocity_m_per_s);
        const double m = pair_mass(scale.min_radius_m);
        const double w = std::sqrt(p.k_n / m) * std::sqrt(1.0 - p.damping_ratio * p.damping_ratio);
        shortest_duration_ = std::min(shortest_duration_, kPi / w);
      } else {
        const double m = pair_mass(scale.min_radius_m);
        const double R = pair_radius(scale.min_radius_m);
        const double t = 2.87 * std::pow(m * m / (R * p.E_eff * p.E_eff * scale.impact_velocity_m_per_s), 0.2);
        shortest_duration_ = std::min(shortest_duration_, t);
      }
    }
}

}  // namespace burden::dem
