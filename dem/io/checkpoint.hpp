#pragma once
// Binary checkpoints of a run: every particle array, next_id, time, step count, time step,
// neighbor-list counters, the contact history of the neighbor list and of the walls (by global
// id, so it survives re-sorting), and named blobs of run state (feeder, sinks, instruments,
// outputs: dem/app/restart.cpp). Written only at the end of a step that rebuilt the neighbor
// list, so that a restart, which rebuilds it, finds the same particle order and the same
// pairs as the run that wrote it (docs/restart.md).
//
// File layout (little-endian): "BURDENCK", format version (u32), then sections, each a u64
// byte count and raw bytes, and at the end the FNV-1a 64 hash of everything before it, so a
// truncated or damaged file is refused instead of silently restarting from garbage.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "dem/core/state_stream.hpp"
#include "dem/core/types.hpp"
#include "dem/neighbor/neighbor_list.hpp"
#include "dem/particles/particle_store.hpp"
#include "dem/walls/wall_set.hpp"

namespace burden::dem {

/// Tangential displacement of one particle-particle contact, as seen by its owner (eq. (5)).
struct ContactHistoryEntry {
  ParticleId owner = 0;
  ParticleId partner = 0;
  Vec3 displacement = Vec3::Zero();
};

struct Checkpoint {
  double time_s = 0.0;
  std::uint64_t step_count = 0;
  double time_step_s = 0.0;
  std::uint64_t neighbor_builds = 0, neighbor_appends = 0;
  ParticleStore particles;
  std::vector<ContactHistoryEntry> history;
  std::vector<WallContactHistory> wall_history;
  std::map<std::string, std::string> run_state;
  /// The format version of the file it was read from (StateReader::format_version): the run
  /// state's parts read their own older layouts with it.
  std::uint32_t format_version = StateReader::kCurrentFormat;
};

class Simulation;

/// True at the end of a step whose neighbor list was rebuilt in it and is still current (no
/// insertion or deletion since): the only moments a checkpoint restarts exactly from.
/// `builds_before`: neighbors().builds() before the step.
bool at_exact_restart_point(const Simulation& sim, std::size_t builds_before);

/// The simulation's part of a checkpoint (run_state left empty). Call at an exact restart
/// point; it changes nothing in the simulation.
Checkpoint capture_simulation(const Simulation& sim);
/// Puts the checkpoint's particles, time, step count and histories into a freshly assembled
/// simulation of the same case and rebuilds its lists as the stopped run had them. Throws
/// InputError (naming `source`) when the time step differs. Returns false when the rebuild
/// re-sorted the store (a checkpoint not taken at an exact restart point: the run goes on,
/// but not bit for bit as the stopped one would have).
bool restore_simulation(Simulation& sim, const Checkpoint& c, const std::string& source);
/// Throws InputError (naming `source`) when the initialised simulation's time step is not the
/// checkpoint's, to the bit (restore_simulation, and the restart on MPI ranks).
void check_time_step(const Simulation& sim, const Checkpoint& c, const std::string& source);

/// Non-zero history entries of a list that is current for `p` (built for its generation).
std::vector<ContactHistoryEntry> capture_history(const ParticleStore& p, const NeighborList& list);

/// After list.build(p) on a restored store: gives every list entry whose pair is in `saved`
/// its displacement (a pair saved the other way round, from an appended row, turned round).
/// Returns how many were restored.
std::size_t restore_history(const ParticleStore& p, NeighborList& list,
                            const std::vector<ContactHistoryEntry>& saved);

std::string encode_checkpoint(const Checkpoint& c);
/// `source` names the file in errors.
Checkpoint decode_checkpoint(const std::string& bytes, const std::string& source);
void write_checkpoint(const std::string& path, const Checkpoint& c);  // atomic
Checkpoint read_checkpoint(const std::string& path);

/// When to write checkpoints and which ones to keep: `<dir>/checkpoint_<step>.bin`, due
/// every `every_steps` steps and/or every `every_s` seconds of simulated time (0 = never)
/// since the last scheduled one, only the newest `keep` files kept.
class CheckpointSchedule {
 public:
  CheckpointSchedule(std::string dir, std::uint64_t every_steps, double every_s, int keep = 2);
  bool due(double time_s, std::uint64_t step) const;
  /// Writes the checkpoint, prunes older ones, returns the file written. `scheduled`: it
  /// counts for due() (a checkpoint at a stop signal does not, so that the schedule of a
  /// restarted run is the uninterrupted run's).
  std::string write(const Checkpoint& c, bool scheduled = true);
  /// The last scheduled checkpoint (restart).
  std::uint64_t last_step() const { return last_step_; }
  double last_time_s() const { return last_time_s_; }
  void restore(std::uint64_t last_step, double last_time_s) {
    last_step_ = last_step;
    last_time_s_ = last_time_s;
  }
  /// Removes the checkpoints after `step` (a restart from `step` writes its own).
  void remove_after(std::uint64_t step) const;
  /// Newest checkpoint file in dir ("" if none).
  static std::string latest(const std::string& dir);
  /// Every checkpoint file in dir, oldest first (by step number).
  static std::vector<std::string> list(const std::string& dir);

 private:
  std::string dir_;
  std::uint64_t every_steps_;
  double every_s_;
  int keep_;
  std::uint64_t last_step_ = 0;
  double last_time_s_ = 0.0;
};

}  // namespace burden::dem
