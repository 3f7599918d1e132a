// `burden check`: assemble the case exactly as `burden run` would, print what would run.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>

#include "dem/app/assemble.hpp"
#include "dem/app/commands.hpp"
#include "dem/app/run_limits.hpp"

namespace burden::app {

int check_command(const std::string& case_path, const std::vector<std::string>& overrides) {
  AssembledCase a = assemble_case(case_path, overrides);
  // The same refusals as `burden run`, so that OK means the run can start.
  check_particles_fit(a, usable_memory_bytes());
  check_steps(a);
  const CaseFile& cf = a.cf;
  const Simulation& sim = *a.sim;
  fmt::print("case: {}\n", cf.file.string());
  for (const auto& o : cf.overrides) fmt::print("  --set {}\n", o);
  fmt::print("end time: {:g} s, snapshots every {:g} s, checkpoints every {:g} s / {} steps\n",
             cf.run.end_time_s, cf.run.write_interval_s, cf.run.checkpoint_interval_s,
             cf.run.checkpoint_every_steps);
  fmt::print("materials:\n");
  for (std::size_t i = 0; i < cf.materials.size(); ++i) {
    const Material& m = cf.materials[static_cast<int>(i)];
    fmt::print("  {}: {}E = {:.3g} Pa, nu = {:g}, e = {:g}, mu = {:g}, mu_wall = {:g}{}\n",
               m.name, m.is_wall ? "" : fmt::format("{:g} kg/m^3, ", m.density_kg_per_m3),
               m.youngs_modulus_Pa, m.poisson_ratio, m.restitution, m.friction, m.friction_wall,
               m.is_wall ? " (wall)" : "");
  }
  const ContactSettings& c = cf.simulation.contact;
  fmt::print("contact: normal {}, tangential {}, rolling {}\n", c.normal, c.tangential, c.rolling);
  if (a.pour) {
    const PourSettings& p = a.pour->settings();
    fmt::print("particles: pour of {} ({:.0f} particles expected), {:g}-{:g} mm, material {}\n",
               p.count > 0 ? fmt::format("{} particles", p.count)
                           : fmt::format("{:g} kg", p.mass_kg),
               p.expected_count(), 1e3 * p.sizes.min_diameter_m(), 1e3 * p.sizes.max_diameter_m(),
               cf.materials[p.material].name);
  } else if (a.charging) {
    const ChargingSettings& cs = a.charging->settings();
    fmt::print("chute charging: {:g} kg/s, {:g} rpm, end of the charging matrix {:g} s, about "
               "{:.0f} particles fed\n", cs.feeder.mass_flow_kg_per_s,
               cs.motion.rotation_speed_rpm, a.charging->end_time_s(),
               a.charging->estimated_particles());
    for (const ChargingStep& step : cs.motion.matrix)
      fmt::print("  tilt {:g} deg for {:g} rotations\n", step.tilt_angle_deg, step.rotations);
    for (const RodSpec& r : cs.rods)
      fmt::print("  rod '{}': wall end at r = {:g} m, z = {:g} m, length {:g} m\n", r.rod.name,
                 r.wall_end_radius_m, r.z_m, r.rod.length_m);
  } else {
    fmt::print("particles: none inserted (no [pour] or [feed])\n");
  }
  if (sim.initialised()) {
    const double dt = sim.time_step(), tc = sim.shortest_contact_duration();
    fmt::print("time step: {:.4g} s ({}), shortest contact duration {:.4g} s = {:.1f} steps\n", dt,
               cf.simulation.time_step_s > 0 ? "given" : "automatic", tc, tc / dt);
    fmt::print("steps to the end time: {:.0f}\n", std::ceil(a.end_time_s() / dt));
  } else {
    fmt::print("time step: decided at the first step (radius range unknown before)\n");
  }
  if (cf.run.has_domain)
    fmt::print("domain: [{:g}, {:g}, {:g}] - [{:g}, {:g}, {:g}] m (particles leaving it are "
               "deleted)\n", cf.run.domain_min_m.x(), cf.run.domain_min_m.y(),
               cf.run.domain_min_m.z(), cf.run.domain_max_m.x(), cf.run.domain_max_m.y(),
               cf.run.domain_max_m.z());
  fmt::print("walls: {}\n", sim.walls().size());
  for (const WallSpec& w : a.walls) fmt::print("  {}\n", w.describe());
  for (std::size_t w = a.walls.size(); w < sim.walls().size(); ++w)
    fmt::print("  {} (furnace)\n", sim.walls().name(static_cast<int>(w)));
  fmt::print("OK\n");
  std::fflush(stdout);
  return kExitOk;
}

}  // namespace burden::app
