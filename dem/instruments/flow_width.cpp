#include "dem/instruments/flow_width.hpp"

#include <fmt/format.h>

#include <cassert>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

#include "dem/instruments/csv_output.hpp"
#include "dem/instruments/percentiles.hpp"

namespace burden::dem {

namespace {

// The checkpoint format (dem/io/checkpoint.cpp) from which a frame holds its long axis.
constexpr std::uint32_t kLongAxisFormat = 5;

// A frame as format 4 wrote it, before the long axis.
struct FlowWidthFrameV4 {
  double time_s = 0.0;
  double azimuth_rad = 0.0;
  std::size_t count = 0;
  double edge_low_m = 0.0;
  double edge_high_m = 0.0;
  double mean_diameter_m = 0.0;
  double width_m = 0.0;
};

/// c · lateral + s · normal of every point: its coordinate along the section axis (c, s).
std::vector<double> along(const std::vector<double>& lateral, const std::vector<double>& normal,
                          double c, double s) {
  std::vector<double> u(lateral.size());
  for (std::size_t k = 0; k < u.size(); ++k) u[k] = c * lateral[k] + s * normal[k];
  return u;
}

/// The straggler-trimmed edges of `values`: their count percentiles f and 1 − f (an image
/// shows particles, not mass).
std::vector<double> count_edges(const std::vector<double>& values, double f) {
  return mass_percentiles(values, std::vector<double>(values.size(), 1.0), {f, 1.0 - f});
}

/// Mean of `values` and the scatter between them (sample standard deviation, 0 for one value).
std::pair<double, double> mean_and_scatter(const std::vector<double>& values) {
  const double n = static_cast<double>(values.size());
  double mean = 0.0;
  for (double x : values) mean += x / n;
  double var = 0.0;
  for (double x : values) var += std::pow(x - mean, 2);
  return {mean, values.size() > 1 ? std::sqrt(var / (n - 1.0)) : 0.0};
}

/// Angle of the principal axis of the points (a_k, b_k), from the a axis towards b, in
/// (−π/2, π/2]: the direction of the larger eigenvalue of their covariance.
double principal_axis_angle(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  double ma = 0.0, mb = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    ma += a[k] / n;
    mb += b[k] / n;
  }
  double caa = 0.0, cbb = 0.0, cab = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    caa += (a[k] - ma) * (a[k] - ma);
    cbb += (b[k] - mb) * (b[k] - mb);
    cab += (a[k] - ma) * (b[k] - mb);
  }
  double phi = 0.5 * std::atan2(2.0 * cab, caa - cbb);
  if (phi <= -0.5 * kPi) phi += kPi;
  return phi;
}

