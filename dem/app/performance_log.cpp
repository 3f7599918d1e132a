#include "dem/app/performance_log.hpp"

#include <ctime>

#include "dem/instruments/csv_output.hpp"

namespace burden::app {

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

PerformanceLog::PerformanceLog(const std::filesystem::path& case_root, double start_time_s,
                               double interval_s)
    : out_(dem::open_csv(dem::instrument_output_dir(case_root, "performance", start_time_s),
                         "performance.csv",
                         "time_s,steps,particles,particle_steps,wall_s,cpu_s,neighbor_builds")),
      interval_s_(interval_s) {}

void PerformanceLog::after_step(const dem::Simulation& sim, double particle_steps,
                                double wall_s) {
  if (wall_s < next_wall_s_) return;
  row(sim, particle_steps, wall_s);
  next_wall_s_ = wall_s + interval_s_;
}

void PerformanceLog::finish(const dem::Simulation& sim, double particle_steps, double wall_s) {
  row(sim, particle_steps, wall_s);
}

void PerformanceLog::row(const dem::Simulation& sim, double particle_steps, double wall_s) {
  out_ << dem::csv_number(sim.time()) << ',' << sim.step_count() << ',' << sim.particles().size()
       << ',' << dem::csv_number(particle_steps) << ',' << dem::csv_number(wall_s) << ','
       << dem::csv_number(process_cpu_seconds()) << ',' << sim.neighbors().builds() << '\n';
  out_.flush();
}

}  // namespace burden::app
