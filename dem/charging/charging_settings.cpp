#include "dem/charging/charging_settings.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "dem/charging/charging_sections.hpp"

namespace burden::dem {

namespace {

// The derived insertion region: a disk just inside the feeder pipe at its upper end, deep
// enough for several layers of the largest particles (the feeder places them at random and
// needs room to do so at the solid fraction of the falling stream).
constexpr double kRegionRadiusFraction = 0.98;  // of the pipe radius: clear of the facets
constexpr double kRegionDepthDiameters = 4.0;   // region depth in largest diameters
// The derived out-of-domain box reaches this many largest diameters beyond the throat and the
// feeder pipe's top: a particle out there has left the furnace (through a gap or a bug).
constexpr double kDomainMarginDiameters = 5.0;
// The largest blast furnaces charge ~1e3 kg/s while a hopper discharges; ten times that is a
// typo (1e300) or a unit mistake (t/h typed as kg/s is 3.6x smaller, not larger).
constexpr double kMaxMassFlow_kg_per_s = 1e4;

/// A [[materials]] entry that must be a wall material (chute liner, feeder pipe, throat).
int wall_material(const CaseFile& cf, const std::string& name, const TomlContext& c,
                  const std::string& key) {
  const int m = cf.materials.find(name);
  if (m < 0) {
    std::vector<std::string> walls;
    for (std::size_t k = 0; k < cf.materials.size(); ++k)
      if (cf.materials[static_cast<int>(k)].is_wall)
        walls.push_back(cf.materials[static_cast<int>(k)].name);
    throw_input_error(c, key,
                      fmt::format("the name of a wall material of [[materials]] ({})",
                                  walls.empty() ? "none defined: add one with is_wall = true"
                                                : fmt::format("{}", fmt::join(walls, ", "))),
                      fmt::format("'{}'", name));
  }
  if (!cf.materials[m].is_wall)
    throw_input_error(c, key, "a wall material (is_wall = true in [[materials]])",
                      fmt::format("particle material '{}'", name));
  return m;
}

toml::array vec3_array(const Vec3& v) { return toml::array{v.x(), v.y(), v.z()}; }

/// The [feed.region] the feeder pipe implies: a disk inside the pipe at its upper end, the
/// particles moving down the pipe axis.
toml::table region_from_feeder(const FurnaceGeometry& g, double max_diameter_m) {
  const double z_top =
      g.chute.pivot_height_m + g.feeder.outlet_height_above_pivot_m + g.feeder.length_m;
  const double r_max = 0.5 * max_diameter_m;
  toml::table region;
  region.insert("centre_m", vec3_array(Vec3(0.0, 0.0, z_top)));
  region.insert("radius_m", kRegionRadiusFraction * 0.5 * g.feeder.inner_diameter_m);
  region.insert("normal", vec3_array(Vec3(0.0, 0.0, -1.0)));
  region.insert("height_range_m",
                toml::array{r_max, r_max + kRegionDepthDiameters * max_diameter_m});
  return region;
}

/// A region given in the case must lie inside the throat and above the stock line.
void check_region_inside(const InsertionRegion& r, const FurnaceGeometry& g, const TomlContext& c) {
  const double radial = std::hypot(r.centre_m.x(), r.centre_m.y()) + r.radius_m;
  if (!(radial < g.throat.radius_m))
    throw_input_error(
        c, "centre_m",
        fmt::format("an insertion region inside the throat (radius {} m)", g.throat.radius_m),
        fmt::format("a region reaching {:.4g} m from the axis", radial));
  const double z_low = std::min(r.centre_m.z() + r.height_min_m * r.normal.z(),
                                r.centre_m.z() + r.height_max_m * r.normal.z());
  if (!(z_low > g.stock_line_height_m))
    throw_input_error(
        c, "centre_m",
        fmt::format("an insertion region above the stock line (z = {} m)", g.stock_line_height_m),
        fmt::format("a region reaching down to z = {:.4g} m", z_low));
}

/// Every tilt of [charging] against the chute's range, each under the key the user wrote (the
/// kinematics would report a bad first tilt as its default initial_tilt_deg).
void check_tilts(const toml::table& t, const TomlContext& c, const FurnaceGeometry& g) {
  if (const toml::node* n = t.get("tilt_angle_deg"); n && n->is_number())
    g.check_tilt(n->value<double>().value_or(0.0), c, "tilt_angle_deg");
  const toml::array* rows = t.get("matrix") ? t.get("matrix")->as_array() : nullptr;
  if (!rows) return;
  for (std::size_t k = 0; k < rows->size(); ++k) {
    const toml::array* row = rows->get(k)->as_array();
    if (row && !row->empty() && row->get(0)->is_number())
      g.check_tilt(row->get(0)->value<double>().value_or(0.0), c, fmt::format("matrix[{}]", k));
  }
}

void read_feed(const CaseFile& cf, ChargingSettings& s) {
  const TomlContext root = cf.context(), fc = root.child("feed");
  toml::table feed = require_table(cf.table, "feed", root);
  if (feed.contains("mass_flow_kg_per_s"))
    require_double_in(feed, "mass_flow_kg_per_s", 0.0, kMaxMassFlow_kg_per_s, fc);
  // Sizes first: the derived region's depth depends on the largest particle.
  const SizeSchedule sizes = SizeSchedule::from_toml(feed, fc);
  // Refused before step 0: a particle that cannot pass the feeder pipe or the chute.
  s.furnace.check_particle_fits(sizes.max_diameter_m());
  const bool region_given = feed.contains("region");
  if (!region_given) {
    const double depth_m = (0.5 + kRegionDepthDiameters) * sizes.max_diameter_m();
    if (!(depth_m < s.furnace.feeder.length_m))
      throw_input_error(root.child("furnace").child("feeder"), "length_m",
                        fmt::format("a pipe longer than the insertion region it holds ({:.4g} m; "
                                    "or give [feed.region] yourself)",
                                    depth_m),
                        fmt::format("{} m", s.furnace.feeder.length_m));
    feed.insert("region", region_from_feeder(s.furnace, sizes.max_diameter_m()));
  }
  // [simulation] seed is the seed of every random draw unless the feed has its own.
  if (!feed.contains("seed")) feed.insert("seed", static_cast<std::int64_t>(cf.run.seed));
  s.feeder = FeederSettings::from_toml(feed, fc);
  s.feeder.resolve_material(cf.materials, fc);
  if (region_given) check_region_inside(s.feeder.region, s.furnace, fc.child("region"));
}

void read_sink(const CaseFile& cf, ChargingSettings& s) {
  const FurnaceGeometry& g = s.furnace;
  s.sink.z_stock_line_m = g.stock_line_height_m;
  s.sink.keep_records = true;
  s.sink.has_domain = true;
  if (cf.run.has_domain) {
    s.sink.domain_min_m = cf.run.domain_min_m;
    s.sink.domain_max_m = cf.run.domain_max_m;
    return;
  }
  const double margin = kDomainMarginDiameters * s.feeder.sizes.max_diameter_m();
  const double r = g.throat.radius_m + margin;
  const double z_top =
      g.chute.pivot_height_m + g.feeder.outlet_height_above_pivot_m + g.feeder.length_m;
  s.sink.domain_min_m = Vec3(-r, -r, std::min(g.throat.z_min_m, g.stock_line_height_m) - margin);
  s.sink.domain_max_m = Vec3(r, r, std::max(z_top, g.throat.z_max_m) + margin);
}

}  // namespace

ChargingSettings ChargingSettings::from_toml(const CaseFile& cf) {
  const TomlContext root = cf.context();
  for (const char* section : {"furnace", "charging", "feed"})
    if (!cf.table.contains(section))
      throw_input_error(root, section,
                        "the three sections of a chute-charging case: [furnace], [charging] and "
                        "[feed]",
                        fmt::format("no [{}]", section));
  // Nothing reads a top-level [chute]: a case that has one means something the run ignores.
  if (cf.table.contains("chute"))
    throw_input_error(root, "chute",
                      "no top-level [chute] in a charging case (the chute's geometry is "
                      "[furnace.chute], its motion [charging])",
                      "a [chute] section");
  ChargingSettings s;
  s.source_file = cf.file.string();
  s.furnace =
      FurnaceGeometry::from_toml(require_table(cf.table, "furnace", root), root.child("furnace"));
  const toml::table& charging = require_table(cf.table, "charging", root);
  check_tilts(charging, root.child("charging"), s.furnace);
  const ChuteKinematics k = ChuteKinematics::from_toml(charging, root.child("charging"), s.furnace);
  s.motion = k.settings();

  const TomlContext fc = root.child("furnace");
  s.liner_material =
      wall_material(cf, s.furnace.chute.liner_material, fc.child("chute"), "liner_material");
  s.feeder_material = wall_material(cf, s.furnace.feeder.material, fc.child("feeder"), "material");
  s.throat_material = wall_material(cf, s.furnace.throat.material, fc.child("throat"), "material");

  read_feed(cf, s);
  read_sink(cf, s);
  s.rods = charging_detail::read_rods(cf, s.furnace);
  charging_detail::read_instruments(cf, k, s);
  return s;
}

ChuteKinematics ChargingSettings::kinematics() const {
  return ChuteKinematics(furnace, motion, {source_file, "charging"});
}

double ChargingSettings::end_time_s() const { return kinematics().total_duration_s(); }

double ChargingSettings::estimated_particles() const {
  const double t0 = std::max(0.0, feeder.t_start_s);
  const double t1 = std::min(end_time_s(), feeder.t_end_s);
  if (!(t1 > t0)) return 0.0;
  const double mass = std::min(feeder.mass_flow_kg_per_s * (t1 - t0), feeder.total_mass_kg);
  // The size mix of the middle of the feed window stands for the whole (exact when constant).
  const double mean_mass =
      feeder.sizes.at(0.5 * (t0 + t1)).mean_particle_mass_kg(feeder.density_kg_per_m3);
  return mass / mean_mass;
}

bool is_charging_case(const CaseFile& cf) {
  return cf.table.contains("furnace") || cf.table.contains("charging") || cf.table.contains("feed");
}

void prepare_settings(const ChargingSettings& s, SimulationSettings& settings) {
  const double d_min = s.feeder.sizes.min_diameter_m(), d_max = s.feeder.sizes.max_diameter_m();
  settings.min_radius_m =
      settings.min_radius_m > 0 ? std::min(settings.min_radius_m, 0.5 * d_min) : 0.5 * d_min;
  settings.max_radius_m = std::max(settings.max_radius_m, 0.5 * d_max);
  settings.min_density_kg_per_m3 =
      settings.min_density_kg_per_m3 > 0
          ? std::min(settings.min_density_kg_per_m3, s.feeder.density_kg_per_m3)
          : s.feeder.density_kg_per_m3;
}

}  // namespace burden::dem
