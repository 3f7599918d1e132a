// Chute charging assembled from a case file (dem/charging): the three shipped cases validate,
// bad case files stop before step 0 naming the key, and a short real run feeds particles that
// slide down the rotating chute, cross the outlet instruments and the rod, and land, with the
// mass ledger closing exactly.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dem/charging/charging_run.hpp"
#include "dem/charging/instrument_reach.hpp"

namespace burden::dem {
namespace {

namespace fs = std::filesystem;

// A small furnace top: short feeder, 0.35 m chute at 45°, 0.6 m throat; 8 and 10 mm sinter at
// 1.5 kg/s. The first particles land ~0.3 s after they are fed.
constexpr const char* kSmallCase = R"(
[simulation]
end_time_s = 0.5
threads = 1
seed = 7

[[materials]]
name = "sinter"
density_kg_per_m3 = 3300.0
youngs_modulus_Pa = 1.0e7
youngs_modulus_reduced = true
physical_youngs_modulus_Pa = 3.5e9   # report section 4: sinter; eq. (6)'s contact radius uses it
poisson_ratio = 0.25
restitution = 0.3
friction = 0.5
friction_wall = 0.4

[[materials]]
name = "liner"
is_wall = true
youngs_modulus_Pa = 2.1e11
youngs_modulus_reduced = false
poisson_ratio = 0.3

[contact]
normal = "hertz"
tangential = "linear_history"
rolling = "eq6"

[furnace]
stock_line_height_m = 0.0
[furnace.feeder]
inner_diameter_m = 0.12
outlet_height_above_pivot_m = 0.05
length_m = 0.15
[furnace.chute]
length_m = 0.35
radius_m = 0.06
pivot_height_m = 0.5
bottom_offset_m = 0.09
liner_material = "liner"
segments_around = 12
segments_along = 8
[furnace.throat]
radius_m = 0.6
z_min_m = -0.2
z_max_m = 0.8

[charging]
rotation_speed_rpm = 13.4
tilt_angle_deg = 45.0
rotations = 1.0

[feed]
mass_flow_kg_per_s = 1.5
material = "sinter"
initial_speed_m_per_s = 1.5
drop_height_m = 0.1
[feed.sizes]
diameters_mm = [8.0, 10.0]
mass_fractions = [0.5, 0.5]
[feed.rolling_friction]
distribution = "uniform"
min = 0.1
max = 0.3

[[rods]]
name = "rodA"
azimuth_deg = 25.0
insertion_angle_deg = 0.0
z_m = 0.1
length_m = 0.55
diameter_m = 0.05

[instruments]
sample_interval_s = 1.0e-3
[instruments.trajectory]
depths_below_tip_m = [0.1]

[outlet]
gate_half_width_deg = 180.0
)";

fs::path scratch_dir(const std::string& name) {
  const fs::path d = fs::path(BURDEN_BINARY_DIR) / "test_charging" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// Writes the small case, with `from` replaced by `to` when given, to a scratch folder.
fs::path write_small_case(const std::string& name, const std::string& from = "",
                          const std::string& to = "") {
  std::string text = kSmallCase;
  if (!from.empty()) {
    const std::size_t at = text.find(from);
    if (at == std::string::npos) throw std::logic_error("test case text not found: " + from);
    text.replace(at, from.size(), to);
  }
  const fs::path file = scratch_dir(name) / "case.toml";
  std::ofstream(file) << text;
  return file;
}

ChargingSettings settings_of(const fs::path& file, const std::vector<std::string>& overrides = {}) {
  return ChargingSettings::from_toml(read_case(file.string(), overrides));
}

// --- the shipped cases --------------------------------------------------------------------

struct ShippedCase {
  const char* folder;
  double rpm;
  double mass_flow_kg_per_s;
  double largest_diameter_m;
  std::size_t rods;
};

TEST(ChargingCases, ShippedCasesValidate) {
  const ShippedCase cases[] = {{"onethird-scale", 13.4, 60.2, 0.020, 4},  // 0° (+ its band ends), 30°
                               {"nagoya3", 8.0, 670.0, 0.035, 1},
                               {"demo", 13.4, 60.2, 0.020, 2}};
  for (const ShippedCase& c : cases) {
    SCOPED_TRACE(c.folder);
    const CaseFile cf = read_case(fmt::format("{}/cases/{}", BURDEN_SOURCE_DIR, c.folder));
    const ChargingSettings s = ChargingSettings::from_toml(cf);
    EXPECT_DOUBLE_EQ(s.motion.rotation_speed_rpm, c.rpm);
    EXPECT_DOUBLE_EQ(s.feeder.mass_flow_kg_per_s, c.mass_flow_kg_per_s);
    EXPECT_NEAR(s.feeder.sizes.max_diameter_m(), c.largest_diameter_m, 1e-12);
    EXPECT_EQ(s.rods.size(), c.rods);
    EXPECT_DOUBLE_EQ(s.motion.matrix.front().tilt_angle_deg, 51.1);
    // [simulation] end_time_s is the end of the charging matrix (to the 0.1 ms the file gives).
    EXPECT_NEAR(cf.run.end_time_s, s.end_time_s(), 1e-4);
    // The time step follows from the feed's radii at construction.
    SimulationSettings set = cf.simulation;
    prepare_settings(s, set);
    const Simulation sim(cf.materials, set);
    EXPECT_TRUE(sim.initialised());
    EXPECT_GT(sim.time_step(), 1e-6);
  }
}

TEST(ChargingCases, TiltSweepThroughOverrides) {
  for (double tilt : {51.1, 49.3, 47.4, 41.2}) {
    const ChargingSettings s =
        settings_of(fmt::format("{}/cases/onethird-scale", BURDEN_SOURCE_DIR),
                    {fmt::format("charging.tilt_angle_deg={}", tilt)});
    EXPECT_DOUBLE_EQ(s.motion.matrix.front().tilt_angle_deg, tilt);
    EXPECT_DOUBLE_EQ(s.trajectory_tilt_deg, tilt);
  }
}

// --- derived settings ---------------------------------------------------------------------

TEST(ChargingSettings, DerivedRegionSinkAndRadiusRange) {
  const ChargingSettings s = settings_of(write_small_case("derived"));
  // The insertion region sits inside the feeder pipe at its top (z = 0.5 + 0.05 + 0.15).
  EXPECT_NEAR(s.feeder.region.centre_m.z(), 0.70, 1e-12);
  EXPECT_LT(s.feeder.region.radius_m, 0.06);
  EXPECT_GT(s.feeder.region.radius_m, 0.05);
  EXPECT_NEAR(s.feeder.region.normal.z(), -1.0, 1e-12);
  EXPECT_GE(s.feeder.region.height_min_m, 0.005);  // the largest sphere stays inside the pipe
  EXPECT_EQ(s.feeder.seed, 7u);                    // [simulation] seed
  EXPECT_DOUBLE_EQ(s.sink.z_stock_line_m, 0.0);
  EXPECT_TRUE(s.sink.has_domain);
  EXPECT_GT(s.sink.domain_max_m.x(), 0.6);
  EXPECT_GT(s.sink.domain_max_m.z(), 0.70);
  SimulationSettings set;
  prepare_settings(s, set);
  EXPECT_DOUBLE_EQ(set.min_radius_m, 0.004);
  EXPECT_DOUBLE_EQ(set.max_radius_m, 0.005);
  EXPECT_DOUBLE_EQ(set.min_density_kg_per_m3, 3300.0);
  // The rod's wall end is on the throat wall at its azimuth and height.
  ASSERT_EQ(s.rods.size(), 1u);
  const Vec3 w = s.rods[0].rod.wall_end_m;
  EXPECT_NEAR(std::hypot(w.x(), w.y()), 0.6, 1e-12);
  EXPECT_NEAR(std::atan2(w.y(), w.x()), 25.0 * kPi / 180.0, 1e-12);
  EXPECT_NEAR(w.z(), 0.1, 1e-12);
}

TEST(ChargingSettings, EndTimeAndEstimatedParticles) {
  const fs::path file = write_small_case("end_time");
  const double period = 60.0 / 13.4;
  // One class of 10 mm: the expected count is rate · T / m exactly.
  const ChargingSettings one =
      settings_of(file, {"feed.sizes.diameters_mm=[10.0]", "feed.sizes.mass_fractions=[1.0]"});
  EXPECT_NEAR(one.end_time_s(), period, 1e-12);
  const double m = 3300.0 * kPi / 6.0 * 1e-6;
  EXPECT_NEAR(one.estimated_particles(), 1.5 * period / m, 1e-9 * 1.5 * period / m);
  // A matrix: 1 rotation at 45°, tilt to 40° at 2°/s (2.5 s), 0.5 rotation there.
  const ChargingSettings matrix = settings_of(
      write_small_case("matrix", "tilt_angle_deg = 45.0\nrotations = 1.0",
                       "matrix = [[45.0, 1.0], [40.0, 0.5]]\ntilting_speed_deg_per_s = 2.0"));
  EXPECT_NEAR(matrix.end_time_s(), 1.5 * period + 2.5, 1e-12);
  ASSERT_EQ(matrix.motion.matrix.size(), 2u);
  EXPECT_DOUBLE_EQ(matrix.motion.matrix[1].rotations, 0.5);
}

TEST(ChargingSettings, DefaultPIVCameraStandsOnTheThroatWallFacingTheFreeSurface) {
  // Rig at 51.1°, camera azimuth 0, view angle 0 (docs/instruments.md): on the throat wall
  // (r = 1.60 m) on the line from the outlet centre along the chute normal, looking back along
  // it; at azimuth 0 the normal is (cos θ, 0, sin θ), θ the tilt from the vertical.
  const fs::path rig = fmt::format("{}/cases/onethird-scale", BURDEN_SOURCE_DIR);
  const ChargingSettings s = settings_of(rig);
  const Vec3 C = s.piv.camera_position_m, d = s.piv.camera_view_direction;
  const double th = 51.1 * kPi / 180.0;
  EXPECT_NEAR(std::hypot(C.x(), C.y()), 1.60, 1e-9);
  EXPECT_NEAR(C.y(), 0.0, 1e-9);
  EXPECT_NEAR((d - Vec3(-std::cos(th), 0.0, -std::sin(th))).norm(), 0.0, 1e-9);
  // The outlet centre of the chute beside the camera lies on the optical axis.
  const ChuteKinematics k = s.kinematics();
  const Vec3 o = s.furnace.body_point_at_tilt(k.outlet_centre_body(), 51.1);
  EXPECT_NEAR((o - C).cross(d).norm(), 0.0, 1e-9);
  EXPECT_GT((o - C).dot(d), 0.0);
  EXPECT_LT(C.z(), s.furnace.throat.z_max_m);  // inside the throat's height
  // Given keys override the default; the direction is made unit.
  const ChargingSettings given =
      settings_of(rig, {"outlet.camera_position_m=[1.6, 0.0, 1.0]",
                        "outlet.camera_view_direction=[-2.0, 0.0, 0.0]"});
  EXPECT_NEAR((given.piv.camera_position_m - Vec3(1.6, 0.0, 1.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((given.piv.camera_view_direction - Vec3(-1.0, 0.0, 0.0)).norm(), 0.0, 1e-12);
}

// --- bad case files -----------------------------------------------------------------------

struct BadCase {
  const char* what;
  std::vector<std::string> overrides;
  std::string from, to;  // text replaced in the small case (empty: none)
  std::string expected;  // the message must contain this (the key)
};

TEST(ChargingBadInput, EveryBadCaseStopsNamingTheKey) {
  const std::vector<BadCase> cases = {
      {"particle larger than the chute",
       {"feed.sizes.diameters_mm=[150.0]", "feed.sizes.mass_fractions=[1.0]",
        "furnace.feeder.inner_diameter_m=0.3"},
       "",
       "",
       "'furnace.chute.radius_m'"},
      {"particle larger than the feeder",
       {"feed.sizes.diameters_mm=[8.0, 125.0]"},
       "",
       "",
       "'furnace.feeder.inner_diameter_m'"},
      {"rod wall end outside the furnace",
       {"rods[0].wall_end_radius_m=0.7"},
       "",
       "",
       "'rods[0].wall_end_radius_m'"},
      {"rod below the stock line", {"rods[0].z_m=-0.05"}, "", "", "'rods[0].z_m'"},
      {"rod longer than the throat diameter",
       {"rods[0].length_m=1.3"},
       "",
       "",
       "'rods[0].length_m'"},
      {"rod pointing outward",
       {"rods[0].insertion_angle_deg=120.0"},
       "",
       "",
       "'rods[0].insertion_angle_deg'"},
      {"rod tip in the burden", {"rods[0].insertion_angle_deg=30.0"}, "", "", "'rods[0].length_m'"},
      {"tilt outside the chute's range",
       {"charging.tilt_angle_deg=75.0"},
       "",
       "",
       "'charging.tilt_angle_deg'"},
      {"matrix tilt outside the range",
       {},
       "tilt_angle_deg = 45.0\nrotations = 1.0",
       "matrix = [[45.0, 1.0], [80.0, 1.0]]\ntilting_speed_deg_per_s = 1.0",
       "'charging.matrix[1]'"},
      {"bad charging matrix entry",
       {},
       "tilt_angle_deg = 45.0\nrotations = 1.0",
       "matrix = [[45.0]]",
       "'charging.matrix[0]'"},
      {"negative rotations",
       {},
       "tilt_angle_deg = 45.0\nrotations = 1.0",
       "matrix = [[45.0, -1.0]]",
       "'charging.matrix[0]'"},
      {"unknown key in [outlet]",
       {"outlet.camera_azimuth=10.0"},
       "",
       "",
       "'outlet.camera_azimuth'"},
      {"PIV camera without a view direction",
       {"outlet.camera_view_direction=[0.0, 0.0, 0.0]"},
       "",
       "",
       "'outlet.camera_view_direction'"},
      {"PIV camera facing away from the outlet",
       {"outlet.camera_view_direction=[1.0, 0.0, 0.0]"},
       "",
       "",
       "'outlet.camera_view_direction'"},
      {"unknown key in [[rods]]", {"rods[0].angle_deg=10.0"}, "", "", "'rods[0].angle_deg'"},
      {"unknown key in [instruments]",
       {"instruments.interval_s=0.1"},
       "",
       "",
       "'instruments.interval_s'"},
      {"negative mass flow", {"feed.mass_flow_kg_per_s=-1.0"}, "", "", "'feed.mass_flow_kg_per_s'"},
      {"missing size-distribution file",
       {},
       "diameters_mm = [8.0, 10.0]\nmass_fractions = [0.5, 0.5]",
       "file = \"no_such_sizes.csv\"",
       "'feed.sizes.file'"},
      {"sample interval 0",
       {"instruments.sample_interval_s=0.0"},
       "",
       "",
       "'instruments.sample_interval_s'"},
      {"unknown liner material",
       {"furnace.chute.liner_material=\"rubber\""},
       "",
       "",
       "'furnace.chute.liner_material'"},
      {"liner is a particle material",
       {"furnace.chute.liner_material=\"sinter\""},
       "",
       "",
       "'furnace.chute.liner_material'"},
      {"unknown feed material", {"feed.material=\"coke\""}, "", "", "'feed.material'"},
      {"trajectory plane below the stock line",
       {"instruments.trajectory.depths_below_tip_m=[0.5]"},
       "",
       "",
       "'instruments.trajectory.depths_below_tip_m'"},
      {"stock line given under [landing]",
       {"landing.z_stock_line_m=0.1"},
       "",
       "",
       "'landing.z_stock_line_m'"},
      {"gate half-width 0",
       {"outlet.gate_half_width_deg=0.0"},
       "",
       "",
       "'outlet.gate_half_width_deg'"},
      {"duplicate rod name",
       {},
       "[instruments]",
       "[[rods]]\nname = \"rodA\"\nazimuth_deg = 0.0\ninsertion_angle_deg = 0.0\nz_m = 0.2\n"
       "length_m = 0.3\ndiameter_m = 0.05\n[instruments]",
       "'rods[1].name'"},
      {"top-level [chute]", {"chute.length_m=1.0"}, "", "", "'chute'"},
  };
  int index = 0;
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.what);
    const fs::path file = write_small_case(fmt::format("bad{}", index++), c.from, c.to);
    try {
      settings_of(file, c.overrides);
      ADD_FAILURE() << "accepted: " << c.what;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(c.expected), std::string::npos) << msg;
      EXPECT_NE(msg.find(file.string()), std::string::npos) << "the file is not named: " << msg;
    }
  }
}

TEST(ChargingBadInput, CaseWithoutFeedNamesTheSection) {
  // The small case without any of its feed tables.
  std::string text = kSmallCase;
  text = text.substr(0, text.find("[feed]")) + text.substr(text.find("[[rods]]"));
  const fs::path file = scratch_dir("nofeed") / "case.toml";
  std::ofstream(file) << text;
  try {
    settings_of(file);
    ADD_FAILURE() << "accepted a charging case without [feed]";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'feed'"), std::string::npos) << e.what();
  }
}

// --- a short real run ---------------------------------------------------------------------

// On MPI ranks only the particles within the instruments' reach travel to rank 0 at a sample:
// a particle that can touch a rod or enter an outlet window before the next sample must be
// among them, one far from every instrument not.
TEST(InstrumentReach, TakesEveryParticleThatCanReachAnInstrumentBeforeTheNextSample) {
  // Without the trajectory band, which takes every particle below its top plane.
  const fs::path file =
      write_small_case("reach", "[instruments.trajectory]\ndepths_below_tip_m = [0.1]\n", "");
  const CaseFile cf = read_case(file.string());
  const ChargingSettings s = ChargingSettings::from_toml(cf);
  SimulationSettings set = cf.simulation;
  prepare_settings(s, set);
  Simulation sim(cf.materials, set);
  auto run = ChargingRun::attach(s, cf, sim);
  const double t = 0.2, interval = s.sample_interval_s, speed = 8.0, r_max = 0.005;
  const InstrumentReach reach(s, run->rods(), run->kinematics(), t, interval, speed, r_max, 9.81);
  const double travel = speed * interval;  // the fastest particle's path to the next sample
  ASSERT_FALSE(run->rods().empty());
  for (const MeteringRod& rod : run->rods()) {
    const Vec3 a = rod.settings().wall_end_m, b = rod.tip();
    const Vec3 axis = (b - a).normalized();
    Vec3 across = axis.cross(Vec3::UnitZ());
    if (across.norm() < 1e-6) across = axis.cross(Vec3::UnitX());
    across.normalize();
    const double touching = 0.5 * rod.settings().rod_diameter_m + r_max;  // centre distance
    for (const double along : {0.0, 0.5, 1.0})
      EXPECT_TRUE(reach(a + along * (b - a) + (touching + travel) * across))
          << "a particle one sample's travel off the rod at " << along << " of its length";
  }
  const ChuteFrame f = run->kinematics().frame(t);
  for (const OutletWindow* w : {&s.piv.window, &s.flow_width.window})
    EXPECT_TRUE(reach(f.outlet_centre - (w->half_thickness_m + travel) * f.flow_direction))
        << "a particle one sample's travel upstream of an outlet window";
  EXPECT_FALSE(reach(Vec3(0.0, 0.0, 5.0))) << "a particle far above the furnace top";
  EXPECT_LT(reach.margin(), 0.05);
}

TEST(ChargingRun, ParticlesAreFedSlideDownTheChuteCrossTheInstrumentsAndLand) {
  const fs::path file = write_small_case("run");
  const CaseFile cf = read_case(file.string());
  const ChargingSettings s = ChargingSettings::from_toml(cf);
  SimulationSettings set = cf.simulation;
  prepare_settings(s, set);
  Simulation sim(cf.materials, set);
  ASSERT_TRUE(sim.initialised());
  auto run = ChargingRun::attach(s, cf, sim);
  ASSERT_EQ(sim.walls().size(), 3u);

  // The ledger closes after every step, not only at the end.
  double worst_imbalance_kg = 0.0;
  double inserted_at_0_1_s = -1.0;
  while (sim.time() + 0.5 * sim.time_step() < cf.run.end_time_s) {
    sim.step();
    worst_imbalance_kg = std::max(worst_imbalance_kg, std::abs(run->imbalance_kg()));
    if (inserted_at_0_1_s < 0.0 && sim.time() >= 0.1)
      inserted_at_0_1_s = run->feeder().inserted_mass_kg();
  }
  const double t_end = sim.time();
  EXPECT_LE(worst_imbalance_kg, 1e-12);

  // Feed: 1.5 kg/s, within 1 % over the whole 0.5 s and over the window [0.1, 0.5] s.
  const double inserted = run->feeder().inserted_mass_kg();
  EXPECT_NEAR(inserted, 1.5 * t_end, 0.01 * 1.5 * t_end);
  EXPECT_NEAR(inserted - inserted_at_0_1_s, 1.5 * (t_end - 0.1), 0.01 * 1.5 * (t_end - 0.1));
  EXPECT_GT(run->feeder().inserted_count(), 300u);
  EXPECT_LT(run->feeder().inserted_count(), 2000u);

  // The outlet instruments saw the stream leave the chute: flow along the chute, forward mass.
  const PIVResults piv = run->piv().results();
  ASSERT_GT(piv.frames, 20u);
  EXPECT_GT(piv.surface_velocity_m_per_s, 0.5);
  EXPECT_LT(piv.surface_velocity_m_per_s, 6.0);
  EXPECT_GT(piv.mean_velocity_m_per_s, 0.5);
  EXPECT_GT(run->flow_width().results().frames, 0u);
  EXPECT_GT(run->flow_width().results().width_m, 0.008);
  EXPECT_LT(run->flow_width().results().width_m, 0.2);
  const OutletMassFlowResults flow = run->mass_flow().results();
  EXPECT_GT(flow.forward_count, 20u);
  EXPECT_GT(flow.forward_mass_kg, 0.0);
  EXPECT_NEAR(static_cast<double>(run->samples()), t_end / 1e-3, 1.0);

  // They landed beyond the outlet's radius (they fly outwards), none left the domain.
  const ChuteFrame outlet = run->kinematics().frame(t_end);
  const double outlet_radius = std::hypot(outlet.outlet_centre.x(), outlet.outlet_centre.y());
  EXPECT_GT(run->sink().deleted_count(), 20u);
  EXPECT_EQ(run->sink().out_of_domain_count(), 0u);
  const LandingDistributionResults landed = run->landing().results();
  EXPECT_EQ(landed.count + landed.outside_count, run->sink().deleted_count());
  EXPECT_GT(landed.mean_radius_m, outlet_radius);
  // The sink removes particles a few steps after they pass the stock line; the distribution
  // gets them moved back to it.
  // (A particle below it that moves up, pushed by a neighbour, is left where it was.)
  const LandingDistribution landings = run->landing();
  std::size_t moved_back = 0;
  for (const Landing& l : landings.landings()) {
    if (l.velocity.z() >= 0.0) continue;
    ASSERT_NEAR(l.position.z(), 0.0, 1e-9);
    ++moved_back;
  }
  EXPECT_GE(moved_back, landings.landings().size() * 9 / 10);
  EXPECT_LT(landed.mean_radius_m, 0.6);

  // The rod and the trajectory plane were crossed.
  ASSERT_EQ(run->rods().size(), 1u);
  const MeteringRodResults rod = run->rods()[0].results();
  EXPECT_GT(rod.impacts, 0u);
  ASSERT_NE(run->trajectory(), nullptr);
  EXPECT_GT(run->trajectory()->results().at(0).count, 0u);

  // Files and summary pieces.
  const fs::path dir = file.parent_path();
  const nlohmann::json j = run->finish(dir);
  std::ofstream(dir / "summary.json") << j.dump(2);  // for a reader of a failed test
  const double in_system = j["mass_kg"]["in_system"], del = j["mass_kg"]["deleted"];
  const double ood = j["mass_kg"]["out_of_domain"];
  EXPECT_DOUBLE_EQ(j["mass_kg"]["inserted"].get<double>(), inserted);
  EXPECT_NEAR(in_system + del + ood, inserted, 1e-12);
  EXPECT_EQ(j["particles"]["inserted"].get<std::size_t>(),
            j["particles"]["in_system"].get<std::size_t>() +
                j["particles"]["deleted"].get<std::size_t>() +
                j["particles"]["out_of_domain"].get<std::size_t>());
  EXPECT_DOUBLE_EQ(j["outlet"]["surface_velocity_m_per_s"].get<double>(),
                   piv.surface_velocity_m_per_s);
  ASSERT_TRUE(j["outlet"].contains("flow_width_m"));
  ASSERT_TRUE(j["outlet"].contains("mean_velocity_m_per_s"));
  // The feed balance (docs/instruments.md) splits exactly what was fed; what left through the
  // outlet is what the mass-flow instrument counted forwards (nothing went backwards here).
  const nlohmann::json& fb = j["outlet"]["feed_balance_kg"];
  EXPECT_NEAR(fb["fed"].get<double>(), inserted, 1e-12);
  EXPECT_NEAR(fb["through_outlet"].get<double>() + fb["elsewhere"].get<double>() +
                  fb["in_chute"].get<double>(),
              inserted, 1e-12);
  EXPECT_EQ(flow.backward_count, 0u);
  EXPECT_NEAR(fb["through_outlet"].get<double>(), run->mass_flow().results().forward_mass_kg,
              1e-12);
  const nlohmann::json& fn = j["outlet"]["feed_balance_particles"];
  EXPECT_EQ(fn["fed"].get<std::size_t>(), run->feeder().inserted_count());
  const double fraction = j["outlet"]["fraction_of_feed"].get<double>();
  EXPECT_GE(fraction, 0.0);
  EXPECT_LE(fraction, 1.0);
  // Both definitions of the PIV velocity (docs/instruments.md): along the chute and in the
  // camera's image plane.
  EXPECT_GT(piv.surface_image_speed_m_per_s, 0.5);  // the case's default camera
  EXPECT_DOUBLE_EQ(j["outlet"]["surface_image_speed_m_per_s"].get<double>(),
                   piv.surface_image_speed_m_per_s);
  ASSERT_TRUE(j["outlet"].contains("mean_image_speed_m_per_s"));
  ASSERT_EQ(j["outlet"]["piv_camera_view_direction"].size(), 3u);
  ASSERT_EQ(j["rods"].size(), 1u);
  EXPECT_EQ(j["rods"][0]["name"], "rodA");
  const auto band = j["rods"][0]["band_m"].get<std::vector<double>>();
  ASSERT_EQ(band.size(), 3u);
  EXPECT_LE(band[0], band[1]);
  EXPECT_LE(band[1], band[2]);
  EXPECT_GE(band[0], 0.0);
  EXPECT_LE(band[2], 0.55);
  EXPECT_DOUBLE_EQ(j["charging"]["tilt_angle_deg"][0].get<double>(), 45.0);
  EXPECT_DOUBLE_EQ(j["charging"]["rotation_speed_rpm"].get<double>(), 13.4);
  EXPECT_DOUBLE_EQ(j["charging"]["mass_flow_kg_per_s"].get<double>(), 1.5);
  EXPECT_TRUE(j.contains("trajectory") && j.contains("landing"));

  const fs::path burden = dir / "postProcessing" / "burden";
  for (const char* name : {"outletPIV", "flowWidth", "outletMassFlow", "rodA", "trajectoryBand",
                           "landingDistribution", "stockLine"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(fs::is_directory(burden / name));
    EXPECT_FALSE(fs::is_empty(burden / name));
  }
  // One line per removed particle below the header.
  const fs::path records_dir = fs::directory_iterator(burden / "stockLine")->path();
  std::ifstream records(records_dir / "records.csv");
  std::string line;
  std::size_t lines = 0;
  while (std::getline(records, line)) ++lines;
  EXPECT_EQ(lines, 1 + run->sink().records().size());
}

}  // namespace
}  // namespace burden::dem
