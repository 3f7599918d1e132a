#pragma once
// LIGGGHTS atom types of an exported case: one per size class of every particle source (a
// linear contact's dashpot depends on the pair's effective mass, which LIGGGHTS can only vary
// per type pair) and one per wall material.
#include <vector>

#include "dem/feed/size_distribution.hpp"

namespace burden::dem::liggghts {

struct AtomType {
  int material = -1;        // burden material index
  bool is_wall = false;
  double radius_m = 0.0;    // particle types: the class's radius
  double mass_kg = 0.0;     // particle types: the class's sphere mass
  double density_kg_per_m3 = 0.0;
  double rolling_alpha = 0.0;  // particle types: mean α of eq. (6) of the source
};

class TypeTable {
 public:
  /// One type per size class of `sizes` (in class order); returns their 1-based numbers.
  std::vector<int> add_particle_classes(const SizeDistribution& sizes, int material,
                                        double density_kg_per_m3, double rolling_alpha);
  /// The type of a wall material, added on first use (1-based).
  int wall_type(int material);

  int count() const { return static_cast<int>(types_.size()); }
  /// Type number t (1-based).
  const AtomType& operator()(int t) const { return types_.at(t - 1); }
  double min_radius_m() const;
  double max_radius_m() const;

 private:
  std::vector<AtomType> types_;
};

}  // namespace burden::dem::liggghts
