#pragma once
// A metering rod inserted through the furnace wall (the report's Figs. 5, 7, 13, 18).
//
// The rod is a straight segment from its wall end inwards. Its direction is set by the
// azimuth of the wall end and the insertion angle from the horizontal:
//     d = cos(θ) · (−e_r(φ)) − sin(θ) · e_z,   e_r(φ) = (cos φ, sin φ, 0),
// so θ > 0 points the tip below the wall end (the rod descends into the furnace) and θ = 0 is
// horizontal. The rig used θ = 0° and 30°, Nagoya No. 3 35°.
//
// Rods are non-intrusive (the report's DEM recorded the mass passing the rod position): a
// particle "impacts" the first time its centre comes within r_p + r_rod of the segment. The
// path between two samples is taken as the straight line between the two sampled positions,
// so a fast particle that jumps over the rod between samples is still caught. Each particle
// is recorded once. Its position along the rod is that of the closest point of the rod axis
// to its centre at first contact, measured from the wall end.
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <unordered_set>
#include <vector>

#include "dem/core/state_stream.hpp"
#include "dem/core/types.hpp"
#include "dem/instruments/previous_sample.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem {

struct MeteringRodSettings {
  std::string name = "rod";
  Vec3 wall_end_m = Vec3::Zero();    // where the rod leaves the wall
  double azimuth_rad = 0.0;          // azimuth of the wall end about the furnace axis
  double insertion_angle_deg = 0.0;  // from the horizontal, + tip below the wall end
  double length_m = 0.0;
  double rod_diameter_m = 0.0;
  double bin_width_m = 0.01;  // histogram along the rod
};

struct RodImpact {
  double time_s = 0.0;
  ParticleId id = 0;
  double position_m = 0.0;  // along the rod from the wall end
  double mass_kg = 0.0;
  double diameter_m = 0.0;
  Vec3 velocity = Vec3::Zero();  // interpolated to the time of contact [m/s]
};

struct RodHistogramBin {
  double from_m = 0.0;
  double to_m = 0.0;
  double mass_kg = 0.0;
  std::size_t count = 0;
};

struct MeteringRodResults {
  std::size_t impacts = 0;
  double mass_kg = 0.0;
  /// Positions of 2.275 %, 50 %, 97.725 % cumulative mass, exact from the sorted records
  /// (mass_percentiles); NaN without impacts. [0]..[2] = lower edge, main flow, upper edge.
  double band_m[3] = {0.0, 0.0, 0.0};
  std::vector<RodHistogramBin> histogram;  // covers [0, length], last bin may be shorter
};

/// First contact of a centre moving straight from x0 to x1 with the capsule of radius R
/// around the segment [a, a + L·d] (d unit). Returns the path fraction τ in [0, 1] and the
/// axial position in [0, L] of the closest axis point at that moment, or nothing.
struct CapsuleHit {
  double tau = 0.0;
  double axial_m = 0.0;
};
std::optional<CapsuleHit> first_capsule_contact(const Vec3& x0, const Vec3& x1, const Vec3& a,
                                                const Vec3& d, double length_m, double radius_m);

class MeteringRod {
 public:
  explicit MeteringRod(MeteringRodSettings settings);
  void sample(const ParticleStore& particles, double t_s);

  const std::string& name() const { return settings_.name; }
  const Vec3& direction() const { return direction_; }
  Vec3 tip() const { return settings_.wall_end_m + settings_.length_m * direction_; }
  const MeteringRodSettings& settings() const { return settings_; }
  const std::vector<RodImpact>& impacts() const { return impacts_; }
  MeteringRodResults results() const;
  /// {name, band_m: [p2.275, p50, p97.725], impacts, mass_kg, insertion_angle_deg}
  nlohmann::json summary() const;
  /// impacts.csv (one line per impact) and histogram.csv.
  void write_csv(const std::filesystem::path& case_root) const;

  /// Everything sampled so far (checkpoints: a restarted run writes the same CSVs).
  void save_state(StateWriter& w) const;
  void load_state(StateReader& r);

 private:
  struct Previous {
    Vec3 x;
    Vec3 v;
  };
  MeteringRodSettings settings_;
  Vec3 direction_;
  PreviousSample<Previous> previous_;
  std::unordered_set<ParticleId> recorded_;
  std::vector<RodImpact> impacts_;
  SampleSpan span_;
};

}  // namespace burden::dem
