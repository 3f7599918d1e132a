// The half kicks of velocity Verlet: the fused pass that ends one step and begins the next
// (the second half kick, then the next first half kick and drift) must give the bits of the
// two passes it replaces, with and without eq. (6)'s limit and with the coupling drag; and the
// result must not depend on where a kicked range starts (the threads' blocks and chunks).
#include <gtest/gtest.h>

#include <random>

#include "dem/simulation/integrator.hpp"

using namespace burden::dem;

namespace {

// 1000 particles with random state, forces and torques; a quarter without a rolling torque
// and a few at rest (the limit's exact-1 branch), spins small enough that eq. (6) stops some.
ParticleStore random_store(bool coupled) {
  ParticleStore p;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 1000; ++i) {
    NewParticle q;
    q.position = Vec3(u(rng), u(rng), u(rng));
    q.velocity = i % 97 == 0 ? Vec3::Zero() : Vec3(u(rng), u(rng), u(rng));
    q.angular_velocity = i % 89 == 0 ? Vec3(Vec3::Zero()) : Vec3(20.0 * Vec3(u(rng), u(rng), u(rng)));
    q.radius_m = 0.003 + 0.002 * (u(rng) + 1);
    q.density_kg_per_m3 = 3300;
    p.add(q);
  }
  if (coupled) p.enable_coupling();
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.force[i] = 0.05 * Vec3(u(rng), u(rng), u(rng));
    p.torque[i] = 1e-5 * Vec3(u(rng), u(rng), u(rng));
    p.rolling_torque[i] = i % 4 == 0 ? 0.0 : 2e-5 * (u(rng) + 1);
    p.skin_level[i] = static_cast<std::uint8_t>(i % 3);
    if (coupled) {
      p.drag_K[i] = i % 2 ? 0.01 * (u(rng) + 1) : 0.0;
      p.drag_u[i] = Vec3(u(rng), u(rng), u(rng));
    }
  }
  return p;
}

void expect_same_bits(const ParticleStore& a, const ParticleStore& b) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.x[i], b.x[i]) << "particle " << i;
    ASSERT_EQ(a.v[i], b.v[i]) << "particle " << i;
    ASSERT_EQ(a.omega[i], b.omega[i]) << "particle " << i;
    ASSERT_EQ(a.force[i], b.force[i]) << "particle " << i;
    ASSERT_EQ(a.torque[i], b.torque[i]) << "particle " << i;
    ASSERT_EQ(a.rolling_torque[i], b.rolling_torque[i]) << "particle " << i;
  }
}

void check_fused_kicks(bool rolling, bool coupled) {
  HalfKick second;
  second.h = 0.5e-4;
  second.g = Vec3(0, 0, -9.81);
  second.rolling = rolling;
  second.drag = coupled;
  HalfKick next = second;
  next.clear_forces = true;
  const double dt = 1e-4;
  ParticleStore a = random_store(coupled), b = random_store(coupled);
  const std::size_t n = a.size();
  // Two passes over the whole range ...
  half_kick_range(a, 0, n, second, 0.0);
  const double speed_a = half_kick_range(a, 0, n, next, dt);
  // ... against the fused pass over ranges that start anywhere.
  double speed_b = 0.0;
  for (std::size_t lo = 0; lo < n;) {
    const std::size_t hi = std::min(n, lo + 1 + (lo * 7919) % 113);
    speed_b = std::max(speed_b, half_kicks_across_steps(b, lo, hi, second, next, dt));
    lo = hi;
  }
  EXPECT_EQ(speed_a, speed_b);
  expect_same_bits(a, b);
  // The limit took effect somewhere (else the rolling case would test nothing of its own).
  if (rolling) {
    ParticleStore c = random_store(coupled);
    HalfKick free_spin = second;
    free_spin.rolling = false;
    half_kick_range(c, 0, n, free_spin, 0.0);
    std::size_t limited = 0;
    ParticleStore d = random_store(coupled);
    half_kick_range(d, 0, n, second, 0.0);
    for (std::size_t i = 0; i < n; ++i) limited += !(c.omega[i] == d.omega[i]);
    EXPECT_GT(limited, 100u);
  }
}

}  // namespace

TEST(Integrator, FusedKicksAcrossStepsGiveTheBitsOfTwoPasses) { check_fused_kicks(false, false); }

TEST(Integrator, FusedKicksAcrossStepsWithRollingLimit) { check_fused_kicks(true, false); }

TEST(Integrator, FusedKicksAcrossStepsWithCouplingDrag) { check_fused_kicks(false, true); }

// The coupled kick's explicit extra force (model A's pressure-gradient force): applied, it
// adds h E / m to each velocity (K = 0 here, so nothing else but gravity acts); with
// `extra_force` off (model B, where the coupling never sets one) the kick gives the bits of
// the applied kick on a store whose extra forces are zero, whatever they hold.
TEST(Integrator, CoupledKickAppliesTheExtraForceOnlyWhereAsked) {
  ParticleStore with = random_store(true), zeroed = random_store(true);
  ParticleStore ignored = random_store(true);
  const std::size_t n = with.size();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t i = 0; i < n; ++i) {
    with.drag_K[i] = zeroed.drag_K[i] = ignored.drag_K[i] = 0.0;
    with.extra_force[i] = ignored.extra_force[i] = 0.02 * Vec3(u(rng), u(rng), u(rng));
  }
  const ParticleStore before = random_store(true);
  HalfKick k;
  k.h = 0.5e-4;
  k.g = Vec3(0, 0, -9.81);
  k.drag = true;
  half_kick_range(with, 0, n, k, 0.0);
  half_kick_range(zeroed, 0, n, k, 0.0);
  k.extra_force = false;
  half_kick_range(ignored, 0, n, k, 0.0);
  expect_same_bits(zeroed, ignored);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 expected =
        before.v[i] + k.h * (before.force[i] + with.extra_force[i]) / with.mass[i] + k.h * k.g;
    ASSERT_LT((with.v[i] - expected).norm(), 1e-12 * (1 + expected.norm())) << "particle " << i;
    ASSERT_GT((with.v[i] - zeroed.v[i]).norm(), 0.0) << "particle " << i;
  }
}
