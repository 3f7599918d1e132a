#pragma once
// The run's own performance record, written as it goes (postProcessing/burden/performance/
// <start>/performance.csv): simulated time, steps, particles, particle-steps, wall and CPU
// seconds, neighbor-list builds and the wall seconds by stage (feed, integrate, neighbor,
// forces, instruments, output), one row every few seconds of wall time and one at the end.
// Particles over time for a long run, and the throughput of any window of it (the benchmark
// reads the window past the filling from it).
#include <array>
#include <filesystem>
#include <fstream>

#include "dem/simulation/simulation.hpp"

namespace burden::app {

class PerformanceLog {
 public:
  /// Opens the file under `case_root`; rows are written every `interval_s` of wall time.
  PerformanceLog(const std::filesystem::path& case_root, double start_time_s, double interval_s);
  /// Restart: goes on in the stopped run's file, without its rows after `step`; CPU seconds
  /// count on from `cpu_s` (the stopped run's), wall seconds come in already continued.
  PerformanceLog(const std::filesystem::path& case_root, double start_time_s, double interval_s,
                 std::uint64_t step, double cpu_s);
  /// After every step: particle_steps is Σ particles over the run's steps so far, and
  /// `particles` those in the system now (with MPI ranks both over all ranks).
  void after_step(const dem::Simulation& sim, double particle_steps, std::size_t particles,
                  double wall_s);
  /// The last row, whatever the interval.
  void finish(const dem::Simulation& sim, double particle_steps, std::size_t particles,
              double wall_s);
  /// CPU seconds of the run so far (continued over restarts).
  double cpu_s() const;
  /// Restart: the stopped run's wall seconds by stage at its last kept row (zeros if none).
  void restore_stage_times(dem::StageTimes& times) const;

 private:
  void row(const dem::Simulation& sim, double particle_steps, std::size_t particles,
           double wall_s);
  std::ofstream out_;
  double interval_s_;
  double cpu_offset_s_ = 0.0;
  double next_wall_s_ = 0.0;
  std::array<double, static_cast<int>(dem::Stage::count)> restored_stage_s_{};
};

/// CPU time of this process (all threads) [s].
double process_cpu_seconds();

}  // namespace burden::app
