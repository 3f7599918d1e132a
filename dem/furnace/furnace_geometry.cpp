#include "dem/furnace/furnace_geometry.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "dem/furnace/furnace_meshes.hpp"

namespace burden::dem {

namespace {

constexpr double kDegToRad = kPi / 180.0;
// A tilt of 90° (horizontal chute) or more cannot discharge: the range must stay below it.
constexpr double kTiltLimitDeg = 90.0;
// Fewest segments that still describe the semicircle (a coarser profile is a different shape).
constexpr int kMinSegmentsAround = 4;

double require_positive(const toml::table& t, const std::string& key, const TomlContext& c) {
  const double v = require_double(t, key, c);
  if (!(v > 0.0)) throw_input_error(c, key, "a positive number", fmt::format("{}", v));
  return v;
}

int get_int_at_least(const toml::table& t, const std::string& key, int fallback, int lo,
                     const TomlContext& c) {
  const long long v = get_int(t, key, fallback, c);
  if (v < lo || v > 100000)
    throw_input_error(c, key, fmt::format("an integer in [{}, 100000]", lo), fmt::format("{}", v));
  return static_cast<int>(v);
}

FeederPipeGeometry read_feeder(const toml::table& t, const TomlContext& c,
                               const std::string& default_material) {
  reject_unknown_keys(t, {"inner_diameter_m", "outlet_height_above_pivot_m", "length_m", "material"},
                      c);
  FeederPipeGeometry f;
  f.inner_diameter_m = require_positive(t, "inner_diameter_m", c);
  f.outlet_height_above_pivot_m = require_double(t, "outlet_height_above_pivot_m", c);
  if (!(f.outlet_height_above_pivot_m >= 0.0))
    throw_input_error(c, "outlet_height_above_pivot_m",
                      "a height >= 0 (the feeder outlet lies above the chute pivot)",
                      fmt::format("{}", f.outlet_height_above_pivot_m));
  f.length_m = require_positive(t, "length_m", c);
  f.material = get_string(t, "material", default_material, c);
  return f;
}

ChuteGeometry read_chute(const toml::table& t, const TomlContext& c) {
  std::vector<std::string> known{"length_m",        "cross_section",  "radius_m",
                                 "width_m",         "side_wall_height_m", "pivot_height_m",
                                 "pivot_radial_offset_m", "bottom_offset_m", "tilt_min_deg",
                                 "tilt_max_deg",    "liner_material", "segments_around",
                                 "segments_along"};
  known.insert(known.end(), chute_head_keys().begin(), chute_head_keys().end());
  reject_unknown_keys(t, known, c);
  ChuteGeometry g;
  g.length_m = require_positive(t, "length_m", c);
  const std::string section =
      get_choice(t, "cross_section", "semicircular", {"semicircular", "rectangular"}, c);
  // A key of the other cross-section is a mistake, not something to ignore silently.
  auto refuse = [&](const std::string& key, const std::string& instead) {
    if (t.contains(key))
      throw_input_error(c, key,
                        fmt::format("no '{}' for a {} chute (use {})", key, section, instead),
                        "the key is set");
  };
  if (section == "semicircular") {
    g.cross_section = ChuteCrossSection::Semicircular;
    refuse("width_m", "radius_m");
    refuse("side_wall_height_m", "radius_m");
    g.radius_m = require_positive(t, "radius_m", c);
  } else {
    g.cross_section = ChuteCrossSection::Rectangular;
    refuse("radius_m", "width_m and side_wall_height_m");
    g.width_m = require_positive(t, "width_m", c);
    g.side_wall_height_m = require_positive(t, "side_wall_height_m", c);
  }
  g.pivot_height_m = require_double(t, "pivot_height_m", c);
  g.pivot_radial_offset_m = get_double(t, "pivot_radial_offset_m", 0.0, c);
  if (!(g.pivot_radial_offset_m >= 0.0))
    throw_input_error(c, "pivot_radial_offset_m", "a distance >= 0 from the furnace axis",
                      fmt::format("{}", g.pivot_radial_offset_m));
  g.bottom_offset_m = get_double_in(t, "bottom_offset_m", 0.0, 0.0, g.length_m, c);
  g.tilt_min_deg = get_double_in(t, "tilt_min_deg", g.tilt_min_deg, 0.0, kTiltLimitDeg, c);
  g.tilt_max_deg = get_double_in(t, "tilt_max_deg", g.tilt_max_deg, 0.0, kTiltLimitDeg, c);
  if (!(g.tilt_max_deg > g.tilt_min_deg && g.tilt_max_deg < kTiltLimitDeg))
    throw_input_error(c, "tilt_max_deg",
                      fmt::format("a tilt above tilt_min_deg = {} and below {} degrees",
                                  g.tilt_min_deg, kTiltLimitDeg),
                      fmt::format("{}", g.tilt_max_deg));
  g.liner_material = require_string(t, "liner_material", c);
  g.segments_around = get_int_at_least(t, "segments_around", g.segments_around,
                                       kMinSegmentsAround, c);
  g.segments_along = get_int_at_least(t, "segments_along", g.segments_along, 1, c);
  g.head = read_chute_head(t, c, g.depth_m(), g.length_m);
  return g;
}

ThroatGeometry read_throat(const toml::table& t, const TomlContext& c,
                           const std::string& default_material) {
  reject_unknown_keys(t, {"radius_m", "z_min_m", "z_max_m", "material"}, c);
  ThroatGeometry g;
  g.radius_m = require_positive(t, "radius_m", c);
  g.z_min_m = require_double(t, "z_min_m", c);
  g.z_max_m = require_double(t, "z_max_m", c);
  if (!(g.z_max_m > g.z_min_m))
    throw_input_error(c, "z_max_m", fmt::format("a height above z_min_m = {}", g.z_min_m),
                      fmt::format("{}", g.z_max_m));
  g.material = get_string(t, "material", default_material, c);
  return g;
}

}  // namespace

FurnaceGeometry FurnaceGeometry::from_toml(const toml::table& furnace, const TomlContext& c) {
  reject_unknown_keys(furnace, {"feeder", "chute", "throat", "stock_line_height_m"}, c);
  FurnaceGeometry g;
  g.source_file = c.file;
  g.table_path = c.path;
  g.chute = read_chute(require_table(furnace, "chute", c), c.child("chute"));
  g.feeder = read_feeder(require_table(furnace, "feeder", c), c.child("feeder"),
                         g.chute.liner_material);
  g.throat = read_throat(require_table(furnace, "throat", c), c.child("throat"),
                         g.chute.liner_material);
  g.stock_line_height_m = require_double(furnace, "stock_line_height_m", c);
  g.validate(c);
  return g;
}

FurnaceGeometry FurnaceGeometry::from_file(const std::string& path) {
  const toml::table root = parse_toml_file(path);
  const TomlContext c{path, ""};
  return from_toml(require_table(root, "furnace", c), c.child("furnace"));
}

// Relations between the parts (each part was checked on its own while reading).
void FurnaceGeometry::validate(const TomlContext& c) const {
  const TomlContext cc = c.child("chute"), fc = c.child("feeder"), tc = c.child("throat");
  if (!(stock_line_height_m >= throat.z_min_m && stock_line_height_m < chute.pivot_height_m))
    throw_input_error(c, "stock_line_height_m",
                      fmt::format("a height between the throat's z_min_m = {} and the chute pivot "
                                  "height {}",
                                  throat.z_min_m, chute.pivot_height_m),
                      fmt::format("{}", stock_line_height_m));
  if (!(chute.pivot_radial_offset_m < throat.radius_m))
    throw_input_error(cc, "pivot_radial_offset_m",
                      fmt::format("a distance from the axis below the throat radius {} m",
                                  throat.radius_m),
                      fmt::format("{}", chute.pivot_radial_offset_m));
  if (!(feeder.inner_diameter_m < 2.0 * throat.radius_m))
    throw_input_error(fc, "inner_diameter_m",
                      fmt::format("a pipe narrower than the throat (diameter {} m)",
                                  2.0 * throat.radius_m),
                      fmt::format("{}", feeder.inner_diameter_m));
  // The chute must swing through its whole range inside the throat, and its upper end (the
  // head included) must stay below the feeder outlet at every tilt of the range.
  const TriangleMesh body = chute_mesh();
  for (double tilt : {chute.tilt_min_deg, chute.tilt_max_deg}) {
    double r_max = 0.0;
    for (const Vec3& v : body.vertices) {
      const Vec3 w = body_point_at_tilt(v, tilt);
      r_max = std::max(r_max, std::hypot(w.x(), w.y()));
    }
    if (!(r_max < throat.radius_m))
      throw_input_error(tc, "radius_m",
                        fmt::format("a throat wider than the chute's reach at its tilt limit {}° "
                                    "({:.4g} m from the axis; shorten the chute or narrow "
                                    "chute.tilt_max_deg)",
                                    tilt, r_max),
                        fmt::format("{}", throat.radius_m));
  }
  double z_top = -1e300;
  for (const Vec3& v : body.vertices) z_top = std::max(z_top, highest_z_in_tilt_range(v));
  const double z_outlet = chute.pivot_height_m + feeder.outlet_height_above_pivot_m;
  if (!(z_top < z_outlet))
    throw_input_error(fc, "outlet_height_above_pivot_m",
                      fmt::format("a feeder outlet above the chute's upper end and head at every "
                                  "tilt in [{}, {}]° (they reach {:.4g} m above the pivot; "
                                  "lower chute.head_* or raise the outlet)",
                                  chute.tilt_min_deg, chute.tilt_max_deg,
                                  z_top - chute.pivot_height_m),
                      fmt::format("{}", feeder.outlet_height_above_pivot_m));
}

void FurnaceGeometry::check_particle_fits(double max_diameter_m) const {
  const TomlContext fc = feeder_context(), cc = chute_context();
  if (!(max_diameter_m > 0.0))
    throw InputError(fmt::format("{}: the largest particle diameter must be positive, found {}",
                                 source_file, max_diameter_m));
  if (!(max_diameter_m < feeder.inner_diameter_m))
    throw_input_error(fc, "inner_diameter_m",
                      fmt::format("a feeder pipe wider than the largest particle ({} m): widen the "
                                  "pipe or drop the largest size class",
                                  max_diameter_m),
                      fmt::format("{} m", feeder.inner_diameter_m));
  if (chute.cross_section == ChuteCrossSection::Semicircular) {
    if (!(max_diameter_m < 2.0 * chute.radius_m))
      throw_input_error(cc, "radius_m",
                        fmt::format("a chute radius above the largest particle radius ({} m): "
                                    "enlarge the chute or drop the largest size class",
                                    0.5 * max_diameter_m),
                        fmt::format("{} m", chute.radius_m));
    return;
  }
  if (!(max_diameter_m < chute.width_m))
    throw_input_error(cc, "width_m",
                      fmt::format("a chute wider than the largest particle ({} m): widen the "
                                  "chute or drop the largest size class",
                                  max_diameter_m),
                      fmt::format("{} m", chute.width_m));
  // A sphere whose centre is above the rim is not held by the side wall.
  if (!(0.5 * max_diameter_m < chute.side_wall_height_m))
    throw_input_error(cc, "side_wall_height_m",
                      fmt::format("side walls higher than the largest particle radius ({} m): "
                                  "raise the walls or drop the largest size class",
                                  0.5 * max_diameter_m),
                      fmt::format("{} m", chute.side_wall_height_m));
}

void FurnaceGeometry::check_tilt(double tilt_deg, const TomlContext& c,
                                 const std::string& key) const {
  if (!(tilt_deg >= chute.tilt_min_deg && tilt_deg <= chute.tilt_max_deg))
    throw_input_error(c, key,
                      fmt::format("a tilt from the vertical within the chute's range [{}, {}] "
                                  "degrees ({}.chute.tilt_min_deg/tilt_max_deg)",
                                  chute.tilt_min_deg, chute.tilt_max_deg, table_path),
                      fmt::format("{}", tilt_deg));
  double z_low = 1e300;
  for (const Vec3& v : chute_mesh().vertices) z_low = std::min(z_low, body_point_at_tilt(v, tilt_deg).z());
  if (!(z_low > stock_line_height_m))
    throw_input_error(c, key,
                      fmt::format("a tilt at which the chute stays above the stock line (z = {} "
                                  "m); its lowest point would be at z = {:.4g} m",
                                  stock_line_height_m, z_low),
                      fmt::format("{}", tilt_deg));
}

// A body point d = (x, ·, z) from the pivot rises to z_p + x sin θ + z cos θ; over the tilt
// range that peaks at the ends or, between them, at tan θ = x / z (height |(x, z)|). The head
// sticks up behind the pivot, so its top is highest at an intermediate tilt.
double FurnaceGeometry::highest_z_in_tilt_range(const Vec3& body) const {
  const Vec3 d = body - pivot_position();
  double z = -1e300;
  for (double tilt : {chute.tilt_min_deg, chute.tilt_max_deg})
    z = std::max(z, body_point_at_tilt(body, tilt).z());
  const double peak_deg = std::atan2(d.x(), d.z()) / kDegToRad;
  if (peak_deg > chute.tilt_min_deg && peak_deg < chute.tilt_max_deg)
    z = std::max(z, pivot_position().z() + std::hypot(d.x(), d.z()));
  return z;
}

Vec3 FurnaceGeometry::pivot_position() const {
  return {chute.pivot_radial_offset_m, 0.0, chute.pivot_height_m};
}

double FurnaceGeometry::chute_inner_width_m() const {
  return chute.cross_section == ChuteCrossSection::Semicircular ? 2.0 * chute.radius_m
                                                                : chute.width_m;
}

TriangleMesh FurnaceGeometry::chute_mesh() const {
  std::vector<Vec3> profile;
  if (chute.cross_section == ChuteCrossSection::Semicircular) {
    profile = semicircular_profile(chute.radius_m, chute.bottom_offset_m, chute.segments_around);
  } else {
    // Share the segments between the walls and the bottom in proportion to their widths.
    const double h = chute.side_wall_height_m, w = chute.width_m;
    const int n_wall = std::max(1, static_cast<int>(std::lround(chute.segments_around * h / (w + 2 * h))));
    const int n_width = std::max(1, chute.segments_around - 2 * n_wall);
    profile = rectangular_profile(w, h, chute.bottom_offset_m, n_width, n_wall);
  }
  TriangleMesh m =
      chute.head.closed
          ? chute_mesh_with_head(profile, -chute.bottom_offset_m, chute.length_m,
                                 chute.segments_along, chute.head)
          : extrude_profile(profile, false, Vec3(0.0, 0.0, -chute.length_m), chute.segments_along);
  const Vec3 p = pivot_position();
  for (Vec3& v : m.vertices) v += p;
  return m;
}

TriangleMesh FurnaceGeometry::feeder_mesh(int n_around, int m_along) const {
  const Vec3 outlet(0.0, 0.0, chute.pivot_height_m + feeder.outlet_height_above_pivot_m);
  return open_cylinder_mesh(outlet, Vec3::UnitZ(), 0.5 * feeder.inner_diameter_m,
                            feeder.length_m, n_around, m_along);
}

TriangleMesh FurnaceGeometry::throat_mesh(int n_around, int m_along) const {
  return open_cylinder_mesh(Vec3(0.0, 0.0, throat.z_min_m), Vec3::UnitZ(), throat.radius_m,
                            throat.z_max_m - throat.z_min_m, n_around, m_along);
}

CylinderWall FurnaceGeometry::throat_wall() const {
  CylinderWall w;
  w.axis_point = Vec3(0.0, 0.0, throat.z_min_m);
  w.axis = Vec3::UnitZ();
  w.radius_m = throat.radius_m;
  w.inside = true;
  w.z_min_m = 0.0;
  w.z_max_m = throat.z_max_m - throat.z_min_m;
  return w;
}

// Tilting turns the chute about the horizontal axis through the pivot perpendicular to its
// vertical plane; the axis is -y so that a positive tilt swings the tip outwards (+x).
Vec3 FurnaceGeometry::body_point_at_tilt(const Vec3& body, double tilt_deg) const {
  const Vec3 p = pivot_position();
  return p + Eigen::AngleAxisd(tilt_deg * kDegToRad, -Vec3::UnitY()) * (body - p);
}

}  // namespace burden::dem
