// Particles packed for another rank (dem/parallel/particle_packing.hpp) arrive with every
// array entry and their ids; a malformed or mismatched buffer is refused.
#include <gtest/gtest.h>

#include "dem/parallel/particle_packing.hpp"

using namespace burden::dem;
using namespace burden::dem::parallel;

namespace {

ParticleStore store(int n, double shift) {
  ParticleStore p;
  for (int k = 0; k < n; ++k) {
    NewParticle q;
    q.position = Vec3(k + shift, 2.0 * k, -k);
    q.velocity = Vec3(0.1 * k, 0.0, -1.0);
    q.angular_velocity = Vec3(1.0, k, 0.0);
    q.radius_m = 0.005 + 0.001 * k;
    q.material = k % 2;
    q.rolling_friction = 3.0 + k;
    q.density_kg_per_m3 = 3300.0;
    p.add(q);
  }
  for (int k = 0; k < n; ++k) {
    p.force[k] = Vec3(k, 1, 2);  // every array gets a value of its own
    p.torque[k] = Vec3(0, k, 3);
    p.rolling_torque[k] = 0.5 * k;
    p.skin_level[k] = static_cast<std::uint8_t>(k % 3);
  }
  return p;
}

}  // namespace

TEST(ParticlePacking, EveryArrayEntryArrivesAfterTheReceiversOwn) {
  const ParticleStore from = store(6, 0.0);
  ParticleStore to = store(2, 100.0);
  const std::uint64_t generation = to.generation();
  const std::vector<Index> which{4, 1, 5};
  EXPECT_EQ(unpack_particles(pack_particles(from, which), to, "test"), 3u);
  ASSERT_EQ(to.size(), 5u);
  EXPECT_TRUE(to.consistent());
  EXPECT_GT(to.generation(), generation);  // lists built for the store are stale
  for (std::size_t k = 0; k < which.size(); ++k) {
    const Index i = which[k];
    const std::size_t j = 2 + k;
    EXPECT_EQ(to.id[j], from.id[i]);
    EXPECT_EQ(to.x[j], from.x[i]);
    EXPECT_EQ(to.v[j], from.v[i]);
    EXPECT_EQ(to.omega[j], from.omega[i]);
    EXPECT_EQ(to.force[j], from.force[i]);
    EXPECT_EQ(to.torque[j], from.torque[i]);
    EXPECT_EQ(to.rolling_torque[j], from.rolling_torque[i]);
    EXPECT_EQ(to.radius[j], from.radius[i]);
    EXPECT_EQ(to.mass[j], from.mass[i]);
    EXPECT_EQ(to.inertia[j], from.inertia[i]);
    EXPECT_EQ(to.alpha[j], from.alpha[i]);
    EXPECT_EQ(to.material[j], from.material[i]);
    EXPECT_EQ(to.skin_level[j], from.skin_level[i]);
  }
  EXPECT_EQ(to.x[0], Vec3(100.0, 0.0, 0.0));  // the receiver's own stay first
}

TEST(ParticlePacking, CouplingArraysTravelWhenBothSidesAreCoupled) {
  ParticleStore from = store(3, 0.0);
  from.enable_coupling();
  from.drag_K[2] = 7.0;
  from.drag_u[2] = Vec3(1, 2, 3);
  from.drag_impulse[2] = Vec3(-1, 0, 1);
  ParticleStore to;
  to.enable_coupling();
  unpack_particles(pack_particles(from, {2}), to, "test");
  ASSERT_EQ(to.size(), 1u);
  EXPECT_EQ(to.drag_K[0], 7.0);
  EXPECT_EQ(to.drag_u[0], Vec3(1, 2, 3));
  EXPECT_EQ(to.drag_impulse[0], Vec3(-1, 0, 1));
  ParticleStore plain;
  EXPECT_THROW(unpack_particles(pack_particles(from, {0}), plain, "test"), InputError);
}

TEST(ParticlePacking, MalformedBuffersAreRefused) {
  const ParticleStore from = store(4, 0.0);
  const std::string bytes = pack_particles(from, {0, 1, 2});
  ParticleStore to;
  EXPECT_THROW(unpack_particles(bytes.substr(0, bytes.size() - 8), to, "rank 1"), InputError);
  EXPECT_THROW(unpack_particles(bytes + "x", to, "rank 1"), InputError);
  EXPECT_TRUE(to.empty());  // a refused buffer leaves the store as it was
  EXPECT_EQ(unpack_particles(pack_particles(from, {}), to, "rank 1"), 0u);
  EXPECT_EQ(unpack_particles(bytes, to, "rank 1"), 3u);
  EXPECT_TRUE(to.consistent());
}
