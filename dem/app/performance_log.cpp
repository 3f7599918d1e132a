#include "dem/app/performance_log.hpp"

#include <fmt/format.h>

#include <ctime>
#include <sstream>

#include "dem/io/atomic_file.hpp"

#include "dem/instruments/csv_output.hpp"

namespace burden::app {

namespace {
constexpr const char* kHeader = "time_s,steps,particles,particle_steps,wall_s,cpu_s,neighbor_builds";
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
  std::string kept, line;
  if (std::getline(in, line)) kept = line + '\n';  // the header
  while (std::getline(in, line)) {
    const auto a = line.find(','), b = line.find(',', a + 1);  // time_s, steps, ...
    if (a == std::string::npos || b == std::string::npos) continue;
    if (std::stoull(line.substr(a + 1, b - a - 1)) <= step) kept += line + '\n';
  }
  if (kept.empty()) kept = std::string(kHeader) + '\n';
  dem::write_file_atomic(file.string(), kept);
  out_.open(file, std::ios::app);
  if (!out_)
    throw dem::WriteError(fmt::format("{}: cannot open for appending", file.string()));
}

void PerformanceLog::after_step(const dem::Simulation& sim, double particle_steps,
                                double wall_s) {
  if (wall_s < next_wall_s_) return;
  row(sim, particle_steps, wall_s);
  next_wall_s_ = wall_s + interval_s_;
}

void PerformanceLog::finish(const dem::Simulation& sim, double particle_steps, double wall_s) {
  row(sim, particle_steps, wall_s);
}

double PerformanceLog::cpu_s() const { return cpu_offset_s_ + process_cpu_seconds(); }

void PerformanceLog::row(const dem::Simulation& sim, double particle_steps, double wall_s) {
  out_ << dem::csv_number(sim.time()) << ',' << sim.step_count() << ',' << sim.particles().size()
       << ',' << dem::csv_number(particle_steps) << ',' << dem::csv_number(wall_s) << ','
       << dem::csv_number(cpu_s()) << ',' << sim.neighbors().builds() << '\n';
  out_.flush();
}

}  // namespace burden::app
