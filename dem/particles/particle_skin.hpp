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
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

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
/// Particle i's reach, r_i + s_i / 2: a pair is listed while its centres are nearer than the
/// sum of the two reaches.
inline double particle_reach(const ParticleStore& p, std::size_t i, double base_skin_m) {
  return p.radius[i] + 0.5 * particle_skin(base_skin_m, p.skin_level[i]);
}

/// The centre of the box of value(i) over i in [0, n) (zero for n = 0). Min and max are exact
/// in any order, so the centre does not depend on the thread count.
template <class Value>
Vec3 box_centre(std::int64_t n, Value&& value) {
  if (n <= 0) return Vec3::Zero();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double lo0 = kInf, lo1 = kInf, lo2 = kInf, hi0 = -kInf, hi1 = -kInf, hi2 = -kInf;
#pragma omp parallel for schedule(static) if (n >= 4096) reduction(min : lo0, lo1, lo2) \
    reduction(max : hi0, hi1, hi2)
  for (std::int64_t i = 0; i < n; ++i) {
    const Vec3 w = value(i);
    lo0 = std::min(lo0, w[0]), hi0 = std::max(hi0, w[0]);
    lo1 = std::min(lo1, w[1]), hi1 = std::max(hi1, w[1]);
    lo2 = std::min(lo2, w[2]), hi2 = std::max(hi2, w[2]);
  }
  return Vec3(0.5 * (lo0 + hi0), 0.5 * (lo1 + hi1), 0.5 * (lo2 + hi2));
}

/// The widest skin of the store [m].
double widest_skin(const ParticleStore& p, double base_skin_m);

/// Sets p.skin_level from the velocities: each particle's rate (its speed relative to the
/// centre of the velocities' box, or half its speed, whichever is larger: the pair and the
/// wall budgets of NeighborList::Drift) against the rate of the `percentile`-th particle; a
/// particle twice as fast gets twice the skin, up to kMaxSkinLevel. The same velocities give
/// the same levels whatever the thread count.
///
/// On ranks (`over_ranks`), the centre and the percentile are those of every rank's
/// particles together, so that every rank gives its particles the skins one process holding
/// them all would (levels chosen from each rank's own flow made the ranks rebuild ~10 % more
/// often than one process on the trough: the rebuild test takes the fastest over all ranks,
/// against skins sized for another rank's flow). Collective then, even with no particles.
struct SkinLevelsOverRanks {
  int ranks = 1;
  /// Element-wise maxima over ranks, in place.
  std::function<void(std::vector<double>&)> max;
  /// Every rank's values one after the other, in rank order: the same vector on every rank.
  std::function<std::vector<double>(const std::vector<double>&)> gather_all;
};
void choose_skin_levels(ParticleStore& p, double percentile = 0.9,
                        const SkinLevelsOverRanks* over_ranks = nullptr);

}  // namespace burden::dem
