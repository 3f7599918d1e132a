#pragma once
// `burden run --restart RUN_DIR` (docs/restart.md): what a checkpoint keeps of a run beyond
// the simulation — the pour / feeder, sinks and instruments, the snapshots listed, the progress
// counters and the checkpoint schedule —, the fingerprint that ties a checkpoint to its case,
// and the refusals of a checkpoint that cannot continue this run.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dem/app/assemble.hpp"
#include "dem/app/eta.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/io/vtk_writer.hpp"

namespace burden::app {

/// A checkpoint to restart from, and its file.
struct RestartPoint {
  std::string file;
  Checkpoint checkpoint;
};

/// Where a run's outputs and counters stood at a checkpoint.
struct RunProgressState {
  double particle_steps = 0.0;  // Σ particles over the steps so far
  double steps = 0.0;           // steps counted by the progress line
  double wall_s = 0.0, cpu_s = 0.0;
  double next_write_s = 0.0;    // simulated time of the next snapshot
  double performance_start_s = 0.0;  // the performance log's time folder
  std::uint64_t schedule_last_step = 0;  // the last scheduled checkpoint
  double schedule_last_time_s = 0.0;
  PvdCollection::Entries particle_snapshots, wall_snapshots;
  EtaHistory eta;  // the progress line's record of the feed (empty from an older checkpoint)

  /// Calls f on every number above, in the order the checkpoint keeps them.
  template <class F>
  void for_each_number(F&& f) {
    f(particle_steps);
    f(steps);
    f(wall_s);
    f(cpu_s);
    f(next_write_s);
    f(performance_start_s);
    f(schedule_last_step);
    f(schedule_last_time_s);
  }
};

/// Hash (FNV-1a, hex) of the case as it runs: the case-file table after every --set, without
/// the keys a restart may change (restart_may_override).
std::string case_fingerprint(const CaseFile& cf);

/// True for a --set a restart accepts: simulation.end_time_s (run on further) and
/// simulation.threads (goes on, but not bit for bit: the force sums follow the thread count).
bool restart_may_override(const std::string& assignment);

/// Fills the checkpoint's run_state: fingerprint, overrides, thread count, the states of the
/// pour, the charging run and the domain sink, and `progress`.
void save_run_state(const AssembledCase& a, const RunProgressState& progress, Checkpoint& c);

/// The run folder's case assembled with the --set assignments of the run that wrote the
/// checkpoint, then `extra` (restart_may_override). A case that refuses them is another case:
/// InputError naming the checkpoint and the fix.
AssembledCase assemble_for_restart(const std::string& case_path, const RestartPoint& point,
                                   const std::vector<std::string>& extra);

/// Refuses a checkpoint of another case or other settings (InputError naming `source`, what
/// differs and the fix), then loads the states (and the source case's name) into the freshly
/// assembled case `a` and returns where the outputs stood.
RunProgressState load_run_state(AssembledCase& a, const Checkpoint& c, const std::string& source);

/// The thread count a checkpoint's run used (0 when unknown).
int saved_threads(const Checkpoint& c);

/// The newest checkpoint of a run folder, read and verified. InputError naming the file, what
/// is wrong and the fix: not a run folder, no checkpoint, a damaged or truncated one.
RestartPoint find_restart_point(const std::filesystem::path& run_dir);

/// Removes what the stopped run wrote after the checkpoint's step and a restart writes again:
/// the instruments' CSVs (rewritten from the restored state at the end; the performance log
/// is continued by PerformanceLog) and the checkpoints after it.
void prune_outputs_after(const std::filesystem::path& run_dir, std::uint64_t step);

}  // namespace burden::app
