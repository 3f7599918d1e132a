#pragma once
// Particles as bytes for another rank: at a rebuild the particles that left a rank's cell
// travel with every per-particle array (ParticleStore::for_each_array), their global ids
// included, and the receiver appends them (issue 10; docs/parallel.md).
#include <string>
#include <vector>

#include "dem/core/types.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem::parallel {

/// Every array entry of the particles `which` of `p`, in that order.
std::string pack_particles(const ParticleStore& p, const std::vector<Index>& which);

/// Appends the particles packed in `bytes` to `p` (after its own, in the packed order) and
/// returns how many. Throws InputError naming `source` on a malformed buffer, or when the
/// sender's store and `p` disagree on the coupling arrays.
std::size_t unpack_particles(const std::string& bytes, ParticleStore& p,
                             const std::string& source);

/// Every particle of `p`, packed (pack_particles over all of them).
std::string pack_all_particles(const ParticleStore& p);

/// The particles of every rank's pack (as gathered on one rank) in one store, in id order:
/// one process holds them in cell order, which the cut changes; the ids do not. `coupled`:
/// the store has the coupling arrays. `what` names the packs in errors ("rank K (what)").
ParticleStore unpack_in_id_order(const std::vector<std::string>& packs, bool coupled,
                                 const std::string& what);

/// The moving state of ghosts between rebuilds: position, velocity and angular velocity of the
/// particles `which` (a ghost list of the last rebuild), in that order.
std::string pack_ghost_motion(const ParticleStore& p, const std::vector<Index>& which);

/// The bytes pack_ghost_motion writes for n particles (the receiver knows n from the rebuild).
std::size_t ghost_motion_bytes(std::size_t n);

/// Writes the state of pack_ghost_motion over the ghosts [first, first + n) of `p` — the block
/// the same list filled at the rebuild — and returns n. Throws InputError naming `source` when
/// the buffer does not hold the block's n entries.
std::size_t unpack_ghost_motion(const std::string& bytes, ParticleStore& p, std::size_t first,
                                std::size_t n, const std::string& source);

}  // namespace burden::dem::parallel
