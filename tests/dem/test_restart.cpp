// Exact restart (docs/restart.md) in process: the state streams, the case fingerprint, and a
// run captured at an exact restart point, written, read back into a freshly assembled case and
// stepped on gives bit for bit the particles and instrument results of the run that went on.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "dem/app/assemble.hpp"
#include "dem/app/restart.hpp"
#include "dem/core/state_stream.hpp"
#include "dem/io/checkpoint.hpp"

namespace fs = std::filesystem;
using namespace burden::app;
using namespace burden::dem;

namespace {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(static_cast<const void*>(a.data()),
                                   static_cast<const void*>(b.data()), a.size() * sizeof(T)) == 0);
}

bool same_particles(const ParticleStore& a, const ParticleStore& b) {
  return a.next_id() == b.next_id() && same_bits(a.x, b.x) && same_bits(a.v, b.v) &&
         same_bits(a.omega, b.omega) && same_bits(a.force, b.force) &&
         same_bits(a.torque, b.torque) && same_bits(a.rolling_torque, b.rolling_torque) &&
         same_bits(a.radius, b.radius) && same_bits(a.mass, b.mass) &&
         same_bits(a.inertia, b.inertia) && same_bits(a.alpha, b.alpha) &&
         same_bits(a.material, b.material) && same_bits(a.id, b.id);
}

/// Steps until the end of a step that rebuilt the neighbor list, at least `min_steps`.
void step_to_restart_point(Simulation& sim, int min_steps) {
  for (int k = 0;; ++k) {
    const std::size_t before = sim.neighbors().builds();
    sim.step();
    if (k + 1 >= min_steps && at_exact_restart_point(sim, before)) return;
  }
}

/// Runs `case_dir` for `first` steps (to a restart point), checkpoints, steps the original on by
/// `then` steps, restores the checkpoint into a fresh assembly and steps it by as many: the two
/// must agree bit for bit.
void expect_exact_continuation(const std::string& case_dir, const std::vector<std::string>& sets,
                               int first, int then) {
  AssembledCase a = assemble_case(case_dir, sets);
  step_to_restart_point(*a.sim, first);
  Checkpoint c = capture_simulation(*a.sim);
  save_run_state(a, RunProgressState{}, c);
  const Checkpoint back = decode_checkpoint(encode_checkpoint(c), "memory");
  const std::uint64_t stop = a.sim->step_count();
  for (int k = 0; k < then; ++k) a.sim->step();

  AssembledCase b = assemble_case(case_dir, sets);
  load_run_state(b, back, "memory");
  ASSERT_TRUE(restore_simulation(*b.sim, back, "memory"));
  EXPECT_EQ(b.sim->step_count(), stop);
  for (int k = 0; k < then; ++k) b.sim->step();

  EXPECT_TRUE(same_particles(a.sim->particles(), b.sim->particles()));
  EXPECT_EQ(a.sim->neighbors().builds(), b.sim->neighbors().builds());
  EXPECT_EQ(a.sim->neighbors().appends(), b.sim->neighbors().appends());
  EXPECT_TRUE(same_bits(a.sim->neighbors().history(), b.sim->neighbors().history()));
  EXPECT_EQ(a.inserted_count(), b.inserted_count());
  EXPECT_EQ(a.deleted_count(), b.deleted_count());
  if (a.charging) EXPECT_EQ(a.charging->summary().dump(), b.charging->summary().dump());
}

}  // namespace

