// Cell grid + half Verlet list against the brute-force all-pairs reference.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "dem/neighbor/neighbor_list.hpp"
#include "dem/neighbor/partner_filter.hpp"
#include "dem/particles/particle_skin.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem {
namespace {

using PairSet = std::vector<std::pair<ParticleId, ParticleId>>;

// Table 1 of the report: diameters 5 to 20 mm (1/3-scale apparatus).
constexpr std::array<double, 8> kTable1Diameters_m = {0.005,  0.0075, 0.0095, 0.0105,
                                                      0.0125, 0.015,  0.0175, 0.020};
constexpr double kDensity_kg_per_m3 = 1000.0;
constexpr double kSkin_m = 0.001;

void add_particle(ParticleStore& p, const Vec3& x, double r) {
  NewParticle np;
  np.position = x;
  np.radius_m = r;
  np.density_kg_per_m3 = kDensity_kg_per_m3;
  p.add(np);
}

/// Adds n particles with Table 1 radii, uniformly in a cube of edge `box_m` (overlaps allowed).
void add_table1_particles(ParticleStore& p, std::size_t n, double box_m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, box_m);
  std::uniform_int_distribution<std::size_t> size(0, kTable1Diameters_m.size() - 1);
  for (std::size_t i = 0; i < n; ++i)
    add_particle(p, Vec3(u(rng), u(rng), u(rng)), 0.5 * kTable1Diameters_m[size(rng)]);
}

/// A store of n such particles.
ParticleStore table1_store(std::size_t n, double box_m, std::mt19937_64& rng) {
  ParticleStore p;
  add_table1_particles(p, n, box_m, rng);
  return p;
}

/// The list as sorted (owner id, partner id) pairs, checking the ownership rule on the way.
PairSet listed_pairs(const NeighborList& list, const ParticleStore& p) {
  PairSet out;
  EXPECT_EQ(list.rows(), p.size());
  for (std::size_t i = 0; i < list.rows(); ++i)
    for (Index e = list.offsets()[i]; e < list.offsets()[i + 1]; ++e) {
      const Index j = list.partner()[e];
      EXPECT_TRUE(p.radius[i] > p.radius[j] || (p.radius[i] == p.radius[j] && p.id[i] < p.id[j]))
          << "pair (" << p.id[i] << ", " << p.id[j] << ") stored in the wrong row";
      out.emplace_back(p.id[i], p.id[j]);
    }
  std::sort(out.begin(), out.end());
  return out;
}

PairSet reference_pairs(const ParticleStore& p, double skin) {
  PairSet out = brute_force_pairs(p, skin);
  std::sort(out.begin(), out.end());
  return out;
}

/// Moves every particle by a random vector of length up to `max_step_m`; returns the
/// largest step actually taken.
double jiggle(ParticleStore& p, double max_step_m, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double largest = 0.0;
  for (auto& x : p.x) {
    const Vec3 dir = Vec3(g(rng), g(rng), g(rng)).normalized();
    const Vec3 step = dir * max_step_m * u(rng);
    x += step;
    largest = std::max(largest, step.norm());
  }
  return largest;
}

TEST(Neighbor, PolydisperseListEqualsBruteForce) {
  std::mt19937_64 rng(1);
  ParticleStore p = table1_store(3000, 0.25, rng);
  NeighborList list(kSkin_m);
  EXPECT_TRUE(list.needs_rebuild(p));
  list.build(p, false);
  const PairSet expected = reference_pairs(p, kSkin_m);
  ASSERT_GT(expected.size(), 1000u);  // the box is dense enough to exercise the search
  EXPECT_EQ(listed_pairs(list, p), expected);
  EXPECT_EQ(list.pairs(), expected.size());
  EXPECT_EQ(list.history().size(), list.pairs());
  EXPECT_FALSE(list.needs_rebuild(p));

  list.build(p, true);  // re-sorted into cell order: same pairs by id
  EXPECT_EQ(listed_pairs(list, p), expected);
  EXPECT_EQ(list.builds(), 2u);
  EXPECT_GT(list.bytes(), list.pairs() * (sizeof(Index) + sizeof(Vec3)));
}

/// Every touching pair of `p` is in the list (the Verlet property).
void expect_touching_listed(const NeighborList& list, const ParticleStore& p) {
  const PairSet listed = listed_pairs(list, p);
  const PairSet touching = reference_pairs(p, 0.0);
  ASSERT_FALSE(touching.empty());
  EXPECT_TRUE(std::includes(listed.begin(), listed.end(), touching.begin(), touching.end()));
}

