// OpenMP: 1 and 2 threads give the same trajectories to round-off. The force sums are grouped
// by chunks of rows with 2 threads (see dem/simulation/force_loop.hpp), so the comparison is to
// round-off, over a span short enough that granular chaos has not amplified it. The threads
// share the chunks out as they go; the results must not depend on how they did.
#include <gtest/gtest.h>

#include <omp.h>

#include <atomic>
#include <chrono>
#include <random>
#include <thread>
#include <vector>

#include "dem/simulation/force_loop.hpp"

#include "test_support.hpp"

using namespace burden::dem;
using namespace burden::dem::testing;

namespace {

// A pile of nx × 20 × 5 spheres, radii 2.5-10 mm, thrown down onto a plane at up to
// `speed` m/s.
Simulation pile(int threads, int nx = 20, double speed = 1.0) {
  TestSetup s;
  s.threads = threads;
  s.rolling = "eq6";
  s.min_radius_m = 0.0025;
  s.max_radius_m = 0.01;
  s.k_n = 1e5;
  Simulation sim = make_simulation(s);
  sim.walls().add_plane({Vec3::Zero(), Vec3::UnitZ()}, kSteel);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < 20; ++j)
      for (int k = 0; k < 5; ++k) {
        const double r = 0.0025 + 0.0075 * u(rng);
        NewParticle p = sphere(Vec3(0.021 * i, 0.021 * j, 0.011 + 0.021 * k), r,
                               speed * Vec3(u(rng) - 0.5, u(rng) - 0.5, -u(rng)));
        p.rolling_friction = 0.2 * u(rng);
        sim.particles().add(p);
      }
  return sim;
}

TEST(Threads, OneAndTwoThreadsAgreeToRoundOff) {
  Simulation a = pile(1);
  a.run(1500);
  Simulation b = pile(2);
  b.run(1500);
  omp_set_num_threads(1);
  ASSERT_EQ(a.particles().size(), b.particles().size());
  double worst = 0;
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    ASSERT_EQ(a.particles().id[i], b.particles().id[i]);  // same cell order
    worst = std::max(worst, (a.particles().x[i] - b.particles().x[i]).norm());
  }
  EXPECT_LT(worst, 1e-12);  // metres; round-off of ~1e-16 relative grown over 1500 steps
  EXPECT_GT(a.neighbors().pairs(), 0u);
}

TEST(Threads, SameThreadCountIsBitwiseReproducible) {
  Simulation a = pile(2);
  a.run(500);
  Simulation b = pile(2);
  b.run(500);
  omp_set_num_threads(1);
  for (std::size_t i = 0; i < a.particles().size(); ++i)
    ASSERT_EQ(a.particles().x[i], b.particles().x[i]);
}

// Which thread runs which chunk changes with the threads' speeds; the trajectories must not.
// Run b shares the two cores with a busy thread that comes and goes, so its threads claim
// other chunks than run a's (10 000 particles thrown fast enough to collide: 16 chunks, and
// thousands of contacts, many across the chunks' borders); the positions must still agree to
// the bit.
TEST(Threads, ResultsDoNotDependOnWhichThreadRanAChunk) {
  Simulation a = pile(2, 100, 6.0);
  a.run(1500);
  Simulation b = pile(2, 100, 6.0);
  std::atomic<bool> stop{false};
  std::thread busy([&] {
    double x = 1.0;
    while (!stop.load()) {
      const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(700);
      while (std::chrono::steady_clock::now() < until) x = x * 1.0000001 + 1e-9;
      std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
    volatile double keep = x;
    (void)keep;
  });
  b.run(1500);
  stop = true;
  busy.join();
  omp_set_num_threads(1);
  ASSERT_EQ(a.particles().size(), b.particles().size());
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    ASSERT_EQ(a.particles().x[i], b.particles().x[i]) << "particle " << i;
    ASSERT_EQ(a.particles().omega[i], b.particles().omega[i]) << "particle " << i;
  }
}

// Every chunk is handed out exactly once per reset, whatever the thread count, while the
// threads claim at the same time, and also when fewer threads run than the queue was reset
// for; within its own pair's range the first thread of a pair climbs from the low end, the
// second comes down from the high end.
TEST(Threads, ChunkQueueHandsOutEveryChunkOnce) {
  for (int threads = 1; threads <= 5; ++threads)
    for (int team = 1; team <= threads; ++team)
      for (std::size_t chunks : {std::size_t(1), std::size_t(5), std::size_t(16), std::size_t(97)}) {
        if (chunks < static_cast<std::size_t>(threads)) continue;
        ChunkQueue q;
        for (int round = 0; round < 10; ++round) {
          q.reset(threads, chunks);
          std::vector<std::atomic<int>> taken(chunks);
          std::vector<std::vector<std::size_t>> order(team);
          // Plain threads, not an OpenMP team: the queue does not need one.
          const auto claimer = [&](int t) {
            const std::size_t pair_lo = chunks * std::min(2 * (t / 2), threads) / threads;
            const std::size_t pair_hi = chunks * std::min(2 * (t / 2) + 2, threads) / threads;
            std::size_t lo = 0, hi = 0;
            while (q.claim(t, lo, hi)) {
              if (lo >= hi) ++taken[0];  // an empty claim: counted as a double hand-out
              for (std::size_t c = lo; c < hi; ++c) ++taken[c];
              if (lo >= pair_lo && hi <= pair_hi) order[t].push_back(t % 2 == 0 ? lo : hi - 1);
            }
          };
          std::vector<std::thread> pool;
          for (int t = 0; t < team; ++t) pool.emplace_back(claimer, t);
          for (auto& th : pool) th.join();
          for (std::size_t c = 0; c < chunks; ++c)
            ASSERT_EQ(taken[c].load(), 1)
                << threads << " threads (team " << team << "), " << chunks << " chunks, chunk " << c;
          for (int t = 0; t < team; ++t)
            for (std::size_t k = 1; k < order[t].size(); ++k) {
              if (t % 2 == 0)
                EXPECT_GT(order[t][k], order[t][k - 1]);
              else
                EXPECT_LT(order[t][k], order[t][k - 1]);
            }
        }
      }
}

}  // namespace
