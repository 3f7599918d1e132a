// [[rods]], [instruments], [outlet] and [landing] of a charging case (keys and defaults:
// docs/case-file-charging.md; the instruments' definitions: docs/instruments.md).
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <set>

#include "dem/charging/charging_sections.hpp"

namespace burden::dem::charging_detail {

namespace {

constexpr double kDegToRad = kPi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
// A rod at ±90° would hang vertically and one beyond would point out of the furnace.
constexpr double kMaxInsertionAngleDeg = 90.0;
constexpr double kDefaultRodBin_m = 0.01;
constexpr double kDefaultSampleInterval_s = 1e-3;  // docs/instruments.md: 1 µm sag per sample
constexpr double kDefaultMassFlowBin_s = 0.1;
constexpr double kDefaultGateHalfWidthDeg = 10.0;  // the chute "just beside the camera"
constexpr double kFullCircleDeg = 180.0;           // a gate this wide accepts every frame
// Default outlet window, in largest particle diameters: a slab a few diameters thick, the
// section rectangle around the chute's cross-section with a margin for the particles the
// stream carries above the rim or beside the trough.
constexpr double kSlabHalfThicknessDiameters = 1.5;
constexpr double kWindowMarginDiameters = 1.0;
constexpr double kWindowTopMarginDiameters = 2.0;
constexpr std::int64_t kDefaultPIVMinParticles = 5;
constexpr std::int64_t kDefaultWidthMinParticles = 10;
constexpr double kDefaultStragglerFraction = 0.01;
constexpr int kDefaultLandingBins = 40;  // across the throat radius

// Instrument folders under postProcessing/burden/: a rod may not take one of these names.
const std::vector<std::string>& reserved_names() {
  static const std::vector<std::string> n{"outletPIV",      "flowWidth",           "outletMassFlow",
                                          "trajectoryBand", "landingDistribution", "stockLine"};
  return n;
}

bool is_folder_name(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char ch) {
    return std::isalnum(ch) || ch == '_' || ch == '-';
  });
}

double require_positive(const toml::table& t, const std::string& key, const TomlContext& c) {
  const double v = require_double(t, key, c);
  if (!(v > 0.0)) throw_input_error(c, key, "a positive number", fmt::format("{}", v));
  return v;
}

double get_positive(const toml::table& t, const std::string& key, double fallback,
                    const TomlContext& c) {
  const double v = get_double(t, key, fallback, c);
  if (!(v > 0.0)) throw_input_error(c, key, "a positive number", fmt::format("{}", v));
  return v;
}

std::size_t get_count(const toml::table& t, const std::string& key, std::int64_t fallback,
                      const TomlContext& c) {
  const long long v = get_int(t, key, fallback, c);
  if (v < 1) throw_input_error(c, key, "an integer >= 1", fmt::format("{}", v));
  return static_cast<std::size_t>(v);
}