// The rebuild test (NeighborList::Drift): a pair left out can only close in by the relative
// displacement of its particles, so the list holds while the displacements spread less than
// skin/2 about a common centre, however far they go together, up to a whole skin.
TEST(Neighbor, NeedsRebuildFollowsTheSpreadOfTheDisplacements) {
  std::mt19937_64 rng(2);
  ParticleStore p = table1_store(3000, 0.25, rng);
  NeighborList list(kSkin_m);
  list.build(p, true);
  const std::vector<Vec3> x0 = p.x;

  // Random steps of less than skin/2: no rebuild, and every touching pair is already listed.
  const double step = jiggle(p, 0.45 * kSkin_m, rng);
  double expected_max = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    expected_max = std::max(expected_max, (p.x[i] - x0[i]).norm());
  EXPECT_NEAR(list.max_displacement(p), expected_max, 1e-15);
  EXPECT_EQ(list.drift(p).largest, list.max_displacement(p));
  EXPECT_LE(list.max_displacement(p), step * (1 + 1e-12));
  EXPECT_FALSE(list.needs_rebuild(p));
  expect_touching_listed(list, p);

  // Together 0.7 skin along x, each up to 0.24 skin on its own: pairs close in by up to
  // 0.48 skin, and no pair is missed though most particles went farther than skin/2.
  p.x = x0;
  jiggle(p, 0.24 * kSkin_m, rng);
  for (Vec3& x : p.x) x += Vec3(0.7 * kSkin_m, 0.0, 0.0);
  const NeighborList::Drift d = list.drift(p);
  EXPECT_GT(d.largest, 0.5 * kSkin_m);
  EXPECT_LT(d.spread[0], 0.25 * kSkin_m);  // all at the base skin: level 0
  EXPECT_FALSE(list.needs_rebuild(p));
  expect_touching_listed(list, p);

  // All together by just over a skin: rebuilt (the wall candidates and the appended
  // particles' search are kept for the whole skin of absolute motion).
  p.x = x0;
  for (Vec3& x : p.x) x += Vec3(0.0, 1.01 * kSkin_m, 0.0);
  EXPECT_NEAR(list.drift(p).spread[0], 0.0, 1e-15);
  EXPECT_TRUE(list.needs_rebuild(p));

  // One particle alone by 0.51 skin: its pairs close in by 0.51 skin, still held; two
  // apart by 0.51 skin each: a pair of them could have closed in by more than the skin.
  p.x = x0;
  p.x[17] += Vec3(0.0, 0.0, 0.51 * kSkin_m);
  EXPECT_NEAR(list.drift(p).spread[0], 0.255 * kSkin_m, 1e-15);
  EXPECT_FALSE(list.needs_rebuild(p));
  p.x[18] -= Vec3(0.0, 0.0, 0.51 * kSkin_m);
  EXPECT_NEAR(list.drift(p).spread[0], 0.51 * kSkin_m, 1e-15);
  EXPECT_TRUE(list.needs_rebuild(p));

  // Everyone moves by more than the skin: the rebuilt, re-sorted list is exact again.
  jiggle(p, 3.0 * kSkin_m, rng);
  EXPECT_TRUE(list.needs_rebuild(p));
  list.build(p, true);
  EXPECT_FALSE(list.needs_rebuild(p));
  EXPECT_EQ(list.max_displacement(p), 0.0);
  EXPECT_EQ(listed_pairs(list, p), reference_pairs(p, kSkin_m));
}

// The drift measured in parts (each thread its block of rows, inside the force loop's
// region) is drift() bit for bit, for any split of the rows, skin levels mixed.
TEST(Neighbor, DriftInPartsIsTheWholeDrift) {
  std::mt19937_64 rng(5);
  ParticleStore p = table1_store(5000, 0.25, rng);
  for (std::size_t i = 0; i < p.size(); ++i) p.skin_level[i] = std::uint8_t(i % 5);
  NeighborList list(kSkin_m);
  list.build(p, true);
  jiggle(p, 0.4 * kSkin_m, rng);
  for (Vec3& x : p.x) x += Vec3(0.3 * kSkin_m, -0.1 * kSkin_m, 0.0);
  const NeighborList::Drift whole = list.drift(p);
  ASSERT_GT(whole.spread[4], 0.0);
  for (const std::size_t parts : {1u, 2u, 3u, 7u}) {
    std::vector<NeighborList::DriftPart> part(parts);
    const auto bound = [&](std::size_t u) { return p.size() * u / parts; };
    for (std::size_t u = 0; u < parts; ++u) list.drift_box(p, bound(u), bound(u + 1), part[u]);
    const Vec3 centre = NeighborList::drift_centre(part.data(), parts);
    for (std::size_t u = 0; u < parts; ++u)
      list.drift_spread(p, bound(u), bound(u + 1), centre, part[u]);
    const NeighborList::Drift d = NeighborList::drift_of(part.data(), parts, centre);
    EXPECT_EQ(d.centre, whole.centre) << parts << " parts";
    EXPECT_EQ(d.spread, whole.spread) << parts << " parts";
    EXPECT_EQ(d.absolute, whole.absolute) << parts << " parts";
    EXPECT_EQ(d.largest, whole.largest) << parts << " parts";
  }
}

// Skins per particle (particle_skin.hpp): the list holds the pairs within r_i + r_j +
// (s_i + s_j)/2, and stays valid while every particle moves less than half its own skin.
TEST(Neighbor, PerParticleSkinsListWhatBruteForceLists) {
  std::mt19937_64 rng(41);
  ParticleStore p = table1_store(2500, 0.22, rng);
  std::uniform_int_distribution<int> level(0, kMaxSkinLevel);
  for (auto& l : p.skin_level) l = static_cast<std::uint8_t>(level(rng));
  NeighborList list(kSkin_m);
  list.build(p, true);
  EXPECT_EQ(listed_pairs(list, p), reference_pairs(p, kSkin_m));
  ASSERT_GT(list.pairs(), reference_pairs(p, 0.0).size() + 1000);  // the skins list more

  // Each particle by 0.49 of its own skin, in its own direction: held, nothing missed. Six
  // particles of the widest skin go that far along ±x, ±y, ±z, so the displacements' box is
  // centred on 0, the centre the test measures about (a lopsided box would move it).
  const std::vector<Vec3> x0 = p.x;
  std::normal_distribution<double> g(0.0, 1.0);
  for (std::size_t i = 0; i < p.size(); ++i)
    p.x[i] += Vec3(g(rng), g(rng), g(rng)).normalized() * 0.49 *
              particle_skin(kSkin_m, p.skin_level[i]);
  const double widest = 0.49 * particle_skin(kSkin_m, kMaxSkinLevel);
  int anchors = 0;
  for (std::size_t i = 0; i < p.size() && anchors < 6; ++i)
    if (p.skin_level[i] == kMaxSkinLevel) {
      Vec3 d = Vec3::Zero();
      d[anchors / 2] = anchors % 2 ? -widest : widest;
      p.x[i] = x0[i] + d;
      ++anchors;
    }
  ASSERT_EQ(anchors, 6);
  EXPECT_GT(list.max_displacement(p), 0.5 * kSkin_m);  // farther than the base half skin
  EXPECT_FALSE(list.needs_rebuild(p));
  expect_touching_listed(list, p);

  // Two particles of the base skin apart by 0.51 of it each: a pair could be missed.
  p.x = x0;
  std::size_t a = p.size(), b = p.size();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.skin_level[i] == 0) (a == p.size() ? a : b) = i;
  ASSERT_LT(b, p.size());
  p.x[a] += Vec3(0.51 * kSkin_m, 0.0, 0.0);
  p.x[b] -= Vec3(0.51 * kSkin_m, 0.0, 0.0);
  EXPECT_TRUE(list.needs_rebuild(p));
}

