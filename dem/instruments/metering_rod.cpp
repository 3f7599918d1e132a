#include "dem/instruments/metering_rod.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "dem/instruments/csv_output.hpp"
#include "dem/instruments/percentiles.hpp"

namespace burden::dem {

namespace {

double axial_clamped(const Vec3& p, const Vec3& a, const Vec3& d, double length_m) {
  return std::clamp((p - a).dot(d), 0.0, length_m);
}

/// Smallest root in [0, 1] of A τ² + B τ + C = 0 (A > 0), if any.
std::optional<double> entry_root(double A, double B, double C) {
  if (!(A > 0.0)) return std::nullopt;
  const double disc = B * B - 4.0 * A * C;
  if (disc < 0.0) return std::nullopt;
  const double tau = (-B - std::sqrt(disc)) / (2.0 * A);
  if (tau < 0.0 || tau > 1.0) return std::nullopt;
  return tau;
}

}  // namespace

std::optional<CapsuleHit> first_capsule_contact(const Vec3& x0, const Vec3& x1, const Vec3& a,
                                                const Vec3& d, double length_m, double radius_m) {
  const double r2 = radius_m * radius_m;
  {
    const double s0 = axial_clamped(x0, a, d, length_m);
    if ((x0 - (a + s0 * d)).squaredNorm() <= r2) return CapsuleHit{0.0, s0};
  }
  const Vec3 D = x1 - x0;
  double best = std::numeric_limits<double>::infinity();
  // Cylinder side: the components perpendicular to the axis.
  const Vec3 w = x0 - a;
  const Vec3 Dp = D - D.dot(d) * d;
  const Vec3 wp = w - w.dot(d) * d;
  if (auto tau = entry_root(Dp.squaredNorm(), 2.0 * wp.dot(Dp), wp.squaredNorm() - r2)) {
    const double axial = (w + *tau * D).dot(d);
    if (axial >= 0.0 && axial <= length_m) best = *tau;
  }
  // Hemispherical ends; an end hit inside the side region is never earlier than the side hit.
  for (const Vec3& c : {a, Vec3(a + length_m * d)}) {
    const Vec3 e = x0 - c;
    if (auto tau = entry_root(D.squaredNorm(), 2.0 * e.dot(D), e.squaredNorm() - r2))
      best = std::min(best, *tau);
  }
  if (!std::isfinite(best)) return std::nullopt;
  return CapsuleHit{best, axial_clamped(x0 + best * D, a, d, length_m)};
}

MeteringRod::MeteringRod(MeteringRodSettings settings) : settings_(std::move(settings)) {
  const std::string owner = "instrument '" + settings_.name + "'";
  auto positive = [&](double v, const char* key) {
    if (!(v > 0.0))
      throw InputError(
          fmt::format("{}: key '{}': expected a positive length, found {}", owner, key, v));
  };
  positive(settings_.length_m, "length_m");
  positive(settings_.rod_diameter_m, "rod_diameter_m");
  positive(settings_.bin_width_m, "bin_width_m");
  if (!(std::abs(settings_.insertion_angle_deg) <= 90.0))
    throw InputError(
        fmt::format("{}: key 'insertion_angle_deg': expected an angle from the "
                    "horizontal in [-90, 90], found {}",
                    owner, settings_.insertion_angle_deg));
  const double theta = settings_.insertion_angle_deg * kPi / 180.0;
  const Vec3 inward(-std::cos(settings_.azimuth_rad), -std::sin(settings_.azimuth_rad), 0.0);
  direction_ = (std::cos(theta) * inward - std::sin(theta) * Vec3::UnitZ()).normalized();
}

void MeteringRod::sample(const ParticleStore& p, double t_s) {
  const Vec3 a = settings_.wall_end_m;
  const Vec3 b = tip();
  const double rod_r = 0.5 * settings_.rod_diameter_m;
  const Vec3 lo = a.cwiseMin(b), hi = a.cwiseMax(b);
  const double dt = span_.count > 0 ? t_s - span_.last_s : 0.0;

  previous_.begin(p);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const ParticleId id = p.id[i];
    const Vec3& x1 = p.x[i];
    const Previous* stored = previous_.previous(id);
    const bool has_prev = stored != nullptr;
    const Previous prev = has_prev ? *stored : Previous{x1, p.v[i]};
    previous_.store(id, Previous{x1, p.v[i]});
    const Vec3 x0 = prev.x;
    const double reach = rod_r + p.radius[i];
    // Cheap rejection: the path's box against the rod's box grown by the contact distance.
    if ((x0.cwiseMax(x1).array() < lo.array() - reach).any() ||
        (x0.cwiseMin(x1).array() > hi.array() + reach).any())
      continue;
    const auto hit = first_capsule_contact(x0, x1, a, direction_, settings_.length_m, reach);
    // A particle counts at its first impact only (a rebound may touch the rod again).
    if (!hit || recorded_.count(id)) continue;
    RodImpact r;
    r.time_s = has_prev ? span_.last_s + hit->tau * dt : t_s;
    r.id = id;
    r.position_m = hit->axial_m;
    r.mass_kg = p.mass[i];
    r.diameter_m = 2.0 * p.radius[i];
    r.velocity = has_prev ? Vec3(prev.v + hit->tau * (p.v[i] - prev.v)) : p.v[i];
    impacts_.push_back(r);
    recorded_.insert(id);
  }
  span_.advance(t_s);
}

