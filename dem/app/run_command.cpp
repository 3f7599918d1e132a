// `burden run`: validate, prepare and lock the run folder, then the time loop with snapshots,
// summary, checkpoints, progress, stop signals, and the failures a run can meet (a file that
// cannot be written, memory running out), each with its status and exit code.
#include <fmt/format.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <new>

#include <omp.h>

#include "dem/app/assemble.hpp"
#include "dem/app/case_summary.hpp"
#include "dem/app/performance_log.hpp"
#include "dem/app/ranks.hpp"
#include "dem/parallel/domain_decomposition.hpp"
#include "dem/app/restart.hpp"
#include "dem/app/commands.hpp"
#include "dem/app/eta.hpp"
#include "dem/app/fatal_errors.hpp"
#include "dem/app/run_folder.hpp"
#include "dem/app/run_limits.hpp"
#include "dem/app/snapshots.hpp"
#include "dem/app/stop_signals.hpp"
#include "dem/io/atomic_file.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/io/json_summary.hpp"

namespace burden::app {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kProgressInterval_s = 2.0;  // wall time between progress lines
constexpr int kCheckpointsKept = 2;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Progress line and throughput; the ETA comes from EtaEstimator (cost a + b N per step, the
/// particle count projected from the insertion and removal so far).
class Progress {
 public:
  Progress(double end_time_s, double expected_particles, bool has_sinks)
      : end_(end_time_s), eta_(end_time_s, expected_particles, 20.0, has_sinks),
        start_(Clock::now()), last_(start_) {}
  /// Restart: the counts and the wall time go on from the stopped run's.
  void resume(const RunProgressState& r) {
    particle_steps_ = r.particle_steps;
    steps_ = r.steps;
    wall_offset_s_ = r.wall_s;
    eta_.resume(r.eta);
  }
  EtaHistory eta_history() const { return eta_.history(); }
  /// `steps` steps with `particles` particles in the system after each (with MPI ranks,
  /// over all ranks).
  void after_steps(std::size_t particles, std::uint64_t steps) {
    particle_steps_ += static_cast<double>(particles) * static_cast<double>(steps);
    steps_ += static_cast<double>(steps);
    particles_ = particles;
  }
  std::size_t particles() const { return particles_; }
  /// The particles the sinks took so far, over all ranks.
  void set_deleted(double deleted) { deleted_ = deleted; }
  void maybe_print(const AssembledCase& a) {
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_).count() < kProgressInterval_s) return;
    last_ = now;
    const Simulation& sim = *a.sim;
    // Inserted: every rank places the whole batch (the same count); deleted: over all ranks.
    eta_.add({wall_s(), sim.time(), steps_, particle_steps_,
              static_cast<double>(a.inserted_count()), deleted_});
    // While the stream has not reached a sink, the plateau is a guess: show its range too.
    const auto range = eta_.eta_range_s();
    const std::string filling =
        range ? fmt::format(" ({} to {}: still filling)", format_duration(range->first),
                            format_duration(range->second))
              : std::string();
    // On ranks, the balance (the max/mean work): the estimate the cuts follow and the
    // ranks' measured work over the last window, both over all ranks.
    std::string balance;
    if (const auto* d = dynamic_cast<const dem::parallel::DomainDecomposition*>(sim.domain()))
      balance = fmt::format(" | {} ranks, imbalance {:.2f} (measured {:.2f})", ranks().size(),
                            d->counters().last_imbalance, d->counters().measured_imbalance);
    spdlog::info("t = {:.4f} / {:.4f} s | {} particles | {:.3g} particle-steps/s | ETA {}{}{}",
                 sim.time(), end_, particles_, particle_steps_per_s(),
                 format_duration(eta_.eta_s()), filling, balance);
  }
  double wall_s() const { return wall_offset_s_ + seconds_since(start_); }
  double particle_steps() const { return particle_steps_; }
  double steps() const { return steps_; }
  double particle_steps_per_s() const {
    const double w = wall_s();
    return w > 0 ? particle_steps_ / w : 0.0;
  }

 private:
  double end_;
  EtaEstimator eta_;
  double deleted_ = 0.0;
  Clock::time_point start_, last_;
  double particle_steps_ = 0.0, steps_ = 0.0;
  std::size_t particles_ = 0;
  double wall_offset_s_ = 0.0;
};

