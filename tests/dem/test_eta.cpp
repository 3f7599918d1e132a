// The progress line's ETA on synthetic runs: the cost model a + b N per step, and the particle
// count projected while it still grows (no sink yet), levels off (first in, first out), or
// stays constant. Each synthetic run is stepped exactly, so the true time left is known.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <utility>

#include "dem/app/eta.hpp"

using namespace burden::app;

namespace {

/// A run of `steps` steps of dt; at step k, inserted(t) and deleted(t) particles; a step costs
/// a + b N of wall time. Feeds the estimator a sample every `every_s` of wall time up to
/// `until_s` of simulated time and returns its ETA there with the true time left.
struct Synthetic {
  double dt = 1e-3, end_s = 10.0, a = 0.0, b = 1e-6, every_s = 2.0;
  std::function<double(double)> inserted, deleted = [](double) { return 0.0; };

  /// Samples from simulated time from_s on only (a restarted run's estimator).
  std::pair<double, double> eta_at(EtaEstimator& eta, double until_s, double from_s = 0.0) const {
    double wall = 0.0, particle_steps = 0.0, next_sample = 0.0, eta_there = NAN;
    double wall_there = 0.0;
    const long long steps = std::llround(end_s / dt);
    for (long long k = 1; k <= steps; ++k) {
      const double t = k * dt;
      const double n = inserted(t) - deleted(t);
      wall += a + b * n;
      particle_steps += n;
      if (t >= from_s && t <= until_s + 0.5 * dt && wall >= next_sample) {
        eta.add({wall, t, double(k), particle_steps, inserted(t), deleted(t)});
        next_sample = wall + every_s;
        eta_there = eta.eta_s();
        wall_there = wall;
      }
    }
    return {eta_there, wall - wall_there};
  }
};

/// Fed at `rate` particles per second, each leaving `residence_s` after it came.
Synthetic first_in_first_out(double rate, double residence_s) {
  Synthetic run;
  run.inserted = [rate](double t) { return rate * t; };
  run.deleted = [rate, residence_s](double t) { return rate * std::max(0.0, t - residence_s); };
  return run;
}

}  // namespace

TEST(Eta, ConstantParticleCountIsExact) {
  Synthetic run;
  run.inserted = [](double) { return 20000.0; };
  EtaEstimator eta(run.end_s, 20000.0);
  const auto [estimate, truth] = run.eta_at(eta, 3.0);
  EXPECT_NEAR(estimate, truth, 0.01 * truth);
}

TEST(Eta, GrowingCountWithoutSinkIsProjected) {
  // A pour or a feed whose stream has not reached a sink yet: N = r t up to the end.
  Synthetic run;
  const double rate = 5000.0;  // particles per simulated second
  run.inserted = [rate](double t) { return rate * t; };
  EtaEstimator eta(run.end_s, rate * run.end_s);
  const auto [estimate, truth] = run.eta_at(eta, 2.0);
  EXPECT_NEAR(estimate, truth, 0.03 * truth);
  // What extrapolating simulated time per wall time would say, for comparison: the recent rate
  // is ~N(2 s)-particle steps, the rest of the run costs ~(N(2 s)+N(10 s))/2 on average.
  const double naive_fraction = (2.0 * rate) / (0.5 * (2.0 * rate + 10.0 * rate));
  EXPECT_LT(naive_fraction, 0.5);  // the old ETA was off by more than a factor of two here
}

TEST(Eta, CountLevelsOffOnceParticlesLeaveFirstInFirstOut) {
  // A charging run: fed at a constant rate, each particle leaves 1.5 s after it entered.
  const double rate = 4000.0, residence = 1.5;
  const Synthetic run = first_in_first_out(rate, residence);
  EtaEstimator eta(run.end_s, rate * run.end_s);
  const auto [estimate, truth] = run.eta_at(eta, 2.5);
  EXPECT_NEAR(estimate, truth, 0.03 * truth);
  EXPECT_NEAR(eta.projected_particles(8.0), rate * residence, 0.03 * rate * residence);
}

TEST(Eta, AFewEarlyStraysDoNotCapTheGrowth) {
  // Three particles bounce out of the domain at once; the stream reaches the stock line at 4 s.
  Synthetic run;
  const double rate = 4000.0, residence = 4.0;
  run.inserted = [rate](double t) { return rate * t; };
  run.deleted = [rate, residence](double t) {
    return (t > 0.2 ? 3.0 : 0.0) + rate * std::max(0.0, t - residence);
  };
  EtaEstimator eta(run.end_s, rate * run.end_s);
  const auto [estimate, truth] = run.eta_at(eta, 2.5);
  // Projected as still growing until the outflow is seen: over (the plateau cannot be known
  // yet), never under as a plateau taken from the strays would be.
  EXPECT_GE(estimate, 0.97 * truth);
  EXPECT_LE(estimate, 2.0 * truth);
}

