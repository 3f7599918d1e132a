#include "dem/app/restart.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <omp.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dem/app/ranks.hpp"
#include "dem/core/state_stream.hpp"
#include "dem/io/atomic_file.hpp"

namespace burden::app {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFingerprint = "case.fingerprint";
constexpr const char* kOverrides = "case.overrides";
constexpr const char* kCaseName = "case.name";
constexpr const char* kThreads = "run.threads";
constexpr const char* kProgress = "run.progress";
constexpr const char* kEta = "run.eta";  // optional: checkpoints before 2026-12-22 lack it
constexpr const char* kPour = "state.pour";
constexpr const char* kCharging = "state.charging";
// optional: checkpoints before 2026-12-24 lack it (the count then goes on from 0)
constexpr const char* kChargingSampled = "state.charging.particles_sampled";
constexpr const char* kDomainSink = "state.domain_sink";

// The keys a restart may change, as (table, key) of the case file.
const std::vector<std::pair<std::string, std::string>>& free_keys() {
  static const std::vector<std::pair<std::string, std::string>> keys{
      {"simulation", "end_time_s"}, {"simulation", "threads"}};
  return keys;
}

void write_entries(StateWriter& w, const PvdCollection::Entries& e) {
  w.pod(static_cast<std::uint64_t>(e.size()));
  for (const auto& [t, file] : e) {
    w.pod(t);
    w.text(file);
  }
}

PvdCollection::Entries read_entries(StateReader& r) {
  PvdCollection::Entries e;
  const auto n = r.pod<std::uint64_t>();
  for (std::uint64_t k = 0; k < n; ++k) {
    const double t = r.pod<double>();
    e.emplace_back(t, r.text());
  }
  return e;
}

template <class Part>
std::string state_of(const Part& part) {
  StateWriter w;
  part.save_state(w);
  return w.release();
}

/// Loads `part` from the blob `key`; a case with the part and a checkpoint without it (or the
/// reverse) is another case.
template <class Part>
void load_part(Part* part, const Checkpoint& c, const char* key, const std::string& source) {
  const auto it = c.run_state.find(key);
  if (!part && it == c.run_state.end()) return;
  if (!part || it == c.run_state.end())
    throw InputError(fmt::format("{}: the checkpoint's run {} '{}' and this case {} (another "
                                 "case); restart the run folder the checkpoint came from",
                                 source, it == c.run_state.end() ? "has no" : "has a", key,
                                 part ? "has" : "has not"));
  StateReader r(it->second, fmt::format("{} ({})", source, key));
  r.set_format_version(c.format_version);
  part->load_state(r);
  r.finish();
}

const std::string& required(const Checkpoint& c, const char* key, const std::string& source) {
  const auto it = c.run_state.find(key);
  if (it == c.run_state.end())
    throw InputError(fmt::format("{}: the checkpoint has no '{}' (written by a burden without "
                                 "restarts?); start the run anew with `burden run`",
                                 source, key));
  return it->second;
}

std::string foreign_checkpoint(const std::string& source, const std::string& what) {
  return fmt::format(
      "{}: the checkpoint was written by a run of another case or with other settings ({}); "
      "restart the run folder the checkpoint came from, changing at most "
      "simulation.end_time_s or simulation.threads, or start a new run with `burden run`",
      source, what);
}

/// The --set values without those a restart may change.
std::vector<std::string> fixed_settings(const std::vector<std::string>& overrides) {
  std::vector<std::string> out;
  for (const std::string& o : overrides)
    if (!restart_may_override(o)) out.push_back(o);
  return out;
}

/// A checkpoint of the same case file run with other --set values (another run folder's)
/// would mix two runs in one folder: its settings must be those the folder's summary.json
/// lists. Without a readable summary the fingerprint check alone decides.
void check_same_settings_as_folder(const fs::path& run_dir, const RestartPoint& point,
                                   const std::vector<std::string>& overrides) {
  std::vector<std::string> listed;
  try {
    const nlohmann::json s =
        nlohmann::json::parse(read_file_bytes((run_dir / "summary.json").string()));
    listed = s.at("overrides").get<std::vector<std::string>>();
  } catch (const std::exception&) {
    return;
  }
  if (fixed_settings(listed) != fixed_settings(overrides))
    throw InputError(foreign_checkpoint(
        point.file, fmt::format("its --set values [{}], this run folder's summary.json lists [{}]",
                                fmt::join(fixed_settings(overrides), ", "),
                                fmt::join(fixed_settings(listed), ", "))));
}

}  // namespace

std::string case_fingerprint(const CaseFile& cf) {
  toml::table t = cf.table;
  for (const auto& [table, key] : free_keys())
    if (toml::table* s = t[table].as_table()) s->erase(key);
  std::ostringstream text;
  text << t;
  const std::string s = text.str();
  return fmt::format("{:016x}", fnv1a_64(s.data(), s.size()));
}

bool restart_may_override(const std::string& assignment) {
  std::string key = assignment.substr(0, assignment.find('='));
  key.erase(0, key.find_first_not_of(" \t"));
  key.erase(key.find_last_not_of(" \t") + 1);
  for (const auto& [table, name] : free_keys())
    if (key == table + "." + name) return true;
  return false;
}

