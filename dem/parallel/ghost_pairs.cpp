#include "dem/parallel/ghost_pairs.hpp"

#include <algorithm>
#include <tuple>

#include "dem/neighbor/cell_index.hpp"
#include "dem/neighbor/partner_filter.hpp"
#include "dem/particles/particle_skin.hpp"

namespace burden::dem {
namespace {

/// A listed pair's history by its ids, sorted: what the next build looks up.
struct HeldHistory {
  ParticleId owned, ghost;
  Vec3 history;
  bool operator<(const HeldHistory& o) const {
    return std::tie(owned, ghost) < std::tie(o.owned, o.ghost);
  }
};

}  // namespace

void GhostPairs::build(const ParticleStore& owned, const ParticleStore& ghosts, double extra) {
  if (!(skin_ >= 0.0) || !std::isfinite(skin_))
    throw InputError("ghost pairs: the skin must be a finite length >= 0 m");
  // The histories worth keeping (a pair that never touched holds zero) by their ids.
  std::vector<HeldHistory> held;
  for (std::size_t e = 0; e < history_.size(); ++e)
    if (history_[e] != Vec3::Zero()) held.push_back({owned_id_[e], ghost_id_[e], history_[e]});
  std::sort(held.begin(), held.end());

  const std::size_t n = owned.size(), m = ghosts.size();
  offsets_.assign(n + 1, 0);
  partner_.clear();
  rows_.clear();
  history_.clear();
  owned_id_.clear();
  ghost_id_.clear();
  if (n == 0 || m == 0) return;

  // The ghosts binned in cells of their widest reach: a query then visits a few cells.
  std::vector<double> ghost_reach(m);
  double widest = 0.0;
  for (std::size_t j = 0; j < m; ++j) {
    ghost_reach[j] = particle_reach(ghosts, j, skin_);
    widest = std::max(widest, ghost_reach[j]);
  }
  CellIndex cells;
  const double edge = std::max(2.0 * widest, 1e-9);
  cells.build(ghosts, edge, edge, nullptr);
  const std::vector<Index>& order = cells.order();

  // The ghosts' box: an owned particle farther from it than its reach and the widest ghost's
  // has no partner, and most owned particles are far from every face (no cell lookup then).
  Vec3 box_lo = ghosts.x[0], box_hi = ghosts.x[0];
  for (std::size_t j = 1; j < m; ++j) {
    box_lo = box_lo.cwiseMin(ghosts.x[j]);
    box_hi = box_hi.cwiseMax(ghosts.x[j]);
  }
  const auto visit_partners = [&](std::size_t i, auto&& take) {
    const double reach_i = particle_reach(owned, i, skin_);
    const Vec3& xi = owned.x[i];
    const Vec3 outside = (box_lo - xi).cwiseMax(xi - box_hi).cwiseMax(0.0);
    const double beyond = (reach_i + widest + extra) * (1.0 + 1e-9);
    if (outside.squaredNorm() > beyond * beyond) return;
    cells.for_each_cell_near(xi, beyond, [&](Index k0, Index k1) {
      for (Index k = k0; k < k1; ++k) {
        const Index j = order[k];
        if (within_reach(xi, ghosts.x[j], reach_i, ghost_reach[j], extra)) take(j);
      }
    });
  };
  // Rows in the owned store's order, each row's ghosts in ghost order: the list does not
  // depend on the thread count. One pass in row order: most rows are far from every face and
  // cost only the box test, and the pairs are few (a vector per row, allocated and freed at
  // every rebuild, was half of this build's time on the trough: 0.57 s a rank over a 2-rank
  // run to 1.2 s, now 0.32 s).
  std::vector<Index> mine;
  for (std::size_t i = 0; i < n; ++i) {
    mine.clear();
    visit_partners(i, [&](Index j) { mine.push_back(j); });
    offsets_[i + 1] = offsets_[i] + static_cast<Index>(mine.size());
    if (mine.empty()) continue;
    rows_.push_back(static_cast<Index>(i));
    std::sort(mine.begin(), mine.end());
    for (const Index j : mine) {
      partner_.push_back(j);
      owned_id_.push_back(owned.id[i]);
      ghost_id_.push_back(ghosts.id[j]);
      const HeldHistory key{owned.id[i], ghosts.id[j], Vec3::Zero()};
      const auto it = std::lower_bound(held.begin(), held.end(), key);
      const bool found = it != held.end() && it->owned == key.owned && it->ghost == key.ghost;
      history_.push_back(found ? it->history : Vec3::Zero());
    }
  }
}

}  // namespace burden::dem
