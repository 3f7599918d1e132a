// `burden run`: the time loop with snapshots, summary, checkpoints, progress and Ctrl-C.
#include <fmt/format.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <deque>
#include <filesystem>

#include "dem/app/assemble.hpp"
#include "dem/app/case_summary.hpp"
#include "dem/app/commands.hpp"
#include "dem/app/snapshots.hpp"
#include "dem/app/version.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/io/json_summary.hpp"

namespace burden::app {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kProgressInterval_s = 2.0;   // wall time between progress lines
constexpr double kThroughputWindow_s = 20.0;  // wall time the ETA's throughput looks back
constexpr int kCheckpointsKept = 2;

volatile std::sig_atomic_t g_interrupted = 0;

extern "C" void on_sigint(int) {
  g_interrupted = 1;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C stops at once
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string format_duration(double s) {
  if (!std::isfinite(s)) return "?";
  if (s < 60) return fmt::format("{:.0f} s", s);
  if (s < 3600) return fmt::format("{:.0f} min {:02.0f} s", std::floor(s / 60), std::fmod(s, 60));
  return fmt::format("{:.0f} h {:02.0f} min", std::floor(s / 3600), std::fmod(s, 3600) / 60);
}

/// Progress and throughput: particle-steps per second overall, and the rate of simulated time
/// over the last kThroughputWindow_s of wall time for the ETA.
class Progress {
 public:
  explicit Progress(double end_time_s) : end_(end_time_s), start_(Clock::now()), last_(start_) {}
  void after_step(std::size_t particles) { particle_steps_ += static_cast<double>(particles); }
  void maybe_print(double sim_time_s, std::size_t particles) {
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_).count() < kProgressInterval_s) return;
    last_ = now;
    const double wall = seconds_since(start_);
    samples_.push_back({wall, sim_time_s});
    while (samples_.size() > 2 && wall - samples_.front().first > kThroughputWindow_s)
      samples_.pop_front();
    double eta = std::numeric_limits<double>::infinity();
    if (samples_.size() >= 2) {
      const double dw = samples_.back().first - samples_.front().first;
      const double dt = samples_.back().second - samples_.front().second;
      if (dt > 0) eta = (end_ - sim_time_s) * dw / dt;
    } else if (sim_time_s > 0) {
      eta = (end_ - sim_time_s) * wall / sim_time_s;
    }
    spdlog::info("t = {:.4f} / {:.4f} s | {} particles | {:.3g} particle-steps/s | ETA {}",
                 sim_time_s, end_, particles, particle_steps_per_s(), format_duration(eta));
  }
  double wall_s() const { return seconds_since(start_); }
  double particle_steps() const { return particle_steps_; }
  double particle_steps_per_s() const {
    const double w = wall_s();
    return w > 0 ? particle_steps_ / w : 0.0;
  }

 private:
  double end_;
  Clock::time_point start_, last_;
  double particle_steps_ = 0.0;
  std::deque<std::pair<double, double>> samples_;  // (wall s, simulated s)
};

void fill_summary(RunSummary& s, AssembledCase& a, const Progress& progress,
                  const std::string& status, std::size_t snapshots,
                  const nlohmann::json& charging_pieces = nullptr) {
  fill_case_summary(s, a, status, charging_pieces);
  s.set("wall_time_s", progress.wall_s());
  s.set("particle_steps", progress.particle_steps());
  s.set("particle_steps_per_s", progress.particle_steps_per_s());
  s.set("snapshots", snapshots);
  s.save();
}

Checkpoint make_checkpoint(AssembledCase& a) {
  Simulation& sim = *a.sim;
  sim.flush_sinks();  // what passed a sink since the last rebuild is booked and deleted
  // A list built for an older store generation (particles inserted or deleted since) cannot be
  // read by id; rebuilding carries the history over, as the next step would.
  if (sim.initialised() && sim.neighbors().needs_rebuild(sim.particles())) {
    sim.neighbors().build(sim.particles(), false);
    sim.walls().build_candidates(sim.particles(), sim.neighbors().skin());
  }
  Checkpoint c;
  c.time_s = sim.time();
  c.step_count = sim.step_count();
  c.particles = sim.particles();
  c.history = capture_history(sim.particles(), sim.neighbors());
  c.run_state["mass_kg.inserted"] = fmt::format("{:.17g}", a.inserted_mass_kg());
  c.run_state["mass_kg.deleted"] = fmt::format("{:.17g}", a.deleted_mass_kg());
  c.run_state["particles.inserted"] = std::to_string(a.inserted_count());
  return c;
}

