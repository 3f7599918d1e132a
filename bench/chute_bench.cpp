// The inclined-chute benchmark, burden side (bench/chute_vs_liggghts.sh runs it next to
// LIGGGHTS 3.8 on the same case; bench/chute_case.py writes the LIGGGHTS input).
//
// Case: flat-bottom trough, length x width in the x-y plane with side walls and a back wall
// at x = 0, open at x = length; gravity tilted by the inclination instead of tilting the trough
// (same physics, axis-aligned planes in both codes). Table 1 sizes by mass fraction, sinter
// 3300 kg/m^3, fed at a constant mass-flow rate into a cylinder along +x at the upper end,
// linear contact (constant K_n) with tangential history and rolling friction (eq. 6).
// Particles whose centre leaves the box of the LIGGGHTS run are deleted after the step, as
// LIGGGHTS loses atoms that leave its fixed ('f') box.
//
// Timing: run `fill_steps` to steady state, then `repeats` windows of `window_steps`, each
// timed by wall clock and by this process's CPU time (the host may be shared). Output: one
// JSON object on stdout.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <iostream>

#include "dem/feed/mass_flow_feeder.hpp"
#include "dem/feed/sink.hpp"
#include "dem/simulation/simulation.hpp"
#include "dem/walls/wall_set.hpp"

