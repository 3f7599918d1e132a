#pragma once
// Trajectory lines of the falling stream (the report's Figs. 14 and 19).
//
// Horizontal planes at given depths below the chute tip. Each particle crossing a plane
// downwards (first time only, per plane) is recorded with its horizontal distance from the
// furnace axis at the crossing (interpolated linearly between two samples). Per plane the
// mass percentiles of that distance give the three flow lines:
//   lower line = 2.275 %  (nearest the axis: the stream's underside, the chute-bottom layer),
//   main line  = 50 %,
//   upper line = 97.725 % (farthest from the axis, nearest the wall).
// Why "upper" is the outer one: the stream leaves the chute moving outwards and down, so in
// the r–z plane the band slopes outwards; at a fixed height its upper boundary (the free-
// surface layer of the chute flow, which leaves higher and flies farther) is the one farther
// from the axis. The report's 41.2° remark (the dispersed "upper layer" detected as impact
// signs) refers to that outer boundary. Crossings from every azimuth are pooled (the stream
// is axisymmetric over a full rotation).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dem/core/state_stream.hpp"
#include "dem/instruments/previous_sample.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem {

struct TrajectoryPlane {
  double depth_below_tip_m = 0.0;
  double wall_radius_m = 0.0;  // furnace wall radius at that height (distances from the wall)
};

struct TrajectoryBandSettings {
  std::string name = "trajectoryBand";
  double tip_z_m = 0.0;                 // height of the chute tip the depths are measured from
  std::vector<TrajectoryPlane> planes;  // at most kMaxPlanes
  static constexpr std::size_t kMaxPlanes = 64;
};

struct TrajectoryCrossing {
  double time_s = 0.0;
  ParticleId id = 0;
  std::size_t plane = 0;
  Vec3 position = Vec3::Zero();    // interpolated crossing point [m]
  double radial_distance_m = 0.0;  // from the furnace axis
  double mass_kg = 0.0;
  double diameter_m = 0.0;
};

struct TrajectoryPlaneResult {
  double depth_below_tip_m = 0.0;
  double z_m = 0.0;
  std::size_t count = 0;
  double mass_kg = 0.0;
  double lower_radius_m = 0.0;  // 2.275 % (NaN without crossings)
  double main_radius_m = 0.0;   // 50 %
  double upper_radius_m = 0.0;  // 97.725 %
  // The same three lines as distances from the wall (wall_radius − r): upper is the smallest.
  double lower_from_wall_m = 0.0;
  double main_from_wall_m = 0.0;
  double upper_from_wall_m = 0.0;
};

class TrajectoryBand {
 public:
  explicit TrajectoryBand(TrajectoryBandSettings settings);
  void sample(const ParticleStore& particles, double t_s);
  const std::vector<TrajectoryCrossing>& crossings() const { return crossings_; }
  std::vector<TrajectoryPlaneResult> results() const;
  /// {planes: [{depth_below_tip_m, z_m, count, radius_band_m: [lower, main, upper],
  ///            from_wall_band_m: [...]}]}
  nlohmann::json summary() const;
  /// lines.csv (one row per plane) and crossings.csv (one row per crossing).
  void write_csv(const std::filesystem::path& case_root) const;

  /// Everything sampled so far (checkpoints: a restarted run writes the same CSVs).
  void save_state(StateWriter& w) const;
  void load_state(StateReader& r);

 private:
  struct Previous {
    Vec3 x;
    std::uint64_t crossed = 0;  // bit k: plane k already crossed
  };
  TrajectoryBandSettings settings_;
  PreviousSample<Previous> previous_;
  std::vector<TrajectoryCrossing> crossings_;
  SampleSpan span_;
};

}  // namespace burden::dem