TEST(Eta, FillingCaseWithSinksGuessesThePlateau) {
  // The rig: fed at a constant rate, each particle reaches the stock line 1.35 s after it
  // entered; seen from a third of the way into that to just before the first has left.
  // Growth to the end (no sink known) over-estimates the run 2-2.5x there; with the sinks
  // known, twice the wait so far is taken as the residence time, and the range brackets the
  // truth.
  Synthetic run;
  const double rate = 58000.0, residence = 1.35;
  run.end_s = 4.48;
  run.b = 2e-7;
  run.every_s = 0.2;
  run.inserted = [rate](double t) { return rate * t; };
  run.deleted = [rate, residence](double t) { return rate * std::max(0.0, t - residence); };
  // Seen at t, the guess 2t of the residence time is off by the factor 2t / 1.35 s: the time
  // left within 30 % for t up to ~2/3 of the residence, within a factor 2 just before the
  // first departure.
  for (const auto [seen_at, tolerance] : {std::pair{0.5, 0.3}, {0.9, 0.3}, {1.3, 1.0}}) {
    EtaEstimator eta(run.end_s, rate * run.end_s, 20.0, true);
    const auto [estimate, truth] = run.eta_at(eta, seen_at);
    EXPECT_NEAR(estimate, truth, tolerance * truth) << "at t = " << seen_at << " s";
    const auto range = eta.eta_range_s();
    ASSERT_TRUE(range.has_value());
    EXPECT_LT(range->first, truth);
    EXPECT_GT(range->second, truth);
    // Without sinks the count grows to the end: no range, and the estimate is that growth.
    EtaEstimator no_sinks(run.end_s, rate * run.end_s);
    const auto [growing, truth_again] = run.eta_at(no_sinks, seen_at);
    EXPECT_GT(growing, 1.5 * truth_again);
    EXPECT_GT(growing, estimate);
    EXPECT_FALSE(no_sinks.eta_range_s().has_value());
  }
}

TEST(Eta, StreamHeadReachingTheSinkEndsTheGuess) {
  // The stream spreads: its head lands 1.0 s after it was fed, its bulk 1.35 s. Between the
  // two the outflow is not established yet, but the wait is then the residence time, not half
  // of it.
  Synthetic run;
  const double rate = 58000.0;
  run.end_s = 4.48;
  run.b = 2e-7;
  run.every_s = 0.2;
  run.inserted = [rate](double t) { return rate * t; };
  // Departures ramp from the head (1.0 s) to the bulk (1.7 s): the residence spread evenly.
  run.deleted = [rate](double t) {
    const double s = std::clamp((t - 1.0) / 0.7, 0.0, 1.0);
    return rate * 0.7 * 0.5 * s * s + rate * std::max(0.0, t - 1.7);
  };
  EtaEstimator eta(run.end_s, rate * run.end_s, 20.0, true);
  const auto [estimate, truth] = run.eta_at(eta, 1.2);
  ASSERT_TRUE(eta.eta_range_s().has_value());  // still filling
  EXPECT_NEAR(estimate, truth, 0.3 * truth);
}

TEST(Eta, FeedThatStopsEmptiesTheSystem) {
  // The charging matrix ends the feed at 6 s; the last particles leave 1 s later.
  Synthetic run;
  const double rate = 3000.0, residence = 1.0, stop = 6.0;
  run.inserted = [=](double t) { return rate * std::min(t, stop); };
  run.deleted = [=](double t) { return rate * std::clamp(t - residence, 0.0, stop); };
  EtaEstimator eta(run.end_s, rate * stop);
  const auto [estimate, truth] = run.eta_at(eta, 3.0);
  EXPECT_NEAR(estimate, truth, 0.05 * truth);
  EXPECT_NEAR(eta.projected_particles(9.0), 0.0, 1.0);
}

TEST(Eta, PerStepOverheadIsFitted) {
  Synthetic run;
  run.a = 2e-4;  // walls, chute mesh: per step, whatever the particle count
  run.inserted = [](double t) { return 1000.0 + 3000.0 * t; };
  EtaEstimator eta(run.end_s, 0.0);
  const auto [estimate, truth] = run.eta_at(eta, 3.0);
  EXPECT_NEAR(eta.seconds_per_step(), run.a, 0.05 * run.a);
  EXPECT_NEAR(eta.seconds_per_particle_step(), run.b, 0.05 * run.b);
  EXPECT_NEAR(estimate, truth, 0.03 * truth);
}

TEST(Eta, DurationsStayReadable) {
  EXPECT_EQ(format_duration(42.0), "42 s");
  EXPECT_EQ(format_duration(185.0), "3 min 05 s");
  EXPECT_EQ(format_duration(7800.0), "2 h 10 min");
  // Rounded before the split: no "60" in the last place.
  EXPECT_EQ(format_duration(1559.7), "26 min 00 s");
  EXPECT_EQ(format_duration(59.6), "1 min 00 s");
  EXPECT_EQ(format_duration(7199.0), "2 h 00 min");
  EXPECT_EQ(format_duration(1e300), "more than 100 days");
  EXPECT_EQ(format_duration(NAN), "?");
}

TEST(Eta, ARestartedRunKeepsWhatTheFeedHistoryTaught) {
  // The rig's feed: stopped at 2.0 s (the outflow established at 1.5 s), restarted from the
  // checkpoint. A fresh estimator would take every particle in the system as inserted at the
  // restart and the residence time as the time since: the run just restarted would seem to
  // hold almost nothing to come.
  const double rate = 4000.0, residence = 1.5;
  const Synthetic run = first_in_first_out(rate, residence);
  EtaEstimator before(run.end_s, rate * run.end_s);
  run.eta_at(before, 2.0);
  EtaEstimator resumed(run.end_s, rate * run.end_s), fresh(run.end_s, rate * run.end_s);
  resumed.resume(before.history());
  const auto [estimate, truth] = run.eta_at(resumed, 2.6, 2.0);
  EXPECT_NEAR(estimate, truth, 0.03 * truth);
  const auto [fresh_estimate, fresh_truth] = run.eta_at(fresh, 2.6, 2.0);
  EXPECT_LT(fresh_estimate, 0.5 * fresh_truth);  // what the history is for
  // A checkpoint from before any insertion: nothing learned, nothing pretended.
  EtaEstimator empty(run.end_s, 0.0);
  EXPECT_LT(empty.history().first_inserting_s, 0.0);
  EXPECT_TRUE(empty.history().inserted.empty());
}
