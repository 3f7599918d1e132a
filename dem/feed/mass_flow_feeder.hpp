#pragma once
// The feeder: sinter leaves the feeder pipe above the rotating chute at a set mass-flow rate.
//
// Scheduling: the target mass is rate x (t - t_start) (capped by t_end and total_mass_kg); a
// batch, every insert_every_steps steps, inserts while
//     inserted + (mass of the next particle) / 2 <= target,
// so |inserted - target| <= (largest particle mass) / 2 after every batch, and the mass over any
// window differs from rate x window by at most one particle mass plus one batch's worth.
// A particle that finds no free place in max_attempts tries is kept as the next one (same size,
// same α: redrawing would bias the feed against the large sizes, which fail more often) and its
// mass is owed to the next batch (the deficit), never dropped.
//
// Entry velocity (an assumption, docs/feed.md): the particles fall freely through the feeder
// by drop_height_m, so they enter along the feeder axis at sqrt(v0^2 + 2 g h_drop).
#include <toml++/toml.h>

#include <limits>
#include <optional>
#include <string>

#include "dem/feed/feed_random.hpp"
#include "dem/feed/insertion_region.hpp"
#include "dem/feed/rolling_friction_distribution.hpp"
#include "dem/feed/size_distribution.hpp"
#include "dem/io/toml_access.hpp"
#include "dem/particles/material.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem {

class Simulation;

struct FeederSettings {
  double mass_flow_kg_per_s = 0.0;
  double t_start_s = 0.0;
  double t_end_s = std::numeric_limits<double>::infinity();
  double total_mass_kg = std::numeric_limits<double>::infinity();
  InsertionRegion region;
  double initial_speed_m_per_s = 0.0;      // v0 at the feeder gate, along the axis
  double drop_height_m = 0.0;              // free fall from the gate to the region
  double transverse_jitter_m_per_s = 0.0;  // largest random speed across the axis
  int insert_every_steps = 10;
  int max_attempts = 100;                  // random tries per particle before it waits
  std::string material_name;               // resolved to material / density
  int material = -1;
  double density_kg_per_m3 = 0.0;
  std::uint64_t seed = 1;
  SizeSchedule sizes;
  RollingFrictionDistribution rolling_friction = RollingFrictionDistribution::constant(0.0);

  /// Reads a [feed] table (keys and units in docs/feed.md). The material stays a name until
  /// resolve_material().
  static FeederSettings from_toml(const toml::table& feed, const TomlContext& c);
  /// Sets material and density from the table; an unknown name is an InputError naming the key.
  void resolve_material(const MaterialTable& materials, const TomlContext& c);
};

class MassFlowFeeder {
 public:
  /// Throws InputError on impossible settings (rate <= 0, region narrower than the largest
  /// particle, unresolved material, ...).
  explicit MassFlowFeeder(FeederSettings settings);

  /// Registers a pre-step hook that calls insert() every insert_every_steps steps. The feeder
  /// must outlive the simulation's stepping.
  void attach(Simulation& sim);

  /// One batch at time t (gravity magnitude g for the entry speed). Returns the number inserted.
  std::size_t insert(ParticleStore& p, double t_s, double g_m_per_s2);

  /// Mass the feeder should have inserted by time t [kg].
  double target_mass_kg(double t_s) const;
  /// Speed along the axis at entry, sqrt(v0^2 + 2 g h_drop) [m/s].
  double entry_speed_m_per_s(double g_m_per_s2) const;

  // --- ledger ---
  double inserted_mass_kg() const { return inserted_.value(); }
  std::size_t inserted_count() const { return inserted_count_; }
  /// Mass owed after the last batch: target - inserted, when positive [kg].
  double deficit_kg() const { return deficit_kg_; }
  double max_deficit_kg() const { return max_deficit_kg_; }
  /// Particles that found no place in max_attempts tries (each retried in the next batch).
  std::size_t failed_placements() const { return failed_placements_; }
  const FeederSettings& settings() const { return s_; }

  /// Random-generator state, the particle waiting for a place, the ledger and deficit
  /// (checkpoints: a restarted run inserts exactly what the stopped one would have).
  void save_state(StateWriter& w) const;
  void load_state(StateReader& r);

 private:
  struct Pending {
    double radius_m;
    double mass_kg;
    double alpha;
  };
  Pending draw(double t_s);

  FeederSettings s_;
  FeedRng rng_;
  SizeDistribution current_sizes_;  // the schedule at the current batch's time
  std::optional<Pending> pending_;
  CompensatedSum inserted_;
  std::size_t inserted_count_ = 0;
  std::size_t failed_placements_ = 0;
  double deficit_kg_ = 0.0;
  double max_deficit_kg_ = 0.0;
};

}  // namespace burden::dem
