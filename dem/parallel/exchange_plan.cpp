#include "dem/parallel/exchange_plan.hpp"

namespace burden::dem::parallel {

std::vector<std::vector<Index>> leaving_particles(const ParticleStore& p, std::size_t owned,
                                                  const Bisection& cells, int self) {
  std::vector<std::vector<Index>> out(cells.parts());
  for (std::size_t i = 0; i < owned; ++i) {
    const int to = cells.owner(p.x[i]);
    if (to != self) out[to].push_back(static_cast<Index>(i));
  }
  return out;
}

std::vector<std::vector<Index>> ghost_lists(const ParticleStore& p, std::size_t owned,
                                            const Bisection& cells, int self,
                                            double reach_beyond_radius) {
  std::vector<std::vector<Index>> out(cells.parts());
  std::vector<int> near;
  for (std::size_t i = 0; i < owned; ++i) {
    near.clear();
    cells.parts_within(p.x[i], p.radius[i] + reach_beyond_radius, self, near);
    for (const int r : near) out[r].push_back(static_cast<Index>(i));
  }
  return out;
}

}  // namespace burden::dem::parallel