TEST(StateStream, RoundTripAndTruncation) {
  StateWriter w;
  w.pod(3.25);
  w.array(std::vector<Vec3>{Vec3(1, 2, 3), Vec3(-0.0, 1e-300, 7)});
  w.text(std::string("a\0b", 3));
  w.map(std::unordered_map<ParticleId, double>{{9, 1.5}, {2, -4.0}, {5, 0.0}});
  w.set(std::unordered_set<ParticleId>{4, 1, 8});
  const std::string bytes = w.bytes();

  StateReader r(bytes, "test");
  EXPECT_EQ(r.pod<double>(), 3.25);
  std::vector<Vec3> v;
  r.array(v);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[1], Vec3(-0.0, 1e-300, 7));
  EXPECT_EQ(r.text(), std::string("a\0b", 3));
  std::unordered_map<ParticleId, double> m;
  r.map(m);
  EXPECT_EQ(m.size(), 3u);
  EXPECT_EQ(m.at(2), -4.0);
  std::unordered_set<ParticleId> s;
  r.set(s);
  EXPECT_EQ(s, (std::unordered_set<ParticleId>{1, 4, 8}));
  EXPECT_NO_THROW(r.finish());

  // Equal states give equal bytes, whatever the hash order of the containers.
  StateWriter w2;
  std::unordered_map<ParticleId, double> m2;
  for (ParticleId id : {5, 2, 9}) m2[id] = id == 9 ? 1.5 : id == 2 ? -4.0 : 0.0;
  w2.map(m2);
  StateWriter w3;
  w3.map(std::unordered_map<ParticleId, double>{{9, 1.5}, {2, -4.0}, {5, 0.0}});
  EXPECT_EQ(w2.bytes(), w3.bytes());

  for (std::size_t cut : {std::size_t(0), std::size_t(5), bytes.size() / 2, bytes.size() - 1}) {
    const std::string part = bytes.substr(0, cut);
    StateReader t(part, "cut");
    EXPECT_THROW(
        {
          t.pod<double>();
          std::vector<Vec3> x;
          t.array(x);
          t.text();
          t.map(m);
          t.set(s);
        },
        InputError)
        << "cut at " << cut;
  }
  const std::string longer_bytes = bytes + "x";
  StateReader longer(longer_bytes, "long");
  longer.pod<double>();
  EXPECT_THROW(longer.finish(), InputError);
}

TEST(Restart, FingerprintIgnoresOnlyTheKeysARestartMayChange) {
  const std::string pour = std::string(BURDEN_SOURCE_DIR) + "/cases/pour";
  const std::string base = case_fingerprint(read_case(pour));
  EXPECT_EQ(case_fingerprint(read_case(pour, {"simulation.end_time_s=3"})), base);
  EXPECT_EQ(case_fingerprint(read_case(pour, {"simulation.threads=1"})), base);
  EXPECT_NE(case_fingerprint(read_case(pour, {"simulation.seed=4"})), base);
  EXPECT_NE(case_fingerprint(read_case(pour, {"pour.count=2000"})), base);
  EXPECT_TRUE(restart_may_override("simulation.end_time_s=2"));
  EXPECT_TRUE(restart_may_override(" simulation.threads =2"));
  EXPECT_FALSE(restart_may_override("simulation.seed=2"));
  EXPECT_FALSE(restart_may_override("simulation.end_time_s_x=2"));
}

TEST(Restart, PourContinuesBitForBit) {
  expect_exact_continuation(std::string(BURDEN_SOURCE_DIR) + "/cases/pour",
                            {"simulation.threads=1"}, 1500, 600);
}

TEST(Restart, ChargingContinuesBitForBit) {
  // The shortened demo of restart_smoke.py: feeder, moving chute (wall-contact history) and
  // the instruments with data before the checkpoint and after it.
  expect_exact_continuation(std::string(BURDEN_SOURCE_DIR) + "/cases/demo",
                            {"simulation.threads=1", "feed.mass_flow_kg_per_s=15",
                             "furnace.chute.length_m=0.6", "charging.initial_azimuth_deg=-35"},
                            7000, 1500);
}

TEST(Restart, CheckpointOfAnotherCaseIsRefused) {
  const std::string pour = std::string(BURDEN_SOURCE_DIR) + "/cases/pour";
  AssembledCase a = assemble_case(pour, {"simulation.threads=1"});
  step_to_restart_point(*a.sim, 10);
  Checkpoint c = capture_simulation(*a.sim);
  save_run_state(a, RunProgressState{}, c);
  AssembledCase other = assemble_case(pour, {"simulation.threads=1", "pour.count=100"});
  try {
    load_run_state(other, c, "checkpoint_x.bin");
    FAIL() << "a checkpoint of other settings was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint_x.bin"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("another case or with other settings"),
              std::string::npos);
  }
}