void fill_summary(RunSummary& s, AssembledCase& a, const Progress& progress,
                  const std::string& status, std::size_t snapshots,
                  const nlohmann::json& charging_pieces = nullptr) {
  fill_case_summary(s, a, status, charging_pieces);
  s.set("wall_time_s", progress.wall_s());
  // (The progress counts every rank's particles already.)
  s.set("particle_steps", progress.particle_steps());
  s.set("particle_steps_per_s",
        progress.wall_s() > 0 ? progress.particle_steps() / progress.wall_s() : 0.0);
  s.set("snapshots", snapshots);
  // How the threads waited (dem/app/wait_policy.hpp): a slow run on a busy machine starts here.
  const char* policy = std::getenv("OMP_WAIT_POLICY");
  const char* spins = std::getenv("GOMP_SPINCOUNT");
  const char* choice = std::getenv("BURDEN_SPIN_CHOICE");
  s.set("openmp", {{"threads", omp_get_max_threads()},
                   {"wait_policy", policy ? policy : "runtime default"},
                   {"spin_count", spins ? spins : "runtime default"},
                   {"spin_choice", choice ? choice : "set by the user"}});
  if (ranks().root()) s.save();  // the root writes the run folder
}

/// Where the wall time went, as LIGGGHTS' end-of-run breakdown: seconds and share by stage.
void log_stage_times(const dem::StageTimes& t, double wall_s) {
  std::string line;
  double sum = 0.0;
  for (int k = 0; k < static_cast<int>(dem::Stage::count); ++k) {
    const double s = t.seconds(static_cast<dem::Stage>(k));
    sum += s;
    line += fmt::format("{}{} {:.1f} s ({:.1f} %)", k ? ", " : "", dem::kStageNames[k], s,
                        wall_s > 0 ? 100.0 * s / wall_s : 0.0);
  }
  spdlog::info("wall time by stage: {}; other {:.1f} s", line, std::max(0.0, wall_s - sum));
}

/// Everything the run depends on at an exact restart point (at_exact_restart_point): the
/// simulation, the case's states and where the outputs stand. Changes nothing in the run.
/// `scheduled`: the checkpoint counts for the schedule (not one at a stop or at the end).
struct CheckpointContext {
  const Progress& progress;
  const Snapshots& snapshots;
  const CheckpointSchedule& schedule;
  const PerformanceLog* performance;  // the root's (none on the other ranks)
  double next_write_s;
  double performance_start_s;
};

Checkpoint make_checkpoint(AssembledCase& a, const CheckpointContext& ctx, bool scheduled) {
  // On several ranks the checkpoint is made whole on the root (collective), as one process's.
  Checkpoint c = gather_checkpoint(*a.sim, capture_simulation(*a.sim));
  RunProgressState r;
  r.particle_steps = ctx.progress.particle_steps();
  r.steps = ctx.progress.steps();
  r.wall_s = ctx.progress.wall_s();
  r.eta = ctx.progress.eta_history();
  r.cpu_s = ctx.performance ? ctx.performance->cpu_s() : 0.0;
  r.next_write_s = ctx.next_write_s;
  r.performance_start_s = ctx.performance_start_s;
  r.schedule_last_step = scheduled ? c.step_count : ctx.schedule.last_step();
  r.schedule_last_time_s = scheduled ? c.time_s : ctx.schedule.last_time_s();
  r.particle_snapshots = ctx.snapshots.particle_entries();
  r.wall_snapshots = ctx.snapshots.wall_entries();
  save_run_state(a, r, c);
  return c;
}

void warn_unassembled_sections(const CaseFile& cf) {
  for (const char* s : {"chute", "coupling"})
    if (cf.table.contains(s))
      spdlog::warn("{}: section [{}] is not used by this version of `burden run` yet",
                   cf.file.string(), s);
}

/// burden.log in the run folder, flushed line by line (a killed run keeps its log); removed
/// from the logger when the run ends.
class RunLog {
 public:
  /// `append`: a restart goes on in the stopped run's log.
  explicit RunLog(const fs::path& file, bool append = false)
      : sink_(std::make_shared<spdlog::sinks::basic_file_sink_mt>(file.string(), !append)) {
    spdlog::default_logger()->sinks().push_back(sink_);
    spdlog::default_logger()->flush_on(spdlog::level::info);
  }
  ~RunLog() {
    auto& sinks = spdlog::default_logger()->sinks();
    sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
    sink_->flush();
  }

 private:
  std::shared_ptr<spdlog::sinks::basic_file_sink_mt> sink_;
};