RodSpec read_rod(const toml::table& t, const TomlContext& c, const FurnaceGeometry& g,
                 std::size_t index) {
  reject_unknown_keys(t,
                      {"name", "azimuth_deg", "insertion_angle_deg", "z_m", "wall_end_radius_m",
                       "length_m", "diameter_m", "bin_m"},
                      c);
  RodSpec r;
  r.rod.name = get_string(t, "name", fmt::format("rod{}", index), c);
  if (!is_folder_name(r.rod.name))
    throw_input_error(c, "name", "a name of letters, digits, '_' and '-' (it names a folder)",
                      fmt::format("'{}'", r.rod.name));
  if (std::find(reserved_names().begin(), reserved_names().end(), r.rod.name) !=
      reserved_names().end())
    throw_input_error(c, "name", "a name not used by another instrument",
                      fmt::format("'{}'", r.rod.name));
  const double azimuth_deg = require_double(t, "azimuth_deg", c);
  r.rod.azimuth_rad = azimuth_deg * kDegToRad;
  r.rod.insertion_angle_deg = require_double(t, "insertion_angle_deg", c);
  if (!(std::abs(r.rod.insertion_angle_deg) < kMaxInsertionAngleDeg))
    throw_input_error(c, "insertion_angle_deg",
                      "an angle from the horizontal in (-90, 90) degrees (at 90 the rod hangs "
                      "vertically, beyond it points out of the furnace)",
                      fmt::format("{}", r.rod.insertion_angle_deg));
  r.z_m = require_double(t, "z_m", c);
  if (!(r.z_m > g.stock_line_height_m && r.z_m <= g.throat.z_max_m))
    throw_input_error(c, "z_m",
                      fmt::format("a wall-end height inside the furnace, above the stock line "
                                  "(z = {} m) and at most the throat's top z_max_m = {} m",
                                  g.stock_line_height_m, g.throat.z_max_m),
                      fmt::format("{} m", r.z_m));
  r.wall_end_radius_m = get_double(t, "wall_end_radius_m", g.throat.radius_m, c);
  if (!(r.wall_end_radius_m > 0.0 && r.wall_end_radius_m <= g.throat.radius_m))
    throw_input_error(c, "wall_end_radius_m",
                      fmt::format("a wall end inside the furnace: a distance from the axis in "
                                  "(0, {}] m (the throat radius)",
                                  g.throat.radius_m),
                      fmt::format("{} m", r.wall_end_radius_m));
  r.rod.length_m = require_positive(t, "length_m", c);
  if (!(r.rod.length_m <= 2.0 * g.throat.radius_m))
    throw_input_error(c, "length_m",
                      fmt::format("a rod no longer than the throat diameter {} m (a longer one "
                                  "would leave the furnace on the far side)",
                                  2.0 * g.throat.radius_m),
                      fmt::format("{} m", r.rod.length_m));
  r.rod.rod_diameter_m = require_positive(t, "diameter_m", c);
  r.rod.bin_width_m = get_positive(t, "bin_m", kDefaultRodBin_m, c);
  const Vec3 e_r(std::cos(r.rod.azimuth_rad), std::sin(r.rod.azimuth_rad), 0.0);
  r.rod.wall_end_m = r.wall_end_radius_m * e_r + Vec3(0.0, 0.0, r.z_m);
  // The rod's convention (metering_rod.hpp): d = cos θ (−e_r) − sin θ e_z.
  const double theta = r.rod.insertion_angle_deg * kDegToRad;
  const Vec3 tip = r.rod.wall_end_m +
                   r.rod.length_m * (-std::cos(theta) * e_r - std::sin(theta) * Vec3::UnitZ());
  const double tip_radius = std::hypot(tip.x(), tip.y());
  if (!(tip_radius <= g.throat.radius_m))
    throw_input_error(
        c, "length_m",
        fmt::format("a rod whose tip stays inside the throat (radius {} m)", g.throat.radius_m),
        fmt::format("a tip {:.4g} m from the axis", tip_radius));
  if (!(tip.z() > g.stock_line_height_m && tip.z() <= g.throat.z_max_m))
    throw_input_error(c, "length_m",
                      fmt::format("a rod whose tip lies between the stock line (z = {} m) and "
                                  "the throat's top ({} m)",
                                  g.stock_line_height_m, g.throat.z_max_m),
                      fmt::format("a tip at z = {:.4g} m", tip.z()));
  return r;
}

OutletWindow read_window(const toml::table& t, const TomlContext& c, const FurnaceGeometry& g,
                         double d_max) {
  const double half_width = 0.5 * g.chute_inner_width_m();
  const double depth = g.chute.cross_section == ChuteCrossSection::Semicircular
                           ? g.chute.radius_m
                           : g.chute.side_wall_height_m;
  OutletWindow w;
  w.half_thickness_m =
      get_positive(t, "slab_half_thickness_m", kSlabHalfThicknessDiameters * d_max, c);
  w.lateral_half_width_m =
      get_positive(t, "lateral_half_width_m", half_width + kWindowMarginDiameters * d_max, c);
  w.normal_min_m = get_double(t, "normal_min_m", -kWindowMarginDiameters * d_max, c);
  w.normal_max_m = get_double(t, "normal_max_m", depth + kWindowTopMarginDiameters * d_max, c);
  if (!(w.normal_max_m > w.normal_min_m))
    throw_input_error(c, "normal_max_m",
                      fmt::format("a value above normal_min_m = {}", w.normal_min_m),
                      fmt::format("{}", w.normal_max_m));
  return w;
}

/// The PIV camera's default (docs/instruments.md): on the throat wall, on the line through the
/// outlet centre along the camera side s = cos β n + sin β lateral of the chute standing at
/// the camera azimuth and the case's first tilt, aimed back along −s at the outlet centre.
struct CameraDefault {
  Vec3 outlet_centre_m;  // of the chute beside the camera
  Vec3 position_m;
  Vec3 direction;
};

