#pragma once
// What a case asks of the machine, checked before step 0: the particles it will hold against
// the memory the process may use, and the steps it will take against the end time. A unit
// mistake (diameters in metres typed into diameters_mm: 1e9 times the particles) or a typed
// exponent (end_time_s = 1e-7, density 1e300) is refused here with the numbers, instead of
// running into std::bad_alloc or reporting a run of zero steps as completed.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "dem/app/assemble.hpp"

namespace burden::app {

/// The process ran out of memory, or would have (the particle count passed the cap).
class OutOfMemoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Rough memory per particle [B]: the particle store holds ~260 B (9 vectors, 5 scalars, ids),
/// the neighbor list with its contact history ~300 B at the coordination of a packed bed, and
/// a growing std::vector holds up to twice its size while it reallocates.
constexpr double kBytesPerParticleEstimate = 1000.0;

/// Particle positions in the store are 32-bit (dem::Index).
constexpr double kMaxParticlesByIndex = 4294967295.0;

/// Memory the process may use [B]: the smallest of physical memory (/proc/meminfo MemTotal,
/// else sysconf) and the address-space and data limits (`ulimit -v`, `ulimit -d`).
double usable_memory_bytes();

/// The most particles this run can hold in memory: usable_memory_bytes() over the estimate per
/// particle, at most kMaxParticlesByIndex.
double particle_capacity(double memory_bytes);

/// Peak particles in the system: a pour keeps all it inserts; a charging case's stock-line
/// sink removes them, so at most the feed rate times kResidenceBound_s are in flight.
double expected_peak_particles(const AssembledCase& a);

/// Refuses (InputError naming the file and the sizes) a case whose expected peak particle
/// count exceeds particle_capacity(memory_bytes).
void check_particles_fit(const AssembledCase& a, double memory_bytes);

/// Refuses (InputError naming [simulation] end_time_s and the time step) a case in which
/// fewer than one step fits before the end time. No-op while the time step is unknown.
void check_steps(const AssembledCase& a);

/// "1.2 GB", "850 MB": bytes for a message.
std::string format_bytes(double bytes);

}  // namespace burden::app
