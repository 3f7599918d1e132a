#include "dem/particles/material.hpp"

#include <fmt/format.h>

#include <cmath>

namespace burden::dem {

namespace {
/// 1/E* = (1-ν_A²)/E_A + (1-ν_B²)/E_B.
double effective_modulus(const Material& A, double E_A, const Material& B, double E_B) {
  return 1.0 / ((1 - A.poisson_ratio * A.poisson_ratio) / E_A +
                (1 - B.poisson_ratio * B.poisson_ratio) / E_B);
}
}  // namespace

double damping_ratio_from_restitution(double e) {
  if (!(e > 0.0 && e <= 1.0))
    throw InputError(fmt::format("restitution coefficient must be in (0, 1], got {}", e));
  if (e == 1.0) return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(kPi * kPi + l * l);
}

int MaterialTable::add(const Material& m) {
  auto bad = [&](const char* key, double v, const char* expected) {
    return InputError(fmt::format("material '{}': {} = {} (expected {})", m.name, key, v, expected));
  };
  if (!m.is_wall && !(m.density_kg_per_m3 > 0)) throw bad("density_kg_per_m3", m.density_kg_per_m3, "> 0");
  if (!(m.youngs_modulus_Pa > 0)) throw bad("youngs_modulus_Pa", m.youngs_modulus_Pa, "> 0");
  if (m.youngs_modulus_reduced && !(m.physical_youngs_modulus_Pa > 0))
    throw bad("physical_youngs_modulus_Pa", m.physical_youngs_modulus_Pa,
              "> 0: the physical modulus of a reduced material");
  if (!(m.poisson_ratio > -1 && m.poisson_ratio < 0.5)) throw bad("poisson_ratio", m.poisson_ratio, "in (-1, 0.5)");
  if (!(m.restitution > 0 && m.restitution <= 1)) throw bad("restitution", m.restitution, "in (0, 1]");
  if (!(m.friction >= 0)) throw bad("friction", m.friction, ">= 0");
  if (!(m.friction_wall >= 0)) throw bad("friction_wall", m.friction_wall, ">= 0");
  if (find(m.name) >= 0) throw InputError(fmt::format("material '{}' defined twice", m.name));
  materials_.push_back(m);
  rebuild_pairs();
  return static_cast<int>(materials_.size() - 1);
}

int MaterialTable::find(const std::string& name) const {
  for (std::size_t i = 0; i < materials_.size(); ++i)
    if (materials_[i].name == name) return static_cast<int>(i);
  return -1;
}

void MaterialTable::set_pair(int a, int b, double restitution, double friction) {
  overrides_.push_back({{a, b}, {restitution, friction}});
  rebuild_pairs();
}

void MaterialTable::rebuild_pairs() {
  const std::size_t n = materials_.size();
  pairs_.assign(n * n, {});
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      const Material& A = materials_[a];
      const Material& B = materials_[b];
      PairCoefficients& c = pairs_[a * n + b];
      c.effective_modulus_Pa = effective_modulus(A, A.youngs_modulus_Pa, B, B.youngs_modulus_Pa);
      c.physical_effective_modulus_Pa =
          effective_modulus(A, A.physical_modulus_Pa(), B, B.physical_modulus_Pa());
      c.modulus_reduced = A.youngs_modulus_reduced || B.youngs_modulus_reduced;
      const double GA = A.youngs_modulus_Pa / (2 * (1 + A.poisson_ratio));
      const double GB = B.youngs_modulus_Pa / (2 * (1 + B.poisson_ratio));
      c.effective_shear_modulus_Pa =
          1.0 / ((2 - A.poisson_ratio) / GA + (2 - B.poisson_ratio) / GB);
      // A wall takes the particle's restitution; its friction_wall is the particle-wall μ.
      if (A.is_wall || B.is_wall) {
        const Material& P = A.is_wall ? B : A;
        c.restitution = P.restitution;
        c.friction = P.friction_wall;
      } else {
        c.restitution = 0.5 * (A.restitution + B.restitution);
        c.friction = 0.5 * (A.friction + B.friction);
      }
    }
  for (const auto& o : overrides_) {
    for (auto [a, b] : {o.first, std::pair{o.first.second, o.first.first}}) {
      pairs_[a * n + b].restitution = o.second.first;
      pairs_[a * n + b].friction = o.second.second;
    }
  }
}

}  // namespace burden::dem
