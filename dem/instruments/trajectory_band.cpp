#include "dem/instruments/trajectory_band.hpp"

#include <fmt/format.h>

#include <cmath>

#include "dem/instruments/csv_output.hpp"
#include "dem/instruments/percentiles.hpp"

namespace burden::dem {

TrajectoryBand::TrajectoryBand(TrajectoryBandSettings settings) : settings_(std::move(settings)) {
  const std::string owner = "instrument '" + settings_.name + "'";
  if (settings_.planes.empty() || settings_.planes.size() > TrajectoryBandSettings::kMaxPlanes)
    throw InputError(fmt::format("{}: key 'planes': expected 1 to {} planes, found {}", owner,
                                 TrajectoryBandSettings::kMaxPlanes, settings_.planes.size()));
  for (std::size_t k = 0; k < settings_.planes.size(); ++k) {
    if (!(settings_.planes[k].depth_below_tip_m >= 0.0))
      throw InputError(
          fmt::format("{}: key 'planes[{}].depth_below_tip_m': expected >= 0, "
                      "found {}",
                      owner, k, settings_.planes[k].depth_below_tip_m));
    if (!(settings_.planes[k].wall_radius_m > 0.0))
      throw InputError(
          fmt::format("{}: key 'planes[{}].wall_radius_m': expected a positive "
                      "radius, found {}",
                      owner, k, settings_.planes[k].wall_radius_m));
  }
}

void TrajectoryBand::sample(const ParticleStore& p, double t_s) {
  const std::size_t n_planes = settings_.planes.size();
  previous_.begin(p);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3& x1 = p.x[i];
    const Previous* stored = previous_.previous(p.id[i]);
    if (!stored) {
      previous_.store(p.id[i], Previous{x1, 0});
      continue;
    }
    Previous state = *stored;
    const Vec3 x0 = state.x;
    for (std::size_t k = 0; k < n_planes; ++k) {
      const std::uint64_t bit = std::uint64_t{1} << k;
      if (state.crossed & bit) continue;
      const double zp = settings_.tip_z_m - settings_.planes[k].depth_below_tip_m;
      if (!(x0.z() > zp && x1.z() <= zp)) continue;
      const double tau = (x0.z() - zp) / (x0.z() - x1.z());
      TrajectoryCrossing c;
      c.time_s = span_.last_s + tau * (t_s - span_.last_s);
      c.id = p.id[i];
      c.plane = k;
      c.position = x0 + tau * (x1 - x0);
      c.radial_distance_m = std::hypot(c.position.x(), c.position.y());
      c.mass_kg = p.mass[i];
      c.diameter_m = 2.0 * p.radius[i];
      crossings_.push_back(c);
      state.crossed |= bit;
    }
    state.x = x1;
    previous_.store(p.id[i], state);
  }
  span_.advance(t_s);
}

std::vector<TrajectoryPlaneResult> TrajectoryBand::results() const {
  const std::size_t n_planes = settings_.planes.size();
  std::vector<std::vector<double>> r(n_planes), m(n_planes);
  for (const TrajectoryCrossing& c : crossings_) {
    r[c.plane].push_back(c.radial_distance_m);
    m[c.plane].push_back(c.mass_kg);
  }
  std::vector<TrajectoryPlaneResult> out(n_planes);
  for (std::size_t k = 0; k < n_planes; ++k) {
    TrajectoryPlaneResult& o = out[k];
    const TrajectoryPlane& plane = settings_.planes[k];
    o.depth_below_tip_m = plane.depth_below_tip_m;
    o.z_m = settings_.tip_z_m - plane.depth_below_tip_m;
    o.count = r[k].size();
    for (double mk : m[k]) o.mass_kg += mk;
    const std::vector<double> band = mass_band(r[k], m[k]);
    o.lower_radius_m = band[0];
    o.main_radius_m = band[1];
    o.upper_radius_m = band[2];
    o.lower_from_wall_m = plane.wall_radius_m - band[0];
    o.main_from_wall_m = plane.wall_radius_m - band[1];
    o.upper_from_wall_m = plane.wall_radius_m - band[2];
  }
  return out;
}

nlohmann::json TrajectoryBand::summary() const {
  nlohmann::json planes = nlohmann::json::array();
  for (const TrajectoryPlaneResult& o : results())
    planes.push_back(
        {{"depth_below_tip_m", o.depth_below_tip_m},
         {"z_m", o.z_m},
         {"count", o.count},
         {"mass_kg", o.mass_kg},
         {"radius_band_m", {o.lower_radius_m, o.main_radius_m, o.upper_radius_m}},
         {"from_wall_band_m", {o.lower_from_wall_m, o.main_from_wall_m, o.upper_from_wall_m}}});
  return {{"planes", planes}};
}

void TrajectoryBand::write_csv(const std::filesystem::path& case_root) const {
  const auto dir = instrument_output_dir(case_root, settings_.name, span_.first_s);
  {
    auto out = open_csv(dir, "lines.csv",
                        "depth_below_tip_m,z_m,count,mass_kg,lower_radius_m,main_radius_m,"
                        "upper_radius_m,lower_from_wall_m,main_from_wall_m,upper_from_wall_m");
    for (const TrajectoryPlaneResult& o : results())
      out << csv_number(o.depth_below_tip_m) << ',' << csv_number(o.z_m) << ',' << o.count << ','
          << csv_number(o.mass_kg) << ',' << csv_number(o.lower_radius_m) << ','
          << csv_number(o.main_radius_m) << ',' << csv_number(o.upper_radius_m) << ','
          << csv_number(o.lower_from_wall_m) << ',' << csv_number(o.main_from_wall_m) << ','
          << csv_number(o.upper_from_wall_m) << '\n';
  }
  auto out = open_csv(dir, "crossings.csv",
                      "time_s,id,plane,x_m,y_m,z_m,radial_distance_m,mass_kg,diameter_m");
  for (const TrajectoryCrossing& c : crossings_)
    out << csv_number(c.time_s) << ',' << c.id << ',' << c.plane << ','
        << csv_number(c.position.x()) << ',' << csv_number(c.position.y()) << ','
        << csv_number(c.position.z()) << ',' << csv_number(c.radial_distance_m) << ','
        << csv_number(c.mass_kg) << ',' << csv_number(c.diameter_m) << '\n';
}

void TrajectoryBand::save_state(StateWriter& w) const {
  previous_.save(w);
  w.array(crossings_);
  span_.save(w);
}

void TrajectoryBand::load_state(StateReader& r) {
  previous_.load(r);
  r.array(crossings_);
  span_.load(r);
}

}  // namespace burden::dem
