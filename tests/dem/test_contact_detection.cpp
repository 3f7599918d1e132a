// Contacts are never missed between rebuilds. The list holds the pairs within r_i + r_j + skin
// and is rebuilt when a bound on the particles' displacements (Σ dt × the largest speed, with
// the exact displacement taken near the threshold: Simulation::rebuild_if_needed) says a pair
// left out could touch; inserted particles get rows in place. Whatever the contact loop skips
// must be apart: on every step, every particle that touches another (by brute force over all
// pairs) feels a contact force, and one that touches nothing feels none — in a cloud of fast,
// randomly moving particles with the rig's 4 mm skin.
#include <gtest/gtest.h>

#include <omp.h>

#include <random>

#include "test_support.hpp"

using namespace burden::dem;
using namespace burden::dem::testing;

namespace {

Simulation cloud(int threads) {
  TestSetup s;
  s.threads = threads;
  s.gravity = Vec3::Zero();
  s.min_radius_m = 0.0025;
  s.max_radius_m = 0.01;
  s.skin_m = 0.004;  // the rig's
  Simulation sim = make_simulation(s);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // 1000 particles on a jittered 22 mm lattice (no overlap at the start: an overlap would
  // shoot its pair apart at tens of m/s), moving at up to 4 m/s in each direction.
  for (int a = 0; a < 10; ++a)
    for (int b = 0; b < 10; ++b)
      for (int c = 0; c < 10; ++c) {
        const double r = 0.0025 + 0.0075 * u(rng);
        const Vec3 x = 0.022 * Vec3(a, b, c) + 0.0005 * Vec3(u(rng), u(rng), u(rng));
        const Vec3 v(8 * u(rng) - 4, 8 * u(rng) - 4, 8 * u(rng) - 4);
        sim.particles().add(sphere(x, r, v));
      }
  return sim;
}

/// Particles touching at least one other (centre distance below the radii's sum).
std::vector<char> touching_any(const ParticleStore& p) {
  std::vector<char> out(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double sum_r = p.radius[i] + p.radius[j];
      if ((p.x[i] - p.x[j]).squaredNorm() < sum_r * sum_r) out[i] = out[j] = 1;
    }
  return out;
}

void every_contact_is_felt(int threads) {
  Simulation sim = cloud(threads);
  std::size_t felt = 0;
  for (int step = 0; step < 600; ++step) {
    sim.step();
    const ParticleStore& p = sim.particles();
    const std::vector<char> touching = touching_any(p);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const bool has_force = p.force[i].squaredNorm() > 0.0;
      ASSERT_EQ(has_force, bool(touching[i]))
          << "step " << sim.step_count() << ", particle " << p.id[i];
      felt += has_force;
    }
  }
  EXPECT_GT(felt, 1000u);  // contacts did happen
  EXPECT_GE(sim.neighbors().builds(), 5u);  // and the list was rebuilt along the way
}

TEST(ContactDetection, EveryContactIsFeltOnTheStepItBegins) { every_contact_is_felt(1); }

TEST(ContactDetection, EveryContactIsFeltWithTwoThreads) {
  every_contact_is_felt(2);
  omp_set_num_threads(1);
}

}  // namespace
