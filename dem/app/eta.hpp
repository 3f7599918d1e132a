#pragma once
// The time a run has left, for its progress line. The cost model: the wall time of a step is
// a + b N (N particles in the system), a and b fitted to the last ~20 s of wall time. The
// particle count is projected to the end time from the run's own counters: particles arrive
// at the recent insertion rate until the case's total is inserted; once the first particles
// have left (stock line, domain box), they leave first-in first-out after the residence time
// the counts imply, so N levels off at (insertion rate x residence time). Until particles
// leave at half the rate they arrive, N keeps growing at the difference of the two rates —
// unless the case has sinks: then the particles will leave, only nobody knows when yet. Having
// waited τ since the first insertion without a departure, the residence time is at least τ,
// and the estimate takes 2τ (the median of a wait seen to last τ so far, Gott's rule): on a
// rig-like feed the time left comes within 30 % from a third to two thirds of the filling,
// within a factor 2 just before the first departure (tests/dem/test_eta.cpp), where growth to
// the end over-estimated the full rig run 2.3x for its first minutes. Once the stream's head
// reaches a sink (departures beyond a few strays, before the outflow is established), the
// wait itself is taken as the residence time. The progress line then also shows the range:
// departures starting now (residence τ) to none before the end.
// Extrapolating simulated time per wall time instead under-estimates a run that is still
// filling by a factor of several.
#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace burden::app {

/// One progress sample: times, and the run's counters at that time.
struct ProgressSample {
  double wall_s = 0.0;
  double sim_s = 0.0;
  double steps = 0.0;
  double particle_steps = 0.0;  // Σ over the steps of the particles in the system
  double inserted = 0.0;
  double deleted = 0.0;
};

/// What the projection has learned of the feed, kept across a restart (the checkpoint holds
/// it): without it, a restarted run would take the particles it holds as inserted at the
/// restart, and the residence time as the time since (an ETA of seconds for a run with a
/// quarter of an hour left).
struct EtaHistory {
  double first_inserting_s = -1.0;                   // simulated s; < 0: nothing inserted yet
  std::vector<std::pair<double, double>> inserted;  // (simulated s, inserted count)
};

class EtaEstimator {
 public:
  /// expected_inserted: the particles the case inserts in all (0: unknown, no limit);
  /// has_sinks: the case removes particles (stock line, domain box), so they will leave.
  EtaEstimator(double end_time_s, double expected_inserted, double window_s = 20.0,
               bool has_sinks = false);
  void add(const ProgressSample& s);
  /// The feed seen so far, for a checkpoint; resume() gives it to a restarted run's estimator
  /// before its first sample.
  EtaHistory history() const;
  void resume(const EtaHistory& h);
  /// Wall seconds left (infinity until two samples with progress exist).
  double eta_s() const;
  /// While a case with sinks is still filling (no outflow yet): the wall seconds left if
  /// particles began to leave now, and if none left before the end. Null otherwise.
  std::optional<std::pair<double, double>> eta_range_s() const;
  /// Projected particles in the system at simulated time t >= the last sample's.
  double projected_particles(double t_s) const;
  /// Fitted wall seconds per step (a) and per particle-step (b).
  double seconds_per_step() const { return a_; }
  double seconds_per_particle_step() const { return b_; }

 private:
  void fit_cost();
  void fit_flow();
  /// Projected count with the residence time taken as `residence_s` (< 0: nobody leaves).
  double projected_with(double t_s, double residence_s) const;
  /// Wall seconds left for a residence time (see projected_with).
  double eta_with(double residence_s) const;
  /// The residence time the estimate takes now: from the counts once the outflow is
  /// established, else the guess while a case with sinks fills (see the header), else < 0.
  double residence_now_s() const;
  /// Simulated seconds since the first insertion while the outflow is not established; < 0
  /// once it is, when the case has no sinks, or when nothing was inserted.
  double filling_for_s() const;

  double end_s_, expected_inserted_, window_s_;
  bool has_sinks_;
  std::deque<ProgressSample> window_;
  ProgressSample first_inserting_{};  // the first sample with particles inserted
  bool inserting_seen_ = false;
  double a_ = 0.0, b_ = 0.0;            // cost model
  double rate_in_ = 0.0;                // particles per simulated second, recent
  double rate_out_ = 0.0;               // particles leaving per simulated second, recent
  double residence_s_ = -1.0;           // < 0: no particle has left yet
  double dt_ = 0.0;                     // simulated seconds per step, recent
  std::vector<std::pair<double, double>> inserted_history_;  // (simulated s, inserted)

  /// Inserted count at simulated time t: recorded up to the last sample, projected after.
  double inserted_at(double t_s) const;
};

/// "42 s", "3 min 05 s", "2 h 10 min", "more than 100 days".
std::string format_duration(double seconds);

}  // namespace burden::app