// The levels follow the speed relative to the stream (or half the speed, near walls): the
// particle at the chosen percentile and those slower keep the base skin; one twice as fast as
// it gets twice the skin; none more than four times.
TEST(Neighbor, SkinLevelsFollowTheSpeed) {
  const auto store = [](const std::vector<Vec3>& velocities) {
    ParticleStore p;
    for (const Vec3& v : velocities) {
      NewParticle np;
      np.radius_m = 0.005;
      np.density_kg_per_m3 = kDensity_kg_per_m3;
      np.velocity = v;
      p.add(np);
    }
    return p;
  };
  // Speeds 0.01 ... 1.00 m/s, to and fro along x (the velocities' box is centred near 0).
  std::vector<Vec3> v;
  for (int k = 1; k <= 100; ++k) v.push_back(Vec3(k % 2 ? 0.01 * k : -0.01 * k, 0.0, 0.0));
  ParticleStore p = store(v);
  choose_skin_levels(p, 0.5);
  Vec3 lo = v[0], hi = v[0];
  for (const Vec3& u : v) lo = lo.cwiseMin(u), hi = hi.cwiseMax(u);
  const Vec3 centre = 0.5 * (lo + hi);
  std::vector<double> rate;
  for (const Vec3& u : v) rate.push_back(std::max((u - centre).norm(), 0.5 * u.norm()));
  std::vector<double> sorted = rate;
  std::nth_element(sorted.begin(), sorted.begin() + 50, sorted.end());
  const double reference = sorted[50];
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double skin = particle_skin(1.0, p.skin_level[i]);
    EXPECT_GE(skin, std::min(rate[i] / reference, 4.0) - 1e-12) << i;  // its budget lasts
    EXPECT_LT(skin, std::max(1.0, rate[i] / reference) + 0.25) << i;   // no wider than that
  }
  EXPECT_EQ(p.skin_level[0], 0);
  EXPECT_EQ(p.skin_level[99], 4);  // 0.995 against ~0.5 m/s (about the centre -0.005): 2 s_0
  // Against the slowest particle everyone else is many times faster: capped at 4 s_0.
  choose_skin_levels(p, 0.0);
  EXPECT_EQ(p.skin_level[0], 0);
  EXPECT_EQ(p.skin_level[99], kMaxSkinLevel);

  // A stream that moves as one: no relative speed, half the speed alike for all: base skins.
  ParticleStore q = store(std::vector<Vec3>(50, Vec3(4.0, 0.0, -2.0)));
  choose_skin_levels(q);
  EXPECT_EQ(*std::max_element(q.skin_level.begin(), q.skin_level.end()), 0);
}

TEST(Neighbor, InsertAndDeleteThenRebuild) {
  std::mt19937_64 rng(3);
  ParticleStore p = table1_store(2500, 0.25, rng);
  NeighborList list(kSkin_m);
  list.build(p, true);

  std::uniform_real_distribution<double> u(0.0, 0.25);
  for (int k = 0; k < 500; ++k) add_particle(p, Vec3(u(rng), u(rng), u(rng)), 0.5 * 0.0095);
  EXPECT_TRUE(list.needs_rebuild(p));
  EXPECT_TRUE(std::isinf(list.max_displacement(p)));
  list.build(p, false);
  EXPECT_EQ(listed_pairs(list, p), reference_pairs(p, kSkin_m));

  const std::size_t removed = p.remove_if([&](std::size_t i) { return p.id[i] % 7 == 3; });
  ASSERT_GT(removed, 300u);
  EXPECT_TRUE(list.needs_rebuild(p));
  list.build(p, true);
  EXPECT_EQ(listed_pairs(list, p), reference_pairs(p, kSkin_m));
  EXPECT_EQ(list.rows(), 3000u - removed);
}

