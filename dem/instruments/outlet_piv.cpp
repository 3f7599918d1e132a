#include "dem/instruments/outlet_piv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "dem/instruments/csv_output.hpp"

namespace burden::dem {

namespace {
double nan() { return std::numeric_limits<double>::quiet_NaN(); }
nlohmann::json vec3_json(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

/// Sums of a mean that may have no terms (NaN then).
struct Mean {
  double sum = 0.0, weight = 0.0;
  void add(double value, double w = 1.0) {
    if (std::isnan(value)) return;
    sum += w * value;
    weight += w;
  }
  double value() const { return weight > 0.0 ? sum / weight : nan(); }
};
}  // namespace

double image_plane_speed(const Vec3& x, const Vec3& v, const Vec3& C, const Vec3& d) {
  const Vec3 X = x - C;
  const double depth = X.dot(d);
  if (!(depth > 0.0)) return nan();
  return (v - v.dot(d) / depth * X).norm();
}

OutletPIV::OutletPIV(OutletPIVSettings settings) : settings_(std::move(settings)) {
  const std::string owner = "instrument '" + settings_.name + "'";
  settings_.window.validate(owner, true);
  settings_.gate.validate(owner);
  if (settings_.surface_bin_width_m < 0.0)
    throw InputError(
        fmt::format("{}: key 'surface_bin_width_m': expected >= 0 (0: largest "
                    "diameter), found {}",
                    owner, settings_.surface_bin_width_m));
  if (settings_.surface_depth_m < 0.0)
    throw InputError(
        fmt::format("{}: key 'surface_depth_m': expected >= 0 (0: largest "
                    "diameter), found {}",
                    owner, settings_.surface_depth_m));
  const double d = settings_.camera_view_direction.norm();
  if (!std::isfinite(d) || !settings_.camera_position_m.allFinite())
    throw InputError(fmt::format("{}: camera position and view direction must be finite", owner));
  if (d > 0.0) settings_.camera_view_direction /= d;
}

bool OutletPIV::sample(const ParticleStore& p, double t_s, const ChuteFrame& frame) {
  assert(frame.is_orthonormal(1e-6));
  if (!started_) {
    started_ = true;
    start_time_s_ = t_s;
  }
  if (!settings_.gate.accepts(frame.azimuth_rad)) {
    ++outside_gate_;
    return false;
  }

  // The camera-side direction and the image coordinate across it, both in section A–A.
  const double cb = std::cos(settings_.view_angle_rad);
  const double sb = std::sin(settings_.view_angle_rad);
  struct Hit {
    std::size_t i;
    double height;  // camera-side surface of the particle along s
    double image;   // image coordinate across the stream
  };
  std::vector<Hit> slab;
  double d_max = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const OutletCoords c = to_outlet_coords(frame, p.x[i]);
    if (!settings_.window.contains(c)) continue;
    slab.push_back(
        {i, cb * c.normal + sb * c.lateral + p.radius[i], -sb * c.normal + cb * c.lateral});
    d_max = std::max(d_max, 2.0 * p.radius[i]);
  }
  if (slab.empty() || slab.size() < settings_.min_particles) {
    ++too_few_;
    return false;
  }

  PIVFrame f;
  f.time_s = t_s;
  f.azimuth_rad = frame.azimuth_rad;
  f.slab_count = slab.size();
  const bool camera = settings_.camera_view_direction.squaredNorm() > 0.0;
  auto image_speed = [&](std::size_t i) {
    return camera ? image_plane_speed(p.x[i], p.v[i], settings_.camera_position_m,
                                      settings_.camera_view_direction)
                  : nan();
  };
  double sm = 0.0, smv = 0.0, sms = 0.0;
  Mean slab_image;
  for (const Hit& h : slab) {
    const double m = p.mass[h.i];
    sm += m;
    smv += m * p.v[h.i].dot(frame.flow_direction);
    sms += m * p.v[h.i].norm();
    slab_image.add(image_speed(h.i), m);
  }
  f.slab_mass_kg = sm;
  f.mean_velocity_m_per_s = smv / sm;
  f.mean_speed_m_per_s = sms / sm;
  f.mean_image_speed_m_per_s = slab_image.value();

