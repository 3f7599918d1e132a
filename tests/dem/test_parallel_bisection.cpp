// Recursive coordinate bisection (dem/parallel/bisection.hpp): balanced work, a tiling of all
// space, ghost targets by distance, and the same cuts whether the particles sit on one rank
// or are spread over several (ranks played by threads that reduce through shared memory); the
// exchange plan (dem/parallel/exchange_plan.hpp) against the cells by brute force.
#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <random>
#include <thread>

#include "dem/parallel/bisection.hpp"
#include "dem/parallel/exchange_plan.hpp"

using namespace burden::dem;
using namespace burden::dem::parallel;

namespace {

std::vector<Vec3> random_points(std::size_t n, unsigned seed, const Vec3& size) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> x(n);
  for (auto& p : x) p = Vec3(u(rng) * size[0], u(rng) * size[1], u(rng) * size[2]);
  return x;
}

/// Work per part when every point goes to its owner.
std::vector<double> work_per_part(const Bisection& b, const std::vector<Vec3>& x,
                                  const std::vector<double>& w) {
  std::vector<double> per(b.parts(), 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) per[b.owner(x[i])] += w[i];
  return per;
}

/// Ranks played by threads: each call deposits a rank's vector, the last to arrive combines
/// them in rank order, and every rank leaves with the result.
class ThreadRanks {
 public:
  explicit ThreadRanks(int ranks) : ranks_(ranks), parts_(ranks) {}

  class View final : public Reduction {
   public:
    View(ThreadRanks& all, int rank) : all_(all), rank_(rank) {}
    void sum(std::vector<double>& v) const override { all_.combine(rank_, v, false); }
    void max(std::vector<double>& v) const override { all_.combine(rank_, v, true); }

   private:
    ThreadRanks& all_;
    int rank_;
  };

 private:
  void combine(int rank, std::vector<double>& v, bool take_max) {
    std::unique_lock<std::mutex> lock(mutex_);
    const long round = round_;
    parts_[rank] = v;
    if (++arrived_ == ranks_) {
      result_ = parts_[0];
      for (int r = 1; r < ranks_; ++r)
        for (std::size_t k = 0; k < result_.size(); ++k)
          result_[k] = take_max ? std::max(result_[k], parts_[r][k]) : result_[k] + parts_[r][k];
      arrived_ = 0;
      ++round_;
      changed_.notify_all();
    } else {
      changed_.wait(lock, [&] { return round_ != round; });
    }
    v = result_;
  }

  int ranks_;
  std::vector<std::vector<double>> parts_;
  std::vector<double> result_;
  int arrived_ = 0;
  long round_ = 0;
  std::mutex mutex_;
  std::condition_variable changed_;
};

}  // namespace

TEST(Bisection, EqualWorkPerPartForAnyPartCount) {
  const auto x = random_points(20000, 7, Vec3(3.0, 1.0, 0.5));
  const std::vector<double> w(x.size(), 1.0);
  for (int parts : {1, 2, 3, 4, 5, 7, 8}) {
    SCOPED_TRACE(parts);
    const Bisection b = Bisection::build(x.data(), w.data(), x.size(), parts, SerialReduction());
    ASSERT_EQ(b.parts(), parts);
    const auto per = work_per_part(b, x, w);
    const double mean = double(x.size()) / parts;
    for (const double p : per) EXPECT_NEAR(p, mean, 2.0);  // a cut falls between two particles
    EXPECT_NEAR(imbalance(b, x.data(), w.data(), x.size(), SerialReduction()), 1.0,
                parts / mean + 1e-12);
  }
}

TEST(Bisection, BalancesWorkNotCounts) {
  // The left half of the box carries three times the work per particle.
  const auto x = random_points(12000, 3, Vec3(2.0, 1.0, 1.0));
  std::vector<double> w(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) w[i] = x[i][0] < 1.0 ? 3.0 : 1.0;
  const Bisection b = Bisection::build(x.data(), w.data(), x.size(), 2, SerialReduction());
  const auto per = work_per_part(b, x, w);
  EXPECT_LE(std::abs(per[0] - per[1]), 6.0);  // the particle at the cut weighs up to 3
  // Equal counts would put the cut at x = 1, with a 3:1 split of the work.
  EXPECT_LT(b.boxes()[0].hi[0], 0.8);
}

TEST(Bisection, CellsTileAllSpaceAndOwnerIsTheCellHoldingThePoint) {
  const auto x = random_points(5000, 11, Vec3(1.0, 2.0, 3.0));
  const std::vector<double> w(x.size(), 1.0);
  const Bisection b = Bisection::build(x.data(), w.data(), x.size(), 6, SerialReduction());
  // Probes inside the particles' region and far outside it: exactly one cell holds each.
  auto probes = random_points(2000, 12, Vec3(5.0, 6.0, 7.0));
  for (auto& p : probes) p -= Vec3(2.0, 2.0, 2.0);
  probes.push_back(Vec3(1e300, -1e300, 0.0));
  for (const Vec3& p : probes) {
    int holders = 0, holder = -1;
    for (int k = 0; k < b.parts(); ++k)
      if (b.boxes()[k].contains(p)) ++holders, holder = k;
    ASSERT_EQ(holders, 1) << p.transpose();
    EXPECT_EQ(b.owner(p), holder);
  }
}