TEST(Neighbor, HistorySurvivesRebuildAndResort) {
  std::mt19937_64 rng(4);
  ParticleStore p = table1_store(3000, 0.25, rng);
  NeighborList list(kSkin_m);
  list.build(p, true);
  const auto tag = [](ParticleId a, ParticleId b) {
    return Vec3(double(a), double(b), double(a) * 1000.0 + double(b));
  };
  std::set<std::pair<ParticleId, ParticleId>> old_pairs;
  for (std::size_t i = 0; i < list.rows(); ++i)
    for (Index e = list.offsets()[i]; e < list.offsets()[i + 1]; ++e) {
      const ParticleId a = p.id[i], b = p.id[list.partner()[e]];
      list.set_history(e, tag(a, b));
      old_pairs.insert({a, b});
    }

  // Shuffle the store, move everyone about a skin, drop some and add some particles.
  std::vector<Index> order(p.size());
  std::iota(order.begin(), order.end(), Index(0));
  std::shuffle(order.begin(), order.end(), rng);
  p.permute(order);
  jiggle(p, kSkin_m, rng);
  p.remove_if([&](std::size_t i) { return p.id[i] % 11 == 5; });
  std::uniform_real_distribution<double> u(0.0, 0.25);
  for (int k = 0; k < 200; ++k) add_particle(p, Vec3(u(rng), u(rng), u(rng)), 0.5 * 0.0125);
  list.build(p, true);

  std::size_t survived = 0, fresh = 0;
  for (std::size_t i = 0; i < list.rows(); ++i)
    for (Index e = list.offsets()[i]; e < list.offsets()[i + 1]; ++e) {
      const ParticleId a = p.id[i], b = p.id[list.partner()[e]];
      if (old_pairs.count({a, b})) {
        ++survived;
        EXPECT_EQ(list.history_at(e), tag(a, b)) << "pair " << a << ", " << b;
      } else {
        ++fresh;
        EXPECT_TRUE(list.history_at(e).isZero(0.0)) << "new pair " << a << ", " << b;
      }
    }
  EXPECT_GT(survived, 1000u);
  EXPECT_GT(fresh, 100u);
  EXPECT_EQ(listed_pairs(list, p), reference_pairs(p, kSkin_m));
}

TEST(Neighbor, SkinSemanticsAndOwnership) {
  const double r_big = 0.005, r_small = 0.0025;
  const Vec3 origin(3.0, -2.0, 7.5);  // away from the frame origin on purpose
  const Vec3 dir = Vec3(1.0, 2.0, -0.5).normalized();
  for (const double fraction : {0.99, 1.01}) {
    ParticleStore p;
    add_particle(p, origin, r_small);  // id 0: smaller, so the pair lives in the row of id 1
    add_particle(p, origin + dir * (r_big + r_small + fraction * kSkin_m), r_big);
    NeighborList list(kSkin_m);
    list.build(p, false);
    const bool listed = fraction < 1.0;
    ASSERT_EQ(list.pairs(), listed ? 1u : 0u) << "distance fraction " << fraction;
    if (listed) {
      EXPECT_EQ(list.offsets()[1] - list.offsets()[0], 0u);  // the small one owns nothing
      EXPECT_EQ(list.partner()[list.offsets()[1]], 0u);
    }
  }
  // Equal radii: the smaller id owns, whatever the store order.
  ParticleStore p;
  add_particle(p, origin, r_big);
  add_particle(p, origin + dir * (2 * r_big + 0.5 * kSkin_m), r_big);
  p.permute({1, 0});
  NeighborList list(kSkin_m);
  list.build(p, false);
  ASSERT_EQ(list.pairs(), 1u);
  EXPECT_EQ(p.id[1], 0u);
  EXPECT_EQ(list.offsets()[2] - list.offsets()[1], 1u);
  EXPECT_EQ(list.partner()[list.offsets()[1]], 0u);
}

/// 4:1 mixture (5 and 20 mm diameters, equal volume of each) at a fixed solid fraction.
ParticleStore four_to_one(std::size_t n_small, double box_m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, box_m);
  ParticleStore p;
  const std::size_t n_large = n_small / 64;  // (20/5)^3 = 64: equal volumes
  for (std::size_t i = 0; i < n_small + n_large; ++i)
    add_particle(p, Vec3(u(rng), u(rng), u(rng)), i % 65 == 0 ? 0.010 : 0.0025);
  return p;
}

TEST(Neighbor, SearchCostIsLinearForFourToOneMixture) {
  std::mt19937_64 rng(6);
  const std::size_t n = 6400;
  const double box_m = 0.16;  // solid fraction about 0.13 with overlaps
  ParticleStore small = four_to_one(n, box_m, rng);
  ParticleStore large = four_to_one(8 * n, 2.0 * box_m, rng);
  NeighborList a(kSkin_m), b(kSkin_m);
  a.build(small, true);
  b.build(large, true);
  EXPECT_EQ(listed_pairs(a, small), reference_pairs(small, kSkin_m));
  const double ratio = double(b.last_build_checks()) / double(a.last_build_checks());
  EXPECT_GT(ratio, 6.0);   // it is a real count of work, so it grows
  EXPECT_LT(ratio, 12.0);  // but linearly, not as 64 (quadratic)
  // A small particle examines a few cells of about its own size, not the large ones' reach.
  EXPECT_LT(double(a.last_build_checks()) / double(small.size()), 100.0);
  EXPECT_NEAR(a.cell_size(), 2 * 0.0025 + kSkin_m, 1e-15);
}

