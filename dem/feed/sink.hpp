#pragma once
// Sinks: particles that reach the stock line (the burden surface) or leave the domain are
// recorded and removed, and a mass ledger accounts for every kilogram fed:
//   inserted = in system + deleted + out of domain   (to round-off; the particles' own masses).
#include <toml++/toml.h>

#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

#include "dem/feed/feed_random.hpp"
#include "dem/io/toml_access.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem {

class Simulation;
class MassFlowFeeder;

enum class RemovalReason { keep, landed, out_of_domain };

/// One removed particle, as it was at the end of the step that removed it.
struct LandingRecord {
  ParticleId id = 0;
  double time_s = 0.0;
  Vec3 position_m = Vec3::Zero();
  double radius_m = 0.0;
  double mass_kg = 0.0;
  Vec3 velocity_m_per_s = Vec3::Zero();
  double rolling_friction = 0.0;  // α of eq. (6)
  int material = 0;
  RemovalReason reason = RemovalReason::landed;
};

/// Removes the particles a classifier marks; "landed" counts as deleted in the ledger.
class DeletionSink {
 public:
  using Classifier = std::function<RemovalReason(const ParticleStore&, std::size_t)>;
  DeletionSink(std::string name, Classifier classify, bool keep_records = true);

  /// Records and removes the marked particles at time t; returns the number removed.
  std::size_t apply(ParticleStore& p, double t_s);
  /// Records the particles it takes out at time t, books their mass and flags them in
  /// `remove` (one entry per particle); particles already flagged are left to their sink.
  /// Returns the number flagged.
  std::size_t mark(const ParticleStore& p, double t_s, std::vector<char>& remove);
  /// Registers the sink with the simulation (Simulation::add_sink): it then runs at the
  /// steps where the neighbor lists are rebuilt. The sink must outlive the stepping.
  void attach(Simulation& sim);

  const std::string& name() const { return name_; }
  const std::vector<LandingRecord>& records() const { return records_; }
  double deleted_mass_kg() const { return deleted_.value(); }
  double out_of_domain_mass_kg() const { return out_of_domain_.value(); }
  std::size_t deleted_count() const { return deleted_count_; }
  std::size_t out_of_domain_count() const { return out_of_domain_count_; }

  /// Records, booked masses and counts (checkpoints).
  void save_state(StateWriter& w) const;
  void load_state(StateReader& r);
  /// Adds another sink's state (as save_state wrote it) to this one: its records after these,
  /// its masses and counts to these. With MPI ranks each rank's sink takes what its own
  /// particles did; rank 0 merges them for the outputs.
  void merge_state(StateReader& r);
  /// The records ordered by time, then id (the order of one process within a rebuild is the
  /// store's, which the ranks' cut changes).
  void sort_records();
  /// merge_state for each rank's saved state, states[k] from rank k, from rank `first` on (the
  /// ranks before it are already in this one), then sort_records.
  void merge_rank_states(const std::vector<std::string>& states, std::size_t first);
  /// No records, masses or counts: a restart on several ranks gives the checkpoint's (the
  /// whole run's) to rank 0 alone.
  void clear_state();

 private:
  std::string name_;
  Classifier classify_;
  bool keep_records_;
  std::vector<LandingRecord> records_;
  std::vector<RemovalReason> marks_;  // scratch: this sink's verdict per particle
  CompensatedSum deleted_, out_of_domain_;
  std::size_t deleted_count_ = 0, out_of_domain_count_ = 0;
};

struct StockLineSinkSettings {
  double z_stock_line_m = 0.0;  // a centre below this has landed
  bool has_domain = false;      // a centre outside [domain_min_m, domain_max_m] is out of domain
  Vec3 domain_min_m = Vec3::Zero();
  Vec3 domain_max_m = Vec3::Zero();
  bool keep_records = true;
  /// Keys: z_stock_line_m, domain_min_m, domain_max_m (both or neither), keep_records.
  static StockLineSinkSettings from_toml(const toml::table& t, const TomlContext& c);
};

/// Landed when the centre is below the stock line (checked first: landing is the event that
/// matters), otherwise out of domain when the centre leaves the box.
class StockLineSink : public DeletionSink {
 public:
  explicit StockLineSink(const StockLineSinkSettings& s);
};

struct MassLedger {
  double inserted_kg = 0.0;
  double deleted_kg = 0.0;
  double out_of_domain_kg = 0.0;
  /// Σ of the masses of the particles in the store (compensated sum) [kg].
  static double in_system_kg(const ParticleStore& p);
  /// inserted - (in system + deleted + out of domain) [kg]; 0 up to round-off.
  double imbalance_kg(const ParticleStore& p) const;
  static MassLedger collect(const MassFlowFeeder& feeder,
                            std::initializer_list<const DeletionSink*> sinks);
};

}  // namespace burden::dem