TEST(Bisection, GhostTargetsAreTheOtherCellsWithinReach) {
  const auto x = random_points(8000, 5, Vec3(1.0, 1.0, 1.0));
  const std::vector<double> w(x.size(), 1.0);
  const Bisection b = Bisection::build(x.data(), w.data(), x.size(), 7, SerialReduction());
  std::size_t sent = 0;
  for (const double reach : {0.0, 0.02, 0.1, 0.4}) {
    for (const Vec3& p : x) {
      const int self = b.owner(p);
      std::vector<int> got;
      b.parts_within(p, reach, self, got);
      std::sort(got.begin(), got.end());
      std::vector<int> expected;
      for (int k = 0; k < b.parts(); ++k)
        if (k != self && b.boxes()[k].distance(p) <= reach) expected.push_back(k);
      ASSERT_EQ(got, expected) << p.transpose() << " reach " << reach;
      sent += got.size();
    }
  }
  EXPECT_GT(sent, 0u);  // the reaches do cross cell faces
}

TEST(Bisection, SameCutsWhenTheParticlesAreSpreadOverRanks) {
  const auto x = random_points(9000, 21, Vec3(2.0, 1.0, 0.7));
  std::vector<double> w(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) w[i] = 1.0 + double(i % 5);  // exact in any order
  const Bisection serial = Bisection::build(x.data(), w.data(), x.size(), 5, SerialReduction());
  const int ranks = 3;
  ThreadRanks all(ranks);
  std::vector<Bisection> got(ranks);
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r)
    threads.emplace_back([&, r] {
      // Rank r holds every third particle.
      std::vector<Vec3> mine;
      std::vector<double> mine_w;
      for (std::size_t i = r; i < x.size(); i += ranks) {
        mine.push_back(x[i]);
        mine_w.push_back(w[i]);
      }
      got[r] = Bisection::build(mine.data(), mine_w.data(), mine.size(), 5,
                                ThreadRanks::View(all, r));
    });
  for (auto& t : threads) t.join();
  for (int r = 0; r < ranks; ++r)
    for (int k = 0; k < 5; ++k) {
      EXPECT_EQ(got[r].boxes()[k].lo, serial.boxes()[k].lo) << "rank " << r << " part " << k;
      EXPECT_EQ(got[r].boxes()[k].hi, serial.boxes()[k].hi) << "rank " << r << " part " << k;
    }
}

TEST(Bisection, EmptyRanksAndCoincidentPointsStillGiveEveryPartACell) {
  // All particles at one point: the cuts cannot separate them, but every part gets a cell.
  const std::vector<Vec3> x(100, Vec3(0.5, 0.5, 0.5));
  const std::vector<double> w(x.size(), 1.0);
  const Bisection b = Bisection::build(x.data(), w.data(), x.size(), 4, SerialReduction());
  EXPECT_EQ(b.parts(), 4);
  const Bisection none = Bisection::build(nullptr, nullptr, 0, 3, SerialReduction());
  EXPECT_EQ(none.parts(), 3);
  EXPECT_GE(none.owner(Vec3(1, 2, 3)), 0);
  EXPECT_THROW(Bisection::build(x.data(), w.data(), x.size(), 0, SerialReduction()),
               std::invalid_argument);
}

TEST(ExchangePlan, LeavingAndGhostListsMatchTheCellsByBruteForce) {
  const auto x = random_points(3000, 8, Vec3(1.0, 1.0, 1.0));
  ParticleStore p;
  for (std::size_t i = 0; i < x.size(); ++i) {
    NewParticle q;
    q.position = x[i];
    q.radius_m = 0.005 + 0.01 * double(i % 3);
    q.density_kg_per_m3 = 3300.0;
    p.add(q);
  }
  const std::vector<double> w(x.size(), 1.0);
  const Bisection cells = Bisection::build(x.data(), w.data(), x.size(), 4, SerialReduction());
  const int self = 2;
  const auto leaving = leaving_particles(p, p.size(), cells, self);
  ASSERT_EQ(leaving.size(), 4u);
  EXPECT_TRUE(leaving[self].empty());
  std::size_t left = 0;
  for (int r = 0; r < 4; ++r) {
    std::vector<Index> expected;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (r != self && cells.boxes()[r].contains(p.x[i])) expected.push_back(Index(i));
    EXPECT_EQ(leaving[r], expected) << "rank " << r;
    left += expected.size();
  }
  EXPECT_GT(left, 0u);
  // Ghosts, from the particles this rank keeps: moved to the front as a rebuild would.
  std::vector<Index> keep;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (cells.owner(p.x[i]) == self) keep.push_back(Index(i));
  p.permute(keep);
  const double beyond = 0.025 + 0.004;  // largest radius + skin
  const auto ghosts = ghost_lists(p, p.size(), cells, self, beyond);
  std::size_t sent = 0;
  for (int r = 0; r < 4; ++r) {
    std::vector<Index> expected;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (r != self && cells.boxes()[r].distance(p.x[i]) <= p.radius[i] + beyond)
        expected.push_back(Index(i));
    EXPECT_EQ(ghosts[r], expected) << "rank " << r;
    sent += expected.size();
  }
  EXPECT_GT(sent, 0u);
  EXPECT_LT(sent, p.size());  // only the particles near the cell faces
}
