// The contacts across a subdomain face (dem/parallel/ghost_contacts.hpp): an owned particle
// touching a ghost gets, to the bit, the force, torque and eq. (6) magnitude it gets when the
// other particle is owned too (one step of the Simulation), for the linear and the Hertz
// law; the pair's tangential history is kept while they touch and dropped once apart.
#include "dem/parallel/ghost_contacts.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace burden::dem {
namespace {

using testing::TestSetup;

struct Pair {
  NewParticle big, small;  // the big one owns the pair in the owned list (larger radius)
};

Pair touching_pair() {
  Pair p;
  p.big = testing::sphere(Vec3(0, 0, 0), 0.006, Vec3(0.3, -0.1, 0.05));
  p.big.angular_velocity = Vec3(2.0, -5.0, 1.0);
  p.big.rolling_friction = 4.0;
  p.small = testing::sphere(Vec3(0.0105, 0.001, -0.0005), 0.005, Vec3(-0.2, 0.15, 0.0));
  p.small.angular_velocity = Vec3(-3.0, 0.5, 4.0);
  p.small.rolling_friction = 6.0;
  return p;
}

void expect_same_as_owned(const std::string& normal) {
  TestSetup setup;
  setup.normal = normal;
  setup.rolling = "eq6";
  setup.gravity = Vec3::Zero();
  setup.time_step_s = 1e-6;
  setup.min_radius_m = 0.005;
  setup.max_radius_m = 0.006;
  const Pair pair = touching_pair();
  // Both owned: one step. With no force yet and no gravity the first half kick leaves v and ω
  // as they are, so the forces are evaluated at x + Δt v with the initial v and ω.
  Simulation sim = testing::make_simulation(setup);
  const ParticleId big_id = sim.particles().add(pair.big);
  sim.particles().add(pair.small);
  sim.step();
  const ParticleStore& both = sim.particles();
  const std::size_t big = both.id[0] == big_id ? 0 : 1;

  // The big one owned, the small one a ghost, at the positions the step drifted them to.
  ParticleStore owned, ghosts;
  owned.add(pair.big);
  ghosts.add(pair.small);
  owned.x[0] += setup.time_step_s * pair.big.velocity;
  ghosts.x[0] += setup.time_step_s * pair.small.velocity;
  ASSERT_EQ(owned.x[0], both.x[big]);
  ghosts.id[0] = both.id[1 - big];
  const ParticleScale scale{setup.min_radius_m, setup.max_radius_m, setup.density, setup.density};
  ContactSettings contact;
  contact.normal = normal;
  contact.tangential = setup.tangential;
  contact.rolling = setup.rolling;
  contact.normal_stiffness_N_per_m = setup.k_n;
  const PairTable pairs(testing::make_materials(setup), contact, scale);
  GhostPairs g(0.001);
  g.build(owned, ghosts);
  ASSERT_EQ(g.pairs(), 1u);
  const GhostContactFn contacts = make_ghost_contacts(normal, setup.tangential, setup.rolling);
  contacts(owned, ghosts, g, pairs, setup.time_step_s);
  EXPECT_EQ(owned.force[0], both.force[big]) << normal;
  EXPECT_EQ(owned.torque[0], both.torque[big]) << normal;
  EXPECT_EQ(owned.rolling_torque[0], both.rolling_torque[big]) << normal;
  EXPECT_GT(owned.force[0].norm(), 0.0);
  EXPECT_GT(owned.rolling_torque[0], 0.0);
  EXPECT_GT(g.history()[0].norm(), 0.0);  // sliding: the tangential spring is stretched
  EXPECT_EQ(ghosts.force[0], Vec3::Zero());  // newton off: the ghost's owner does its side

  // Apart: no force, and the history is dropped.
  ghosts.x[0] += Vec3(0.01, 0.0, 0.0);
  owned.force[0] = owned.torque[0] = Vec3::Zero();
  contacts(owned, ghosts, g, pairs, setup.time_step_s);
  EXPECT_EQ(owned.force[0], Vec3::Zero());
  EXPECT_EQ(g.history()[0], Vec3::Zero());
}

TEST(GhostContacts, TheOwnedSideGetsWhatAPairOfOwnedParticlesGives) {
  expect_same_as_owned("linear");
  expect_same_as_owned("hertz");
}

}  // namespace
}  // namespace burden::dem
