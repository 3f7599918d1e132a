#include "dem/particles/particle_skin.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace burden::dem {

double widest_skin(const ParticleStore& p, double base_skin_m) {
  const auto widest = std::max_element(p.skin_level.begin(), p.skin_level.end());
  return particle_skin(base_skin_m, widest == p.skin_level.end() ? 0 : *widest);
}

void choose_skin_levels(ParticleStore& p, double percentile) {
  const auto n = static_cast<std::int64_t>(p.size());
  if (n == 0) return;
  const Vec3 centre = box_centre(n, [&](std::int64_t i) { return p.v[i]; });
  std::vector<double> rate(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static) if (n >= 4096)
  for (std::int64_t i = 0; i < n; ++i)
    rate[i] = std::max((p.v[i] - centre).norm(), 0.5 * p.v[i].norm());
  // The percentile from an evenly strided sample of the particles (a few thousand are
  // enough for a choice that only sets how often the list is rebuilt).
  constexpr std::int64_t kSample = 2048;
  const std::int64_t stride = std::max<std::int64_t>(1, n / kSample);
  std::vector<double> sample;
  sample.reserve(static_cast<std::size_t>(n / stride + 1));
  for (std::int64_t i = 0; i < n; i += stride) sample.push_back(rate[i]);
  const auto m = static_cast<std::int64_t>(sample.size());
  const auto k = static_cast<std::int64_t>(std::min(double(m - 1), percentile * double(m)));
  std::nth_element(sample.begin(), sample.begin() + k, sample.end());
  const double reference = sample[k];
  // Quarters of the base skin above it, rounded up (s_i / s_0 >= rate_i / reference), but
  // not for a rounding's worth: rates that are equal but for the last bit get one skin.
  constexpr double kRounding = 1e-9;
#pragma omp parallel for schedule(static) if (n >= 4096)
  for (std::int64_t i = 0; i < n; ++i) {
    const double quarters =
        reference > 0 ? std::ceil(4.0 * (rate[i] / reference - 1.0) - kRounding) : 0.0;
    p.skin_level[i] = static_cast<std::uint8_t>(std::clamp(quarters, 0.0, double(kMaxSkinLevel)));
  }
}

}  // namespace burden::dem
