#pragma once
// A chute-charging run attached to a Simulation: the furnace walls (rotating, tilting chute;
// feeder pipe; throat), the mass-flow feeder, the virtual instruments and the stock-line sink.
//
// Hooks, in the order they run within a step (DESIGN.md, data flow 2):
//   pre-step:  the feeder inserts (every feed.insert_every_steps steps);
//   post-step: the instruments sample (every sample_interval_s of simulated time), THEN the
//              sink deletes the particles below the stock line (landed) or outside the domain,
//              so that a crossing instrument sees a particle's last interval before it goes.
//              The sink runs every feed.insert_every_steps steps, just before the feeder's
//              next batch (each store change costs a neighbor-list rebuild; aligned, the two
//              share one); landings are moved back to the stock line for the distribution.
// Mass ledger: inserted = in system + deleted (landed) + out of domain, exactly (every term is
// a compensated sum of the particles' own masses; MassLedger::imbalance_kg).
//
// Typical use (the `burden run` assembler):
//   const ChargingSettings cs = ChargingSettings::from_toml(cf);
//   SimulationSettings settings = cf.simulation;
//   prepare_settings(cs, settings);                     // radius range: time step at construction
//   Simulation sim(cf.materials, settings);
//   auto run = ChargingRun::attach(cs, cf, sim);        // walls + hooks; must outlive stepping
//   while (sim.time() < run->end_time_s()) sim.step();
//   nlohmann::json pieces = run->finish(cf.directory);  // CSVs + summary pieces
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "dem/charging/charging_settings.hpp"
#include "dem/instruments/outlet_feed_balance.hpp"

namespace burden::dem {

class ChargingRun {
 public:
  /// Adds the walls and registers the hooks on `sim` (whose settings went through
  /// prepare_settings). The returned object must outlive every later sim.step().
  static std::unique_ptr<ChargingRun> attach(const ChargingSettings& settings, const CaseFile& cf,
                                             Simulation& sim);
  ChargingRun(const ChargingRun&) = delete;
  ChargingRun& operator=(const ChargingRun&) = delete;

  /// End of the charging matrix [s] (ChargingSettings::end_time_s).
  double end_time_s() const { return end_time_s_; }
  /// Expected number of particles the feeder inserts until end_time_s().
  double estimated_particles() const { return estimated_particles_; }

  /// Writes every instrument's CSV under <case_dir>/postProcessing/burden/<name>/<time>/ and
  /// the stock-line records (stockLine/<time>/records.csv), and returns summary().
  nlohmann::json finish(const std::filesystem::path& case_dir);
  /// The summary pieces without writing files: mass_kg {inserted, in_system, deleted,
  /// out_of_domain, imbalance}, particles {inserted, deleted, out_of_domain, in_system},
  /// outlet {surface_velocity_m_per_s, mean_velocity_m_per_s, flow_width_m, ...,
  /// fraction_of_feed, feed_balance_kg, feed_balance_particles}, rods
  /// [{name, band_m: [p2.275, p50, p97.725], ...}], trajectory, landing, feed, charging
  /// {tilt_angle_deg, rotation_speed_rpm, mass_flow_kg_per_s, ...}.
  nlohmann::json summary() const;

  MassLedger ledger() const;
  /// Where the feed is now: through the outlet, left elsewhere, still in the chute
  /// (outlet_feed_balance.hpp; the sinks' records and the particles in the system).
  FeedBalance feed_balance() const;
  /// inserted − (in system + deleted + out of domain) [kg]; 0 up to round-off.
  double imbalance_kg() const;

  const ChargingSettings& settings() const { return settings_; }
  const ChuteKinematics& kinematics() const { return kinematics_; }
  const MassFlowFeeder& feeder() const { return feeder_; }
  const StockLineSink& sink() const { return sink_; }
  const OutletPIV& piv() const { return piv_; }
  const FlowWidth& flow_width() const { return flow_width_; }
  const OutletMassFlow& mass_flow() const { return mass_flow_; }
  const std::vector<MeteringRod>& rods() const { return rods_; }
  const TrajectoryBand* trajectory() const { return trajectory_.get(); }
  /// Landings so far (built from the sink's records on each call).
  LandingDistribution landing() const;
  std::size_t samples() const { return samples_; }
  /// Σ over the samples of the particles the instruments read (checkpoints carry it beside
  /// the state of save_state).
  std::uint64_t particles_sampled() const { return particles_sampled_; }
  void set_particles_sampled(std::uint64_t n) { particles_sampled_ = n; }
  /// A restart on several ranks: the ranks but 0 drop the checkpoint's sink records and
  /// counts, which rank 0 keeps for the whole run (its outputs merge every rank's).
  void clear_sink_state() { sink_.clear_state(); }

  /// Index of the first wall this run added and their display meshes in body coordinates, in
  /// the order added: chute (moving, wall_motion of the kinematics), feeder pipe, throat (the
  /// simulation uses the analytic CylinderWall; the mesh is for pictures).
  int first_wall() const { return first_wall_; }
  const std::vector<TriangleMesh>& display_meshes() const { return display_; }

  /// The feeder, the sink, every instrument and the sampling clock (checkpoints; the chute's
  /// pose is a function of time and needs nothing).
  void save_state(StateWriter& w) const;
  void load_state(StateReader& r);

 private:
  ChargingRun(const ChargingSettings& settings, const CaseFile& cf, Simulation& sim);
  void add_walls();
  void sample(Simulation& sim);
  /// With a domain (MPI ranks): gathers every rank's sink state and (with_particles) its
  /// particles to rank 0 for the outputs (collective); without one, nothing. summary() and
  /// finish() call it first, save_state() for the sink alone.
  void gather_for_outputs(bool with_particles = true) const;
  /// summary() from what gather_for_outputs collected last (finish(), which has just
  /// gathered, does not gather again).
  nlohmann::json summary_of_outputs() const;
  /// The sink and particles the outputs read: the gathered ones with a domain (on rank 0),
  /// this process's own without.
  const DeletionSink& output_sink() const;
  const ParticleStore& output_particles() const;

  ChargingSettings settings_;
  ChuteKinematics kinematics_;
  Simulation& sim_;
  MassFlowFeeder feeder_;
  StockLineSink sink_;
  OutletPIV piv_;
  FlowWidth flow_width_;
  OutletMassFlow mass_flow_;
  std::vector<MeteringRod> rods_;
  std::unique_ptr<TrajectoryBand> trajectory_;
  double end_time_s_ = 0.0;
  double estimated_particles_ = 0.0;
  double next_sample_s_ = 0.0;
  std::size_t samples_ = 0;
  std::uint64_t particles_sampled_ = 0;
  int first_wall_ = -1;
  std::vector<TriangleMesh> display_;
  // With MPI ranks: what gather_for_outputs collected (rank 0 holds it all), and the store
  // the instruments sampled last.
  mutable std::unique_ptr<StockLineSink> gathered_sink_;
  mutable ParticleStore gathered_particles_;
  ParticleStore sampled_;
};

}  // namespace burden::dem