MeteringRodResults MeteringRod::results() const {
  MeteringRodResults r;
  r.impacts = impacts_.size();
  std::vector<double> pos, mass;
  pos.reserve(impacts_.size());
  mass.reserve(impacts_.size());
  for (const RodImpact& i : impacts_) {
    pos.push_back(i.position_m);
    mass.push_back(i.mass_kg);
    r.mass_kg += i.mass_kg;
  }
  const std::vector<double> band = mass_band(pos, mass);
  std::copy(band.begin(), band.end(), r.band_m);

  const double bw = settings_.bin_width_m;
  const auto n_bins = static_cast<std::size_t>(std::ceil(settings_.length_m / bw));
  r.histogram.resize(n_bins);
  for (std::size_t k = 0; k < n_bins; ++k) {
    r.histogram[k].from_m = static_cast<double>(k) * bw;
    r.histogram[k].to_m = std::min(static_cast<double>(k + 1) * bw, settings_.length_m);
  }
  for (const RodImpact& i : impacts_) {
    const auto k = std::min(static_cast<std::size_t>(i.position_m / bw), n_bins - 1);
    r.histogram[k].mass_kg += i.mass_kg;
    ++r.histogram[k].count;
  }
  return r;
}

nlohmann::json MeteringRod::summary() const {
  const MeteringRodResults r = results();
  return {{"name", settings_.name},
          {"band_m", {r.band_m[0], r.band_m[1], r.band_m[2]}},
          {"impacts", r.impacts},
          {"mass_kg", r.mass_kg},
          {"insertion_angle_deg", settings_.insertion_angle_deg}};
}

void MeteringRod::write_csv(const std::filesystem::path& case_root) const {
  const auto dir = instrument_output_dir(case_root, settings_.name, span_.first_s);
  {
    auto out = open_csv(dir, "impacts.csv",
                        "time_s,id,position_from_wall_m,mass_kg,diameter_m,vx_m_per_s,"
                        "vy_m_per_s,vz_m_per_s");
    for (const RodImpact& i : impacts_)
      out << csv_number(i.time_s) << ',' << i.id << ',' << csv_number(i.position_m) << ','
          << csv_number(i.mass_kg) << ',' << csv_number(i.diameter_m) << ','
          << csv_number(i.velocity.x()) << ',' << csv_number(i.velocity.y()) << ','
          << csv_number(i.velocity.z()) << '\n';
  }
  auto out = open_csv(dir, "histogram.csv", "from_wall_m,to_wall_m,mass_kg,count");
  for (const RodHistogramBin& b : results().histogram)
    out << csv_number(b.from_m) << ',' << csv_number(b.to_m) << ',' << csv_number(b.mass_kg) << ','
        << b.count << '\n';
}

void MeteringRod::save_state(StateWriter& w) const {
  previous_.save(w);
  w.set(recorded_);
  w.array(impacts_);
  span_.save(w);
}

void MeteringRod::load_state(StateReader& r) {
  previous_.load(r);
  r.set(recorded_);
  r.array(impacts_);
  span_.load(r);
}

}  // namespace burden::dem