TEST(Neighbor, StrayParticlesFarAwayAreHandled) {
  std::mt19937_64 rng(7);
  ParticleStore p = table1_store(5000, 0.25, rng);
  NeighborList bulk_only(kSkin_m);
  bulk_only.build(p, false);
  const std::uint64_t bulk_checks = bulk_only.last_build_checks();
  // Two strays a kilometre away, one on top of the other, and one just outside the bulk.
  add_particle(p, Vec3(1.0e3, 0.0, 0.0), 0.01);
  add_particle(p, Vec3(1.0e3, 0.0, 0.012), 0.005);
  add_particle(p, Vec3(-0.3, 0.1, -1.0e3), 0.0025);
  NeighborList list(kSkin_m);
  list.build(p, true);
  const PairSet expected = reference_pairs(p, kSkin_m);
  EXPECT_EQ(listed_pairs(list, p), expected);
  EXPECT_EQ(std::count(expected.begin(), expected.end(), std::make_pair(ParticleId(5000), ParticleId(5001))), 1);
  EXPECT_LT(double(list.last_build_checks()), 1.5 * double(bulk_checks));
  EXPECT_LT(list.bytes(), 2000 * p.size());  // the cell cap held

  // A sparse cloud over a kilometre box: the cells grow instead of the memory.
  ParticleStore sparse = table1_store(1000, 1.0e3, rng);
  NeighborList s(kSkin_m);
  s.build(sparse, true);
  EXPECT_EQ(listed_pairs(s, sparse), reference_pairs(sparse, kSkin_m));
  EXPECT_GT(s.cell_size(), 1.0);
  EXPECT_LT(s.bytes(), 2000 * sparse.size());

  // Coordinates whose differences overflow a double still give the exact list.
  ParticleStore extreme;
  add_particle(extreme, Vec3(-1.0e308, 0.0, 0.0), 0.005);
  add_particle(extreme, Vec3(1.0e308, 0.0, 0.0), 0.005);
  add_particle(extreme, Vec3(1.0e308, 0.0, 0.009), 0.005);
  add_particle(extreme, Vec3(0.0, 0.0, 0.0), 0.005);
  NeighborList e(kSkin_m);
  e.build(extreme, true);
  EXPECT_EQ(listed_pairs(e, extreme), reference_pairs(extreme, kSkin_m));
  EXPECT_EQ(e.pairs(), 1u);
}

// A charging case's particles: a dense stream in a small part of a furnace-sized box (a chute
// and a jet over several cubic metres). The cells must follow the particles (the smallest
// interaction range along x, their density across), not the box (a dense array of cells capped
// at 8 per particle had 40 mm cells here), so a particle examines as few candidates as in a
// dense box of its own.
TEST(Neighbor, DenseStreamInALargeSparseBoxKeepsFineCells) {
  std::mt19937_64 rng(9);
  ParticleStore dense = table1_store(4000, 0.25, rng);
  NeighborList alone(kSkin_m);
  alone.build(dense, true);
  ParticleStore stream = dense;
  // Spread beside it: 2000 particles scattered through a 1.2 m box (110 times its volume).
  std::uniform_real_distribution<double> u(0.3, 1.2);
  for (std::size_t k = 0; k < 2000; ++k) add_particle(stream, Vec3(u(rng), u(rng), u(rng)), 0.0025);
  NeighborList list(kSkin_m);
  list.build(stream, true);
  EXPECT_EQ(listed_pairs(list, stream), reference_pairs(stream, kSkin_m));
  EXPECT_NEAR(list.cell_size(), 2 * 0.0025 + kSkin_m, 1e-15);
  // The scattered particles see almost nobody; the dense part costs what it costs alone.
  EXPECT_LT(double(list.last_build_checks()), 1.3 * double(alone.last_build_checks()));
  EXPECT_LT(list.bytes(), 400 * stream.size());
}

// Across (y, z) the cells take a few mean spacings (a visited row costs far more than a
// tested candidate): they follow the number density as n^(-1/3), while along x they keep the
// smallest interaction range. The choice is a function of the particles alone, not of their
// order in the store (a restart rebuilds a store in another order and must find the same
// grid), and the list stays exact whatever the cells.
TEST(Neighbor, RowCellsFollowTheDensityNotTheStoreOrder) {
  std::mt19937_64 rng(10);
  ParticleStore dense = table1_store(6000, 0.15, rng);
  ParticleStore dilute = table1_store(6000, 0.20, rng);
  NeighborList a(kSkin_m), b(kSkin_m);
  a.build(dense, true);
  b.build(dilute, true);
  EXPECT_EQ(listed_pairs(a, dense), reference_pairs(dense, kSkin_m));
  EXPECT_EQ(listed_pairs(b, dilute), reference_pairs(dilute, kSkin_m));
  EXPECT_NEAR(a.cell_size(), 2 * 0.0025 + kSkin_m, 1e-15);
  EXPECT_NEAR(b.cell_size(), 2 * 0.0025 + kSkin_m, 1e-15);
  // 6000 particles in 0.15³ m³: spacing 8.3 mm, so about 30 mm rows (3.6 spacings); the
  // count of cellmates misses a little at the box's faces, so the tolerance is 15 %.
  EXPECT_NEAR(a.row_cell_size(), 3.6 * 0.15 / std::cbrt(6000.0), 0.15 * a.row_cell_size());
  EXPECT_NEAR(b.row_cell_size() / a.row_cell_size(), 0.20 / 0.15, 0.1);

  ParticleStore shuffled = dense;
  std::vector<Index> order(shuffled.size());
  std::iota(order.begin(), order.end(), Index(0));
  std::shuffle(order.begin(), order.end(), rng);
  shuffled.permute(order);
  NeighborList c(kSkin_m);
  c.build(shuffled, true);
  EXPECT_EQ(c.row_cell_size(), a.row_cell_size());  // bit for bit
  EXPECT_EQ(listed_pairs(c, shuffled), listed_pairs(a, dense));

  // A cloud too sparse for any two to share a probe cube: rows of twice the largest reach
  // (2 m box: few enough rows that the grid's cap does not coarsen them further).
  ParticleStore sparse = table1_store(200, 2.0, rng);
  NeighborList s(kSkin_m);
  s.build(sparse, true);
  EXPECT_EQ(listed_pairs(s, sparse), reference_pairs(sparse, kSkin_m));
  EXPECT_NEAR(s.row_cell_size(), 2.0 * (2 * 0.010 + kSkin_m), 1e-12);
}

