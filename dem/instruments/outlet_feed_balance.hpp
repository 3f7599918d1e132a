#pragma once
// Where the feed went (issue 8, item 4: "feed that never reaches the outlet"): each particle
// fed is, at the end of a run, in one of three places, decided by its id:
//   through_outlet  it crossed the outlet section forwards (OutletMassFlow::passed_through);
//   elsewhere       it left the chute some other way: removed (landed, out of the domain)
//                   without that crossing, or still in flight outside the chute envelope;
//   in_chute        still in the system and inside the envelope (feeder pipe, the fall onto
//                   the chute, the chute itself): it has not left yet;
// so fed = through_outlet + elsewhere + in_chute (mass and count).
//
// fraction_of_feed = through_outlet / (through_outlet + elsewhere), by mass, over a COHORT: the
// particles fed first, up to the longest run of ids in which at most kUndecidedFraction of the
// particles are still in the chute (ids grow with the time of feeding). Over all particles
// that have left, a short run would look lossy: what leaves elsewhere does so within ~0.1 s of
// being fed, what goes through the outlet spends ~1 s in the chute, so at the end the late feed
// that has left is mostly the lost part (rig reduced case, open head: 0.85 over all, 0.92 over
// the cohort). The cohort's few undecided particles are left out of both sums, which
// bounds the bias by kUndecidedFraction; a particle resting in the chute for good does not stop
// the cohort. docs/instruments.md.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <vector>

#include "dem/instruments/chute_frame.hpp"
#include "dem/instruments/outlet_mass_flow.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem {

/// A particle the sinks took out (landed or out of the domain), by id.
struct RemovedParticle {
  ParticleId id = 0;
  double mass_kg = 0.0;
};

/// Where a particle still counts as "in the chute": a box over the trough in the outlet frame
/// (from the head's back wall to the outlet section, across the chute and from just below its
/// bottom upwards without limit: what is above the open trough falls back into it), or the
/// vertical column of the feeder pipe down to feed_column_z_min_m (the fall onto the chute).
struct ChuteEnvelope {
  double along_min_m = 0.0;           // upper end, relative to the outlet section (< 0)
  double lateral_half_width_m = 0.0;  // |lateral| <= this
  double normal_min_m = 0.0;          // normal coordinate >= this (relative to the bottom)
  double feed_column_radius_m = 0.0;  // distance from the furnace axis
  double feed_column_z_min_m = 0.0;

  bool contains(const ChuteFrame& frame, const Vec3& x) const;
};

/// Mass and number of particles.
struct FeedShare {
  double mass_kg = 0.0;
  std::size_t count = 0;
  void add(double m) {
    mass_kg += m;
    ++count;
  }
};

struct FeedBalance {
  /// Most of a cohort that may still be in the chute (its share of the cohort's particles).
  static constexpr double kUndecidedFraction = 1e-2;
  FeedShare fed, through_outlet, elsewhere, in_chute;  // the whole run
  FeedShare cohort, cohort_through_outlet, cohort_elsewhere;
  /// cohort_through_outlet / (cohort_through_outlet + cohort_elsewhere) by mass; NaN while
  /// nothing has left.
  double fraction_of_feed() const;
  double fraction_of_feed_by_count() const;
  /// {fraction_of_feed, fraction_of_feed_by_count, fraction_cohort {fed_kg, particles},
  /// feed_balance_kg {fed, through_outlet, elsewhere, in_chute}, feed_balance_particles {...}}
  /// for the summary's outlet object.
  nlohmann::json summary() const;
};

/// The balance at the end of a run: `removed` are the sinks' records, `p` the particles still
/// in the system, `frame` the chute at that time.
FeedBalance feed_balance(const std::vector<RemovedParticle>& removed, const ParticleStore& p,
                         const OutletMassFlow& outlet, const ChuteFrame& frame,
                         const ChuteEnvelope& envelope);

}  // namespace burden::dem