  // Surface layer: per image bin, the particles whose camera-side surface lies less than one
  // depth below the outermost surface of that bin.
  const double bin = settings_.surface_bin_width_m > 0.0 ? settings_.surface_bin_width_m : d_max;
  const double depth = settings_.surface_depth_m > 0.0 ? settings_.surface_depth_m : d_max;
  auto key = [bin](double image) { return static_cast<long long>(std::floor(image / bin)); };
  std::unordered_map<long long, double> top;
  for (const Hit& h : slab) {
    auto [it, inserted] = top.emplace(key(h.image), h.height);
    if (!inserted) it->second = std::max(it->second, h.height);
  }
  double sv = 0.0, ss = 0.0;
  Mean surface_image;
  std::size_t n = 0;
  for (const Hit& h : slab) {
    if (h.height > top.at(key(h.image)) - depth) {
      sv += p.v[h.i].dot(frame.flow_direction);
      ss += p.v[h.i].norm();
      surface_image.add(image_speed(h.i));
      ++n;
    }
  }
  f.surface_count = n;
  f.surface_velocity_m_per_s = sv / static_cast<double>(n);
  f.surface_speed_m_per_s = ss / static_cast<double>(n);
  f.surface_image_speed_m_per_s = surface_image.value();
  frames_.push_back(f);
  return true;
}

PIVResults OutletPIV::results() const {
  PIVResults r;
  r.frames = frames_.size();
  r.frames_outside_gate = outside_gate_;
  r.frames_too_few_particles = too_few_;
  if (frames_.empty()) {
    r.surface_velocity_m_per_s = r.surface_velocity_std_m_per_s = r.surface_speed_m_per_s =
        r.mean_velocity_m_per_s = r.mean_speed_m_per_s = r.surface_image_speed_m_per_s =
            r.mean_image_speed_m_per_s = nan();
    return r;
  }
  const double n = static_cast<double>(frames_.size());
  double sv = 0, ss = 0, mv = 0, ms = 0;
  Mean si, mi;  // frames without an imaged particle do not count
  for (const PIVFrame& f : frames_) {
    sv += f.surface_velocity_m_per_s;
    ss += f.surface_speed_m_per_s;
    mv += f.mean_velocity_m_per_s;
    ms += f.mean_speed_m_per_s;
    si.add(f.surface_image_speed_m_per_s);
    mi.add(f.mean_image_speed_m_per_s);
  }
  r.surface_image_speed_m_per_s = si.value();
  r.mean_image_speed_m_per_s = mi.value();
  r.surface_velocity_m_per_s = sv / n;
  r.surface_speed_m_per_s = ss / n;
  r.mean_velocity_m_per_s = mv / n;
  r.mean_speed_m_per_s = ms / n;
  double var = 0.0;
  for (const PIVFrame& f : frames_)
    var += std::pow(f.surface_velocity_m_per_s - r.surface_velocity_m_per_s, 2);
  r.surface_velocity_std_m_per_s = frames_.size() > 1 ? std::sqrt(var / (n - 1.0)) : 0.0;
  return r;
}

nlohmann::json OutletPIV::summary() const {
  const PIVResults r = results();
  return {{"surface_velocity_m_per_s", r.surface_velocity_m_per_s},
          {"surface_velocity_std_m_per_s", r.surface_velocity_std_m_per_s},
          {"surface_speed_m_per_s", r.surface_speed_m_per_s},
          {"mean_velocity_m_per_s", r.mean_velocity_m_per_s},
          {"mean_speed_m_per_s", r.mean_speed_m_per_s},
          {"surface_image_speed_m_per_s", r.surface_image_speed_m_per_s},
          {"mean_image_speed_m_per_s", r.mean_image_speed_m_per_s},
          {"camera_position_m", vec3_json(settings_.camera_position_m)},
          {"camera_view_direction", vec3_json(settings_.camera_view_direction)},
          {"frames", r.frames}};
}

void OutletPIV::write_csv(const std::filesystem::path& case_root) const {
  const auto dir = instrument_output_dir(case_root, settings_.name, start_time_s_);
  auto out = open_csv(dir, "frames.csv",
                      "time_s,azimuth_rad,slab_count,surface_count,surface_velocity_m_per_s,"
                      "surface_speed_m_per_s,mean_velocity_m_per_s,mean_speed_m_per_s,"
                      "slab_mass_kg,surface_image_speed_m_per_s,mean_image_speed_m_per_s");
  for (const PIVFrame& f : frames_)
    out << csv_number(f.time_s) << ',' << csv_number(f.azimuth_rad) << ',' << f.slab_count << ','
        << f.surface_count << ',' << csv_number(f.surface_velocity_m_per_s) << ','
        << csv_number(f.surface_speed_m_per_s) << ',' << csv_number(f.mean_velocity_m_per_s) << ','
        << csv_number(f.mean_speed_m_per_s) << ',' << csv_number(f.slab_mass_kg) << ','
        << csv_number(f.surface_image_speed_m_per_s) << ','
        << csv_number(f.mean_image_speed_m_per_s) << '\n';
}

void OutletPIV::save_state(StateWriter& w) const {
  w.array(frames_);
  w.pod(static_cast<std::uint64_t>(outside_gate_));
  w.pod(static_cast<std::uint64_t>(too_few_));
  w.pod(static_cast<std::uint8_t>(started_));
  w.pod(start_time_s_);
}

void OutletPIV::load_state(StateReader& r) {
  r.array(frames_);
  outside_gate_ = r.pod<std::uint64_t>();
  too_few_ = r.pod<std::uint64_t>();
  started_ = r.pod<std::uint8_t>() != 0;
  r.pod(start_time_s_);
}

}  // namespace burden::dem
