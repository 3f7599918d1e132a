#include "dem/liggghts/liggghts_types.hpp"

#include <algorithm>
#include <limits>

namespace burden::dem::liggghts {

std::vector<int> TypeTable::add_particle_classes(const SizeDistribution& sizes, int material,
                                                 double density_kg_per_m3, double rolling_alpha) {
  std::vector<int> added;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    AtomType t;
    t.material = material;
    t.radius_m = 0.5 * sizes.diameter_m(k);
    t.density_kg_per_m3 = density_kg_per_m3;
    t.mass_kg = density_kg_per_m3 * 4.0 / 3.0 * kPi * t.radius_m * t.radius_m * t.radius_m;
    t.rolling_alpha = rolling_alpha;
    types_.push_back(t);
    added.push_back(count());
  }
  return added;
}

int TypeTable::wall_type(int material) {
  for (int t = 1; t <= count(); ++t)
    if (types_[t - 1].is_wall && types_[t - 1].material == material) return t;
  AtomType w;
  w.material = material;
  w.is_wall = true;
  types_.push_back(w);
  return count();
}

double TypeTable::min_radius_m() const {
  double r = std::numeric_limits<double>::infinity();
  for (const AtomType& t : types_)
    if (!t.is_wall) r = std::min(r, t.radius_m);
  return r;
}

double TypeTable::max_radius_m() const {
  double r = 0.0;
  for (const AtomType& t : types_)
    if (!t.is_wall) r = std::max(r, t.radius_m);
  return r;
}

}  // namespace burden::dem::liggghts
