#include "dem/instruments/outlet_feed_balance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace burden::dem {

bool ChuteEnvelope::contains(const ChuteFrame& frame, const Vec3& x) const {
  const OutletCoords c = to_outlet_coords(frame, x);
  if (c.along >= along_min_m && c.along < 0.0 && std::abs(c.lateral) <= lateral_half_width_m &&
      c.normal >= normal_min_m)
    return true;
  return std::hypot(x.x(), x.y()) <= feed_column_radius_m && x.z() >= feed_column_z_min_m;
}

namespace {

enum class Fate : unsigned char { through_outlet, elsewhere, in_chute };

struct Fed {
  ParticleId id;
  double mass_kg;
  Fate fate;
};

double ratio(double a, double b) {
  return a + b > 0.0 ? a / (a + b) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

double FeedBalance::fraction_of_feed() const {
  return ratio(cohort_through_outlet.mass_kg, cohort_elsewhere.mass_kg);
}

double FeedBalance::fraction_of_feed_by_count() const {
  return ratio(static_cast<double>(cohort_through_outlet.count),
               static_cast<double>(cohort_elsewhere.count));
}

nlohmann::json FeedBalance::summary() const {
  nlohmann::json kg = nlohmann::json::object(), n = nlohmann::json::object();
  const std::pair<const char*, const FeedShare*> parts[] = {{"fed", &fed},
                                                            {"through_outlet", &through_outlet},
                                                            {"elsewhere", &elsewhere},
                                                            {"in_chute", &in_chute}};
  for (const auto& [name, share] : parts) {
    kg[name] = share->mass_kg;
    n[name] = share->count;
  }
  return {{"fraction_of_feed", fraction_of_feed()},
          {"fraction_of_feed_by_count", fraction_of_feed_by_count()},
          {"fraction_cohort", {{"fed_kg", cohort.mass_kg}, {"particles", cohort.count}}},
          {"feed_balance_kg", kg},
          {"feed_balance_particles", n}};
}

FeedBalance feed_balance(const std::vector<RemovedParticle>& removed, const ParticleStore& p,
                         const OutletMassFlow& outlet, const ChuteFrame& frame,
                         const ChuteEnvelope& envelope) {
  std::vector<Fed> all;
  all.reserve(removed.size() + p.size());
  for (const RemovedParticle& r : removed)
    all.push_back(
        {r.id, r.mass_kg, outlet.passed_through(r.id) ? Fate::through_outlet : Fate::elsewhere});
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Fate fate = outlet.passed_through(p.id[i])     ? Fate::through_outlet
                      : envelope.contains(frame, p.x[i]) ? Fate::in_chute
                                                         : Fate::elsewhere;
    all.push_back({p.id[i], p.mass[i], fate});
  }
  FeedBalance b;
  for (const Fed& f : all) {
    b.fed.add(f.mass_kg);
    (f.fate == Fate::through_outlet ? b.through_outlet
     : f.fate == Fate::elsewhere    ? b.elsewhere
                                    : b.in_chute)
        .add(f.mass_kg);
  }
  // The cohort: the longest prefix in feeding (= id) order whose particles still in the chute
  // are at most kUndecidedFraction of it.
  std::sort(all.begin(), all.end(), [](const Fed& a, const Fed& c) { return a.id < c.id; });
  std::size_t cohort_end = 0, undecided = 0;
  for (std::size_t k = 0; k < all.size(); ++k) {
    undecided += all[k].fate == Fate::in_chute;
    if (static_cast<double>(undecided) <=
        FeedBalance::kUndecidedFraction * static_cast<double>(k + 1))
      cohort_end = k + 1;
  }
  for (std::size_t k = 0; k < cohort_end; ++k) {
    const Fed& f = all[k];
    b.cohort.add(f.mass_kg);
    if (f.fate == Fate::through_outlet) b.cohort_through_outlet.add(f.mass_kg);
    if (f.fate == Fate::elsewhere) b.cohort_elsewhere.add(f.mass_kg);
  }
  return b;
}

}  // namespace burden::dem
