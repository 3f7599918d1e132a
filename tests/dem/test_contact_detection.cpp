// Contacts are never missed between rebuilds. The list holds the pairs within r_i + r_j +
// (s_i + s_j)/2 and is rebuilt when bounds on the particles' displacements (Σ dt × the largest
// speed per skin, with the exact measures taken near the thresholds:
// Simulation::rebuild_if_needed) say a pair left out could touch (NeighborList::Drift);
// inserted particles get rows in place. Whatever the contact loop skips must be apart: on
// every step, every particle that touches another (by brute force over all pairs) feels a
// contact force, and one that touches nothing feels none — in a cloud of fast, randomly
// moving particles with the rig's 4 mm skin, at rest on the whole or streaming.
#include <gtest/gtest.h>

#include <omp.h>

#include <functional>
#include <random>

#include "test_support.hpp"

using namespace burden::dem;
using namespace burden::dem::testing;

namespace {

Simulation cloud(int threads, const Vec3& stream_m_per_s = Vec3::Zero(),
                 double spread_m_per_s = 4.0) {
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
        const Vec3 v = stream_m_per_s + spread_m_per_s * Vec3(2 * u(rng) - 1, 2 * u(rng) - 1,
                                                             2 * u(rng) - 1);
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

/// Pairs touching (centre distance below the radii's sum), by brute force.
std::size_t touching_pairs(const ParticleStore& p) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double sum_r = p.radius[i] + p.radius[j];
      n += (p.x[i] - p.x[j]).squaredNorm() < sum_r * sum_r;
    }
  return n;
}

/// Runs 600 steps checking every particle's force against brute force, and that exactly the
/// pairs in contact hold a tangential history (NeighborList::contact_history: a slot each,
/// given back when the pair parts, none for the listed pairs apart). `feed` (if any) runs
/// before each step, as a feeder's hook would.
void every_contact_is_felt(Simulation& sim, const std::function<void(Simulation&)>& feed = {}) {
  std::size_t felt = 0;
  for (int step = 0; step < 600; ++step) {
    if (feed) feed(sim);
    sim.step();
    const ParticleStore& p = sim.particles();
    const std::vector<char> touching = touching_any(p);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const bool has_force = p.force[i].squaredNorm() > 0.0;
      ASSERT_EQ(has_force, bool(touching[i]))
          << "step " << sim.step_count() << ", particle " << p.id[i];
      felt += has_force;
    }
    ASSERT_EQ(sim.neighbors().histories_held(), touching_pairs(p)) << "step " << sim.step_count();
    const NeighborList& list = sim.neighbors();
    for (std::size_t i = 0; i < list.rows(); ++i)
      for (Index e = list.offsets()[i]; e < list.offsets()[i + 1]; ++e) {
        const Index j = list.partner()[e];
        const double sum_r = p.radius[i] + p.radius[j];
        if ((p.x[i] - p.x[j]).squaredNorm() >= sum_r * sum_r)
          ASSERT_TRUE(list.history_at(e).isZero(0.0)) << "step " << sim.step_count();
      }
  }
  EXPECT_GT(felt, 1000u);  // contacts did happen
  EXPECT_GE(sim.neighbors().builds(), 5u);  // and the list was rebuilt along the way
}

TEST(ContactDetection, EveryContactIsFeltOnTheStepItBegins) {
  Simulation sim = cloud(1);
  every_contact_is_felt(sim);
}

TEST(ContactDetection, EveryContactIsFeltWithTwoThreads) {
  Simulation sim = cloud(2);
  every_contact_is_felt(sim);
  omp_set_num_threads(1);
}

// A cloud that streams at 6 m/s with ±2 m/s each way about it: the list is rebuilt on how far
// the displacements spread (about 3.5 m/s worth), not on how far the fastest particle went
// (about 9.5 m/s): rebuilt far less often, and still no contact is missed.
TEST(ContactDetection, EveryContactIsFeltInAStream) {
  Simulation sim = cloud(1, Vec3(6.0, 0.0, 0.0), 2.0);
  const double dt = sim.time_step(), skin = sim.neighbors().skin();
  every_contact_is_felt(sim);
  const std::size_t builds = sim.neighbors().builds();
  // The stream's momentum keeps its mean at 6 m/s, so its fastest particle goes at least that:
  // rebuilding at half a skin of that particle's travel takes 1 + 7.6 builds; 6 are taken.
  const double half_skin_rule = 1.0 + 600 * dt * 6.0 / (0.5 * skin);
  EXPECT_LT(double(builds), 0.8 * half_skin_rule) << builds << " builds";
}

// The stream fed as it goes: every third step a few particles are inserted among the others
// (where they overlap none), moving against the stream. They are listed in place
// (NeighborList::append), and the rebuild test must count them too: they start from where
// they are put while the stream has moved on since the build, so about the stream's centre
// they are as far off as that centre, and they go the other way.
TEST(ContactDetection, EveryContactIsFeltInAFedStream) {
  Simulation sim = cloud(1, Vec3(6.0, 0.0, 0.0), 2.0);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int calls = 0;
  std::size_t inserted = 0;
  const auto feed = [&](Simulation& s) {
    if (calls++ % 3 != 0) return;
    ParticleStore& p = s.particles();
    Vec3 lo = p.x[0], hi = p.x[0];
    for (const Vec3& x : p.x) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
    for (int k = 0; k < 3; ++k) {
      const double r = 0.0025 + 0.0075 * u(rng);
      const Vec3 x = lo + (hi - lo).cwiseProduct(Vec3(u(rng), u(rng), u(rng)));
      bool clear = true;
      for (std::size_t i = 0; i < p.size() && clear; ++i)
        clear = (p.x[i] - x).norm() > p.radius[i] + r;
      if (!clear) continue;
      p.add(sphere(x, r, Vec3(-6.0 + 4 * u(rng) - 2, 4 * u(rng) - 2, 4 * u(rng) - 2)));
      ++inserted;
    }
  };
  every_contact_is_felt(sim, feed);
  EXPECT_GT(inserted, 150u);
  EXPECT_GT(sim.neighbors().appends(), 100u);  // inserted in place, not by rebuilds
}

}  // namespace