void warn_unassembled_sections(const CaseFile& cf) {
  for (const char* s : {"chute", "coupling"})
    if (cf.table.contains(s))
      spdlog::warn("{}: section [{}] is not used by this version of `burden run` yet",
                   cf.file.string(), s);
}

}  // namespace

int run_command(const RunOptions& o) {
  std::string case_path = o.case_path;
  if (!o.out_dir.empty()) {
    case_path = prepare_output_folder(o.case_path, o.out_dir, o.force);
    spdlog::info("case copied to {}", o.out_dir);
  }
  AssembledCase a = assemble_case(case_path, o.overrides);
  a.case_name = case_file_path(o.case_path).parent_path().filename().string();
  const fs::path root = a.cf.directory;
  spdlog::default_logger()->sinks().push_back(
      std::make_shared<spdlog::sinks::basic_file_sink_mt>((root / "burden.log").string(), true));
  warn_unassembled_sections(a.cf);
  Simulation& sim = *a.sim;
  const RunSettings& run = a.cf.run;
  const double end_time_s = a.end_time_s();

  Snapshots snapshots(root / "VTK", a);
  RunSummary summary((root / "summary.json").string());
  CheckpointSchedule checkpoints((root / "checkpoints").string(), run.checkpoint_every_steps,
                                 run.checkpoint_interval_s, kCheckpointsKept);
  const bool checkpointing = run.checkpoint_every_steps > 0 || run.checkpoint_interval_s > 0;
  Progress progress(end_time_s);

  g_interrupted = 0;
  std::signal(SIGINT, on_sigint);
  spdlog::info("running {} to t = {} s", a.cf.file.string(), end_time_s);
  snapshots.write(sim);
  fill_summary(summary, a, progress, "running", snapshots.count());
  double next_write_s = run.write_interval_s > 0 ? run.write_interval_s : end_time_s;
  bool written_now = true;
  // Stop within half a step of the end time (t accumulates dt, so compare with a margin).
  while (!g_interrupted) {
    if (sim.initialised() && sim.time() + 0.5 * sim.time_step() >= end_time_s) break;
    sim.step();
    progress.after_step(sim.particles().size());
    written_now = false;
    if (sim.time() + 0.5 * sim.time_step() >= next_write_s) {
      snapshots.write(sim);
      fill_summary(summary, a, progress, "running", snapshots.count());
      written_now = true;
      while (next_write_s <= sim.time() + 0.5 * sim.time_step())
        next_write_s += run.write_interval_s > 0 ? run.write_interval_s : end_time_s;
    }
    if (checkpointing && checkpoints.due(sim.time(), sim.step_count()))
      spdlog::debug("checkpoint {}", checkpoints.write(make_checkpoint(a)));
    progress.maybe_print(sim.time(), sim.particles().size());
  }
  std::signal(SIGINT, SIG_DFL);
  const bool interrupted = g_interrupted != 0;
  sim.flush_sinks();  // sinks act at rebuilds: book what passed them since the last one
  if (!written_now) snapshots.write(sim);
  if (interrupted || checkpointing) {
    const std::string file = checkpoints.write(make_checkpoint(a));
    spdlog::info("checkpoint written: {}", file);
  }
  // The instruments' CSVs are written whether the run completed or was interrupted: what was
  // measured so far is kept.
  const nlohmann::json pieces = a.charging ? a.charging->finish(root) : nlohmann::json();
  fill_summary(summary, a, progress, interrupted ? "interrupted" : "completed", snapshots.count(),
               pieces);
  spdlog::info("{} at t = {:.4f} s after {} steps, {} particles, {:.3g} particle-steps/s; "
               "summary: {}",
               interrupted ? "interrupted" : "done", sim.time(), sim.step_count(),
               sim.particles().size(), progress.particle_steps_per_s(), summary.path());
  return interrupted ? kExitInterrupted : kExitOk;
}

}  // namespace burden::app
