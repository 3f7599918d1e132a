#include "dem/instruments/flow_width.hpp"

#include <fmt/format.h>

#include <cassert>
#include <cmath>
#include <limits>

#include "dem/instruments/csv_output.hpp"
#include "dem/instruments/percentiles.hpp"

namespace burden::dem {

FlowWidth::FlowWidth(FlowWidthSettings settings) : settings_(std::move(settings)) {
  const std::string owner = "instrument '" + settings_.name + "'";
  settings_.window.validate(owner, true);
  settings_.gate.validate(owner);
  if (!(settings_.straggler_fraction >= 0.0 && settings_.straggler_fraction < 0.5))
    throw InputError(
        fmt::format("{}: key 'straggler_fraction': expected a fraction in "
                    "[0, 0.5), found {}",
                    owner, settings_.straggler_fraction));
}

bool FlowWidth::sample(const ParticleStore& p, double t_s, const ChuteFrame& frame) {
  assert(frame.is_orthonormal(1e-6));
  if (!started_) {
    started_ = true;
    start_time_s_ = t_s;
  }
  if (!settings_.gate.accepts(frame.azimuth_rad)) return false;
  const double cb = std::cos(settings_.view_angle_rad);
  const double sb = std::sin(settings_.view_angle_rad);
  std::vector<double> w;
  double sum_d = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const OutletCoords c = to_outlet_coords(frame, p.x[i]);
    if (!settings_.window.contains(c)) continue;
    w.push_back(-sb * c.normal + cb * c.lateral);
    sum_d += 2.0 * p.radius[i];
  }
  if (w.empty() || w.size() < settings_.min_particles) return false;
  const std::vector<double> ones(w.size(), 1.0);
  const double f = settings_.straggler_fraction;
  const std::vector<double> edges = mass_percentiles(w, ones, {f, 1.0 - f});
  FlowWidthFrame r;
  r.time_s = t_s;
  r.azimuth_rad = frame.azimuth_rad;
  r.count = w.size();
  r.edge_low_m = edges[0];
  r.edge_high_m = edges[1];
  r.mean_diameter_m = sum_d / static_cast<double>(w.size());
  r.width_m = r.edge_high_m - r.edge_low_m + r.mean_diameter_m;
  frames_.push_back(r);
  return true;
}

FlowWidthResults FlowWidth::results() const {
  FlowWidthResults r;
  r.frames = frames_.size();
  if (frames_.empty()) {
    r.width_m = r.width_std_m = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  const double n = static_cast<double>(frames_.size());
  for (const FlowWidthFrame& f : frames_) r.width_m += f.width_m / n;
  double var = 0.0;
  for (const FlowWidthFrame& f : frames_) var += std::pow(f.width_m - r.width_m, 2);
  r.width_std_m = frames_.size() > 1 ? std::sqrt(var / (n - 1.0)) : 0.0;
  return r;
}

nlohmann::json FlowWidth::summary() const {
  const FlowWidthResults r = results();
  return {{"flow_width_m", r.width_m}, {"flow_width_std_m", r.width_std_m}, {"frames", r.frames}};
}

void FlowWidth::write_csv(const std::filesystem::path& case_root) const {
  const auto dir = instrument_output_dir(case_root, settings_.name, start_time_s_);
  auto out = open_csv(dir, "frames.csv",
                      "time_s,azimuth_rad,count,edge_low_m,edge_high_m,mean_diameter_m,width_m");
  for (const FlowWidthFrame& f : frames_)
    out << csv_number(f.time_s) << ',' << csv_number(f.azimuth_rad) << ',' << f.count << ','
        << csv_number(f.edge_low_m) << ',' << csv_number(f.edge_high_m) << ','
        << csv_number(f.mean_diameter_m) << ',' << csv_number(f.width_m) << '\n';
}

void FlowWidth::save_state(StateWriter& w) const {
  w.array(frames_);
  w.pod(static_cast<std::uint8_t>(started_));
  w.pod(start_time_s_);
}

void FlowWidth::load_state(StateReader& r) {
  r.array(frames_);
  started_ = r.pod<std::uint8_t>() != 0;
  r.pod(start_time_s_);
}

}  // namespace burden::dem
