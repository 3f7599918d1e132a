// Where the feed went (dem/instruments/outlet_feed_balance.hpp): designed particle sets with
// known fates, and one DEM particle dropped from the feeder's back edge onto the rig chute at
// 51.1° (issue 8, item 4: with the open upper end of before it falls past the trough).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dem/furnace/chute_kinematics.hpp"
#include "dem/furnace/furnace_geometry.hpp"
#include "dem/instruments/outlet_feed_balance.hpp"
#include "dem/simulation/simulation.hpp"
#include "test_support.hpp"

using namespace burden::dem;

namespace {

constexpr double kDensity = 3300.0;

double deg(double a) { return a * kPi / 180.0; }

ChuteFrame frame_at_51() {
  const double tilt = deg(51.1);
  const Vec3 flow(std::sin(tilt), 0.0, -std::cos(tilt)),
      normal(std::cos(tilt), 0.0, std::sin(tilt));
  return ChuteFrame::make(Vec3(1.0, 0.0, 1.0), flow, normal, 0.0);
}

Vec3 at(const ChuteFrame& f, double along, double lateral, double normal) {
  return f.outlet_centre + along * f.flow_direction + lateral * f.lateral + normal * f.chute_normal;
}

ParticleId add(ParticleStore& s, const Vec3& x, double r, ParticleId id) {
  s.set_next_id(id);
  NewParticle p;
  p.position = x;
  p.radius_m = r;
  p.density_kg_per_m3 = kDensity;
  return s.add(p);
}

// A 1.4 m chute ending at the frame's outlet, 0.3 m wide; a feeder column at the axis.
ChuteEnvelope envelope() {
  ChuteEnvelope e;
  e.along_min_m = -1.5;
  e.lateral_half_width_m = 0.15;
  e.normal_min_m = -0.02;
  e.feed_column_radius_m = 0.12;
  e.feed_column_z_min_m = 1.8;
  return e;
}

OutletMassFlow outlet_instrument() {
  OutletMassFlowSettings set;
  set.window = {0.0, 0.15, -0.02, 0.2};
  return OutletMassFlow(set);
}

double mass(double r) { return kDensity * 4.0 / 3.0 * kPi * r * r * r; }

}  // namespace

