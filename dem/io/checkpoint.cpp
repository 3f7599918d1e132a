#include "dem/io/checkpoint.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <type_traits>
#include <unordered_map>

#include "dem/core/state_stream.hpp"
#include "dem/io/atomic_file.hpp"

namespace burden::dem {

namespace {

constexpr char kMagic[8] = {'B', 'U', 'R', 'D', 'E', 'N', 'C', 'K'};
// 2: rolling torque array, coupling flag; 3: time step, neighbor counters, wall history;
// 4: skin levels (version 3 is still read: its particles restart with the base skin);
// 5: the flow width's long axis in each frame (a version 4 run state is still read: its frames
// have no long-axis width, dem/instruments/flow_width.cpp)
constexpr std::uint32_t kFormatVersion = 5;
constexpr std::uint32_t kOldestReadable = 3;
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");

// Every array of the store is written in ParticleStore::for_each_array's order. Fails when
// ParticleStore gains (or loses) a member: check for_each_array and bump kFormatVersion, or
// restarts would silently lose it.
constexpr std::size_t kStoreArrays = 17;
static_assert(sizeof(ParticleStore) ==
                  kStoreArrays * sizeof(std::vector<double>) + 4 * sizeof(std::uint64_t),
              "ParticleStore changed: update the checkpoint's list of arrays");

struct PairHash {
  std::size_t operator()(const std::pair<ParticleId, ParticleId>& k) const {
    return std::hash<std::uint64_t>()(k.first * 0x9E3779B97F4A7C15ULL ^ k.second);
  }
};

std::uint64_t step_of(const std::filesystem::path& file) {
  const std::string stem = file.stem().string();  // checkpoint_<step>
  return std::stoull(stem.substr(std::string("checkpoint_").size()));
}

bool is_checkpoint_file(const std::filesystem::path& file) {
  const std::string name = file.filename().string();
  const std::string prefix = "checkpoint_";
  if (name.rfind(prefix, 0) != 0 || file.extension() != ".bin") return false;
  const std::string digits = file.stem().string().substr(prefix.size());
  return !digits.empty() && std::all_of(digits.begin(), digits.end(), ::isdigit);
}

}  // namespace

std::vector<ContactHistoryEntry> capture_history(const ParticleStore& p,
                                                 const NeighborList& list) {
  std::vector<ContactHistoryEntry> out;
  if (list.rows() != p.size()) return out;  // list not built for this store
  const auto& off = list.offsets();
  const auto& partner = list.partner();
  for (std::size_t i = 0; i < list.rows(); ++i)
    for (Index k = off[i]; k < off[i + 1]; ++k)
      if (const Vec3 h = list.history_at(k); h != Vec3::Zero())
        out.push_back({p.id[i], p.id[partner[k]], h});
  return out;
}

std::size_t restore_history(const ParticleStore& p, NeighborList& list,
                            const std::vector<ContactHistoryEntry>& saved) {
  std::unordered_map<std::pair<ParticleId, ParticleId>, Vec3, PairHash> by_pair;
  by_pair.reserve(saved.size());
  for (const auto& e : saved) by_pair[{e.owner, e.partner}] = e.displacement;
  std::size_t restored = 0;
  const auto& off = list.offsets();
  const auto& partner = list.partner();
  for (std::size_t i = 0; i < list.rows(); ++i)
    for (Index k = off[i]; k < off[i + 1]; ++k) {
      auto it = by_pair.find({p.id[i], p.id[partner[k]]});
      if (it != by_pair.end()) {
        list.set_history(k, it->second);
        ++restored;
      } else if ((it = by_pair.find({p.id[partner[k]], p.id[i]})) != by_pair.end()) {
        // Captured from a row appended since the last build, which may hold a pair the
        // ownership rule gives to the partner: ξ seen by one is −ξ seen by the other.
        list.set_history(k, -it->second);
        ++restored;
      }
    }
  return restored;
}

std::string encode_checkpoint(const Checkpoint& c) {
  StateWriter w;
  w.raw(kMagic, sizeof(kMagic));
  w.pod(kFormatVersion);
  w.pod(c.time_s);
  w.pod(c.step_count);
  w.pod(c.time_step_s);
  w.pod(c.neighbor_builds);
  w.pod(c.neighbor_appends);
  w.pod(static_cast<std::uint64_t>(c.particles.next_id()));
  w.pod(static_cast<std::uint64_t>(c.particles.size()));
  w.pod(static_cast<std::uint8_t>(c.particles.coupled()));
  c.particles.for_each_array([&](const auto& a) { w.array(a); });
  w.pod(static_cast<std::uint64_t>(c.history.size()));
  for (const auto& e : c.history) {
    w.pod(e.owner);
    w.pod(e.partner);
    w.pod(e.displacement);
  }
  w.pod(static_cast<std::uint64_t>(c.wall_history.size()));
  for (const auto& e : c.wall_history) {
    w.pod(e.particle);
    w.pod(e.wall);
    w.pod(e.element);
    w.pod(e.displacement);
  }
  w.pod(static_cast<std::uint64_t>(c.run_state.size()));
  for (const auto& [k, v] : c.run_state) {
    w.text(k);
    w.text(v);
  }
  const std::uint64_t hash = fnv1a_64(w.bytes().data(), w.bytes().size());
  w.pod(hash);
  return w.release();
}

Checkpoint decode_checkpoint(const std::string& bytes, const std::string& source) {
  const std::size_t hash_size = sizeof(std::uint64_t);
  if (bytes.size() < sizeof(kMagic) + hash_size || std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw InputError(fmt::format("{}: not a burden checkpoint (bad magic)", source));
  const std::size_t body = bytes.size() - hash_size;
  std::uint64_t stored_hash;
  std::memcpy(&stored_hash, bytes.data() + body, hash_size);
  if (stored_hash != fnv1a_64(bytes.data(), body))
    throw InputError(fmt::format("{}: corrupt checkpoint (checksum mismatch)", source));

  StateReader r(bytes, source, body);
  for (std::size_t k = 0; k < sizeof(kMagic); ++k) r.pod<char>();
  const auto version = r.pod<std::uint32_t>();
  if (version < kOldestReadable || version > kFormatVersion)
    throw InputError(fmt::format("{}: checkpoint format version {}, this program reads {} to {}",
                                 source, version, kOldestReadable, kFormatVersion));
  Checkpoint c;
  c.format_version = version;
  c.time_s = r.pod<double>();
  c.step_count = r.pod<std::uint64_t>();
  c.time_step_s = r.pod<double>();
  c.neighbor_builds = r.pod<std::uint64_t>();
  c.neighbor_appends = r.pod<std::uint64_t>();
  const auto next_id = r.pod<std::uint64_t>();
  const auto n = r.pod<std::uint64_t>();
  const bool coupled = r.pod<std::uint8_t>() != 0;
  if (coupled) c.particles.enable_coupling();
  // Only the coupling arrays of an uncoupled store are empty; consistent() checks which.
  c.particles.for_each_array([&](auto& a) {
    if constexpr (std::is_same_v<std::decay_t<decltype(a)>, std::vector<std::uint8_t>>)
      if (version < 4 && &a == &c.particles.skin_level) {
        // Written before skins followed the speed: the base skin, one per position read (not
        // per the header's count, which a damaged file may make huge while the arrays before
        // were empty).
        a.assign(c.particles.x.size(), 0);
        return;
      }
    r.array(a, n, !coupled);
  });
  if (!c.particles.consistent())
    throw InputError(fmt::format("{}: corrupt checkpoint (particle arrays of different sizes)",
                                 source));
  c.particles.set_next_id(next_id);
  const auto n_history = r.pod<std::uint64_t>();
  r.need_items(n_history, 2 * sizeof(ParticleId) + sizeof(Vec3));  // before reserving for them
  c.history.reserve(n_history);
  for (std::uint64_t k = 0; k < n_history; ++k) {
    ContactHistoryEntry e;
    e.owner = r.pod<ParticleId>();
    e.partner = r.pod<ParticleId>();
    e.displacement = r.pod<Vec3>();
    c.history.push_back(e);
  }
  const auto n_wall = r.pod<std::uint64_t>();
  for (std::uint64_t k = 0; k < n_wall; ++k) {
    WallContactHistory e;
    e.particle = r.pod<ParticleId>();
    e.wall = r.pod<std::uint32_t>();
    e.element = r.pod<std::uint32_t>();
    e.displacement = r.pod<Vec3>();
    c.wall_history.push_back(e);
  }
  const auto n_state = r.pod<std::uint64_t>();
  for (std::uint64_t k = 0; k < n_state; ++k) {
    std::string key = r.text();
    c.run_state[key] = r.text();
  }
  r.finish();
  return c;
}

void write_checkpoint(const std::string& path, const Checkpoint& c) {
  write_file_atomic(path, encode_checkpoint(c));
}

Checkpoint read_checkpoint(const std::string& path) {
  return decode_checkpoint(read_file_bytes(path), path);
}

CheckpointSchedule::CheckpointSchedule(std::string dir, std::uint64_t every_steps, double every_s,
                                       int keep)
    : dir_(std::move(dir)), every_steps_(every_steps), every_s_(every_s), keep_(keep) {}

bool CheckpointSchedule::due(double time_s, std::uint64_t step) const {
  if (every_steps_ > 0 && step >= last_step_ + every_steps_) return true;
  // Half a step of tolerance would need dt here; a relative 1e-9 absorbs round-off in t.
  if (every_s_ > 0 && time_s >= last_time_s_ + every_s_ * (1.0 - 1e-9)) return true;
  return false;
}

std::string CheckpointSchedule::write(const Checkpoint& c, bool scheduled) {
  const std::string file =
      (std::filesystem::path(dir_) / fmt::format("checkpoint_{}.bin", c.step_count)).string();
  write_checkpoint(file, c);
  if (scheduled) {
    last_step_ = c.step_count;
    last_time_s_ = c.time_s;
  }
  auto files = list(dir_);
  while (static_cast<int>(files.size()) > keep_) {
    std::filesystem::remove(files.front());
    files.erase(files.begin());
  }
  return file;
}

std::vector<std::string> CheckpointSchedule::list(const std::string& dir) {
  std::vector<std::filesystem::path> found;
  if (std::filesystem::is_directory(dir))
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.is_regular_file() && is_checkpoint_file(e.path())) found.push_back(e.path());
  std::sort(found.begin(), found.end(),
            [](const auto& a, const auto& b) { return step_of(a) < step_of(b); });
  std::vector<std::string> out;
  for (const auto& f : found) out.push_back(f.string());
  return out;
}

void CheckpointSchedule::remove_after(std::uint64_t step) const {
  for (const std::string& f : list(dir_))
    if (step_of(f) > step) std::filesystem::remove(f);
}

std::string CheckpointSchedule::latest(const std::string& dir) {
  const auto files = list(dir);
  return files.empty() ? std::string() : files.back();
}

}  // namespace burden::dem
