#pragma once
// Which particles the charging run's instruments can use at a sample. On MPI ranks the
// instruments live on rank 0 and only these particles travel there (ChargingRun::sample), not
// every rank's every particle: the gather was ~150 ns a particle and sample on rank 0 whatever
// the rank count, the term that dominated the model of the full Nagoya case from ~8 ranks on
// (docs/scaling.md).
//
// A particle is within reach when it lies within `margin` of
//   - an outlet window (PIV, flow width, mass flow) in the chute's frame now,
//   - a metering rod's capsule (its radius and the particle's),
//   - or at or below the trajectory band's top plane (the band keeps, by particle, which planes
//     it has crossed: a particle is followed from there until it is gone);
// margin = the particle's travel over the next sample interval (twice the fastest particle's
// speed, with gravity's gain), the windows' own travel then (the chute turns and tilts) and the
// largest particle radius. An instrument compares a particle's position at two consecutive
// samples, so a particle that could reach an instrument between two samples is within reach
// at both: what the instruments record is what they record from every particle (test
// mpi_charging_demo_2_ranks: a sparse stream's records on 3 ranks as on one process).
#include <vector>

#include "dem/charging/charging_settings.hpp"
#include "dem/core/types.hpp"
#include "dem/furnace/chute_kinematics.hpp"
#include "dem/instruments/metering_rod.hpp"

namespace burden::dem {

class InstrumentReach {
 public:
  /// At simulated time t_s, the next sample `interval_s` later; `max_speed` the fastest
  /// particle's speed now (over every rank), `max_radius` the largest particle's [m].
  InstrumentReach(const ChargingSettings& s, const std::vector<MeteringRod>& rods,
                  const ChuteKinematics& kinematics, double t_s, double interval_s,
                  double max_speed, double max_radius, double gravity);
  bool operator()(const Vec3& x) const;
  double margin() const { return margin_; }

 private:
  struct Segment {
    Vec3 a, b;
    double reach;
  };
  ChuteFrame frame_;
  std::vector<OutletWindow> windows_;
  std::vector<Segment> rods_;
  bool below_plane_ = false;  // a trajectory band: every particle at or below z_top_
  double z_top_ = 0.0;
  double margin_ = 0.0;
};

}  // namespace burden::dem