TEST(Neighbor, StoreOrderVariesSlowestAlongTheLongestAxis) {
  // A layer of particles 1 m long, 0.3 m wide and 30 mm deep (a trough's flow), its long side
  // along x, y and z in turn, its thin side on another axis: two threads' halves of the store
  // must meet in one thin layer across the long side, whichever axis it is (before x could be
  // the slowest axis, the trough's halves met across its width, in a layer that held 36 % of
  // a thread's particles).
  for (const auto& [longest, thin] : {std::pair{0, 2}, {0, 1}, {1, 2}, {2, 0}}) {
    std::mt19937_64 rng(21);
    std::uniform_real_distribution<double> along(0.0, 1.0), across(0.0, 0.3), depth(0.0, 0.03);
    ParticleStore p;
    const int wide = 3 - longest - thin;
    for (int i = 0; i < 6000; ++i) {
      Vec3 x;
      x[longest] = along(rng);
      x[wide] = across(rng);
      x[thin] = depth(rng);
      add_particle(p, x, 0.004);
    }
    NeighborList list(kSkin_m);
    list.build(p, true);
    EXPECT_EQ(listed_pairs(list, p), reference_pairs(p, kSkin_m));
    double first_half_max = -1.0, second_half_min = 2.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (i < p.size() / 2)
        first_half_max = std::max(first_half_max, p.x[i][longest]);
      else
        second_half_min = std::min(second_half_min, p.x[i][longest]);
    }
    // Sorted by layers of the long axis: the halves overlap by at most one layer.
    EXPECT_LT(first_half_max - second_half_min, list.row_cell_size() + 1e-12)
        << "long " << longest << ", thin " << thin;
    // And the halves' pairs reach across the middle only near it: few partners on the other
    // side (a layer of the cross edge, ~40 mm, of 500 mm).
    std::size_t crossing = 0;
    for (std::size_t i = 0; i < p.size() / 2; ++i)
      for (Index e = list.offsets()[i]; e < list.offsets()[i + 1]; ++e)
        crossing += list.partner()[e] >= p.size() / 2;
    EXPECT_LT(double(crossing), 0.02 * double(list.pairs()))
        << "long " << longest << ", thin " << thin;
  }
}

TEST(Neighbor, PartnerFilterTakesWhatTheScalarTestTakes) {
  // take_partners (eight candidates at a time where the processor has AVX-512) against the
  // ownership rule and distance test one candidate at a time, over runs of every length and
  // offset, with equal radii (the id decides), reaches of several skins, and pairs near the
  // cut-off.
  std::mt19937_64 rng(5);
  ParticleStore p = table1_store(400, 0.06, rng);
  for (std::size_t i = 0; i < p.size(); i += 7) p.radius[i] = 0.005;
  std::vector<double> reach(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) reach[i] = p.radius[i] + 0.5 * kSkin_m * (1 + i % 5);
  const double* X = p.x.front().data();
  std::vector<Index> out(p.size() + 8);
  for (std::size_t i = 0; i < p.size(); ++i)
    for (Index k0 : {Index(0), Index(3), Index(i % 11)}) {
      const Index k1 = static_cast<Index>(std::min(p.size(), k0 + 1 + i % 97));
      const std::size_t m =
          take_partners(X, p.radius.data(), reach.data(), p.id.data(), k0, k1, p.x[i],
                        p.radius[i], reach[i], p.id[i], out.data(), 0);
      std::vector<Index> expected;
      for (Index k = k0; k < k1; ++k)
        if (owns(p.radius[i], p.id[i], p.radius[k], p.id[k]) &&
            within_reach(p.x[i], p.x[k], reach[i], reach[k]))
          expected.push_back(k);
      ASSERT_EQ(std::vector<Index>(out.begin(), out.begin() + m), expected)
          << "particle " << i << ", run " << k0 << " … " << k1;
    }
}

// Builds `one` over p with one thread and `many` over q with four (the same particles), then
// restores the thread count.
void build_with_one_and_four_threads(NeighborList& one, ParticleStore& p, NeighborList& many,
                                     ParticleStore& q, const std::vector<char>* remove = nullptr) {
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  one.build(p, true, remove);
  omp_set_num_threads(4);
  many.build(q, true, remove);
  omp_set_num_threads(threads);
}

// More particles than the cell index's threading threshold (4096), so that its sort, box and
// counts run threaded too; every third particle deleted by the build's mask in the second pair.
TEST(Neighbor, ResultDoesNotDependOnThreadCount) {
  std::mt19937_64 rng(8);
  ParticleStore p = table1_store(6000, 0.25, rng);
  ParticleStore q = p;
  NeighborList one(kSkin_m), many(kSkin_m);
  build_with_one_and_four_threads(one, p, many, q);
  EXPECT_EQ(one.offsets(), many.offsets());
  EXPECT_EQ(one.partner(), many.partner());
  EXPECT_EQ(one.last_build_checks(), many.last_build_checks());
  EXPECT_EQ(p.id, q.id);
  std::vector<char> remove(p.size(), 0);
  for (std::size_t i = 0; i < remove.size(); i += 3) remove[i] = 1;
  build_with_one_and_four_threads(one, p, many, q, &remove);
  EXPECT_EQ(p.size(), 4000u);
  EXPECT_EQ(one.partner(), many.partner());
  EXPECT_EQ(p.id, q.id);
}