void save_run_state(const AssembledCase& a, const RunProgressState& progress, Checkpoint& c) {
  c.run_state[kFingerprint] = case_fingerprint(a.cf);
  c.run_state[kOverrides] = nlohmann::json(a.cf.overrides).dump();
  c.run_state[kCaseName] = a.case_name;
  c.run_state[kThreads] = std::to_string(omp_get_max_threads());
  if (a.pour) c.run_state[kPour] = state_of(*a.pour);
  if (a.charging) {
    c.run_state[kCharging] = state_of(*a.charging);
    c.run_state[kChargingSampled] = std::to_string(a.charging->particles_sampled());
  }
  if (a.domain_sink) c.run_state[kDomainSink] = sink_state_over_ranks(*a.domain_sink);
  StateWriter w;
  RunProgressState numbers = progress;
  numbers.for_each_number([&](const auto& v) { w.pod(v); });
  write_entries(w, progress.particle_snapshots);
  write_entries(w, progress.wall_snapshots);
  c.run_state[kProgress] = w.release();
  StateWriter eta;
  eta.pod(progress.eta.first_inserting_s);
  eta.array(progress.eta.inserted);
  c.run_state[kEta] = eta.release();
  // For a reader of the file, not for the restart (the states above hold these exactly).
  c.run_state["mass_kg.inserted"] = fmt::format("{:.17g}", a.inserted_mass_kg());
  c.run_state["mass_kg.deleted"] = fmt::format("{:.17g}", a.deleted_mass_kg());
  c.run_state["particles.inserted"] = std::to_string(a.inserted_count());
}

AssembledCase assemble_for_restart(const std::string& case_path, const RestartPoint& point,
                                   const std::vector<std::string>& extra) {
  const nlohmann::json j =
      nlohmann::json::parse(required(point.checkpoint, kOverrides, point.file), nullptr, false);
  if (!j.is_array() || !std::all_of(j.begin(), j.end(), [](const auto& v) { return v.is_string(); }))
    throw InputError(fmt::format("{}: corrupt checkpoint (overrides)", point.file));
  std::vector<std::string> overrides = j.get<std::vector<std::string>>();
  check_same_settings_as_folder(fs::path(case_path).parent_path(), point, overrides);
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  try {
    return assemble_case(case_path, overrides);
  } catch (const InputError& e) {
    throw InputError(foreign_checkpoint(
        point.file, fmt::format("its --set values do not fit {}: {}", case_path, e.what())));
  }
}

int saved_threads(const Checkpoint& c) {
  const auto it = c.run_state.find(kThreads);
  return it == c.run_state.end() ? 0 : std::atoi(it->second.c_str());
}

RunProgressState load_run_state(AssembledCase& a, const Checkpoint& c,
                                const std::string& source) {
  const std::string& saved = required(c, kFingerprint, source);
  const std::string now = case_fingerprint(a.cf);
  if (saved != now)
    throw InputError(foreign_checkpoint(
        source, fmt::format("case fingerprint {}, {} with its --set values gives {}", saved,
                            a.cf.file.string(), now)));
  a.case_name = required(c, kCaseName, source);
  load_part(a.pour.get(), c, kPour, source);
  load_part(a.charging.get(), c, kCharging, source);
  if (const auto it = c.run_state.find(kChargingSampled); a.charging && it != c.run_state.end())
    a.charging->set_particles_sampled(std::stoull(it->second));
  load_part(a.domain_sink.get(), c, kDomainSink, source);
  RunProgressState p;
  StateReader r(required(c, kProgress, source), fmt::format("{} ({})", source, kProgress));
  p.for_each_number([&](auto& v) { r.pod(v); });
  p.particle_snapshots = read_entries(r);
  p.wall_snapshots = read_entries(r);
  r.finish();
  if (const auto it = c.run_state.find(kEta); it != c.run_state.end()) {
    StateReader e(it->second, fmt::format("{} ({})", source, kEta));
    e.pod(p.eta.first_inserting_s);
    e.array(p.eta.inserted);
    e.finish();
  }
  return p;
}

RestartPoint find_restart_point(const fs::path& run_dir) {
  const std::string dir = run_dir.string();
  if (!fs::is_directory(run_dir))
    throw InputError(fmt::format("--restart '{}': not a folder; give the folder a `burden run` "
                                 "wrote into (its --out, or the case folder)", dir));
  if (!fs::is_regular_file(case_file_path(dir)))
    throw InputError(fmt::format("--restart '{}': not a run folder (no {}); give the folder a "
                                 "`burden run` wrote into (its --out, or the case folder)",
                                 dir, case_file_path(dir).filename().string()));
  const std::vector<std::string> files = CheckpointSchedule::list((run_dir / "checkpoints").string());
  if (files.empty())
    throw InputError(fmt::format(
        "--restart '{}': no checkpoint to restart from (no checkpoints/checkpoint_<step>.bin); "
        "a run writes one when it is stopped (Ctrl-C, SIGTERM, SIGHUP) and every [simulation] "
        "checkpoint_interval_s or checkpoint_every_steps; start the run anew with `burden run`",
        dir));
  RestartPoint point{files.back(), {}};
  try {
    point.checkpoint = read_checkpoint(point.file);
  } catch (const InputError& e) {
    const std::string older =
        files.size() > 1 ? fmt::format("delete it to restart from {}, or ", files[files.size() - 2])
                         : std::string();
    throw InputError(fmt::format("{}; the newest checkpoint is damaged or incomplete (changed "
                                 "or cut short after it was written); {}start the run anew "
                                 "with `burden run`",
                                 e.what(), older));
  }
  return point;
}

void prune_outputs_after(const fs::path& run_dir, std::uint64_t step) {
  const fs::path post = run_dir / "postProcessing" / "burden";
  if (fs::is_directory(post))
    for (const auto& e : fs::directory_iterator(post))
      if (e.path().filename() != "performance") fs::remove_all(e.path());
  CheckpointSchedule((run_dir / "checkpoints").string(), 0, 0.0).remove_after(step);
}

}  // namespace burden::app
