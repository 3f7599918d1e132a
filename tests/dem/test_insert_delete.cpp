// Insertion and deletion between steps (issue 7 item 1, issue 8 item 2): they never force a
// neighbor rebuild by themselves, an inserted particle sees its partners and walls at once,
// sinks act at rebuilds, and every per-particle quantity (the eq. (6) rolling torque among
// them) stays with its particle.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "dem/feed/sink.hpp"
#include "test_support.hpp"

namespace burden::dem {
namespace {

using testing::make_simulation;
using testing::sphere;
using testing::TestSetup;

constexpr double kR = 0.005;

// A resting block of particles (no gravity) and one particle inserted per step elsewhere:
// nothing moves more than the skin, so the list is built once; the inserted particles are
// appended in place. A sink flags some of them, but only a rebuild (or a flush) takes them out.
TEST(InsertDelete, InsertionNeverForcesARebuildAndSinksWaitForOne) {
  TestSetup s;
  s.gravity = Vec3::Zero();
  Simulation sim = make_simulation(s);
  sim.walls().add_plane({Vec3(0, 0, 0), Vec3(0, 0, 1)}, 1);
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) sim.particles().add(sphere(Vec3(2.1 * kR * i, 2.1 * kR * j, kR), kR));
  DeletionSink sink("far", [](const ParticleStore& p, std::size_t i) {
    return p.x[i].y() > 0.5 ? RemovalReason::out_of_domain : RemovalReason::keep;
  });
  sink.attach(sim);
  int inserted = 0;
  sim.add_pre_step([&](Simulation& sm) {
    if (sm.step_count() == 0 || inserted >= 40) return;
    // Alternately inside the sink's region (y > 0.5) and beside the block.
    const double y = inserted % 2 == 0 ? 0.6 : 0.3;
    sm.particles().add(sphere(Vec3(2.5 * kR * inserted, y, kR), kR));
    ++inserted;
  });
  sim.run(60);
  EXPECT_EQ(inserted, 40);
  EXPECT_EQ(sim.particles().size(), 140u);
  EXPECT_EQ(sim.neighbors().builds(), 1u) << "an insertion forced a rebuild";
  EXPECT_EQ(sim.neighbors().appends(), 40u);
  EXPECT_EQ(sink.out_of_domain_count(), 0u);  // no rebuild yet: nothing taken out
  EXPECT_EQ(sim.flush_sinks(), 20u);
  EXPECT_EQ(sink.out_of_domain_count(), 20u);
  EXPECT_EQ(sim.particles().size(), 120u);
  for (const Vec3& x : sim.particles().x) EXPECT_LT(x.y(), 0.5);
}

// A particle inserted just above a wall and a resting particle, moving down: it bounces off
// both within the same build (its wall candidates and pairs were appended with it).
TEST(InsertDelete, InsertedParticleTouchesWallAndPartnerWithoutARebuild) {
  TestSetup s;
  s.gravity = Vec3::Zero();
  Simulation sim = make_simulation(s);
  sim.neighbors().set_skin(0.01);
  sim.walls().add_plane({Vec3(0, 0, 0), Vec3(0, 0, 1)}, 1);
  sim.particles().add(sphere(Vec3(0, 0, kR), kR));
  sim.run(1);  // first build
  const std::size_t builds = sim.neighbors().builds();
  // One falls onto the wall, one onto the resting particle.
  sim.particles().add(sphere(Vec3(0.05, 0, kR + 0.0005), kR, Vec3(0, 0, -0.2)));
  sim.particles().add(sphere(Vec3(0, 0, 3 * kR + 0.0005), kR, Vec3(0, 0, -0.2)));
  const std::size_t steps = static_cast<std::size_t>(std::ceil(0.01 / sim.time_step()));
  sim.run(steps);
  EXPECT_EQ(sim.neighbors().builds(), builds);
  const ParticleStore& p = sim.particles();
  std::map<ParticleId, std::size_t> at;
  for (std::size_t i = 0; i < p.size(); ++i) at[p.id[i]] = i;
  EXPECT_GT(p.v[at.at(1)].z(), 0.0) << "the inserted particle passed through the wall";
  EXPECT_GT(p.v[at.at(2)].z(), 0.0) << "the inserted particle passed through its partner";
  EXPECT_GT(p.v[at.at(0)].norm(), 0.01);  // the resting one was hit
}

// Two identical runs of spheres rolling on a plane with eq. (6); in the second, a far-away
// particle is inserted and another deleted between two steps. The rolling torque of the
// survivors is the one their own contacts gave (it moves with the particle), so the next
// step's spins agree to round-off; a torque lost or handed to another particle would change
// them by h M / I (~1e-6 of the spin here).
TEST(InsertDelete, RollingTorqueStaysWithItsParticle) {
  TestSetup s;
  s.rolling = "eq6";
  auto make = [&] {
    Simulation sim = make_simulation(s);
    sim.walls().add_plane({Vec3(0, 0, 0), Vec3(0, 0, 1)}, 1);
    for (int i = 0; i < 20; ++i) {
      NewParticle np = sphere(Vec3(3 * kR * i, 0, kR * 0.9999), kR, Vec3(0.5 + 0.01 * i, 0, 0));
      np.angular_velocity = Vec3(0, (0.5 + 0.01 * i) / kR, 0);
      np.rolling_friction = 2.0;
      sim.particles().add(np);
    }
    sim.particles().add(sphere(Vec3(0, 5.0, kR), kR));  // far away, at rest on the plane
    return sim;
  };
  Simulation a = make(), b = make();
  a.run(50);
  b.run(50);
  ASSERT_GT(a.particles().rolling_torque[3], 0.0);
  // Between steps: b loses the far particle and gains another far one.
  ParticleStore& pb = b.particles();
  std::map<ParticleId, double> torque_before;
  for (std::size_t i = 0; i < pb.size(); ++i) torque_before[pb.id[i]] = pb.rolling_torque[i];
  pb.add(sphere(Vec3(0, -5.0, kR), kR));
  pb.remove_if([&](std::size_t i) { return pb.id[i] == 20; });
  for (std::size_t i = 0; i < pb.size(); ++i)
    if (pb.id[i] < 20) EXPECT_EQ(pb.rolling_torque[i], torque_before.at(pb.id[i]));
  a.step();
  b.step();
  std::map<ParticleId, Vec3> spin_a;
  for (std::size_t i = 0; i < a.particles().size(); ++i) spin_a[a.particles().id[i]] = a.particles().omega[i];
  std::size_t compared = 0;
  for (std::size_t i = 0; i < pb.size(); ++i) {
    if (pb.id[i] >= 20) continue;
    const Vec3& wa = spin_a.at(pb.id[i]);
    EXPECT_LE((pb.omega[i] - wa).norm(), 1e-12 * wa.norm()) << "particle " << pb.id[i];
    ++compared;
  }
  EXPECT_EQ(compared, 20u);
}

// The store after a build's re-sort keeps room for the feed batches that follow (an eighth of
// its size): an exact-size permutation made the first batch after every build re-allocate and
// copy every array, on one thread (5.5 % of the rig's wall time at 2 threads). A full store
// grows by an eighth, not by doubling.
TEST(InsertDelete, FeedBatchAfterABuildDoesNotReallocateTheStore) {
  ParticleStore p;
  constexpr int kN = 800;
  for (int i = 0; i < kN; ++i) p.add(sphere(Vec3(3 * kR * i, 0, kR), kR));
  std::vector<Index> order(kN);
  for (int i = 0; i < kN; ++i) order[i] = Index(kN - 1 - i);
  p.permute(order);
  const Vec3* x = p.x.data();
  const double* r = p.radius.data();
  for (int i = 0; i < kN / 10; ++i) p.add(sphere(Vec3(3 * kR * i, 1, kR), kR));
  EXPECT_EQ(p.x.data(), x) << "a batch of a tenth re-allocated the positions";
  EXPECT_EQ(p.radius.data(), r);
  EXPECT_EQ(p.id[0], ParticleId(kN - 1));  // the permutation itself
  // Full: one re-allocation gives an eighth more room to every array, not twice the size.
  while (p.size() < p.x.capacity()) p.add(sphere(Vec3(0, 2, kR), kR));
  p.add(sphere(Vec3(0, 3, kR), kR));
  const std::size_t n = p.size();
  EXPECT_GE(p.x.capacity(), n);
  EXPECT_LE(p.x.capacity(), n + n / 8 + 64);
  EXPECT_EQ(p.v.capacity(), p.x.capacity());
  EXPECT_EQ(p.mass.capacity(), p.x.capacity());
}

}  // namespace
}  // namespace burden::dem