/// The cap on the particles in the system while running: what the memory allows at the
/// estimate per particle. A run past it stops with status "failed" before std::bad_alloc.
void check_capacity(const Simulation& sim, double capacity, double memory_bytes) {
  const double n = static_cast<double>(sim.particles().size());
  if (n <= capacity) return;
  throw OutOfMemoryError(fmt::format(
      "{:.0f} particles in the system at t = {:.4g} s, more than the {:.3g} that {} of memory "
      "holds at ~{:.0f} B each; check the sizes, the feed rate and the sinks",
      n, sim.time(), capacity, format_bytes(memory_bytes), kBytesPerParticleEstimate));
}

/// The instruments write their CSVs at the end; the case was validated long before, so a
/// failure there is a failed write, not bad input.
nlohmann::json finish_instruments(AssembledCase& a, const fs::path& root) {
  if (!a.charging) return nlohmann::json();
  try {
    return a.charging->finish(root);
  } catch (const InputError& e) {
    throw WriteError(e.what());
  }
}

/// A run that cannot go on: the reason in the log and in summary.json (status "failed"). On a
/// full disk the atomic rewrite may find no room for its temporary; the summary is then
/// overwritten in place (its own blocks are freed first). The last good snapshots, CSVs and
/// checkpoints stay as they are.
int record_failure(AssembledCase& a, RunSummary& summary, const Progress& progress,
                   std::size_t snapshots, const std::string& reason, int exit_code) {
  spdlog::error("run failed: {}", reason);
  summary.set("error", reason);
  summary.set("exit_code", exit_code);
  if (ranks().many()) {
    // One rank failing cannot wait for the others' totals (main() ends the job): the root says
    // why in summary.json as it stands.
    if (ranks().root()) {
      summary.set("status", "failed");
      try {
        write_json_atomic(summary.path(), summary.data());
      } catch (const WriteError& e) {
        spdlog::critical("summary.json not updated: {}", e.what());
      }
    }
    spdlog::default_logger()->flush();
    return exit_code;
  }
  try {
    fill_summary(summary, a, progress, "failed", snapshots);
  } catch (const WriteError&) {
    try {
      overwrite_file(summary.path(), summary.data().dump(2) + "\n");
    } catch (const WriteError& e) {
      spdlog::critical("summary.json not updated: {}", e.what());
    }
  } catch (const std::bad_alloc&) {
    spdlog::critical("summary.json not updated: out of memory");
  }
  spdlog::default_logger()->flush();
  return exit_code;
}

/// Steps and wall time a stopped run may go on for to reach an exact restart point (the next
/// neighbor-list rebuild: normally within a few dozen steps) before it stops without one.
constexpr int kMaxStepsToRestartPoint = 20000;
/// The most steps one Simulation::advance() call runs (a batch also ends at every rebuild and
/// wherever a hook, a write or the end is due): progress, the performance log and a stop
/// signal are seen within this many steps.
constexpr std::uint64_t kMaxStepsPerAdvance = 64;
constexpr double kMaxWaitForRestartPoint_s = 10.0;