namespace {

using burden::dem::Vec3;
namespace dem = burden::dem;

// Table 1 of the report (1/3-scale apparatus).
const std::vector<double> kDiametersMm = {5.0, 7.5, 9.5, 10.5, 12.5, 15.0, 17.5, 20.0};
const std::vector<double> kMassFractions = {0.142, 0.142, 0.142, 0.115,
                                            0.115, 0.115, 0.115, 0.115};
constexpr double kSinterDensity = 3300.0;
constexpr double kGravity = 9.81;

struct Options {
  double kn_N_per_m = 2.5e4;
  double restitution = 0.5;
  double friction = 0.5;
  double rolling_alpha = 0.7;
  double incline_deg = 38.0;
  double length_m = 1.2, width_m = 0.3, height_m = 0.4, margin_m = 0.01;
  double skin_m = 0.001;
  double dt_s = 1e-5;
  double mass_flow_kg_per_s = 24.0;
  int insert_every = 1000;
  double feed_x0_m = 0.02, feed_x1_m = 0.27, feed_r_m = 0.12, feed_zc_m = 0.16;
  double feed_vx_m_per_s = 1.0;
  std::uint64_t fill_steps = 80000, window_steps = 5000;
  int repeats = 3;
  std::uint64_t seed = 86028121;
  /// When leavers are deleted: "rebuild" (only in a step that rebuilds the neighbor list
  /// anyway, as LIGGGHTS drops lost atoms only when it re-neighbors) or "every_step".
  std::string sink = "rebuild";
};

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double wall_seconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

/// Bytes of the particle store's arrays (capacity, not size: what the process holds).
std::size_t store_bytes(const dem::ParticleStore& p) {
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::size_t total = 0;
  p.for_each_array([&](const auto& a) { total += b(a); });
  return total;
}

int run(const Options& o) {
  dem::MaterialTable materials;
  dem::Material sinter;
  sinter.name = "sinter";
  sinter.density_kg_per_m3 = kSinterDensity;
  sinter.youngs_modulus_Pa = 1e7;  // unused by the linear model (K_n is given directly)
  sinter.restitution = o.restitution;
  sinter.friction = o.friction;
  sinter.friction_wall = o.friction;
  const int sinter_id = materials.add(sinter);
  dem::Material steel = sinter;
  steel.name = "chute";
  steel.is_wall = true;
  steel.density_kg_per_m3 = 0.0;
  const int wall_id = materials.add(steel);

  dem::SimulationSettings s;
  s.time_step_s = o.dt_s;
  const double tilt = o.incline_deg * dem::kPi / 180.0;
  s.gravity_m_per_s2 = Vec3(kGravity * std::sin(tilt), 0.0, -kGravity * std::cos(tilt));
  s.skin_m = o.skin_m;
  s.min_radius_m = 0.5e-3 * kDiametersMm.front();
  s.max_radius_m = 0.5e-3 * kDiametersMm.back();
  s.min_density_kg_per_m3 = kSinterDensity;
  s.contact.normal = "linear";
  s.contact.tangential = "linear_history";
  s.contact.rolling = "eq6";
  s.contact.normal_stiffness_N_per_m = o.kn_N_per_m;
  dem::Simulation sim(materials, s);

  dem::WallSet& walls = sim.walls();
  walls.add_plane({Vec3(0, 0, 0), Vec3(0, 0, 1)}, wall_id, {}, "bottom");
  walls.add_plane({Vec3(0, 0, 0), Vec3(0, 1, 0)}, wall_id, {}, "side_left");
  walls.add_plane({Vec3(0, o.width_m, 0), Vec3(0, -1, 0)}, wall_id, {}, "side_right");
  walls.add_plane({Vec3(0, 0, 0), Vec3(1, 0, 0)}, wall_id, {}, "back");

  dem::FeederSettings f;
  f.mass_flow_kg_per_s = o.mass_flow_kg_per_s;
  f.region.centre_m = Vec3(o.feed_x0_m, 0.5 * o.width_m, o.feed_zc_m);
  f.region.radius_m = o.feed_r_m;
  f.region.normal = Vec3(1, 0, 0);
  f.region.height_min_m = 0.0;
  f.region.height_max_m = o.feed_x1_m - o.feed_x0_m;
  f.initial_speed_m_per_s = o.feed_vx_m_per_s;
  f.insert_every_steps = o.insert_every;
  f.max_attempts = 10000;  // as LIGGGHTS ntry_mc
  f.material = sinter_id;
  f.density_kg_per_m3 = kSinterDensity;
  f.seed = o.seed;
  std::vector<double> d_m;
  for (double d : kDiametersMm) d_m.push_back(1e-3 * d);
  f.sizes = dem::SizeSchedule(dem::SizeDistribution(d_m, kMassFractions, "Table 1"));
  f.rolling_friction = dem::RollingFrictionDistribution::constant(o.rolling_alpha);
  dem::MassFlowFeeder feeder(f);
  feeder.attach(sim);

  const Vec3 lo(-o.margin_m, -o.margin_m, -o.margin_m);
  const Vec3 hi(o.length_m, o.width_m + o.margin_m, o.height_m);
  dem::DeletionSink sink(
      "chute_end",
      [lo, hi](const dem::ParticleStore& p, std::size_t i) {
        const Vec3& x = p.x[i];
        const bool inside = (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
        return inside ? dem::RemovalReason::keep : dem::RemovalReason::out_of_domain;
      },
      false);
  if (o.sink == "every_step") {
    // Deleting after every step that has a leaver forces a neighbor rebuild each time.
    sim.add_post_step([&sink](dem::Simulation& sm) { sink.apply(sm.particles(), sm.time()); });
  } else {
    sink.attach(sim);  // the library's way: deletion folded into the next rebuild
  }

  double particle_steps = 0.0;
  sim.add_post_step([&](dem::Simulation& sm) {
    particle_steps += static_cast<double>(sm.particles().size());
  });

  sim.run(o.fill_steps);

  nlohmann::json out;
  out["code"] = "burden";
  out["threads"] = omp_get_max_threads();
  out["time_step_s"] = sim.time_step();
  out["shortest_contact_duration_s"] = sim.shortest_contact_duration();
  out["fill_steps"] = o.fill_steps;
  out["sink"] = o.sink;
  out["particles_after_fill"] = sim.particles().size();
  nlohmann::json windows = nlohmann::json::array();
  for (int r = 0; r < o.repeats; ++r) {
    particle_steps = 0.0;
    const std::size_t builds0 = sim.neighbors().builds();
    const double w0 = wall_seconds(), c0 = cpu_seconds();
    sim.run(o.window_steps);
    const double w1 = wall_seconds(), c1 = cpu_seconds();
    windows.push_back({{"steps", o.window_steps},
                       {"particle_steps", particle_steps},
                       {"wall_s", w1 - w0},
                       {"cpu_s", c1 - c0},
                       {"particles_end", sim.particles().size()},
                       {"neighbor_pairs_end", sim.neighbors().pairs()},
                       {"neighbor_builds", sim.neighbors().builds() - builds0}});
  }
  out["windows"] = windows;
  const std::size_t n = sim.particles().size();
  out["particles_end"] = n;
  out["store_bytes"] = store_bytes(sim.particles());
  out["simulation_bytes"] = sim.bytes();  // neighbor list, wall candidates, force scratch
  out["neighbor_bytes"] = sim.neighbors().bytes();
  out["wall_bytes"] = sim.walls().bytes();
  out["fed_kg"] = feeder.inserted_mass_kg();
  out["fed_count"] = feeder.inserted_count();
  out["out_of_domain_count"] = sink.out_of_domain_count();
  out["failed_placements"] = feeder.failed_placements();
  std::cout << out.dump() << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"burden inclined-chute benchmark (see bench/chute_vs_liggghts.sh)"};
  app.add_option("--kn", o.kn_N_per_m, "normal stiffness K_n [N/m]");
  app.add_option("--restitution", o.restitution);
  app.add_option("--friction", o.friction);
  app.add_option("--rolling-alpha", o.rolling_alpha, "alpha of eq. (6), every particle");
  app.add_option("--incline-deg", o.incline_deg, "chute inclination from horizontal [deg]");
  app.add_option("--length", o.length_m);
  app.add_option("--width", o.width_m);
  app.add_option("--height", o.height_m);
  app.add_option("--margin", o.margin_m);
  app.add_option("--skin", o.skin_m);
  app.add_option("--dt", o.dt_s);
  app.add_option("--massrate", o.mass_flow_kg_per_s, "feed mass-flow rate [kg/s]");
  app.add_option("--insert-every", o.insert_every);
  app.add_option("--feed-x0", o.feed_x0_m);
  app.add_option("--feed-x1", o.feed_x1_m);
  app.add_option("--feed-r", o.feed_r_m);
  app.add_option("--feed-zc", o.feed_zc_m);
  app.add_option("--feed-vx", o.feed_vx_m_per_s);
  app.add_option("--fill-steps", o.fill_steps);
  app.add_option("--window-steps", o.window_steps);
  app.add_option("--repeats", o.repeats);
  app.add_option("--seed", o.seed);
  app.add_option("--sink", o.sink, "when leavers are deleted")
      ->check(CLI::IsMember({"rebuild", "every_step"}));
  CLI11_PARSE(app, argc, argv);
  try {
    return run(o);
  } catch (const burden::dem::InputError& e) {
    std::cerr << "chute_bench: " << e.what() << "\n";
    return 2;
  }
}