// Seven groups with known fates; two samples of the outlet instrument, then the sinks' records
// and the particles left. Every particle is counted once, where it went.
TEST(InstrumentFeedBalance, EveryParticleIsCountedOnceWhereItWent) {
  const ChuteFrame f = frame_at_51();
  const ChuteEnvelope env = envelope();
  struct Group {
    ParticleId first;
    int n;
    double r;
    Vec3 before, after;  // at the two samples
    bool removed;
  };
  const Group groups[] = {
      {0, 20, 0.010, at(f, -0.01, 0.0, 0.05), at(f, 0.01, 0.0, 0.05), true},      // out, landed
      {20, 20, 0.008, at(f, -0.01, 0.05, 0.05), at(f, 0.01, 0.05, 0.05), false},  // out, flying
      {40, 10, 0.009, at(f, -0.01, 0.3, 0.05), at(f, 0.01, 0.3, 0.05), true},     // past the side
      {50, 10, 0.007, at(f, -0.5, 0.0, 0.05), at(f, -0.45, 0.0, 0.05), false},    // in the chute
      {60, 10, 0.006, at(f, -0.5, 0.4, 0.0), at(f, -0.5, 0.45, -0.05), false},    // over the rim
      {70, 5, 0.005, Vec3(0.0, 0.05, 2.5), Vec3(0.0, 0.05, 2.4), false},          // in the feeder
      {75, 5, 0.0055, Vec3(0.6, 0.0, 0.5), Vec3(0.6, 0.0, 0.4), false},           // fell behind
  };
  ParticleStore s, left;
  for (const Group& g : groups)
    for (int k = 0; k < g.n; ++k) add(s, g.before, g.r, g.first + k);
  OutletMassFlow outlet = outlet_instrument();
  outlet.sample(s, 0.0, f);
  std::vector<RemovedParticle> removed;
  std::size_t i = 0;
  for (const Group& g : groups)
    for (int k = 0; k < g.n; ++k, ++i) {
      s.x[i] = g.after;
      if (g.removed)
        removed.push_back({g.first + k, mass(g.r)});
      else
        add(left, g.after, g.r, g.first + k);
    }
  outlet.sample(s, 1e-3, f);
  const FeedBalance b = feed_balance(removed, left, outlet, f, env);
  const double m_out = 20 * mass(0.010) + 20 * mass(0.008);
  const double m_else = 10 * mass(0.009) + 10 * mass(0.006) + 5 * mass(0.0055);
  const double m_in = 10 * mass(0.007) + 5 * mass(0.005);
  EXPECT_EQ(b.fed.count, 80u);
  EXPECT_EQ(b.through_outlet.count, 40u);
  EXPECT_EQ(b.elsewhere.count, 25u);
  EXPECT_EQ(b.in_chute.count, 15u);
  EXPECT_NEAR(b.through_outlet.mass_kg, m_out, 1e-15);
  EXPECT_NEAR(b.elsewhere.mass_kg, m_else, 1e-15);
  EXPECT_NEAR(b.in_chute.mass_kg, m_in, 1e-15);
  EXPECT_NEAR(b.fed.mass_kg, m_out + m_else + m_in, 1e-15);
  // The cohort stops before id 50, the first of the ten still in the chute (one undecided in
  // 51 is more than 1 %): ids 0-49, 40 through the outlet and 10 past its side.
  EXPECT_EQ(b.cohort.count, 50u);
  const double m_cohort_else = 10 * mass(0.009);
  EXPECT_NEAR(b.fraction_of_feed(), m_out / (m_out + m_cohort_else), 1e-14);
  EXPECT_NEAR(b.fraction_of_feed_by_count(), 40.0 / 50.0, 1e-15);
  const nlohmann::json j = b.summary();
  EXPECT_DOUBLE_EQ(j["fraction_of_feed"].get<double>(), b.fraction_of_feed());
  EXPECT_EQ(j["feed_balance_particles"]["in_chute"].get<std::size_t>(), 15u);
  EXPECT_DOUBLE_EQ(j["feed_balance_kg"]["elsewhere"].get<double>(), b.elsewhere.mass_kg);
  EXPECT_EQ(j["fraction_cohort"]["particles"].get<std::size_t>(), 50u);
}

// 1000 equal particles: all through the outlet except 50 lost (ids 100-149), one straggler
// resting in the chute (id 5) and the last hundred still in it (900-999). The cohort is the
// longest prefix with at most 1 % undecided: 1 + (k - 899) <= 0.01 (k + 1) holds up to
// k = 907, so ids 0-907 with 9 undecided; fraction = (908 - 50 - 9) / (908 - 9).
TEST(InstrumentFeedBalance, CohortRunsPastARareStragglerAndStopsAtTheFeedStillInTheChute) {
  const ChuteFrame f = frame_at_51();
  const double r = 0.008;
  ParticleStore s, left;
  for (ParticleId id = 0; id < 1000; ++id) add(s, at(f, -0.01, 0.0, 0.05), r, id);
  OutletMassFlow outlet = outlet_instrument();
  outlet.sample(s, 0.0, f);
  std::vector<RemovedParticle> removed;
  for (ParticleId id = 0; id < 1000; ++id) {
    const bool stays = id == 5 || id >= 900, lost = id >= 100 && id < 150;
    s.x[id] = stays  ? at(f, -0.3, 0.0, 0.05)
              : lost ? at(f, -0.01, 0.5, 0.05)
                     : at(f, 0.01, 0.0, 0.05);
    if (stays)
      add(left, s.x[id], r, id);
    else
      removed.push_back({id, mass(r)});
  }
  outlet.sample(s, 1e-3, f);
  const FeedBalance b = feed_balance(removed, left, outlet, f, envelope());
  EXPECT_EQ(b.in_chute.count, 101u);
  EXPECT_EQ(b.elsewhere.count, 50u);
  EXPECT_EQ(b.cohort.count, 908u);
  EXPECT_EQ(b.cohort_through_outlet.count, 849u);
  EXPECT_NEAR(b.fraction_of_feed_by_count(), 849.0 / 899.0, 1e-15);
  EXPECT_NEAR(b.fraction_of_feed(), 849.0 / 899.0, 1e-14);
}

