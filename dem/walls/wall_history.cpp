// Wall-contact history by global id, for checkpoints: the candidate lists are rebuilt on
// restart and their history is put back by (particle id, wall, element).
#include <algorithm>
#include <tuple>

#include "dem/walls/wall_set_impl.hpp"

namespace burden::dem {

namespace {

using Key = std::tuple<ParticleId, std::uint32_t, std::uint32_t>;

Key key_of(const WallContactHistory& h) { return {h.particle, h.wall, h.element}; }

}  // namespace

std::vector<WallContactHistory> WallSet::contact_history() const {
  std::vector<WallContactHistory> out;
  const Impl& s = impl();
  const std::size_t rows = candidate_rows();
  for (std::size_t i = 0; i < rows && i < s.row_id.size(); ++i)
    for (Index k = s.offsets[i]; k < s.offsets[i + 1]; ++k) {
      const WallCandidate& c = s.candidates[k];
      if (c.history != Vec3::Zero()) out.push_back({s.row_id[i], c.wall, c.element, c.history});
    }
  return out;
}

std::size_t WallSet::restore_contact_history(const std::vector<WallContactHistory>& saved) {
  std::vector<WallContactHistory> sorted = saved;
  const auto less = [](const WallContactHistory& a, const WallContactHistory& b) {
    return key_of(a) < key_of(b);
  };
  std::sort(sorted.begin(), sorted.end(), less);
  Impl& s = impl();
  const std::size_t rows = candidate_rows();
  std::size_t restored = 0;
  for (std::size_t i = 0; i < rows && i < s.row_id.size(); ++i)
    for (Index k = s.offsets[i]; k < s.offsets[i + 1]; ++k) {
      WallCandidate& c = s.candidates[k];
      const WallContactHistory probe{s.row_id[i], c.wall, c.element, Vec3::Zero()};
      const auto it = std::lower_bound(sorted.begin(), sorted.end(), probe, less);
      if (it != sorted.end() && key_of(*it) == key_of(probe)) {
        c.history = it->displacement;
        ++restored;
      }
    }
  return restored;
}

}  // namespace burden::dem
