// OpenMP: 1 and 2 threads give the same trajectories to round-off. The force sums are grouped
// by chunks of rows with 2 threads (see dem/simulation/force_loop.hpp), so the comparison is to
// round-off, over a span short enough that granular chaos has not amplified it. Which thread
// runs which chunks follows the threads' measured speed; the results must not depend on it.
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
// Run b shares the two cores with a busy thread that comes and goes, so its threads take
// other blocks of chunks than run a's (10 000 particles thrown fast enough to collide: 16 chunks, and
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

// The spills and second half kick of a chunk wait only for the chunks it shares a listed pair
// with (ForceScratch::wait_lo/wait_hi), not for a barrier: every pair's two chunks must lie in
// each other's ranges, or a thread could kick a particle another thread is still reading, or
// sum a chunk's spills before they are written (a run would still pass the tests above most of
// the time: the race needs the threads to meet at the wrong chunk).
TEST(Threads, EveryPairsChunksWaitForEachOther) {
  Simulation sim = pile(2, 100, 6.0);
  sim.run(300);
  omp_set_num_threads(1);
  const ForceScratch& s = sim.force_scratch();
  const std::size_t chunks = s.chunk.size() - 1;
  ASSERT_GE(chunks, 8u);
  ASSERT_EQ(s.wait_lo.size(), chunks);
  const auto chunk_of = [&](Index row) {
    return static_cast<std::size_t>(std::upper_bound(s.chunk.begin() + 1, s.chunk.end(), row) -
                                    s.chunk.begin() - 1);
  };
  const auto& off = sim.neighbors().offsets();
  const auto& partner = sim.neighbors().partner();
  std::size_t across = 0;
  for (Index i = 0; i + 1 < off.size(); ++i)
    for (Index e = off[i]; e < off[i + 1]; ++e) {
      const std::size_t c = chunk_of(i), d = chunk_of(partner[e]);
      across += c != d;
      ASSERT_LE(s.wait_lo[d], c) << "pair " << i << "-" << partner[e];
      ASSERT_GE(s.wait_hi[d], c) << "pair " << i << "-" << partner[e];
      ASSERT_LE(s.wait_lo[c], d) << "pair " << i << "-" << partner[e];
      ASSERT_GE(s.wait_hi[c], d) << "pair " << i << "-" << partner[e];
    }
  EXPECT_GT(across, 20u);  // the test has pairs across the chunks' borders to check
}

// The blocks of chunks follow the threads' measured rates: a thread that takes twice as long
// per chunk ends with about half the chunks of the other; every chunk is in exactly one block,
// each block holds at least one, and the blocks keep their proportions when the chunk count
// changes.
TEST(Threads, BlockSharesFollowTheMeasuredRates) {
  BlockShares b;
  b.fit(2, 16);
  EXPECT_EQ(b.first(0), 0u);
  EXPECT_EQ(b.first(1), 8u);
  EXPECT_EQ(b.first(2), 16u);
  for (int window = 0; window < 8; ++window)
    for (int step = 0; step < BlockShares::kWindow; ++step) {
      const double per_chunk0 = 1e-6, per_chunk1 = 2e-6;  // thread 1 twice as slow
      b.add_busy(0, per_chunk0 * double(b.first(1) - b.first(0)));
      b.add_busy(1, per_chunk1 * double(b.first(2) - b.first(1)));
      b.end_step();
    }
  EXPECT_NEAR(double(b.first(1)), 16.0 * 2.0 / 3.0, 1.0);  // 11 or 10 chunks for thread 0
  EXPECT_EQ(b.first(2), 16u);
  const std::size_t before = b.first(1);
  b.fit(2, 32);  // the lists changed: twice the chunks, the same proportions
  EXPECT_NEAR(double(b.first(1)), 2.0 * double(before), 1.0);
  EXPECT_EQ(b.first(2), 32u);
  b.fit(3, 2);  // fewer chunks than threads: every chunk still once, in order
  EXPECT_EQ(b.first(0), 0u);
  EXPECT_EQ(b.first(3), 2u);
  for (int t = 0; t < 3; ++t) EXPECT_LE(b.first(t), b.first(t + 1));
  b.fit(4, 40);  // a new team: equal blocks of at least one
  for (int t = 0; t < 4; ++t) EXPECT_EQ(b.first(t + 1) - b.first(t), 10u);
}

// Simulation::advance() runs the steps between the hooks' calls in one parallel region, each
// step's first half kick following the last one's second half kick chunk by chunk. It must give
// the bits of one step() per step, call the hooks at the same steps with the same state, and
// really run several steps per region. The pre-step hook inserts a particle every 7 steps;
// the post-step hook samples the kinetic energy once time() + dt/2 reaches its next sample
// time (every 0.13 ms: not a whole number of steps).
TEST(Threads, StepsInOneRegionGiveTheBitsOfSingleSteps) {
  struct Record {
    std::vector<std::uint64_t> inserted_at;
    std::vector<double> sampled;
  };
  const auto with_hooks = [](Simulation& sim, Record& r, double& next_sample_s) {
    constexpr std::uint64_t kEvery = 7;
    sim.add_pre_step(
        [&r](Simulation& s) {
          if (s.step_count() % kEvery != 0) return;
          const double k = double(r.inserted_at.size());
          s.particles().add(sphere(Vec3(0.03 * std::fmod(k, 60.0), 0.2, 0.6), 0.004,
                                   Vec3(0, 0, -1)));
          r.inserted_at.push_back(s.step_count());
        },
        [](const Simulation& s) { return kEvery - s.step_count() % kEvery; });
    sim.add_post_step(
        [&r, &next_sample_s](Simulation& s) {
          if (s.time() + 0.5 * s.time_step() < next_sample_s) return;
          r.sampled.push_back(s.kinetic_energy());
          while (next_sample_s <= s.time() + 0.5 * s.time_step()) next_sample_s += 1.3e-4;
        },
        [&next_sample_s](const Simulation& s) { return s.steps_to_reach(next_sample_s); });
  };
  Record ra, rb;
  double next_a = 0.0, next_b = 0.0;
  Simulation a = pile(2, 100, 6.0);
  with_hooks(a, ra, next_a);
  a.run(1500);
  const std::uint64_t regions_a = a.force_scratch().regions;
  Simulation b = pile(2, 100, 6.0);
  with_hooks(b, rb, next_b);
  for (int k = 0; k < 1500; ++k) b.step();
  const std::uint64_t regions_b = b.force_scratch().regions;
  omp_set_num_threads(1);
  EXPECT_EQ(a.step_count(), 1500u);
  EXPECT_EQ(b.step_count(), 1500u);
  EXPECT_EQ(ra.inserted_at, rb.inserted_at);
  ASSERT_EQ(ra.sampled.size(), rb.sampled.size());
  EXPECT_GT(ra.sampled.size(), 20u);
  for (std::size_t k = 0; k < ra.sampled.size(); ++k) ASSERT_EQ(ra.sampled[k], rb.sampled[k]);
  ASSERT_EQ(a.particles().size(), b.particles().size());
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    ASSERT_EQ(a.particles().x[i], b.particles().x[i]) << "particle " << i;
    ASSERT_EQ(a.particles().v[i], b.particles().v[i]) << "particle " << i;
    ASSERT_EQ(a.particles().omega[i], b.particles().omega[i]) << "particle " << i;
  }
  // One step per region with step(); with run() the regions hold several steps (a batch ends
  // at the insertions, the samples, the rebuilds and the exact drift passes).
  EXPECT_GE(regions_b, 1400u);
  EXPECT_LT(double(regions_a), 0.5 * double(regions_b)) << regions_a << " regions";
}