CameraDefault default_camera(const ChuteKinematics& k, const ChargingSettings& s) {
  const FurnaceGeometry& g = s.furnace;
  const double tilt_deg = s.motion.matrix.front().tilt_angle_deg;
  const double az = s.piv.gate.centre_rad, beta = s.piv.view_angle_rad;
  const Vec3 o_body = k.outlet_centre_body();
  const Vec3 o = g.body_point_at_tilt(o_body, tilt_deg);
  // Body frame of the chute (ChuteKinematics::frame): flow along −z, chute normal along +x.
  const Vec3 flow = g.body_point_at_tilt(o_body - Vec3::UnitZ(), tilt_deg) - o;
  const Vec3 normal = g.body_point_at_tilt(o_body + Vec3::UnitX(), tilt_deg) - o;
  const Mat3 Rz = Eigen::AngleAxisd(az, Vec3::UnitZ()).toRotationMatrix();
  const ChuteFrame f = ChuteFrame::make(Rz * o, Rz * flow, Rz * normal, az);
  const Vec3 side = std::cos(beta) * f.chute_normal + std::sin(beta) * f.lateral;
  // |(O + L s)_xy| = R: the root L > 0 (the outlet lies inside the throat, so c < 0).
  const Eigen::Vector2d O = f.outlet_centre.head<2>(), S = side.head<2>();
  const double R = g.throat.radius_m;
  const double qa = S.squaredNorm(), qb = 2.0 * O.dot(S), qc = O.squaredNorm() - R * R;
  const double L =
      qa > 0.0 && qc < 0.0 ? (-qb + std::sqrt(qb * qb - 4.0 * qa * qc)) / (2.0 * qa) : 0.0;
  return {f.outlet_centre, f.outlet_centre + L * side, -side};
}

void read_camera(const toml::table& t, const TomlContext& c, const ChuteKinematics& k,
                 ChargingSettings& s) {
  const CameraDefault cam = default_camera(k, s);
  s.piv.camera_position_m = get_vec3(t, "camera_position_m", cam.position_m, c);
  const Vec3 d = get_vec3(t, "camera_view_direction", cam.direction, c);
  if (!(d.norm() > 0.0))
    throw_input_error(c, "camera_view_direction",
                      "a non-zero direction (the camera's optical axis)", "[0, 0, 0]");
  s.piv.camera_view_direction = d.normalized();
  if (!((cam.outlet_centre_m - s.piv.camera_position_m).dot(s.piv.camera_view_direction) > 0.0))
    throw_input_error(c, "camera_view_direction",
                      "a camera that looks towards the chute outlet at the camera azimuth "
                      "(camera_azimuth_deg)",
                      "the outlet behind the camera");
}

void read_outlet(const CaseFile& cf, const ChuteKinematics& k, ChargingSettings& s) {
  const TomlContext root = cf.context(), c = root.child("outlet");
  static const toml::table empty;
  const toml::table* found = find_table(cf.table, "outlet", root);
  const toml::table& t = found ? *found : empty;
  reject_unknown_keys(
      t,
      {"camera_azimuth_deg", "gate_half_width_deg", "view_angle_deg", "slab_half_thickness_m",
       "lateral_half_width_m", "normal_min_m", "normal_max_m", "surface_depth_m",
       "surface_bin_width_m", "min_particles", "straggler_fraction", "flow_width_min_particles",
       "camera_position_m", "camera_view_direction"},
      c);
  const double d_max = s.feeder.sizes.max_diameter_m();
  const OutletWindow window = read_window(t, c, s.furnace, d_max);
  AzimuthGate gate;
  gate.centre_rad = wrap_angle_rad(get_double(t, "camera_azimuth_deg", 0.0, c) * kDegToRad);
  const double gate_deg = get_double(t, "gate_half_width_deg", kDefaultGateHalfWidthDeg, c);
  if (!(gate_deg > 0.0))
    throw_input_error(c, "gate_half_width_deg",
                      "a positive half-width in degrees (180 or more: every frame)",
                      fmt::format("{}", gate_deg));
  gate.half_width_rad = gate_deg >= kFullCircleDeg ? kPi : gate_deg * kDegToRad;
  const double view_rad = get_double(t, "view_angle_deg", 0.0, c) * kDegToRad;

  s.piv.window = window;
  s.piv.gate = gate;
  s.piv.view_angle_rad = view_rad;
  s.piv.surface_depth_m = get_double_in(t, "surface_depth_m", 0.0, 0.0, kInf, c);
  s.piv.surface_bin_width_m = get_double_in(t, "surface_bin_width_m", 0.0, 0.0, kInf, c);
  s.piv.min_particles = get_count(t, "min_particles", kDefaultPIVMinParticles, c);
  read_camera(t, c, k, s);

  s.flow_width.window = window;
  s.flow_width.gate = gate;
  s.flow_width.view_angle_rad = view_rad;
  s.flow_width.straggler_fraction =
      get_double(t, "straggler_fraction", kDefaultStragglerFraction, c);
  if (!(s.flow_width.straggler_fraction >= 0.0 && s.flow_width.straggler_fraction < 0.5))
    throw_input_error(c, "straggler_fraction", "a fraction in [0, 0.5)",
                      fmt::format("{}", s.flow_width.straggler_fraction));
  s.flow_width.min_particles =
      get_count(t, "flow_width_min_particles", kDefaultWidthMinParticles, c);

  s.mass_flow.window = window;
}

