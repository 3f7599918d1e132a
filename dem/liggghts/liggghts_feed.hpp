#pragma once
// A particle source of the case ([pour] or [feed]) as LIGGGHTS insertion commands: one
// `fix particletemplate/sphere` per size class, `fix particledistribution/discrete` by mass
// fraction, a cylinder region and `fix insert/rate/region` (or `insert/pack` when everything
// is inserted at once).
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "dem/feed/insertion_region.hpp"
#include "dem/feed/size_distribution.hpp"
#include "dem/io/toml_access.hpp"
#include "dem/liggghts/liggghts_meshes.hpp"

namespace burden::dem::liggghts {

struct ParticleSource {
  std::string name;    // "pour", "feed": names the LIGGGHTS fixes
  TomlContext where;   // the case file and the section, for errors
  SizeDistribution sizes;
  double density_kg_per_m3 = 0.0;
  InsertionRegion region;
  Vec3 velocity_m_per_s = Vec3::Zero();
  double start_time_s = 0.0;
  double mass_rate_kg_per_s = 0.0;  // one of the two rates, or neither: all at once
  double rate_per_s = 0.0;
  double total_mass_kg = std::numeric_limits<double>::infinity();  // or total_count
  std::uint64_t total_count = 0;
  int insert_every_steps = 0;  // 0: chosen here (batches every 10 ms, at most 10 % of the region)
  int max_attempts = 100;
};

struct FeedDeck {
  std::vector<std::string> commands;
  std::vector<std::string> notes;
};

/// `types` are the source's atom types, one per size class in order. Throws InputError (naming
/// the section's region.normal) for an insertion cylinder not along x, y or z.
FeedDeck feed_deck(const ParticleSource& s, const std::vector<int>& types, double time_step_s,
                   std::uint64_t seed);

/// A prime above 10000 derived from seed and salt (LIGGGHTS refuses other seeds).
std::uint64_t prime_seed(std::uint64_t seed, std::uint64_t salt);

}  // namespace burden::dem::liggghts