/// The time loop and its outputs, from step 0 or (with `resume`) from a restored checkpoint.
/// Returns the exit code; a write failure or running out of memory ends in status "failed"
/// with the reason in summary.json.
/// `folder`: the run folder, on the root rank only (nullptr on the others, which write nothing
/// and pass the root's path in `root`).
int run_loop(AssembledCase& a, RunFolder* folder, const fs::path& root,
             const RunProgressState* resume) {
  Simulation& sim = *a.sim;
  const RunSettings& run = a.cf.run;
  const double end_time_s = a.end_time_s();
  const double memory_bytes = usable_memory_bytes();
  const double capacity = particle_capacity(memory_bytes);

  RunSummary summary((root / "summary.json").string());
  Progress progress(end_time_s, a.expected_particles(), a.sim->has_sinks());
  if (resume) progress.resume(*resume);
  std::size_t snapshot_count = 0;
  const FailureHook hook([&](const std::string& reason, int code) {
    record_failure(a, summary, progress, snapshot_count, reason, code);
  });
  try {
    Snapshots snapshots(root / "VTK", a);
    CheckpointSchedule checkpoints((root / "checkpoints").string(), run.checkpoint_every_steps,
                                   run.checkpoint_interval_s, kCheckpointsKept);
    const bool checkpointing = run.checkpoint_every_steps > 0 || run.checkpoint_interval_s > 0;
    const double performance_start_s = resume ? resume->performance_start_s : sim.time();
    // The root's log (the other ranks write nothing).
    std::unique_ptr<PerformanceLog> performance =
        !ranks().root() ? nullptr
        : resume ? std::make_unique<PerformanceLog>(root, performance_start_s, kProgressInterval_s,
                                                    sim.step_count(), resume->cpu_s)
                 : std::make_unique<PerformanceLog>(root, performance_start_s, kProgressInterval_s);
    double next_write_s = run.write_interval_s > 0 ? run.write_interval_s : end_time_s;
    if (resume) {
      snapshots.restore(resume->particle_snapshots, resume->wall_snapshots);
      checkpoints.restore(resume->schedule_last_step, resume->schedule_last_time_s);
      next_write_s = resume->next_write_s;
      if (performance) performance->restore_stage_times(sim.stage_times());
      spdlog::info("continuing {} from t = {} s (step {}) to t = {} s", a.cf.file.string(),
                   sim.time(), sim.step_count(), end_time_s);
    } else {
      spdlog::info("running {} to t = {} s", a.cf.file.string(), end_time_s);
      snapshots.write(sim);
    }
    snapshot_count = snapshots.count();
    fill_summary(summary, a, progress, "running", snapshot_count);
    const auto checkpoint = [&](bool scheduled) {
      const CheckpointContext ctx{progress, snapshots, checkpoints, performance.get(),
                                  next_write_s, performance_start_s};
      const Checkpoint c = make_checkpoint(a, ctx, scheduled);
      if (ranks().root()) return checkpoints.write(c, scheduled);
      if (scheduled) checkpoints.restore(c.step_count, c.time_s);  // the same schedule
      return std::string();
    };
    bool written_now = true;
    // A restored run stands at an exact restart point.
    bool at_restart_point = resume != nullptr;
    bool stop_at_restart_point = false;
    int steps_after_signal = 0;
    Clock::time_point signal_at;
    bool stop_on_ranks = false;
    // Stop within half a step of the end time (t accumulates dt, so compare with a margin).
    while (true) {
      if (sim.initialised() && sim.time() + 0.5 * sim.time_step() >= end_time_s) break;
      // On several ranks a stop is decided together, after every advance (without checkpoints
      // there is no restart point to run on to).
      if (ranks().many() && stop_on_ranks) break;
      if (!ranks().many() && StopSignals::received()) {
        // Checkpoints restart exactly only where the neighbor list was just rebuilt
        // (docs/restart.md): run on to the next such step, within bounds.
        if (at_restart_point) {
          stop_at_restart_point = true;
          break;
        }
        if (steps_after_signal == 0) {
          signal_at = Clock::now();
          spdlog::info("{}: stopping at the next neighbor-list rebuild (an exact restart point)",
                       StopSignals::name(StopSignals::received()));
        }
        if (steps_after_signal >= kMaxStepsToRestartPoint ||
            seconds_since(signal_at) > kMaxWaitForRestartPoint_s) {
          spdlog::warn("no neighbor-list rebuild within {} steps: stopping without a checkpoint; "
                       "a restart continues from the last one ({})",
                       steps_after_signal, CheckpointSchedule::latest((root / "checkpoints").string()));
          break;
        }
        ++steps_after_signal;
      }
      const std::size_t builds_before = sim.neighbors().builds();
      // Steps in one go where nothing below acts before the last of them (the hooks, the next
      // write and the end time allow it); one at a time while stopping.
      const std::uint64_t most =
          StopSignals::received()
              ? 1
              : std::min({kMaxStepsPerAdvance, sim.steps_to_reach(end_time_s),
                          sim.steps_to_reach(next_write_s)});
      const Simulation::Advanced advanced = sim.advance(most);
      // A batch ends with its only rebuild, if any.
      at_restart_point = at_exact_restart_point(sim, builds_before);
      check_capacity(sim, capacity, memory_bytes);
      a.peak_particles = std::max({a.peak_particles, advanced.particles, sim.particles().size()});
      // The particles over all ranks, whether any rank was told to stop, and whether every
      // rank stands at a restart point (a checkpoint is collective: all must agree): one
      // reduction per advance (a batch of steps).
      // The ETA's deleted particles too: each rank's sinks take their own.
      std::vector<double> counts{static_cast<double>(advanced.particles),
                                 static_cast<double>(sim.particles().size()),
                                 StopSignals::received() ? 1.0 : 0.0, at_restart_point ? 1.0 : 0.0,
                                 static_cast<double>(a.deleted_count())};
      if (ranks().many()) ranks().sum(counts);
      stop_on_ranks = counts[2] > 0;
      at_restart_point = counts[3] == static_cast<double>(ranks().size());
      progress.set_deleted(counts[4]);
      progress.after_steps(static_cast<std::size_t>(counts[0]), advanced.steps - 1);
      progress.after_steps(static_cast<std::size_t>(counts[1]), 1);
      if (performance)
        performance->after_step(sim, progress.particle_steps(), progress.particles(),
                                progress.wall_s());
      if (folder) folder->commit();  // the new run has started: an earlier run's outputs can go
      written_now = false;
      if (sim.time() + 0.5 * sim.time_step() >= next_write_s) {
        snapshots.write(sim);
        snapshot_count = snapshots.count();
        fill_summary(summary, a, progress, "running", snapshot_count);
        written_now = true;
        while (next_write_s <= sim.time() + 0.5 * sim.time_step())
          next_write_s += run.write_interval_s > 0 ? run.write_interval_s : end_time_s;
      }
      // A due checkpoint waits for the next exact restart point.
      if (checkpointing && at_restart_point && checkpoints.due(sim.time(), sim.step_count()))
        spdlog::debug("checkpoint {}", checkpoint(true));
      if (ranks().root()) progress.maybe_print(a);
      sim.stage_times().mark(dem::Stage::output);  // from the end of the step to here
    }
    const int signal =
        ranks().many() ? static_cast<int>(ranks().max(StopSignals::received())) : StopSignals::received();
    if (performance)
      performance->finish(sim, progress.particle_steps(), progress.particles(), progress.wall_s());
    // Before the sinks are flushed below: the checkpoint holds the run as it goes on.
    if (stop_at_restart_point || (checkpointing && !signal && at_restart_point)) {
      spdlog::info("checkpoint written: {}", checkpoint(false));
    } else if (checkpointing && !signal) {
      spdlog::info("no checkpoint at the end (the last step did not rebuild the neighbor list); "
                   "a restart with a later end time continues from {}",
                   CheckpointSchedule::latest((root / "checkpoints").string()));
    }
    sim.flush_sinks();  // sinks act at rebuilds: book what passed them since the last one
    if (!written_now) snapshots.write(sim);
    snapshot_count = snapshots.count();
    // The instruments' CSVs are written whether the run completed or was interrupted: what was
    // measured so far is kept.
    // Collective on ranks (the sinks' records and the particles gather to the root, which
    // alone writes).
    const nlohmann::json pieces = finish_instruments(a, root);
    if (signal) summary.set("stop_signal", StopSignals::name(signal));
    fill_summary(summary, a, progress, signal ? "interrupted" : "completed", snapshot_count,
                 pieces);
    spdlog::info("{} at t = {:.4f} s after {} steps, {} particles, {:.3g} particle-steps/s; "
                 "summary: {}",
                 signal ? "interrupted (" + StopSignals::name(signal) + ")" : "done", sim.time(),
                 sim.step_count(), summary.data()["particles"]["in_system"].get<std::uint64_t>(),
                 summary.data()["particle_steps_per_s"].get<double>(), summary.path());
    log_stage_times(sim.stage_times(), progress.wall_s());
    return signal ? StopSignals::exit_code(signal) : kExitOk;
  } catch (const WriteError& e) {
    return record_failure(a, summary, progress, snapshot_count, e.what(), kExitWriteFailed);
  } catch (const fs::filesystem_error& e) {
    return record_failure(a, summary, progress, snapshot_count,
                          fmt::format("{}: {}", e.path1().string(), e.code().message()),
                          kExitWriteFailed);
  } catch (const OutOfMemoryError& e) {
    return record_failure(a, summary, progress, snapshot_count, e.what(), kExitOutOfMemory);
  } catch (const std::bad_alloc&) {
    return record_failure(a, summary, progress, snapshot_count,
                          fmt::format("out of memory with {} particles at t = {:.4g} s",
                                      sim.particles().size(), sim.time()),
                          kExitOutOfMemory);
  }
}

}  // namespace