void read_trajectory(const toml::table* t, const TomlContext& c, const ChuteKinematics& k,
                     ChargingSettings& s) {
  s.trajectory_tilt_deg = s.motion.matrix.front().tilt_angle_deg;
  s.trajectory.planes.clear();
  if (!t) return;
  reject_unknown_keys(*t, {"depths_below_tip_m", "tilt_angle_deg"}, c);
  s.trajectory_tilt_deg = get_double(*t, "tilt_angle_deg", s.trajectory_tilt_deg, c);
  s.furnace.check_tilt(s.trajectory_tilt_deg, c, "tilt_angle_deg");
  s.trajectory.tip_z_m =
      s.furnace.body_point_at_tilt(k.outlet_centre_body(), s.trajectory_tilt_deg).z();
  const std::vector<double> depths = get_doubles(*t, "depths_below_tip_m", c);
  if (depths.empty() || depths.size() > TrajectoryBandSettings::kMaxPlanes)
    throw_input_error(c, "depths_below_tip_m",
                      fmt::format("a list of 1 to {} depths below the chute tip [m]",
                                  TrajectoryBandSettings::kMaxPlanes),
                      fmt::format("{} values", depths.size()));
  for (double depth : depths) {
    const double z = s.trajectory.tip_z_m - depth;
    if (!(depth > 0.0 && z > s.furnace.stock_line_height_m))
      throw_input_error(
          c, "depths_below_tip_m",
          fmt::format("depths > 0 whose planes lie above the stock line (the tip "
                      "is at z = {:.4g} m at {}°, the stock line at {} m)",
                      s.trajectory.tip_z_m, s.trajectory_tilt_deg, s.furnace.stock_line_height_m),
          fmt::format("{} m", depth));
    s.trajectory.planes.push_back({depth, s.furnace.throat.radius_m});
  }
}

void read_landing(const CaseFile& cf, ChargingSettings& s) {
  const TomlContext root = cf.context(), c = root.child("landing");
  static const toml::table empty;
  const toml::table* found = find_table(cf.table, "landing", root);
  const toml::table& t = found ? *found : empty;
  if (t.contains("z_stock_line_m") || t.contains("stock_line_height_m"))
    throw_input_error(c, t.contains("z_stock_line_m") ? "z_stock_line_m" : "stock_line_height_m",
                      "no stock line here: it is furnace.stock_line_height_m", "the key is set");
  reject_unknown_keys(t, {"radial_bin_width_m", "max_radius_m"}, c);
  const double R = s.furnace.throat.radius_m;
  s.landing.max_radius_m = get_positive(t, "max_radius_m", R, c);
  s.landing.radial_bin_width_m = get_positive(t, "radial_bin_width_m", R / kDefaultLandingBins, c);
  // Size classes: the diameters of the feed's first and last distribution (a diameter only a
  // middle knot of a schedule has falls into the nearest class).
  std::set<double> diameters;
  for (double tk : {-kInf, kInf}) {
    const SizeDistribution d = s.feeder.sizes.at(tk);
    for (std::size_t k = 0; k < d.size(); ++k) diameters.insert(d.diameter_m(k));
  }
  s.landing.size_class_diameters_m.assign(diameters.begin(), diameters.end());
}

}  // namespace

std::vector<RodSpec> read_rods(const CaseFile& cf, const FurnaceGeometry& furnace) {
  const TomlContext root = cf.context();
  std::vector<RodSpec> rods;
  std::set<std::string> names;
  const auto tables = get_table_array(cf.table, "rods", root);
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const TomlContext c = root.child(fmt::format("rods[{}]", i));
    RodSpec r = read_rod(*tables[i], c, furnace, i);
    if (!names.insert(r.rod.name).second)
      throw_input_error(c, "name", "a rod name not used before", fmt::format("'{}'", r.rod.name));
    rods.push_back(std::move(r));
  }
  return rods;
}

void read_instruments(const CaseFile& cf, const ChuteKinematics& kinematics, ChargingSettings& s) {
  const TomlContext root = cf.context(), c = root.child("instruments");
  static const toml::table empty;
  const toml::table* found = find_table(cf.table, "instruments", root);
  const toml::table& t = found ? *found : empty;
  reject_unknown_keys(t, {"sample_interval_s", "mass_flow_bin_width_s", "trajectory"}, c);
  s.sample_interval_s = get_double(t, "sample_interval_s", kDefaultSampleInterval_s, c);
  if (!(s.sample_interval_s > 0.0))
    throw_input_error(c, "sample_interval_s",
                      "a positive interval of simulated time between instrument samples [s]",
                      fmt::format("{}", s.sample_interval_s));
  s.mass_flow.bin_width_s = get_positive(t, "mass_flow_bin_width_s", kDefaultMassFlowBin_s, c);
  read_trajectory(find_table(t, "trajectory", c), c.child("trajectory"), kinematics, s);
  read_outlet(cf, kinematics, s);
  read_landing(cf, s);
}

}  // namespace burden::dem::charging_detail
