#pragma once
// [pour]: the demo's simple particle source. Particles of one material, sizes drawn from a
// distribution, placed at random without overlap in a cylindrical region (the feed module's
// InsertionRegion), a given count or mass at a given rate. The chute-charging cases use the
// mass-flow feeder of dem/feed ([feed]) instead.
#include <cstdint>
#include <string>

#include "dem/feed/feed_random.hpp"
#include "dem/feed/insertion_region.hpp"
#include "dem/feed/rolling_friction_distribution.hpp"
#include "dem/feed/size_distribution.hpp"
#include "dem/io/case_file.hpp"

namespace burden::dem {

class Simulation;

struct PourSettings {
  int material = 0;
  double density_kg_per_m3 = 0.0;
  std::uint64_t count = 0;        // particles to insert, or 0 when mass_kg is given
  double mass_kg = 0.0;           // mass to insert, or 0 when count is given
  double rate_per_s = 0.0;        // particles per second; 0 with mass_rate 0: all at start
  double mass_rate_kg_per_s = 0.0;
  double start_time_s = 0.0;
  Vec3 velocity_m_per_s = Vec3::Zero();
  int max_attempts = 100;         // random tries per particle and batch before it waits
  int insert_every_steps = 1;     // a batch every this many steps (what is due by then)
  InsertionRegion region;
  SizeDistribution sizes;
  RollingFrictionDistribution rolling_friction = RollingFrictionDistribution::constant(0.0);

  /// Expected number of particles (count, or mass / mean particle mass).
  double expected_count() const;
};

/// Reads [pour] into `out`; returns false when the case has no [pour].
bool read_pour(const CaseFile& cf, PourSettings& out);

/// Inserts the pour's particles as a pre-step hook of the simulation.
class Pour {
 public:
  Pour(PourSettings s, std::uint64_t seed);
  void attach(Simulation& sim);
  /// Inserts what is due at time t (those that find no free place wait for the next call).
  void insert_due(ParticleStore& p, double t_s);
  bool finished() const;
  std::uint64_t inserted() const { return inserted_; }
  double inserted_mass_kg() const { return inserted_mass_.value(); }
  const PourSettings& settings() const { return s_; }

  /// Random-generator state, counts and the particle waiting for a place (checkpoints).
  void save_state(StateWriter& w) const;
  void load_state(StateReader& r);

 private:
  PourSettings s_;
  FeedRng rng_;
  std::uint64_t inserted_ = 0;
  CompensatedSum inserted_mass_;
  double pending_radius_m_ = 0.0;  // drawn but not yet placed
  double pending_alpha_ = 0.0;
};

}  // namespace burden::dem
