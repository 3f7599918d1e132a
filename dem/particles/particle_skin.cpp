#include "dem/particles/particle_skin.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace burden::dem {

double widest_skin(const ParticleStore& p, double base_skin_m) {
  const auto widest = std::max_element(p.skin_level.begin(), p.skin_level.end());
  return particle_skin(base_skin_m, widest == p.skin_level.end() ? 0 : *widest);
}

void choose_skin_levels(ParticleStore& p, double percentile,
                        const SkinLevelsOverRanks* over_ranks) {
  const auto n = static_cast<std::int64_t>(p.size());
  if (n == 0 && !over_ranks) return;
  // The percentile from an evenly strided sample of the particles (a few thousand are
  // enough for a choice that only sets how often the list is rebuilt; on ranks each gives its
  // share). The sampled velocities are copied out in the pass that finds the velocities'
  // box: read afterwards, every stride-th particle's was a cache miss each, on one thread.
  constexpr std::int64_t kSample = 2048, kLeastPerRank = 64;
  const std::int64_t sample_size =
      over_ranks ? std::max<std::int64_t>(kLeastPerRank, kSample / std::max(1, over_ranks->ranks))
                 : kSample;
  const std::int64_t stride = std::max<std::int64_t>(1, n / sample_size);
  std::vector<Vec3> sampled(static_cast<std::size_t>((n + stride - 1) / stride));
  const int threads = n >= 4096 ? omp_get_max_threads() : 1;
  // Per thread, the box of its velocities: lo, hi per component (min and max are exact in
  // any order, so the centre does not depend on the thread count).
  std::vector<std::array<double, 6>> box(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads)
  {
    const auto team = static_cast<std::int64_t>(omp_get_num_threads());
    const auto t = static_cast<std::int64_t>(omp_get_thread_num());
    const std::int64_t lo = n * t / team, hi = n * (t + 1) / team;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    std::array<double, 6> b{kInf, kInf, kInf, -kInf, -kInf, -kInf};
    std::int64_t next = (lo + stride - 1) / stride * stride;  // the next sampled particle
    for (std::int64_t i = lo; i < hi; ++i) {
      const Vec3& v = p.v[i];
      for (int d = 0; d < 3; ++d) b[d] = std::min(b[d], v[d]), b[3 + d] = std::max(b[3 + d], v[d]);
      if (i == next) {
        sampled[static_cast<std::size_t>(i / stride)] = v;
        next += stride;
      }
    }
    box[static_cast<std::size_t>(t)] = b;
  }
  std::array<double, 6> whole = box[0];
  for (const auto& b : box)
    for (int d = 0; d < 3; ++d) {
      whole[d] = std::min(whole[d], b[d]);
      whole[3 + d] = std::max(whole[3 + d], b[3 + d]);
    }
  if (over_ranks) {  // the lower corner as a maximum of its negative: one reduction
    std::vector<double> m{-whole[0], -whole[1], -whole[2], whole[3], whole[4], whole[5]};
    over_ranks->max(m);
    for (int d = 0; d < 3; ++d) {
      whole[d] = -m[d];
      whole[3 + d] = m[3 + d];
    }
  }
  // No particle on any rank (every rank sees the same box): nothing to choose, and the empty
  // box's centre would be inf - inf (a trapped floating-point exception under OpenFOAM).
  if (!(whole[0] <= whole[3])) return;
  Vec3 centre;
  for (int d = 0; d < 3; ++d) centre[d] = 0.5 * (whole[d] + whole[3 + d]);
  const auto rate = [&](const Vec3& v) { return std::max((v - centre).norm(), 0.5 * v.norm()); };
  std::vector<double> sample(sampled.size());
  for (std::size_t k = 0; k < sampled.size(); ++k) sample[k] = rate(sampled[k]);
  if (over_ranks) sample = over_ranks->gather_all(sample);
  const auto m = static_cast<std::int64_t>(sample.size());
  const auto k = static_cast<std::int64_t>(std::min(double(m - 1), percentile * double(m)));
  std::nth_element(sample.begin(), sample.begin() + k, sample.end());
  const double reference = sample[k];
  // Quarters of the base skin above it, rounded up (s_i / s_0 >= rate_i / reference), but
  // not for a rounding's worth: rates that are equal but for the last bit get one skin.
  constexpr double kRounding = 1e-9;
  // Raw pointers: a byte store may alias anything, so through the vectors the loop reloaded
  // their data pointers at every particle and could not run as a vector loop.
  const Vec3* V = p.v.data();
  std::uint8_t* level = p.skin_level.data();
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::int64_t i = 0; i < n; ++i) {
    const double quarters =
        reference > 0 ? std::ceil(4.0 * (rate(V[i]) / reference - 1.0) - kRounding) : 0.0;
    level[i] = static_cast<std::uint8_t>(std::clamp(quarters, 0.0, double(kMaxSkinLevel)));
  }
}

}  // namespace burden::dem