int run_command(const RunOptions& o) {
  StopSignals signals;
  // Everything is validated on the source case before the run folder is touched: a refused
  // input leaves --out (and an earlier run in it) as it was.
  auto a = std::make_unique<AssembledCase>(assemble_case(o.case_path, o.overrides));
  check_particles_fit(*a, usable_memory_bytes());
  check_steps(*a);
  decompose_for_ranks(*a);  // what cannot run on several ranks is refused here
  const std::string case_name = case_file_path(o.case_path).parent_path().filename().string();
  if (!ranks().root()) {
    // The other ranks run the source case's assembly (the root's copy is the same case) and
    // write nothing.
    a->case_name = case_name;
    return run_loop(*a, nullptr, fs::path(o.out_dir), nullptr);
  }
  RunFolder folder(o.case_path, o.out_dir, o.force);
  if (!o.out_dir.empty()) {
    a.reset();  // one case in memory at a time
    a = std::make_unique<AssembledCase>(assemble_case(folder.case_path(), o.overrides));
    spdlog::info("case copied to {}", o.out_dir);
  }
  a->case_name = case_name;
  decompose_for_ranks(*a);
  RunLog log(folder.root() / "burden.log");
  warn_unassembled_sections(a->cf);
  return run_loop(*a, &folder, folder.root(), nullptr);
}

