#include "dem/instruments/outlet_mass_flow.hpp"

#include <fmt/format.h>

#include <cassert>
#include <cmath>
#include <limits>

#include "dem/instruments/csv_output.hpp"

namespace burden::dem {

OutletMassFlow::OutletMassFlow(OutletMassFlowSettings settings) : settings_(std::move(settings)) {
  const std::string owner = "instrument '" + settings_.name + "'";
  settings_.window.validate(owner, false);
  if (!(settings_.bin_width_s > 0.0))
    throw InputError(fmt::format("{}: key 'bin_width_s': expected a positive time, found {}", owner,
                                 settings_.bin_width_s));
}

void OutletMassFlow::add_crossing(double t_s, double mass_kg, bool forward) {
  const double dt = settings_.bin_width_s;
  const auto k = static_cast<long long>(std::floor(t_s / dt));
  auto [it, inserted] = bins_.try_emplace(k);
  MassFlowBin& b = it->second;
  if (inserted) {
    b.t_start_s = static_cast<double>(k) * dt;
    b.t_end_s = static_cast<double>(k + 1) * dt;
  }
  if (forward) {
    b.forward_mass_kg += mass_kg;
    ++b.forward_count;
  } else {
    b.backward_mass_kg += mass_kg;
    ++b.backward_count;
  }
}

void OutletMassFlow::sample(const ParticleStore& p, double t_s, const ChuteFrame& frame) {
  assert(frame.is_orthonormal(1e-6));
  previous_.begin(p);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const OutletCoords c = to_outlet_coords(frame, p.x[i]);
    const Previous* stored = span_.count == 0 ? nullptr : previous_.previous(p.id[i]);
    const OutletCoords a = stored ? stored->c : c;
    previous_.store(p.id[i], Previous{c});
    if (!stored) continue;
    const bool forward = a.along < 0.0 && c.along >= 0.0;
    const bool backward = a.along >= 0.0 && c.along < 0.0;
    if (!forward && !backward) continue;
    const double tau = a.along / (a.along - c.along);
    const OutletCoords hit{0.0, a.lateral + tau * (c.lateral - a.lateral),
                           a.normal + tau * (c.normal - a.normal)};
    if (!settings_.window.in_section(hit)) continue;
    if (forward) passed_.insert(p.id[i]);
    add_crossing(span_.last_s + tau * (t_s - span_.last_s), p.mass[i], forward);
  }
  span_.advance(t_s);
}

OutletMassFlowResults OutletMassFlow::results() const {
  OutletMassFlowResults r;
  if (span_.count > 0) {
    // Every bin of the sampled interval, empty ones included, so the series has no gaps.
    const double dt = settings_.bin_width_s;
    const auto k_first = static_cast<long long>(std::floor(span_.first_s / dt));
    const auto k_last = static_cast<long long>(std::floor(span_.last_s / dt));
    for (long long k = k_first; k <= k_last; ++k) {
      const auto it = bins_.find(k);
      MassFlowBin b;
      if (it != bins_.end()) b = it->second;
      b.t_start_s = static_cast<double>(k) * dt;
      b.t_end_s = static_cast<double>(k + 1) * dt;
      r.bins.push_back(b);
      r.forward_mass_kg += b.forward_mass_kg;
      r.backward_mass_kg += b.backward_mass_kg;
      r.forward_count += b.forward_count;
      r.backward_count += b.backward_count;
    }
  }
  r.sampled_from_s = span_.first_s;
  r.sampled_to_s = span_.last_s;
  r.mean_mass_flow_kg_per_s =
      span_.count > 1 && span_.last_s > span_.first_s
          ? (r.forward_mass_kg - r.backward_mass_kg) / (span_.last_s - span_.first_s)
          : std::numeric_limits<double>::quiet_NaN();
  return r;
}

nlohmann::json OutletMassFlow::summary() const {
  const OutletMassFlowResults r = results();
  return {{"mass_kg", r.forward_mass_kg - r.backward_mass_kg},
          {"mean_mass_flow_kg_per_s", r.mean_mass_flow_kg_per_s},
          {"forward_count", r.forward_count},
          {"backward_count", r.backward_count}};
}

void OutletMassFlow::write_csv(const std::filesystem::path& case_root) const {
  const auto dir = instrument_output_dir(case_root, settings_.name, span_.first_s);
  auto out = open_csv(dir, "mass_flow.csv",
                      "t_start_s,t_end_s,forward_mass_kg,backward_mass_kg,forward_count,"
                      "backward_count,mass_flow_kg_per_s");
  for (const MassFlowBin& b : results().bins)
    out << csv_number(b.t_start_s) << ',' << csv_number(b.t_end_s) << ','
        << csv_number(b.forward_mass_kg) << ',' << csv_number(b.backward_mass_kg) << ','
        << b.forward_count << ',' << b.backward_count << ',' << csv_number(b.mass_flow_kg_per_s())
        << '\n';
}

void OutletMassFlow::save_state(StateWriter& w) const {
  previous_.save(w);
  w.map(bins_);
  w.set(passed_);
  span_.save(w);
}

void OutletMassFlow::load_state(StateReader& r) {
  previous_.load(r);
  r.map(bins_);
  r.set(passed_);
  span_.load(r);
}

}  // namespace burden::dem
