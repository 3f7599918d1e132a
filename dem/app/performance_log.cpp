#include "dem/app/performance_log.hpp"

#include <fmt/format.h>

#include <ctime>
#include <sstream>
#include <string>
#include <vector>

#include "dem/io/atomic_file.hpp"

#include "dem/instruments/csv_output.hpp"

namespace burden::app {

namespace {
// Then the wall seconds by stage (dem/simulation/stage_times.hpp), cumulative like wall_s.
constexpr const char* kHeader =
    "time_s,steps,particles,particle_steps,wall_s,cpu_s,neighbor_builds,wall_feed_s,"
    "wall_integrate_s,wall_neighbor_s,wall_forces_s,wall_instruments_s,wall_output_s,wall_comm_s";
constexpr int kFirstStageColumn = 7;

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) out.push_back(cell);
  return out;
}
}  // namespace

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

PerformanceLog::PerformanceLog(const std::filesystem::path& case_root, double start_time_s,
                               double interval_s)
    : out_(dem::open_csv(dem::instrument_output_dir(case_root, "performance", start_time_s),
                         "performance.csv", kHeader)),
      interval_s_(interval_s) {}

PerformanceLog::PerformanceLog(const std::filesystem::path& case_root, double start_time_s,
                               double interval_s, std::uint64_t step, double cpu_s)
    : interval_s_(interval_s), cpu_offset_s_(cpu_s) {
  const std::filesystem::path file =
      dem::instrument_output_dir(case_root, "performance", start_time_s) / "performance.csv";
  std::istringstream in(std::filesystem::exists(file) ? dem::read_file_bytes(file.string())
                                                      : std::string());
  std::string kept = std::string(kHeader) + '\n', header, line;
  std::getline(in, header);
  // A log of an older version (another header) is not continued: its rows are dropped.
  const std::size_t columns = split_csv_line(kHeader).size();
  while (header == kHeader && std::getline(in, line)) {
    const std::vector<std::string> cells = split_csv_line(line);
    if (cells.size() != columns) continue;
    if (std::stoull(cells[1]) > step) continue;  // steps
    kept += line + '\n';
    for (int s = 0; s < static_cast<int>(dem::Stage::count); ++s)
      restored_stage_s_[s] = std::stod(cells[kFirstStageColumn + s]);
  }
  dem::write_file_atomic(file.string(), kept);
  out_.open(file, std::ios::app);
  if (!out_)
    throw dem::WriteError(fmt::format("{}: cannot open for appending", file.string()));
}

void PerformanceLog::after_step(const dem::Simulation& sim, double particle_steps,
                                std::size_t particles, double wall_s) {
  if (wall_s < next_wall_s_) return;
  row(sim, particle_steps, particles, wall_s);
  next_wall_s_ = wall_s + interval_s_;
}

void PerformanceLog::finish(const dem::Simulation& sim, double particle_steps,
                            std::size_t particles, double wall_s) {
  row(sim, particle_steps, particles, wall_s);
}

double PerformanceLog::cpu_s() const { return cpu_offset_s_ + process_cpu_seconds(); }

void PerformanceLog::restore_stage_times(dem::StageTimes& times) const {
  for (int s = 0; s < static_cast<int>(dem::Stage::count); ++s)
    times.set_seconds(static_cast<dem::Stage>(s), restored_stage_s_[s]);
}

void PerformanceLog::row(const dem::Simulation& sim, double particle_steps,
                         std::size_t particles, double wall_s) {
  out_ << dem::csv_number(sim.time()) << ',' << sim.step_count() << ',' << particles
       << ',' << dem::csv_number(particle_steps) << ',' << dem::csv_number(wall_s) << ','
       << dem::csv_number(cpu_s()) << ',' << sim.neighbors().builds();
  for (int s = 0; s < static_cast<int>(dem::Stage::count); ++s)
    out_ << ',' << dem::csv_number(sim.stage_times().seconds(static_cast<dem::Stage>(s)));
  out_ << '\n';
  out_.flush();
}

}  // namespace burden::app
