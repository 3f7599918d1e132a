#pragma once
// The contacts across a subdomain face: each owned particle with the ghosts GhostPairs lists
// for it, through the same contact laws as two owned particles (evaluate_contacts), the force
// kept on the owned side only (newton off across ranks: the rank that owns the ghost evaluates
// the same pair for its own particle), each pair's tangential history in GhostPairs.
#include <string>

#include "dem/parallel/ghost_pairs.hpp"
#include "dem/particles/particle_store.hpp"
#include "dem/simulation/pair_table.hpp"

namespace burden::dem {

/// Adds to owned.force, .torque and .rolling_torque what each listed ghost in contact exerts,
/// and updates the pairs' histories (a pair that has come apart loses its history, as in the
/// owned list). Positions and velocities as the force loop sees them (after the first half
/// kick and drift).
using GhostContactFn = void (*)(ParticleStore& owned, const ParticleStore& ghosts, GhostPairs& g,
                                const PairTable& pairs, double dt);

/// The function for the case's contact models (names as make_force_loop takes them).
GhostContactFn make_ghost_contacts(const std::string& normal, const std::string& tangential,
                                   const std::string& rolling);

}  // namespace burden::dem