// The cell sort keeps store order among particles of one cell whatever the thread count (a
// stable sort, threaded by blocks of the store): three particles per lattice site, 0.1 mm
// apart, the copies 2000 places apart in the store, so that each cell's particles come from
// different threads' blocks.
TEST(Neighbor, CellmatesKeepStoreOrderWhateverTheThreadCount) {
  ParticleStore p;
  for (int copy = 0; copy < 3; ++copy)
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < 10; ++j)
        for (int k = 0; k < 10; ++k)
          add_particle(p, Vec3(0.012 * i + 1e-4 * copy, 0.012 * j, 0.012 * k), 0.0025);
  ParticleStore q = p;
  NeighborList one(kSkin_m), many(kSkin_m);
  build_with_one_and_four_threads(one, p, many, q);
  ASSERT_EQ(p.size(), 6000u);
  EXPECT_EQ(p.id, q.id);
  // The copies of a site share a cell (same key), so their order is the store's: ascending
  // ids wherever two copies of one site follow each other.
  std::size_t copies_adjacent = 0, in_store_order = 0;
  for (std::size_t k = 0; k + 1 < p.size(); ++k)
    if ((p.x[k] - p.x[k + 1]).norm() < 2e-4) {
      ++copies_adjacent;
      in_store_order += p.id[k] < p.id[k + 1];
    }
  EXPECT_GT(copies_adjacent, 1000u);
  EXPECT_EQ(in_store_order, copies_adjacent);
}

TEST(Neighbor, EmptyStoreAndBadSkin) {
  ParticleStore p;
  NeighborList list(kSkin_m);
  list.build(p, true);
  EXPECT_EQ(list.rows(), 0u);
  EXPECT_EQ(list.pairs(), 0u);
  EXPECT_FALSE(list.needs_rebuild(p));
  NeighborList bad(-1e-3);
  EXPECT_THROW(bad.build(p, true), InputError);
  add_particle(p, Vec3(std::nan(""), 0.0, 0.0), 0.005);
  EXPECT_THROW(list.build(p, true), InputError);
}

