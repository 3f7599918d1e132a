#include "dem/liggghts/liggghts_contact.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "dem/simulation/pair_table.hpp"

namespace burden::dem::liggghts {

namespace {

/// What burden would use for a contact between LIGGGHTS types i and j.
struct TypePair {
  const contact::PairParams* params = nullptr;  // burden's constants of the material pair
  double m_eff = 0.0, r_eff = 0.0, alpha = 0.0, restitution = 0.5;
  bool wall_wall = false;
};

TypePair type_pair(const TypeTable& types, const MaterialTable& materials, const PairTable& table,
                   int i, int j) {
  const AtomType& a = types(i);
  const AtomType& b = types(j);
  TypePair p;
  p.wall_wall = a.is_wall && b.is_wall;
  if (p.wall_wall) return p;
  p.params = &table(a.material, b.material);
  p.restitution = materials.pair(a.material, b.material).restitution;
  if (a.is_wall || b.is_wall) {  // against a wall: the particle's own mass and radius
    const AtomType& q = a.is_wall ? b : a;
    p.m_eff = q.mass_kg;
    p.r_eff = q.radius_m;
    p.alpha = q.rolling_alpha;
  } else {
    p.m_eff = a.mass_kg * b.mass_kg / (a.mass_kg + b.mass_kg);
    p.r_eff = a.radius_m * b.radius_m / (a.radius_m + b.radius_m);
    p.alpha = 0.5 * (a.rolling_alpha + b.rolling_alpha);
  }
  return p;
}

/// Overlap at the turning point of a head-on impact at v_ref (undamped): the contact the
/// rolling-friction equivalent is matched at.
double reference_overlap(const TypePair& p, bool linear) {
  const double v = kRollingReferenceSpeed_m_per_s;
  if (linear) return v * std::sqrt(p.m_eff / p.params->k_n);
  return std::pow(15.0 * p.m_eff * v * v / (16.0 * p.params->E_eff * std::sqrt(p.r_eff)), 0.4);
}

/// LIGGGHTS cdt: torque μ_r R* |F_n|; eq. (6): 3/8 α b |F_n|. Equal at the reference overlap
/// δ_ref: μ_r = 3/8 α b(δ_ref) / R*, with b = sqrt(R* δ) for an unreduced modulus and, under a
/// reduced one, the Hertz radius of the physical modulus at the normal force of δ_ref (what
/// eq. (6) uses, contact_models.hpp).
double rolling_coefficient(const TypePair& p, bool linear) {
  if (p.wall_wall) return 0.0;
  const double delta = reference_overlap(p, linear);
  const contact::PairParams& c = *p.params;
  if (c.rolling_E_eff_Pa > 0) {
    const double force = linear ? c.k_n * delta
                                : 4.0 / 3.0 * c.E_eff * std::sqrt(p.r_eff) * std::pow(delta, 1.5);
    return 0.375 * p.alpha * contact::hertz_contact_radius(force, p.r_eff, c.rolling_E_eff_Pa) /
           p.r_eff;
  }
  return 0.375 * p.alpha * std::sqrt(delta / p.r_eff);
}

std::string per_type(const TypeTable& types, const std::string& name,
                     const std::function<double(const AtomType&)>& value) {
  std::string s = fmt::format("all property/global {} peratomtype", name);
  for (int t = 1; t <= types.count(); ++t) s += fmt::format(" {:.9g}", value(types(t)));
  return s;
}

std::string per_pair(const TypeTable& types, const std::string& name,
                     const std::function<double(int, int)>& value) {
  std::string s = fmt::format("all property/global {} peratomtypepair {}", name, types.count());
  for (int i = 1; i <= types.count(); ++i)
    for (int j = 1; j <= types.count(); ++j) s += fmt::format(" {:.9g}", value(i, j));
  return s;
}

ParticleScale scale_of(const TypeTable& types, const MaterialTable& materials, double v_impact) {
  ParticleScale s;
  s.min_radius_m = types.min_radius_m();
  s.max_radius_m = types.max_radius_m();
  s.impact_velocity_m_per_s = v_impact;
  double rho_min = 1e300, rho_max = 0.0;
  for (int t = 1; t <= types.count(); ++t)
    if (!types(t).is_wall) {
      rho_min = std::min(rho_min, materials[types(t).material].density_kg_per_m3);
      rho_max = std::max(rho_max, materials[types(t).material].density_kg_per_m3);
    }
  s.min_density_kg_per_m3 = rho_min;
  s.max_density_kg_per_m3 = rho_max;
  return s;
}

}  // namespace

ContactDeck contact_deck(const TypeTable& types, const MaterialTable& materials,
                         const ContactSettings& contact, double impact_velocity_m_per_s) {
  const PairTable table(materials, contact, scale_of(types, materials, impact_velocity_m_per_s));
  const bool linear = contact.normal == "linear";
  const bool frictionless = contact.tangential == "none";
  const bool rolling = contact.rolling == "eq6";
  auto pair = [&](int i, int j) { return type_pair(types, materials, table, i, j); };
  ContactDeck d;
  d.model = fmt::format("model {} tangential history{}", linear ? "hooke/stiffness" : "hertz",
                        rolling ? " rolling_friction cdt" : "");
  int properties = 0;
  auto add = [&](const std::string& what) {
    d.commands.push_back(fmt::format("fix m{} {}", ++properties, what));
  };
  // LIGGGHTS refuses E > 1 GPa in SI units unless told (the walls' steel has 210 GPa).
  double e_max = 0.0;
  for (int t = 1; t <= types.count(); ++t)
    e_max = std::max(e_max, materials[types(t).material].youngs_modulus_Pa);
  if (e_max > 1e9) d.commands.push_back("hard_particles yes");
  // Hertz reads E and ν per type; hooke/stiffness ignores them but LIGGGHTS wants them defined.
  add(per_type(types, "youngsModulus",
               [&](const AtomType& t) { return materials[t.material].youngs_modulus_Pa; }));
  add(per_type(types, "poissonsRatio",
               [&](const AtomType& t) { return materials[t.material].poisson_ratio; }));
  add(per_pair(types, "coefficientFriction", [&](int i, int j) {
    const TypePair p = pair(i, j);
    return p.wall_wall || frictionless ? 0.0 : p.params->friction;
  }));
  if (linear) {
    // A wall-wall pair never touches; LIGGGHTS still wants a value: the first particle type's.
    int first_particle = 1;
    while (types(first_particle).is_wall) ++first_particle;
    const double kn_placeholder = pair(first_particle, first_particle).params->k_n;
    auto kn = [&](const TypePair& p) { return p.wall_wall ? kn_placeholder : p.params->k_n; };
    auto gamman = [&](const TypePair& p) {
      return p.wall_wall ? 0.0 : 2.0 * p.params->damping_ratio * std::sqrt(p.params->k_n / p.m_eff);
    };
    const double ratio = contact.tangential_stiffness_ratio;
    add(per_pair(types, "kn", [&](int i, int j) { return kn(pair(i, j)); }));
    add(per_pair(types, "kt", [&](int i, int j) { return ratio * kn(pair(i, j)); }));
    add(per_pair(types, "gamman", [&](int i, int j) { return gamman(pair(i, j)); }));
    add(per_pair(types, "gammat", [&](int i, int j) {
      return contact.tangential_damping_ratio * gamman(pair(i, j)) * std::sqrt(ratio);
    }));
  } else {
    add(per_pair(types, "coefficientRestitution", [&](int i, int j) { return pair(i, j).restitution; }));
  }
  double mu_r_min = 1e300, mu_r_max = 0.0;
  if (rolling) {
    add(per_pair(types, "coefficientRollingFriction", [&](int i, int j) {
      const TypePair p = pair(i, j);
      const double mu = rolling_coefficient(p, linear);
      if (!p.wall_wall) mu_r_min = std::min(mu_r_min, mu), mu_r_max = std::max(mu_r_max, mu);
      return mu;
    }));
  }

  // --- what differs between the two codes ---
  auto note = [&](std::string s) { d.notes.push_back(std::move(s)); };
  if (linear) {
    note("normal: burden's linear spring-dashpot (eq. 4) = LIGGGHTS hooke/stiffness with kn, "
         "gamman per type pair (gamman x m* = 2 zeta sqrt(m* K_n), zeta from the restitution): "
         "the same force for every size pair.");
  } else {
    note("normal: Hertz with the Tsuji dashpot in both codes (E*, beta from the restitution).");
  }
  if (contact.tangential == "linear_history") {
    if (linear)
      note(fmt::format("tangential: linear spring K_t = {:g} K_n, dashpot {:g} eta_n sqrt(K_t/K_n), "
                       "Coulomb slider, history: the same law in both codes (burden keeps the "
                       "spring rotated onto the tangent plane at constant length).",
                       contact.tangential_stiffness_ratio, contact.tangential_damping_ratio));
    else
      note(fmt::format("tangential DIFFERS: burden uses a linear spring K_t = {:g} x the Hertz "
                       "stiffness 2 E* a with the linear dashpot of zeta; LIGGGHTS hertz uses "
                       "Mindlin's 8 G* a with the Tsuji dashpot (burden's 'mindlin' model).",
                       contact.tangential_stiffness_ratio));
  } else if (contact.tangential == "mindlin") {
    note(linear ? "tangential DIFFERS: burden 'mindlin' (8 G* a) under a linear normal force has "
                  "no LIGGGHTS equivalent; the deck uses the linear spring kt = ratio kn."
                : "tangential: Mindlin 8 G* a with the Tsuji dashpot and the slider in both codes.");
  } else {
    note("tangential: burden 'none' (frictionless) = LIGGGHTS history with coefficientFriction 0.");
  }
  if (rolling)
    note(fmt::format(
        "rolling DIFFERS: burden's eq. (6) torque 3/8 alpha_i b |F_n| (b = sqrt(R* delta), or "
        "under a reduced modulus the Hertz radius of the physical one, alpha per particle, spin "
        "limited so it never reverses) vs LIGGGHTS cdt mu_r R* |F_n| on the relative spin, no "
        "limit. Equivalent used: mu_r = 3/8 alpha b(delta_ref)/R* "
        "per type pair, alpha the mean of the source's distribution (a pair: the mean of the "
        "two), delta_ref the overlap of a head-on impact at {:g} m/s; mu_r = {:.3g} ... {:.3g}.",
        kRollingReferenceSpeed_m_per_s, mu_r_min, mu_r_max));
  else
    note("rolling: none in both codes (no rolling_friction model).");
  return d;
}

}  // namespace burden::dem::liggghts