/// Refuses a restart that would only repeat what the run already did: its checkpoint, or the
/// end of the run (summary.json "completed"), at or past the end time.
void check_something_to_continue(const fs::path& root, const RestartPoint& point,
                                 double end_time_s) {
  const Checkpoint& c = point.checkpoint;
  double reached_s = c.time_s;
  std::string where = point.file;
  try {
    const nlohmann::json s = nlohmann::json::parse(read_file_bytes((root / "summary.json").string()));
    if (s.value("status", "") == "completed") {
      reached_s = std::max(reached_s, s.value("simulated_time_s", 0.0));
      where = (root / "summary.json").string() + " (completed)";
    }
  } catch (const std::exception&) {
    // No readable summary: the checkpoint alone says how far the run got.
  }
  if (reached_s + 0.5 * c.time_step_s >= end_time_s)
    throw InputError(fmt::format(
        "{}: the run reached t = {} s, its end time is {} s: nothing to continue; add --set "
        "simulation.end_time_s=T with a later T to run further",
        where, reached_s, end_time_s));
}

int restart_command(const RunOptions& o) {
  StopSignals signals;
  for (const std::string& set : o.overrides)
    if (!restart_may_override(set))
      throw InputError(fmt::format(
          "--set {}: a restart continues the run as it was set up; only simulation.end_time_s "
          "(run further) and simulation.threads may change. Start a new run with `burden run` "
          "to change anything else", set));
  RestartPoint point = find_restart_point(o.restart_dir);
  const Checkpoint& c = point.checkpoint;
  // The root opens the run folder (it refuses while another run writes there); every rank
  // reads the checkpoint and the folder's case.
  std::unique_ptr<RunFolder> folder =
      ranks().root() ? std::make_unique<RunFolder>(o.restart_dir, RunFolder::Resume{}) : nullptr;
  const fs::path root = folder ? folder->root() : fs::path(o.restart_dir);
  auto a = std::make_unique<AssembledCase>(assemble_for_restart(
      folder ? folder->case_path() : (root / "case.toml").string(), point, o.overrides));
  const RunProgressState progress = load_run_state(*a, c, point.file);
  check_something_to_continue(root, point, a->end_time_s());
  decompose_for_ranks(*a);
  if (ranks().many()) {
    spdlog::info("restarting on {} ranks: the cut and the skin levels are chosen anew, so the "
                 "run goes on to round-off, not bit for bit as it would have", ranks().size());
    restore_case_on_ranks(*a, c, point.file);
  } else {
    const int threads = saved_threads(c);
    if (threads > 0 && threads != omp_get_max_threads())
      spdlog::warn("the run went with {} thread{}, the restart with {}: it goes on, but not bit "
                   "for bit as the run would have (the force sums follow the thread count)",
                   threads, threads == 1 ? "" : "s", omp_get_max_threads());
    if (!restore_simulation(*a->sim, c, point.file))
      spdlog::warn("{}: not taken at a neighbor-list rebuild; the restart goes on, but not bit "
                   "for bit as the run would have", point.file);
  }
  check_capacity(*a->sim, particle_capacity(usable_memory_bytes()), usable_memory_bytes());
  if (!folder) return run_loop(*a, nullptr, root, &progress);
  prune_outputs_after(folder->root(), c.step_count);
  RunLog log(folder->root() / "burden.log", true);
  spdlog::info("restarting from {} (t = {} s, step {})", point.file, c.time_s, c.step_count);
  warn_unassembled_sections(a->cf);
  return run_loop(*a, folder.get(), folder->root(), &progress);
}

}  // namespace burden::app