/// The section's long axis, robust to stragglers: the principal axis of the centres, then
/// again of those inside the trimmed range (count percentiles f, 1 − f) along both the first
/// axis and the one across it. A few particles bounced far out would otherwise tilt the axis
/// of the whole stream (covariance weighs distance squared).
double long_axis_angle(const std::vector<double>& lateral, const std::vector<double>& normal,
                       double f) {
  const double phi = principal_axis_angle(lateral, normal);
  if (f <= 0.0) return phi;
  const double c = std::cos(phi), s = std::sin(phi);
  const std::vector<double> u = along(lateral, normal, c, s);   // along the first axis
  const std::vector<double> v = along(lateral, normal, -s, c);  // across it
  const std::vector<double> ue = count_edges(u, f);
  const std::vector<double> ve = count_edges(v, f);
  std::vector<double> kept_lateral, kept_normal;
  for (std::size_t k = 0; k < u.size(); ++k)
    if (u[k] >= ue[0] && u[k] <= ue[1] && v[k] >= ve[0] && v[k] <= ve[1]) {
      kept_lateral.push_back(lateral[k]);
      kept_normal.push_back(normal[k]);
    }
  return kept_lateral.size() >= 2 ? principal_axis_angle(kept_lateral, kept_normal) : phi;
}

}  // namespace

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
  std::vector<double> lateral, normal;
  double sum_d = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const OutletCoords c = to_outlet_coords(frame, p.x[i]);
    if (!settings_.window.contains(c)) continue;
    lateral.push_back(c.lateral);
    normal.push_back(c.normal);
    sum_d += 2.0 * p.radius[i];
  }
  if (lateral.empty() || lateral.size() < settings_.min_particles) return false;
  const double f = settings_.straggler_fraction;
  // w = −sin β · normal + cos β · lateral, the image axis across the stream (see the header).
  const std::vector<double> edges = count_edges(along(lateral, normal, cb, -sb), f);
  FlowWidthFrame r;
  r.time_s = t_s;
  r.azimuth_rad = frame.azimuth_rad;
  r.count = lateral.size();
  r.edge_low_m = edges[0];
  r.edge_high_m = edges[1];
  r.mean_diameter_m = sum_d / static_cast<double>(lateral.size());
  r.width_m = r.edge_high_m - r.edge_low_m + r.mean_diameter_m;
  r.long_axis_angle_rad = long_axis_angle(lateral, normal, f);
  const std::vector<double> long_edges = count_edges(
      along(lateral, normal, std::cos(r.long_axis_angle_rad), std::sin(r.long_axis_angle_rad)), f);
  r.long_edge_low_m = long_edges[0];
  r.long_edge_high_m = long_edges[1];
  r.long_width_m = r.long_edge_high_m - r.long_edge_low_m + r.mean_diameter_m;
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
  std::vector<double> widths, long_widths, long_angles_deg;
  for (const FlowWidthFrame& f : frames_) {
    widths.push_back(f.width_m);
    if (std::isfinite(f.long_width_m)) {
      long_widths.push_back(f.long_width_m);
      long_angles_deg.push_back(f.long_axis_angle_rad * 180.0 / kPi);
    }
  }
  std::tie(r.width_m, r.width_std_m) = mean_and_scatter(widths);
  r.long_axis_frames = long_widths.size();
  if (long_widths.empty()) {
    r.long_width_m = r.long_width_std_m = r.long_axis_angle_deg =
        std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  std::tie(r.long_width_m, r.long_width_std_m) = mean_and_scatter(long_widths);
  r.long_axis_angle_deg = mean_and_scatter(long_angles_deg).first;
  return r;
}

nlohmann::json FlowWidth::summary() const {
  const FlowWidthResults r = results();
  return {{"flow_width_m", r.width_m},
          {"flow_width_std_m", r.width_std_m},
          {"frames", r.frames},
          {"flow_width_long_axis_m", r.long_width_m},
          {"flow_width_long_axis_std_m", r.long_width_std_m},
          {"flow_width_long_axis_angle_deg", r.long_axis_angle_deg},
          {"long_axis_frames", r.long_axis_frames}};
}

void FlowWidth::write_csv(const std::filesystem::path& case_root) const {
  const auto dir = instrument_output_dir(case_root, settings_.name, start_time_s_);
  auto out = open_csv(dir, "frames.csv",
                      "time_s,azimuth_rad,count,edge_low_m,edge_high_m,mean_diameter_m,width_m,"
                      "long_axis_angle_rad,long_edge_low_m,long_edge_high_m,long_width_m");
  for (const FlowWidthFrame& f : frames_)
    out << csv_number(f.time_s) << ',' << csv_number(f.azimuth_rad) << ',' << f.count << ','
        << csv_number(f.edge_low_m) << ',' << csv_number(f.edge_high_m) << ','
        << csv_number(f.mean_diameter_m) << ',' << csv_number(f.width_m) << ','
        << csv_number(f.long_axis_angle_rad) << ',' << csv_number(f.long_edge_low_m) << ','
        << csv_number(f.long_edge_high_m) << ',' << csv_number(f.long_width_m) << '\n';
}

void FlowWidth::save_state(StateWriter& w) const {
  w.array(frames_);
  w.pod(static_cast<std::uint8_t>(started_));
  w.pod(start_time_s_);
}

void FlowWidth::load_state(StateReader& r) {
  if (r.format_version() < kLongAxisFormat) {
    // Frames of a format 4 checkpoint: no long axis (NaN, left out of its mean).
    std::vector<FlowWidthFrameV4> old;
    r.array(old);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    frames_.clear();
    for (const FlowWidthFrameV4& o : old)
      frames_.push_back({o.time_s, o.azimuth_rad, o.count, o.edge_low_m, o.edge_high_m,
                         o.mean_diameter_m, o.width_m, nan, nan, nan, nan});
  } else {
    r.array(frames_);
  }
  started_ = r.pod<std::uint8_t>() != 0;
  r.pod(start_time_s_);
}

}  // namespace burden::dem
