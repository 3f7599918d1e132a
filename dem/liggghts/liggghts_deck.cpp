#include "dem/liggghts/liggghts_deck.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "dem/liggghts/liggghts_contact.hpp"
#include "dem/liggghts/liggghts_feed.hpp"

namespace burden::dem::liggghts {

namespace {

constexpr int kThermoEverySteps = 500;

/// The simulation box: the case's domain (charging: the sink's box, its floor at the stock
/// line). LIGGGHTS drops an atom whose centre leaves it, which is burden's domain sink.
Box simulation_box(const ExportInput& in, std::vector<std::string>& notes) {
  const CaseFile& cf = *in.cf;
  Box b;
  if (in.charging) {
    const StockLineSinkSettings& s = in.charging->sink;
    b.lo = s.domain_min_m;
    b.hi = s.domain_max_m;
    if (s.z_stock_line_m > b.lo.z()) {
      b.lo.z() = s.z_stock_line_m;
      notes.push_back(fmt::format(
          "stock-line sink: the box's lower z bound is the stock line z = {:g} m, so LIGGGHTS "
          "drops a particle whose centre goes below it (burden: 'landed', deleted every "
          "feed.insert_every_steps steps; LIGGGHTS: at its next re-neighboring).",
          s.z_stock_line_m));
    }
    return b;
  }
  if (!cf.run.has_domain)
    throw_input_error({cf.file.string(), "simulation"}, "domain_min_m",
                      "a domain box (domain_min_m and domain_max_m): LIGGGHTS needs a finite "
                      "simulation box",
                      "none");
  b.lo = cf.run.domain_min_m;
  b.hi = cf.run.domain_max_m;
  return b;
}

/// [walls.motion] of walls[i] (WallSpec keeps the motion as a pose chain only).
RigidMotion motion_of(const CaseFile& cf, std::size_t i, const WallSpec& w) {
  RigidMotion m;
  m.rpm = w.rpm;
  m.translation_velocity_m_per_s = w.translation_velocity_m_per_s;
  const TomlContext c{cf.file.string(), fmt::format("walls[{}].motion", i)};
  const auto* walls = cf.table["walls"].as_array();
  const toml::table* wall = walls && i < walls->size() ? walls->get(i)->as_table() : nullptr;
  const toml::table* t = wall ? (*wall)["motion"].as_table() : nullptr;
  if (t && m.rpm != 0.0) {
    m.rotation_axis = get_vec3(*t, "rotation_axis", Vec3::UnitZ(), c).normalized();
    m.rotation_point_m = get_vec3(*t, "rotation_point_m", Vec3::Zero(), c);
  }
  return m;
}

void add_case_walls(const ExportInput& in, WallExporter& walls) {
  for (std::size_t i = 0; i < in.walls->size(); ++i) {
    const WallSpec& w = (*in.walls)[i];
    const RigidMotion m = motion_of(*in.cf, i, w);
    switch (w.type) {
      case WallSpec::Type::plane: walls.add_plane(w.name, w.plane, w.material, m); break;
      case WallSpec::Type::cylinder: walls.add_cylinder(w.name, w.cylinder, w.material, m); break;
      case WallSpec::Type::cone: walls.add_cone(w.name, w.cone, w.material, m); break;
      case WallSpec::Type::stl: walls.add_mesh(w.name, w.mesh, w.material, m); break;
    }
  }
}

/// Chute (at the first tilt of the matrix, in world coordinates at t = 0, turning about z),
/// feeder pipe and throat (fixed).
void add_charging_walls(const ChargingSettings& cs, WallExporter& walls,
                        std::vector<std::string>& notes) {
  const FurnaceGeometry& g = cs.furnace;
  const ChuteKinematics k = cs.kinematics();
  const double tilt = cs.motion.matrix.front().tilt_angle_deg;
  // World pose at t = 0 (chute_kinematics.hpp): x_w = Rz(φ0) [p + Rtilt (x − p)], with Rtilt
  // read off the geometry's own body_point_at_tilt (so the tilt convention lives there only).
  const Mat3 Rz = Eigen::AngleAxisd(k.azimuth_rad(0.0), Vec3::UnitZ()).toRotationMatrix();
  const Vec3 p = g.pivot_position();
  Mat3 Rtilt;
  for (int c = 0; c < 3; ++c) Rtilt.col(c) = g.body_point_at_tilt(p + Vec3::Unit(c), tilt) - p;
  const Vec3 tilted_origin = g.body_point_at_tilt(Vec3::Zero(), tilt);  // p − Rtilt p
  TriangleMesh chute = g.chute_mesh().transformed(Rz * Rtilt, Rz * tilted_origin);
  RigidMotion spin;
  spin.rpm = cs.motion.rotation_speed_rpm;
  walls.add_mesh("chute", std::move(chute), cs.liner_material, spin);
  walls.add_mesh("feeder", g.feeder_mesh(), cs.feeder_material, RigidMotion{});
  walls.add_cylinder("throat", g.throat_wall(), cs.throat_material, RigidMotion{});
  const auto& matrix = cs.motion.matrix;
  std::string held = fmt::format(
      "chute: tilt {:g} deg (from the vertical) at azimuth {:g} deg written in world "
      "coordinates at t = 0 (STL), turning about z at {:g} rpm (move/mesh rotate, period "
      "{:.6g} s).",
      tilt, cs.motion.initial_azimuth_deg, cs.motion.rotation_speed_rpm, k.rotation_period_s());
  if (matrix.size() > 1 || cs.motion.initial_tilt_deg != tilt)
    held += fmt::format(" ONE charging-matrix step only: the case's matrix has {} entries "
                        "(initial tilt {:g} deg); LIGGGHTS holds {:g} deg for the whole run.",
                        matrix.size(), cs.motion.initial_tilt_deg, tilt);
  notes.push_back(held);
  notes.push_back("rods and instruments (PIV, flow width, landing) are burden's virtual "
                  "instruments: they do not act on the particles and are not exported.");
}

ParticleSource pour_source(const PourSettings& p, const CaseFile& cf) {
  ParticleSource s;
  s.name = "pour";
  s.where = {cf.file.string(), "pour"};
  s.sizes = p.sizes;
  s.density_kg_per_m3 = p.density_kg_per_m3;
  s.region = p.region;
  s.velocity_m_per_s = p.velocity_m_per_s;
  s.start_time_s = p.start_time_s;
  s.mass_rate_kg_per_s = p.mass_rate_kg_per_s;
  s.rate_per_s = p.rate_per_s;
  s.total_count = p.count;
  if (p.count == 0) s.total_mass_kg = p.mass_kg;
  s.max_attempts = p.max_attempts;
  // Every step (the default) is exported as batches chosen there; a set batch interval as is.
  s.insert_every_steps = p.insert_every_steps > 1 ? p.insert_every_steps : 0;
  return s;
}

ParticleSource feed_source(const ChargingSettings& cs, double g, std::vector<std::string>& notes) {
  const FeederSettings& f = cs.feeder;
  ParticleSource s;
  s.name = "feed";
  s.where = {cs.source_file, "feed"};
  s.sizes = f.sizes.at(f.t_start_s);
  if (f.sizes.knots() > 1)
    notes.push_back(fmt::format("[feed] size schedule: LIGGGHTS feeds the distribution at "
                                "t = {:g} s for the whole run.", f.t_start_s));
  s.density_kg_per_m3 = f.density_kg_per_m3;
  s.region = f.region;
  const double speed = std::sqrt(f.initial_speed_m_per_s * f.initial_speed_m_per_s +
                                 2.0 * g * f.drop_height_m);
  s.velocity_m_per_s = speed * f.region.normal;
  if (f.transverse_jitter_m_per_s > 0)
    notes.push_back(fmt::format("[feed] transverse jitter (up to {:g} m/s) is not exported: "
                                "LIGGGHTS inserts at {:.4g} m/s along the feeder axis exactly.",
                                f.transverse_jitter_m_per_s, speed));
  s.start_time_s = f.t_start_s;
  s.mass_rate_kg_per_s = f.mass_flow_kg_per_s;
  s.total_mass_kg = std::min(f.total_mass_kg, f.mass_flow_kg_per_s * (f.t_end_s - f.t_start_s));
  s.insert_every_steps = f.insert_every_steps;
  s.max_attempts = f.max_attempts;
  return s;
}

std::string vec(const Vec3& v) { return fmt::format("{:.9g} {:.9g} {:.9g}", v.x(), v.y(), v.z()); }

}  // namespace

Deck build_deck(const ExportInput& in) {
  const CaseFile& cf = *in.cf;
  Deck deck;
  std::vector<std::string>& notes = deck.notes;
  const Box box = simulation_box(in, notes);
  const Vec3 gravity = cf.simulation.gravity_m_per_s2;

  // Atom types: particle classes first, then wall materials as the walls name them.
  TypeTable types;
  std::vector<std::pair<ParticleSource, std::vector<int>>> sources;
  if (in.pour) sources.push_back({pour_source(*in.pour, cf), {}});
  if (in.charging) sources.push_back({feed_source(*in.charging, gravity.norm(), notes), {}});
  if (sources.empty())
    throw InputError(fmt::format("{}: the case inserts no particles (no [pour] or [feed]): "
                                 "nothing to export", cf.file.string()));
  auto alpha_of = [&](const std::string& name) {
    return name == "pour" ? in.pour->rolling_friction.mean() : in.charging->feeder.rolling_friction.mean();
  };
  for (auto& [s, t] : sources)
    t = types.add_particle_classes(s.sizes, in.pour && s.name == "pour" ? in.pour->material
                                                                        : in.charging->feeder.material,
                                   s.density_kg_per_m3, alpha_of(s.name));

  WallExporter walls(types, box, types.min_radius_m());
  add_case_walls(in, walls);
  if (in.charging) add_charging_walls(*in.charging, walls, notes);
  const ContactDeck contact = contact_deck(types, cf.materials, cf.simulation.contact,
                                           cf.simulation.impact_velocity_m_per_s);
  std::vector<std::string> feed;
  for (const auto& [s, t] : sources) {
    const FeedDeck f = feed_deck(s, t, in.time_step_s, cf.run.seed);
    feed.insert(feed.end(), f.commands.begin(), f.commands.end());
    notes.insert(notes.end(), f.notes.begin(), f.notes.end());
  }
  notes.insert(notes.end(), contact.notes.begin(), contact.notes.end());
  notes.insert(notes.end(), walls.notes().begin(), walls.notes().end());
  notes.push_back("walls: LIGGGHTS primitives and meshes are two-sided (burden's planes, "
                  "cylinders and cones act on the side the case names); LIGGGHTS drops mesh "
                  "elements whose centre is outside the box, so every mesh written lies in it.");
  notes.push_back("sinks: burden deletes particles leaving the box (its domain sink); LIGGGHTS "
                  "loses them at re-neighboring (boundary f f f, thermo_modify lost ignore).");
  notes.push_back("integration: velocity Verlet in both (LIGGGHTS nve/sphere). Neighbor lists: "
                  "LIGGGHTS rebuilds when a particle moved half the skin; burden widens the "
                  "skin of its fastest particles (up to 4x) and rebuilds when the particles' "
                  "displacements spread half their skins about a common centre, or one moved "
                  "its skin against the walls: the same pairs can touch, fewer rebuilds.");
  deck.steps = std::max(1LL, static_cast<long long>(std::ceil(in.end_time_s / in.time_step_s - 0.5)));

  std::string o;
  auto line = [&o](const std::string& s = "") { o += s + "\n"; };
  line(fmt::format("# LIGGGHTS 3.8 deck of {} (written by {} export-liggghts; regenerate, do "
                   "not edit)", cf.file.string(), in.generator));
  line(fmt::format("# {} steps of {:.6g} s to t = {:.6g} s. Differences between the two codes:",
                   deck.steps, in.time_step_s, in.end_time_s));
  for (const std::string& n : notes) line("#  - " + n);
  line("#");
  line("# Benchmark windows (defaults: one plain run): liggghts -in in.burden -var stamps 1");
  line("#   -var lpid PID -var fill_steps F -var windows W -var window_steps S runs F steps, then");
  line("#   W windows of S steps, each between 'shell sh cpustamp.sh PID begin<k>/end<k>' calls");
  line("#   (bench/cpustamp.sh in the working folder; PID the liggghts process, e.g. via exec).");
  line("variable stamps index 0");
  line("variable lpid index 0");
  line(fmt::format("variable fill_steps index {}", deck.steps));
  line("variable windows index 0");
  line("variable window_steps index 0");
  line();
  line("atom_style granular");
  line("atom_modify map array");
  line("boundary f f f");
  line("newton off");
  line("communicate single vel yes");
  line("units si");
  line(fmt::format("region domain block {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} units box",
                   box.lo.x(), box.hi.x(), box.lo.y(), box.hi.y(), box.lo.z(), box.hi.z()));
  line(fmt::format("create_box {} domain", types.count()));
  line(fmt::format("neighbor {:.9g} bin", in.skin_m));
  line("neigh_modify delay 0");
  line();
  for (const std::string& c : contact.commands) line(c);
  line(fmt::format("pair_style gran {}", contact.model));
  line("pair_coeff * *");
  line(fmt::format("timestep {:.9g}", in.time_step_s));
  line(fmt::format("fix gravi all gravity {:.9g} vector {}", gravity.norm(),
                   vec(gravity.normalized())));
  line();
  for (const std::string& c : walls.commands(contact.model)) line(c);
  line();
  for (const std::string& c : feed) line(c);
  line();
  line("fix integr all nve/sphere");
  line("compute_modify thermo_temp dynamic yes");
  line("thermo_style custom step atoms ke");
  line(fmt::format("thermo {}", kThermoEverySteps));
  line("thermo_modify lost ignore norm no");
  line();
  line("if \"${stamps} == 1\" then \"shell sh cpustamp.sh ${lpid} start\"");
  line("run ${fill_steps}");
  line("if \"${windows} == 0\" then \"jump SELF done\"");
  line("variable window loop ${windows}");
  line("label next_window");
  line("if \"${stamps} == 1\" then \"shell sh cpustamp.sh ${lpid} begin${window}\"");
  line("run ${window_steps}");
  line("if \"${stamps} == 1\" then \"shell sh cpustamp.sh ${lpid} end${window}\"");
  line("next window");
  line("jump SELF next_window");
  line("label done");
  deck.input = std::move(o);
  deck.meshes = walls.stl_files();
  return deck;
}

std::vector<std::string> write_deck(const Deck& deck, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw InputError(fmt::format("export folder {}: cannot create it ({})", dir.string(), ec.message()));
  std::vector<std::string> written;
  const std::filesystem::path input = dir / "in.burden";
  std::ofstream out(input);
  out << deck.input;
  if (!out) throw InputError(fmt::format("{}: cannot write the deck", input.string()));
  written.push_back(input.string());
  for (const StlFile& m : deck.meshes) {
    const std::string path = (dir / m.name).string();
    write_stl_ascii(path, m.mesh);
    written.push_back(path);
  }
  return written;
}

}  // namespace burden::dem::liggghts
