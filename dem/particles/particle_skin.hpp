#pragma once
// A skin per particle that follows its speed (issue 7).
//
// The list is rebuilt when the fastest particle (relative to the stream, or absolutely near a
// wall: NeighborList::Drift) has used up its skin. With one skin for all, the few fastest
// particles set the interval for everyone: on the trough the 90th percentile of the relative
// speeds is 1.05 m/s, the largest 2.33. A particle's skin is therefore widened with its speed
// at each rebuild, s_i = s_0 (1 + level_i / 4): the pair {i, j} is listed within
// r_i + r_j + (s_i + s_j) / 2, and stays valid while every particle has moved less than half
// its own skin about the common centre (the pair closes in by at most (s_i + s_j) / 2). The
// few fast particles list a few more pairs; the rebuilds come about twice as rarely.
#include <array>
#include <cstddef>
#include <cstdint>

#include "dem/particles/particle_store.hpp"

namespace burden::dem {

/// Widest skin, in quarters of the base skin above it: s <= 4 s_0.
constexpr std::uint8_t kMaxSkinLevel = 12;

/// A particle's skin in base skins.
constexpr double skin_multiple(std::uint8_t level) { return 1.0 + 0.25 * double(level); }
/// 1 / skin_multiple(level)², by level: the integrator's speed per skin without a division.
inline constexpr std::array<double, kMaxSkinLevel + 1> kInverseSquaredSkinMultiple = [] {
  std::array<double, kMaxSkinLevel + 1> a{};
  for (std::size_t L = 0; L < a.size(); ++L) {
    const double m = skin_multiple(static_cast<std::uint8_t>(L));
    a[L] = 1.0 / (m * m);
  }
  return a;
}();
inline double particle_skin(double base_skin_m, std::uint8_t level) {
  return base_skin_m * skin_multiple(level);
}

/// The widest skin of the store [m].
double widest_skin(const ParticleStore& p, double base_skin_m);

/// Sets p.skin_level from the velocities: each particle's rate (its speed relative to the
/// centre of the velocities' box, or half its speed, whichever is larger: the pair and the
/// wall budgets of NeighborList::Drift) against the rate of the `percentile`-th particle; a
/// particle twice as fast gets twice the skin, up to kMaxSkinLevel. The same velocities give
/// the same levels whatever the thread count.
void choose_skin_levels(ParticleStore& p, double percentile = 0.9);

}  // namespace burden::dem
