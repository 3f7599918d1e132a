// The pairs across a subdomain face (dem/parallel/ghost_pairs.hpp) against brute force: every
// owned particle lists exactly the ghosts within r_i + r_j + (s_i + s_j)/2, Table 1 radii and
// mixed skin levels; the histories follow the pairs by their ids when the ghosts come back in
// another order, and a pair that parted leaves none behind.
#include "dem/parallel/ghost_pairs.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <utility>

#include "dem/neighbor/partner_filter.hpp"
#include "dem/particles/particle_skin.hpp"

namespace burden::dem {
namespace {

constexpr double kSkin_m = 0.001;
constexpr std::array<double, 8> kTable1Diameters_m = {0.005,  0.0075, 0.0095, 0.0105,
                                                      0.0125, 0.015,  0.0175, 0.020};

/// n particles with Table 1 radii uniformly in [lo, hi], ids from first_id on.
ParticleStore random_store(std::size_t n, const Vec3& lo, const Vec3& hi, ParticleId first_id,
                           std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ParticleStore p;
  for (std::size_t k = 0; k < n; ++k) {
    NewParticle np;
    for (int d = 0; d < 3; ++d) np.position[d] = lo[d] + u(rng) * (hi[d] - lo[d]);
    np.radius_m = 0.5 * kTable1Diameters_m[rng() % kTable1Diameters_m.size()];
    np.density_kg_per_m3 = 3300.0;
    p.add(np);
    p.id.back() = first_id + k;
    p.skin_level.back() = static_cast<std::uint8_t>(rng() % 4);
  }
  return p;
}

/// A rank's cell x < 0.1 m and, as ghosts, the neighbour's particles within reach of its face
/// (dense enough that most owned particles near the face have several).
struct Face {
  ParticleStore owned, ghosts;
};
Face face(std::size_t n_owned, std::size_t n_ghosts, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Face f;
  f.owned = random_store(n_owned, Vec3(-0.1, 0, 0), Vec3(0.1, 0.2, 0.2), 0, rng);
  f.ghosts = random_store(n_ghosts, Vec3(0.1, 0, 0), Vec3(0.13, 0.2, 0.2), 100000, rng);
  return f;
}

using IdPairs = std::set<std::pair<ParticleId, ParticleId>>;

IdPairs listed(const GhostPairs& g, const ParticleStore& owned, const ParticleStore& ghosts) {
  IdPairs s;
  for (std::size_t i = 0; i < owned.size(); ++i)
    for (Index e = g.offsets()[i]; e < g.offsets()[i + 1]; ++e)
      EXPECT_TRUE(s.insert({owned.id[i], ghosts.id[g.partner()[e]]}).second) << "listed twice";
  return s;
}

IdPairs brute_force(const ParticleStore& owned, const ParticleStore& ghosts, double skin) {
  IdPairs s;
  for (std::size_t i = 0; i < owned.size(); ++i)
    for (std::size_t j = 0; j < ghosts.size(); ++j)
      if (within_reach(owned.x[i], ghosts.x[j], particle_reach(owned, i, skin),
                       particle_reach(ghosts, j, skin)))
        s.insert({owned.id[i], ghosts.id[j]});
  return s;
}

TEST(GhostPairs, ListsExactlyTheGhostsWithinReach) {
  const auto [owned, ghosts] = face(6000, 1500, 11);
  GhostPairs g(kSkin_m);
  g.build(owned, ghosts);
  const IdPairs want = brute_force(owned, ghosts, kSkin_m);
  ASSERT_GT(want.size(), 200u);
  EXPECT_EQ(listed(g, owned, ghosts), want);
  EXPECT_EQ(g.pairs(), want.size());
  for (const Vec3& h : g.history()) EXPECT_EQ(h, Vec3::Zero());  // new pairs start at zero

  // No ghosts (one rank), or no owned particles: nothing listed.
  g.build(owned, ParticleStore());
  EXPECT_EQ(g.pairs(), 0u);
  EXPECT_EQ(g.offsets().size(), owned.size() + 1);
  g.build(ParticleStore(), ghosts);
  EXPECT_EQ(g.pairs(), 0u);
}

TEST(GhostPairs, HistoriesFollowThePairsByTheirIds) {
  const auto [owned, ghosts] = face(3000, 800, 12);
  GhostPairs g(kSkin_m);
  g.build(owned, ghosts);
  ASSERT_GT(g.pairs(), 100u);
  // A history per pair that names it, and one pair with none (it never touched).
  std::map<std::pair<ParticleId, ParticleId>, Vec3> given;
  for (std::size_t i = 0; i < owned.size(); ++i)
    for (Index e = g.offsets()[i]; e < g.offsets()[i + 1]; ++e) {
      const Vec3 h(double(owned.id[i]), double(ghosts.id[g.partner()[e]]), 1.0);
      g.history()[e] = e == 0 ? Vec3::Zero() : h;
      if (e != 0) given[{owned.id[i], ghosts.id[g.partner()[e]]}] = h;
    }
  // The next exchange: the ghosts come back reversed and the last 100 are gone; one ghost
  // moves out of every owned particle's reach.
  ParticleStore again;
  std::vector<Index> order;
  for (std::size_t j = ghosts.size() - 100; j-- > 0;) order.push_back(static_cast<Index>(j));
  again = ghosts;
  again.permute(order);
  const ParticleId moved_away = again.id[0];
  again.x[0] += Vec3(1.0, 0.0, 0.0);
  g.build(owned, again);
  std::size_t carried = 0;
  for (std::size_t i = 0; i < owned.size(); ++i)
    for (Index e = g.offsets()[i]; e < g.offsets()[i + 1]; ++e) {
      const std::pair<ParticleId, ParticleId> key{owned.id[i], again.id[g.partner()[e]]};
      EXPECT_NE(key.second, moved_away);
      const auto it = given.find(key);
      const Vec3 want = it == given.end() ? Vec3::Zero() : it->second;
      EXPECT_EQ(g.history()[e], want) << "pair " << key.first << "-" << key.second;
      carried += it != given.end();
    }
  EXPECT_GT(carried, 50u);
  EXPECT_EQ(listed(g, owned, again), brute_force(owned, again, kSkin_m));
}

}  // namespace
}  // namespace burden::dem
