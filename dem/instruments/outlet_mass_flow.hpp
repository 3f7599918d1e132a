#pragma once
// Mass crossing the outlet plane (section A–A) per time bin.
//
// Each particle's signed distance from the outlet plane (along flow_direction, + downstream)
// is kept between samples, keyed by its global id. A sign change from < 0 to >= 0 is one
// forward crossing (its mass counts once), from >= 0 to < 0 a backward one (subtracted from
// the net). The crossing time and point are interpolated linearly between the two samples; a
// crossing counts only when the interpolated point lies inside the window's section rectangle
// (the rotating infinite plane must not count the burden pile). A particle seen for the first
// time cannot have crossed yet. The chute frame moves, so distances are taken from the frame
// given at each sample.
//
// The ids of the particles that crossed forward at least once are kept for the run (the
// feed balance, outlet_feed_balance.hpp: which of the feed left through the outlet; ids, as
// the store is re-sorted).
#include <cstddef>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <unordered_set>
#include <vector>

#include "dem/core/state_stream.hpp"
#include "dem/instruments/outlet_window.hpp"
#include "dem/instruments/previous_sample.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem {

struct OutletMassFlowSettings {
  std::string name = "outletMassFlow";
  OutletWindow window;       // only the section rectangle is used (half_thickness_m ignored)
  double bin_width_s = 0.1;  // bin k covers [k·Δ, (k+1)·Δ) of simulation time
};

struct MassFlowBin {
  double t_start_s = 0.0;
  double t_end_s = 0.0;
  double forward_mass_kg = 0.0;
  double backward_mass_kg = 0.0;
  std::size_t forward_count = 0;
  std::size_t backward_count = 0;
  double net_mass_kg() const { return forward_mass_kg - backward_mass_kg; }
  double mass_flow_kg_per_s() const { return net_mass_kg() / (t_end_s - t_start_s); }
};

struct OutletMassFlowResults {
  std::vector<MassFlowBin> bins;  // every bin from the first to the last sample, in order
  double forward_mass_kg = 0.0;
  double backward_mass_kg = 0.0;
  std::size_t forward_count = 0;
  std::size_t backward_count = 0;
  double sampled_from_s = 0.0;  // first and last sample times
  double sampled_to_s = 0.0;
  /// Net mass over the sampled interval [kg/s]; NaN before two samples.
  double mean_mass_flow_kg_per_s = 0.0;
};

class OutletMassFlow {
 public:
  explicit OutletMassFlow(OutletMassFlowSettings settings);
  void sample(const ParticleStore& particles, double t_s, const ChuteFrame& frame);
  OutletMassFlowResults results() const;
  /// {mass_kg, mean_mass_flow_kg_per_s, forward_count, backward_count}
  nlohmann::json summary() const;
  void write_csv(const std::filesystem::path& case_root) const;  // mass_flow.csv
  /// True when particle `id` crossed the section forwards at least once so far.
  bool passed_through(ParticleId id) const { return passed_.count(id) != 0; }

  /// Everything sampled so far (checkpoints: a restarted run writes the same CSVs).
  void save_state(StateWriter& w) const;
  void load_state(StateReader& r);

 private:
  struct Previous {
    OutletCoords c;
  };
  void add_crossing(double t_s, double mass_kg, bool forward);
  OutletMassFlowSettings settings_;
  PreviousSample<Previous> previous_;
  std::map<long long, MassFlowBin> bins_;
  std::unordered_set<ParticleId> passed_;  // ids with a forward crossing (one entry each)
  SampleSpan span_;
};

}  // namespace burden::dem