TEST(InstrumentFeedBalance, NothingLeftYetIsNaN) {
  const ChuteFrame f = frame_at_51();
  ParticleStore left;
  add(left, at(f, -0.3, 0.0, 0.05), 0.01, 0);
  const OutletMassFlow outlet = outlet_instrument();
  const FeedBalance b = feed_balance({}, left, outlet, f, envelope());
  EXPECT_EQ(b.in_chute.count, 1u);
  EXPECT_TRUE(std::isnan(b.fraction_of_feed()));
}

// --- one particle on the rig's chute ---------------------------------------------------------
namespace {

// The [furnace] of the reduced rig case (its chute head), or with the open upper end of before.
FurnaceGeometry rig(bool closed_head) {
  const std::string file =
      std::string(BURDEN_SOURCE_DIR) + "/cases/validation/onethird-scale/case.toml";
  toml::table root = parse_toml_file(file);
  toml::table& chute = *root["furnace"]["chute"].as_table();
  if (!closed_head) {
    for (const std::string& key : chute_head_keys()) chute.erase(key);
    chute.insert_or_assign("head", "open");
  }
  return FurnaceGeometry::from_toml(*root["furnace"].as_table(), {file, "furnace"});
}

// Drops a 20 mm sphere from the feeder's outlet, 0.105 m behind the axis (the feeder's back
// edge less a radius), at the rig's 4.9 m/s, onto the chute at 51.1° turning at 13.4 rpm, and
// follows it for 1.5 s with the outlet instrument: true when it left through the outlet.
bool leaves_through_outlet(const FurnaceGeometry& g) {
  constexpr double kRadius = 0.01;
  ChuteMotionSettings motion;
  motion.rotation_speed_rpm = 13.4;
  motion.initial_tilt_deg = 51.1;
  motion.matrix = {{51.1, 1.0}};
  const ChuteKinematics k(g, motion);
  burden::dem::testing::TestSetup setup;  // linear contacts, k_n = 1e5 N/m (as the chute ODE test)
  setup.restitution = 0.3;
  setup.min_radius_m = setup.max_radius_m = kRadius;
  Simulation sim = burden::dem::testing::make_simulation(setup);
  sim.walls().add_mesh(g.chute_mesh(), burden::dem::testing::kSteel, k.wall_motion(), "chute");
  sim.walls().update(0.0);
  NewParticle np =
      burden::dem::testing::sphere(Vec3(-0.105, 0.0, 2.2 - kRadius), kRadius, Vec3(0, 0, -4.9));
  np.material = burden::dem::testing::kSinter;
  const ParticleId id = sim.particles().add(np);
  OutletMassFlowSettings window;
  window.window = {0.0, 0.155, -0.02, 0.175};  // the case's default section (R + d, R + 2d)
  OutletMassFlow outlet(window);
  double next_sample = 0.0;
  while (sim.time() < 1.5 && !outlet.passed_through(id)) {
    sim.step();
    if (sim.time() >= next_sample) {
      outlet.sample(sim.particles(), sim.time(), k.frame(sim.time()));
      next_sample += 1e-3;
    }
  }
  return outlet.passed_through(id);
}

}  // namespace

// The stream's back edge falls behind the open trough's upper end (its bottom edge lies at
// x = -0.15 cos 51.1° = -0.094 m): lost. The closed head catches it and it leaves through the
// outlet like the rest.
TEST(ChuteHead, ParticleFromTheFeedersBackEdgeLeavesThroughTheOutlet) {
  EXPECT_TRUE(leaves_through_outlet(rig(true)));
  EXPECT_FALSE(leaves_through_outlet(rig(false)));
}