/// The listed pairs as sorted unordered (smaller id, larger id) pairs, whatever the row: an
/// appended particle's row may hold a pair the ownership rule gives to its partner.
PairSet unordered_pairs(const NeighborList& list, const ParticleStore& p) {
  PairSet out;
  EXPECT_EQ(list.rows(), p.size());
  for (std::size_t i = 0; i < list.rows(); ++i)
    for (Index e = list.offsets()[i]; e < list.offsets()[i + 1]; ++e) {
      const ParticleId a = p.id[i], b = p.id[list.partner()[e]];
      out.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(out.begin(), out.end());
  EXPECT_EQ(std::adjacent_find(out.begin(), out.end()), out.end()) << "a pair listed twice";
  return out;
}

PairSet unordered(PairSet pairs) {
  for (auto& [a, b] : pairs)
    if (a > b) std::swap(a, b);
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

/// Moves particle i by a random step of up to `max_m`, keeping it within `bound_m` of x0[i].
void wander(ParticleStore& p, std::size_t i, const Vec3& x0, double max_m, double bound_m,
            std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Vec3 step = Vec3(g(rng), g(rng), g(rng)).normalized() * max_m;
  Vec3 x = p.x[i] + step;
  if ((x - x0).norm() > bound_m) x = x0 + (x - x0).normalized() * bound_m;
  p.x[i] = x;
}

// Insertion between builds: the appended rows hold every pair that can touch before the next
// rebuild check fires, with the listed particles already moved up to `drift` and everyone
// moving on to skin/2 from where the list knows them.
TEST(Neighbor, AppendedParticlesFindEveryPartnerUntilTheNextRebuild) {
  std::mt19937_64 rng(9);
  ParticleStore p = table1_store(3000, 0.2, rng);
  NeighborList list(kSkin_m);
  list.build(p, true);
  const std::vector<Vec3> x_build = p.x;
  const double drift = jiggle(p, 0.3 * kSkin_m, rng);
  EXPECT_LE(list.max_displacement(p), 0.5 * kSkin_m);

  add_table1_particles(p, 300, 0.2, rng);
  EXPECT_TRUE(list.needs_rebuild(p));
  ASSERT_TRUE(list.can_append(p));
  list.append(p, list.max_displacement(p) > 0 ? drift : 0.0);
  EXPECT_EQ(list.rows(), p.size());
  EXPECT_FALSE(list.needs_rebuild(p));
  EXPECT_EQ(list.builds(), 1u);
  EXPECT_EQ(list.appends(), 1u);
  EXPECT_EQ(list.history().size(), list.pairs());
  const PairSet listed = unordered_pairs(list, p);
  // Now: every pair of an inserted particle (ids from 3000) within reach + skin is listed.
  PairSet near_now = unordered(reference_pairs(p, kSkin_m));
  near_now.erase(std::remove_if(near_now.begin(), near_now.end(),
                                [](const auto& q) { return q.second < 3000; }),
                 near_now.end());
  ASSERT_GT(near_now.size(), 50u);
  EXPECT_TRUE(std::includes(listed.begin(), listed.end(), near_now.begin(), near_now.end()));

  // Everyone wanders up to skin/2 from where the list knows them (build or insertion
  // position): still no rebuild needed, and every touching pair is listed.
  const std::vector<Vec3> x_known = list.positions_at_build();
  for (int round = 0; round < 4; ++round)
    for (std::size_t i = 0; i < p.size(); ++i)
      wander(p, i, x_known[i], 0.3 * kSkin_m, 0.499 * kSkin_m, rng);
  EXPECT_FALSE(list.needs_rebuild(p));
  const PairSet touching = unordered(reference_pairs(p, 0.0));
  ASSERT_GT(touching.size(), 100u);
  EXPECT_TRUE(std::includes(listed.begin(), listed.end(), touching.begin(), touching.end()));
  (void)x_build;
}

// Two feed batches between builds: the second batch's particles find the first's too (they
// are not in the last build's cells), so a pair across batches is listed like any other.
TEST(Neighbor, SecondBatchFindsTheFirstBatchBetweenBuilds) {
  std::mt19937_64 rng(31);
  ParticleStore p = table1_store(1500, 0.2, rng);
  NeighborList list(kSkin_m);
  list.build(p, true);
  for (int batch = 0; batch < 3; ++batch) {
    add_table1_particles(p, 200, 0.2, rng);
    ASSERT_TRUE(list.can_append(p));
    list.append(p, 0.0);
  }
  PairSet near_new = unordered(reference_pairs(p, kSkin_m));
  const auto both_listed_before = [](const auto& q) { return q.second < 1500; };
  near_new.erase(std::remove_if(near_new.begin(), near_new.end(), both_listed_before),
                 near_new.end());
  ASSERT_GT(near_new.size(), 100u);
  const PairSet listed = unordered_pairs(list, p);
  EXPECT_TRUE(std::includes(listed.begin(), listed.end(), near_new.begin(), near_new.end()));
  EXPECT_FALSE(list.needs_rebuild(p));
}

// Memory (issue 7: bytes per particle): a list grown by many small feed batches and rebuilt
// several times holds little more than one built once on the same particles — neither the
// previous build's pairs nor the slack of vectors grown by doubling. Before, it held about
// twice as much (the old list kept for its history, capacities doubled by the appends).
TEST(Neighbor, MemoryFollowsTheListNotItsPast) {
  std::mt19937_64 rng(12);
  ParticleStore p = table1_store(2000, 0.2, rng);
  NeighborList list(kSkin_m);
  list.build(p, true);
  for (int build = 0; build < 4; ++build) {
    for (int batch = 0; batch < 40; ++batch) {
      add_table1_particles(p, 10, 0.2, rng);
      list.append(p, 0.0);
    }
    // Every pair holds a history, the worst case for what a build carries.
    for (std::size_t e = 0; e < list.pairs(); ++e) list.set_history(e, Vec3(1e-5, 2e-5, 3e-5));
    jiggle(p, kSkin_m, rng);
    list.build(p, true);
  }
  ParticleStore copy = p;
  NeighborList fresh(kSkin_m);
  fresh.build(copy, true);
  ASSERT_EQ(fresh.pairs(), list.pairs());
  for (std::size_t e = 0; e < fresh.pairs(); ++e) fresh.set_history(e, Vec3(1e-5, 2e-5, 3e-5));
  const double ratio = double(list.bytes()) / double(fresh.bytes());
  EXPECT_LT(ratio, 1.4) << list.bytes() << " bytes against " << fresh.bytes() << " for "
                        << list.pairs() << " pairs of " << p.size() << " particles";
}

// History written in appended rows (either orientation) survives the next build, turned to
// the owner's view; a removal mask deletes particles in that build and the list is exact.
TEST(Neighbor, AppendedHistoryAndRemovalMaskSurviveTheBuild) {
  std::mt19937_64 rng(10);
  ParticleStore p = table1_store(2500, 0.2, rng);
  NeighborList list(kSkin_m);
  list.build(p, true);
  std::uniform_real_distribution<double> u(0.0, 0.2);
  for (int k = 0; k < 400; ++k) add_particle(p, Vec3(u(rng), u(rng), u(rng)), 0.5 * 0.020);
  list.append(p, 0.0);
  // ξ of the pair {a, b} as seen by a: a tag of the pair, negated when seen from the other side.
  const auto seen_by = [](ParticleId a, ParticleId b) {
    const ParticleId lo = std::min(a, b), hi = std::max(a, b);
    const Vec3 tag{double(lo), double(hi), double(lo) * 1000.0 + double(hi)};
    return a == lo ? tag : Vec3(-tag);
  };
  std::set<std::pair<ParticleId, ParticleId>> old_pairs;
  std::size_t against_rule = 0;
  for (std::size_t i = 0; i < list.rows(); ++i)
    for (Index e = list.offsets()[i]; e < list.offsets()[i + 1]; ++e) {
      const Index j = list.partner()[e];
      const ParticleId a = p.id[i], b = p.id[j];
      list.set_history(e, seen_by(a, b));
      old_pairs.insert({std::min(a, b), std::max(a, b)});
      if (p.radius[i] < p.radius[j] || (p.radius[i] == p.radius[j] && a > b)) ++against_rule;
    }
  EXPECT_GT(against_rule, 50u);  // appended large particles hold pairs with smaller ones

  std::vector<char> remove(p.size(), 0);
  std::size_t removed = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.id[i] % 9 == 4) {
      remove[i] = 1;
      ++removed;
    }
  const std::size_t before = p.size();
  list.build(p, true, &remove);
  EXPECT_EQ(p.size(), before - removed);
  for (ParticleId id : p.id) EXPECT_NE(id % 9, 4u);
  EXPECT_EQ(listed_pairs(list, p), reference_pairs(p, kSkin_m));
  std::size_t survived = 0;
  for (std::size_t i = 0; i < list.rows(); ++i)
    for (Index e = list.offsets()[i]; e < list.offsets()[i + 1]; ++e) {
      const ParticleId a = p.id[i], b = p.id[list.partner()[e]];
      if (old_pairs.count({std::min(a, b), std::max(a, b)})) {
        ++survived;
        EXPECT_EQ(list.history_at(e), seen_by(a, b)) << "pair " << a << ", " << b;
      } else {
        EXPECT_TRUE(list.history_at(e).isZero(0.0));
      }
    }
  EXPECT_GT(survived, 1000u);
  // The index map of the build: every particle's row before it, none for the removed.
  ASSERT_EQ(list.previous_row().size(), p.size());
  for (Index r : list.previous_row()) EXPECT_NE(r, NeighborList::kNoRow);
}

}  // namespace
}  // namespace burden::dem
