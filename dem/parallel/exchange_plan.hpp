#pragma once
// Which particles a rank sends where at a rebuild (issue 10; docs/parallel.md): first the
// particles whose cell now belongs to another rank (migration), then, from the particles it
// owns after that, a ghost copy to every other rank whose cell a contact could reach.
#include <cstddef>
#include <vector>

#include "dem/core/types.hpp"
#include "dem/parallel/bisection.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem::parallel {

/// Per rank, the particles of [0, owned) whose owner under `cells` is that rank (none for
/// `self`), in store order.
std::vector<std::vector<Index>> leaving_particles(const ParticleStore& p, std::size_t owned,
                                                  const Bisection& cells, int self);

/// Per rank, the particles of [0, owned) (all owned by `self`) that the rank needs as ghosts:
/// those whose cell distance to it is at most their radius + `reach_beyond_radius` (the
/// largest partner radius plus the largest skin: any pair a list could hold), in store order.
std::vector<std::vector<Index>> ghost_lists(const ParticleStore& p, std::size_t owned,
                                            const Bisection& cells, int self,
                                            double reach_beyond_radius);

}  // namespace burden::dem::parallel
