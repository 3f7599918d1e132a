#pragma once
// Materials of a case and the coefficients of every material pair.
#include <string>
#include <vector>

#include "dem/core/types.hpp"

namespace burden::dem {

struct Material {
  std::string name;
  double density_kg_per_m3 = 0.0;
  double youngs_modulus_Pa = 0.0;  // sets the contact stiffness; may be a reduced modulus
  bool youngs_modulus_reduced = false;    // youngs_modulus_Pa is softened for a larger step
  double physical_youngs_modulus_Pa = 0.0;  // the real modulus when reduced (eq. (6)'s b)
  double poisson_ratio = 0.25;
  double restitution = 0.5;        // coefficient of restitution with itself [-]
  double friction = 0.5;           // sliding friction μ with itself (eq. 5 slider) [-]
  double friction_wall = 0.5;      // sliding friction against walls of any material [-]
  bool is_wall = false;            // a wall material has no density
  /// The modulus the physics other than the contact stiffness uses [Pa].
  double physical_modulus_Pa() const {
    return youngs_modulus_reduced ? physical_youngs_modulus_Pa : youngs_modulus_Pa;
  }
};

/// Pair coefficients, symmetric. Mixing rules when a pair is not given explicitly:
/// effective modulus 1/E* = (1-ν_i²)/E_i + (1-ν_j²)/E_j; e and μ the mean of the two.
struct PairCoefficients {
  double effective_modulus_Pa = 0.0;  // E* (of the stiffness moduli)
  double physical_effective_modulus_Pa = 0.0;  // E* of the physical moduli
  bool modulus_reduced = false;       // either material's modulus is reduced
  double effective_shear_modulus_Pa = 0.0;  // G*
  double restitution = 0.5;
  double friction = 0.5;
};

class MaterialTable {
 public:
  int add(const Material& m);  // throws InputError on impossible values
  int find(const std::string& name) const;  // -1 if absent
  const Material& operator[](int i) const { return materials_.at(i); }
  std::size_t size() const { return materials_.size(); }
  /// Overrides the mixing rule for one pair.
  void set_pair(int a, int b, double restitution, double friction);
  const PairCoefficients& pair(int a, int b) const { return pairs_[a * materials_.size() + b]; }

 private:
  void rebuild_pairs();
  std::vector<Material> materials_;
  std::vector<PairCoefficients> pairs_;
  std::vector<std::pair<std::pair<int, int>, std::pair<double, double>>> overrides_;
};

/// Dashpot damping ratio ζ that gives restitution e for a linear spring-dashpot:
/// e = exp(-π ζ / sqrt(1-ζ²))  =>  ζ = -ln e / sqrt(π² + ln² e).
double damping_ratio_from_restitution(double e);

}  // namespace burden::dem
