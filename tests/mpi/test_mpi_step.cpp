// The step on real MPI ranks (mpirun -np 1 to 4): the decomposition tests' box flow
// (tests/dem/test_support.hpp), each rank starting with every ranks-th particle (none near its
// cell: the first rebuild migrates most of them), against the same flow run by one process on
// rank 0. After kSteps steps every particle is owned once, and its position lies within
// kTolerance of the one-process run (the issue asks 1e-9 m; found: 2e-14 m), its velocity
// within kVelocityTolerance: the rank count changes the order of the force sums only (a pair
// across a face is evaluated on both sides).
// A roller on the floor in a lane of its own crosses from one cell to the next. Rolling, its
// floor contact sticks: the tangential spring holds the static friction that eq. (6)'s torque
// calls for (~3e-8 m), and a spring lost at the migration would let it slip by about that
// much. That it stays on the one-process trajectory shows its wall spring travelled with it
// (with the wall histories left behind, its |dx| is 1.05e-9 m on 2 ranks: 50 times kTolerance).
// Behind it in the lane a pyramid of three slides: two spheres side by side across the lane,
// a third in their groove, whose deceleration along x only its two pair springs can give
// (the contact normals lie across x); they stick while it crosses, so its trajectory shows
// the pair springs travelled too (with the pair histories left behind, its |dx| is 2e-8 m).
// Both are put just before the first cell face the rank count gives (first_face), so that
// they cross it early on any count.
// Exit status 0 only when every rank passes.
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <string>

#include "../dem/test_support.hpp"
#include "dem/app/ranks.hpp"
#include "dem/core/state_stream.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/io/case_pour.hpp"
#include "dem/parallel/domain_decomposition.hpp"
#include "dem/parallel/mpi/mpi_communicator.hpp"
#include "dem/particles/particle_skin.hpp"
#include "tests/mpi/mpi_checks.hpp"

using namespace burden::dem;
using namespace burden::dem::parallel;

namespace {

constexpr int kParticles = 700;
constexpr std::uint64_t kSteps = 4000;
constexpr double kTolerance = 2e-11;          // m
constexpr double kVelocityTolerance = 1e-10;  // m/s
constexpr ParticleId kRoller = 1000000;
constexpr ParticleId kPyramid = 1000001;  // and the next two: the bottom pair, the top

struct State {
  ParticleId id;
  Vec3 x, v;
};

/// The box flow, and with `face_x` the roller and the pyramid in the lane, 1.5 cm and 4 cm before
/// that cell face.
void add_flow(Simulation& sim, const std::function<bool(int)>& keep, double face_x = 0.0) {
  testing::add_box_flow(sim, kParticles, keep);
  if (!(face_x > 0.0)) return;
  // In the lane at y = 0.133 m, beside the lattice (y <= 0.116 m), rolling along x without
  // slip (omega_y = v / r), resting on the floor already (its weight's overlap).
  const double r = 0.005, v = 3.0, lane = 0.133;
  NewParticle s = testing::sphere(Vec3(face_x - 0.015, lane, r - 1.5e-7), r, Vec3(v, 0, 0));
  s.angular_velocity = Vec3(0, v / r, 0);
  s.rolling_friction = 4.0;
  sim.particles().add(s);
  sim.particles().id.back() = kRoller;
  const double apart = 2.0 * r - 2e-7;  // the pyramid's contacts, slightly pressed
  const Vec3 pyramid[3] = {Vec3(face_x - 0.04, lane - 0.5 * apart, r - 2e-7),
                           Vec3(face_x - 0.04, lane + 0.5 * apart, r - 2e-7),
                           Vec3(face_x - 0.04, lane, r - 2e-7 + std::sqrt(3.0) * 0.5 * apart)};
  for (int k = 0; k < 3; ++k) {
    NewParticle q = testing::sphere(pyramid[k], r, Vec3(v, 0, 0));
    q.rolling_friction = 4.0;
    sim.particles().add(q);
    sim.particles().id.back() = kPyramid + k;
  }
}

/// The first face along x past x = 0.12 m of the cells the flow's particles are cut into on
/// `ranks` ranks (the cuts of these flows lie across x), or 0.2 m on one rank: where the roller
/// and the pyramid are put so as to cross it early in the run, whatever the rank count.
double first_face(const testing::TestSetup& setup, int ranks) {
  if (ranks == 1) return 0.2;
  Simulation sim = testing::make_simulation(setup);
  testing::add_box_flow(sim, kParticles, [](int) { return true; });
  const ParticleStore& p = sim.particles();
  const std::vector<double> work(p.size(), 1.0);
  const Bisection cells = Bisection::build(p.x.data(), work.data(), p.size(), ranks, SerialReduction());
  double face = std::numeric_limits<double>::infinity();
  for (const Box& b : cells.boxes())
    if (b.hi.x() > 0.12) face = std::min(face, b.hi.x());
  return face;
}

using burden::test_mpi::expect;
using burden::test_mpi::failures;

/// Decomposes `sim` over the ranks of `comm` with `setup`'s contact models; returns its domain.
std::shared_ptr<DomainDecomposition> decompose(Simulation& sim, const testing::TestSetup& setup,
                                               const std::shared_ptr<MpiCommunicator>& comm) {
  auto domain = std::make_shared<DomainDecomposition>(comm, setup.normal, setup.tangential,
                                                      setup.rolling);
  sim.set_domain(domain);
  return domain;
}

std::size_t index_of(const Simulation& sim, ParticleId id) {
  const auto& ids = sim.particles().id;
  return static_cast<std::size_t>(std::find(ids.begin(), ids.end(), id) - ids.begin());
}

/// Every rank's particles to rank 0, by id (empty elsewhere); `count` gets how many arrived.
std::map<ParticleId, State> gather(const Simulation& sim, const Communicator& comm,
                                   std::size_t& count) {
  std::vector<State> mine;
  const ParticleStore& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) mine.push_back({p.id[i], p.x[i], p.v[i]});
  StateWriter w;
  w.array(mine);
  std::vector<std::string> send(static_cast<std::size_t>(comm.size()));
  send[0] = w.release();
  const std::vector<std::string> got = comm.exchange(send);
  std::map<ParticleId, State> all;
  count = 0;
  if (comm.rank() != 0) return all;
  for (int r = 0; r < comm.size(); ++r) {
    StateReader in(got[static_cast<std::size_t>(r)], "rank " + std::to_string(r));
    std::vector<State> s;
    in.array(s);
    count += s.size();
    for (const State& q : s) all[q.id] = q;
  }
  return all;
}

/// Largest |dx| and |dv| of the gathered particles against the one-process run's.
std::pair<double, double> deviation(const std::map<ParticleId, State>& all, const Simulation& alone) {
  double dx = 0.0, dv = 0.0;
  const ParticleStore& q = alone.particles();
  for (std::size_t i = 0; i < q.size(); ++i) {
    const auto it = all.find(q.id[i]);
    if (it == all.end()) continue;
    dx = std::max(dx, (it->second.x - q.x[i]).norm());
    dv = std::max(dv, (it->second.v - q.v[i]).norm());
  }
  return {dx, dv};
}

/// A pour over the box's middle, above a thinner flow (every cut of the box runs through its
/// region): up to 240 particles of 10 and 13 mm, a batch every 2 ms of what is due and finds a
/// place (185 in 3000 steps), placed against every rank's particles near the region.
std::unique_ptr<Pour> make_pour() {
  PourSettings s;
  s.count = 240;
  s.rate_per_s = 20000.0;
  s.insert_every_steps = 200;
  s.velocity_m_per_s = Vec3(0.3, 0.0, -0.5);
  s.max_attempts = 1000;
  s.density_kg_per_m3 = 3300.0;
  s.region.centre_m = Vec3(0.2, 0.06, 0.16);
  s.region.radius_m = 0.05;
  s.region.normal = Vec3(0, 0, -1);
  s.region.height_min_m = 0.0;
  s.region.height_max_m = 0.04;
  s.sizes = SizeDistribution({0.010, 0.013}, {0.5, 0.5}, "test pour");
  s.rolling_friction = RollingFrictionDistribution::constant(4.0);
  return std::make_unique<Pour>(s, 77);
}

/// The fed box on the ranks of `comm` against one process: the same particles inserted (count
/// and ids), the same trajectories.
void check_fed_box(const std::shared_ptr<MpiCommunicator>& comm) {
  const int me = comm->rank(), ranks = comm->size();
  const testing::TestSetup setup = testing::box_flow_setup();
  constexpr int kFlow = 300;
  constexpr std::uint64_t kFedSteps = 3000;
  Simulation sim = testing::make_simulation(setup);
  const auto domain = decompose(sim, setup, comm);
  testing::add_box_flow(sim, kFlow, [&](int k) { return k % ranks == me; });
  sim.particles().set_next_id(kFlow);
  const std::unique_ptr<Pour> pour = make_pour();
  pour->attach(sim);
  sim.run(kFedSteps);
  std::size_t count = 0;
  const std::map<ParticleId, State> all = gather(sim, *comm, count);
  std::vector<double> inserted{double(pour->inserted()), -double(pour->inserted())};
  comm->max(inserted);
  expect(inserted[0] == -inserted[1], me, "every rank's pour placed as many");
  // The pour straddles every cut: its batches went in place with the ghosts sent anew.
  expect(ranks == 1 || domain->counters().ghost_refreshes > 0, me, "batches near a face in place");
  const std::uint64_t refreshes = domain->counters().ghost_refreshes;
  if (me != 0) return;
  Simulation alone = testing::make_simulation(setup);
  testing::add_box_flow(alone, kFlow, [](int) { return true; });
  alone.particles().set_next_id(kFlow);
  const std::unique_ptr<Pour> pour_alone = make_pour();
  pour_alone->attach(alone);
  alone.run(kFedSteps);
  const auto [dx, dv] = deviation(all, alone);
  bool same_ids = all.size() == alone.particles().size();
  for (const ParticleId id : alone.particles().id) same_ids &= all.count(id) == 1;
  // Every rank's pour placed the same particles as the one process's (its count is every
  // rank's: each places the whole batch and keeps its share).
  expect(double(pour_alone->inserted()) == inserted[0] && inserted[0] >= 100, me,
         "the pour inserted as many as in one process");
  expect(count == all.size() && same_ids, me, "the same particles, each owned once");
  expect(dx <= kTolerance && dv <= kVelocityTolerance, me, "fed: trajectories as one process's");
  std::printf("%d ranks, fed box: %s (%g inserted, %zu particles, max |dx| %.3g m, |dv| %.3g m/s after %llu "
              "steps; %llu batches near a face)\n", ranks, failures == 0 ? "PASS" : "FAIL", inserted[0],
              count, dx, dv, static_cast<unsigned long long>(kFedSteps),
              static_cast<unsigned long long>(refreshes));
}

/// A checkpoint taken on the ranks of `comm` while the roller and the pyramid cross the first
/// face (after kCheckpointStep steps: the pyramid's springs are pairs across the face, the
/// roller's a wall spring), made whole on rank 0 as `burden run` writes it, read back by every
/// rank and restarted on them (app::restore_on_ranks), run on to kSteps: every particle as one
/// process that went through has it. With the face histories or the wall histories left out
/// of the checkpoint the pyramid's top or the roller strays (as at a migration, above).
void check_restart(const std::shared_ptr<MpiCommunicator>& comm) {
  constexpr std::uint64_t kCheckpointStep = 1300;
  const int me = comm->rank(), ranks = comm->size();
  burden::app::ranks().set(comm);
  const testing::TestSetup setup = testing::box_flow_setup();
  const double face_x = first_face(setup, ranks);
  Simulation first = testing::make_simulation(setup);
  decompose(first, setup, comm);
  add_flow(first, [&](int k) { return k % ranks == me; }, me == 0 ? face_x : 0.0);
  first.run(kCheckpointStep);
  // On to the end of a step that rebuilt the lists, where burden run takes its checkpoints
  // (docs/restart.md): the lists of a restored run are rebuilt, and only there do they match.
  for (std::size_t builds = first.neighbors().builds(); first.neighbors().builds() == builds;)
    first.step();
  const Checkpoint whole = burden::app::gather_checkpoint(first, capture_simulation(first));
  // Rank 0 writes it; every rank reads the file.
  std::vector<std::string> send(static_cast<std::size_t>(ranks));
  if (me == 0)
    for (std::string& bytes : send) bytes = encode_checkpoint(whole);
  const std::vector<std::string> got = comm->exchange(send);
  const Checkpoint c = decode_checkpoint(got[0], "the test's checkpoint");
  Simulation again = testing::make_simulation(setup);
  decompose(again, setup, comm);
  testing::add_box_flow(again, kParticles, [](int) { return false; });  // its walls alone
  burden::app::restore_on_ranks(again, c, "the test's checkpoint");
  again.run(kSteps - first.step_count());
  std::size_t received = 0;
  const std::map<ParticleId, State> all = gather(again, *comm, received);
  if (me != 0) return;
  Simulation alone = testing::make_simulation(setup);
  add_flow(alone, [](int) { return true; }, face_x);
  alone.run(kSteps);
  const auto [dx, dv] = deviation(all, alone);
  const double dx_roller = (all.at(kRoller).x - alone.particles().x[index_of(alone, kRoller)]).norm();
  const double dx_top =
      (all.at(kPyramid + 2).x - alone.particles().x[index_of(alone, kPyramid + 2)]).norm();
  expect(received == kParticles + 4 && all.size() == received, me,
         "restarted: every particle owned once over the ranks");
  expect(dx <= kTolerance && dv <= kVelocityTolerance, me,
         "restarted: positions and velocities as one process's");
  std::printf("%d ranks, restarted at step %llu: %s (max |dx| %.3g m, |dv| %.3g m/s at step %llu; "
              "roller |dx| %.3g m, pyramid top |dx| %.3g m; %zu pair and %zu wall histories in the "
              "checkpoint)\n",
              ranks, static_cast<unsigned long long>(c.step_count),
              failures == 0 ? "PASS" : "FAIL", dx, dv, static_cast<unsigned long long>(kSteps),
              dx_roller, dx_top, c.history.size(), c.wall_history.size());
}

/// Insertions on ranks (issue 7's rule that an insertion never forces a rebuild by itself):
/// a particle placed deep inside one rank's cell goes into that rank's lists in place, with no
/// rebuild on any rank and the ghosts left as they are; a pair placed across a cell face,
/// touching and closing in, goes in place too, the ghosts are sent anew, and the two collide
/// across the face as in one process (without the new ghosts they pass through each other:
/// 1.3e-4 m off after 20 steps).
void check_insertion(const std::shared_ptr<MpiCommunicator>& comm) {
  const int me = comm->rank(), ranks = comm->size();
  const testing::TestSetup setup = testing::box_flow_setup();
  Simulation sim = testing::make_simulation(setup);
  const auto domain = decompose(sim, setup, comm);
  constexpr int kFlow = 300;
  testing::add_box_flow(sim, kFlow, [&](int k) { return k % ranks == me; });
  sim.particles().set_next_id(kFlow);
  // On to the end of a step that rebuilt (the first does: it cuts the box), so that the next
  // step's particles have hardly moved since and no rebuild is due by the drift.
  sim.step();
  for (std::size_t builds = sim.neighbors().builds(); sim.neighbors().builds() == builds;) sim.step();
  // Above the flow (z = 0.2 m): the point of the box farthest from every cell but its own,
  // and a point on the face of the first cell along x.
  const std::vector<Box>& boxes = domain->cells().boxes();
  const auto owner_of = [&](const Vec3& x) {
    for (std::size_t r = 0; r < boxes.size(); ++r)
      if (boxes[r].contains(x)) return r;
    return boxes.size();
  };
  Vec3 far(0.2, 0.075, 0.2);
  double far_margin = -1.0;
  for (double x = 0.01; x < 0.4; x += 0.005)
    for (double y = 0.01; y < 0.15; y += 0.005) {
      const Vec3 q(x, y, 0.2);
      double margin = std::numeric_limits<double>::infinity();
      for (std::size_t r = 0; r < boxes.size(); ++r)
        if (r != owner_of(q)) margin = std::min(margin, boxes[r].distance(q));
      if (margin > far_margin) far_margin = margin, far = q;
    }
  // A face of that cell (the cells tile all space: its sides toward the box are finite).
  Vec3 on_face = far;
  int across = 0;  // the face's normal
  if (ranks > 1) {
    const Box& own = boxes[owner_of(far)];
    for (int d = 0; d < 2; ++d)
      for (const double side : {own.lo[d], own.hi[d]})
        if (std::isfinite(side)) on_face[d] = side, across = d;
  }
  on_face.z() = 0.26;
  // Two spheres of 5 mm across the face, 0.1 mm pressed, closing at 1 m/s.
  const Vec3 e = Vec3::Unit(across);
  const std::vector<std::pair<Vec3, Vec3>> pair{{on_face - (0.005 - 5e-5) * e, 0.5 * e},
                                                {on_face + (0.005 - 5e-5) * e, -0.5 * e}};
  const auto counts = [&] {
    std::vector<double> c{double(sim.neighbors().builds()), -double(sim.neighbors().builds()),
                          double(sim.neighbors().appends())};
    comm->max(c);
    std::vector<double> appends{double(sim.neighbors().appends())};
    comm->sum(appends);
    return std::vector<double>{c[0], -c[1], appends[0]};  // most builds, fewest, appends in all
  };
  // The same script on the ranks and in one process: the steps before, the insertions and the
  // steps between them.
  const std::uint64_t steps_before = sim.step_count();
  constexpr std::uint64_t kAfterPair = 20;
  const auto insert_at = [](Simulation& s, const std::vector<std::pair<Vec3, Vec3>>& at) {
    s.insert_particles([](const ParticleStore&, std::size_t) { return false; },
                       [&](ParticleStore& p) {
                         for (const auto& [x, v] : at) p.add(testing::sphere(x, 0.005, v));
                       });
  };
  // Whether any rank holds particle `id` as a ghost.
  const auto a_ghost = [&](ParticleId id) {
    const auto& ghost_ids = domain->ghosts().id;
    std::vector<double> held{std::find(ghost_ids.begin(), ghost_ids.end(), id) != ghost_ids.end() ? 1.0 : 0.0};
    comm->max(held);
    return held[0] > 0.0;
  };
  const std::vector<double> before = counts();
  const std::uint64_t refreshes = domain->counters().ghost_refreshes;
  const ParticleId far_id = sim.particles().next_id();
  insert_at(sim, {{far, Vec3::Zero()}});
  sim.step();
  const std::vector<double> after_far = counts();
  expect(after_far[0] == before[0] && after_far[1] == before[1] && after_far[2] == before[2] + 1,
         me, "a particle inserted far from every face goes in place (no rebuild)");
  expect(domain->counters().ghost_refreshes == refreshes && !a_ghost(far_id), me,
         "far from every face: the ghosts left as they are");
  const ParticleId pair_id = sim.particles().next_id();
  insert_at(sim, pair);
  sim.step();
  const std::vector<double> after_face = counts();
  if (ranks > 1) {
    expect(after_face[0] == before[0] && after_face[1] == before[1] && after_face[2] >= before[2] + 2,
           me, "a pair inserted across a face goes in place too (no rebuild)");
    expect(domain->counters().ghost_refreshes == refreshes + 1 && a_ghost(pair_id) &&
           a_ghost(pair_id + 1), me, "across a face: the ghosts sent anew, the new pair among them");
  }
  sim.run(kAfterPair - 1);
  const bool rebuilt = counts()[1] > before[1];
  std::size_t count = 0;
  const std::map<ParticleId, State> all = gather(sim, *comm, count);
  if (me != 0) return;
  Simulation alone = testing::make_simulation(setup);
  testing::add_box_flow(alone, kFlow, [](int) { return true; });
  alone.particles().set_next_id(kFlow);
  alone.run(steps_before);
  insert_at(alone, {{far, Vec3::Zero()}});
  alone.step();
  insert_at(alone, pair);
  alone.run(kAfterPair);
  double dx_pair = 0.0;
  for (const ParticleId id : {pair_id, pair_id + 1})
    dx_pair = std::max(dx_pair, (all.at(id).x - alone.particles().x[index_of(alone, id)]).norm());
  const auto [dx, dv] = deviation(all, alone);
  expect(count == std::size_t(kFlow) + 3 && all.size() == count, me, "the inserted particles owned once");
  expect(dx_pair <= kTolerance && dx <= kTolerance && dv <= kVelocityTolerance, me,
         "the pair collides across the face as in one process");
  expect(!rebuilt, me, "no rebuild before the pair's collision is compared (it tests the new ghosts)");
  std::printf("%d ranks, insertion: %s (a particle %.3f m from the other cells and a pair across a "
              "face appended in place; builds %g -> %g; the pair |dx| %.3g m from one process's "
              "after %llu steps, all |dx| %.3g m)\n", ranks, failures == 0 ? "PASS" : "FAIL",
              far_margin, before[0], after_face[0], dx_pair,
              static_cast<unsigned long long>(kAfterPair), dx);
}

/// The skin levels on ranks are those one process holding every particle gives them: the
/// velocities' centre and the rates' percentile are taken over all ranks (with 700 particles
/// every one is sampled, on ranks as in one process, so the levels agree exactly). Levels from
/// each rank's own flow made the trough's ranks rebuild 10 % more often than one process.
void check_skin_levels(const std::shared_ptr<MpiCommunicator>& comm) {
  const int me = comm->rank(), ranks = comm->size();
  const testing::TestSetup setup = testing::box_flow_setup();
  DomainDecomposition domain(comm, setup.normal, setup.tangential, setup.rolling);
  Simulation mine = testing::make_simulation(setup), all = testing::make_simulation(setup);
  // The box flow's velocities, with every fifth particle three times as fast (a jet).
  const auto fill = [&](Simulation& sim, const std::function<bool(int)>& keep) {
    testing::add_box_flow(sim, kParticles, keep);
    ParticleStore& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.id[i] % 5 == 0) p.v[i] *= 3.0;
  };
  // Ranks by x (as the cuts split the box): their flows differ, as a trough's do.
  fill(mine, [&](int k) { return (k % 21) * ranks / 21 == me; });
  fill(all, [](int) { return true; });
  const SkinLevelsOverRanks over{ranks, [&](std::vector<double>& v) { domain.max(v); },
                                 [&](const std::vector<double>& v) { return domain.gather_all(v); }};
  choose_skin_levels(mine.particles(), 0.9, &over);
  choose_skin_levels(all.particles());
  std::map<ParticleId, int> level;
  for (std::size_t i = 0; i < all.particles().size(); ++i)
    level[all.particles().id[i]] = all.particles().skin_level[i];
  int differ = 0, raised = 0;
  const ParticleStore& p = mine.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    differ += p.skin_level[i] != level.at(p.id[i]);
    raised += p.skin_level[i] > 0;
  }
  std::vector<double> counts{double(differ), double(raised), double(p.size())};
  comm->sum(counts);
  expect(counts[0] == 0 && counts[1] > 0 && counts[2] == kParticles, me,
         "skin levels on ranks as one process's");
  if (me == 0)
    std::printf("%d ranks, skin levels: %s (%g of %g particles differ from one process's, %g above "
                "the base skin)\n", ranks, failures == 0 ? "PASS" : "FAIL", counts[0], counts[2],
                counts[1]);
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  {
    auto comm = std::make_shared<MpiCommunicator>();
    const int me = comm->rank(), ranks = comm->size();
    const testing::TestSetup setup = testing::box_flow_setup();
    Simulation sim = testing::make_simulation(setup);
    const auto domain = decompose(sim, setup, comm);
    const double face_x = first_face(setup, ranks);
    add_flow(sim, [&](int k) { return k % ranks == me; }, me == 0 ? face_x : 0.0);
    // The ranks holding the roller and the pyramid's top after the first step (its rebuild
    // cut the box) and at the end.
    const auto owners = [&] {
      std::vector<double> o{-1.0, -1.0};
      for (const ParticleId id : sim.particles().id) {
        if (id == kRoller) o[0] = me;
        if (id == kPyramid + 2) o[1] = me;
      }
      comm->max(o);
      return o;
    };
    sim.step();
    const std::vector<double> owner = owners();
    sim.run(kSteps - 1);
    const std::vector<double> owner_end = owners();

    std::size_t received = 0;
    const std::map<ParticleId, State> all = gather(sim, *comm, received);
    const DomainDecomposition::Counters& c = domain->counters();
    std::vector<double> totals{double(c.migrated), double(domain->ghost_pairs() ? domain->ghost_pairs()->pairs() : 0)};
    comm->sum(totals);
    std::vector<double> worst_imbalance{c.last_imbalance};
    comm->max(worst_imbalance);

    if (me == 0) {
      expect(received == kParticles + 4 && all.size() == received, me,
             "every particle owned once over the ranks");
      Simulation alone = testing::make_simulation(setup);
      add_flow(alone, [](int) { return true; }, face_x);
      alone.run(kSteps);
      const auto [dx, dv] = deviation(all, alone);
      const auto strayed = [&](ParticleId id) {
        return (all.at(id).x - alone.particles().x[index_of(alone, id)]).norm();
      };
      const double dx_roller = strayed(kRoller), dx_top = strayed(kPyramid + 2);
      expect(dx <= kTolerance && dv <= kVelocityTolerance, me, "positions and velocities as one process's");
      if (ranks > 1) {
        expect(totals[0] > 0, me, "particles migrated");
        expect(totals[1] > 0, me, "pairs across a face");
        expect(owner[0] != owner_end[0], me, "the roller changed ranks");
        expect(owner[1] != owner_end[1], me, "the pyramid changed ranks");
      }
      std::printf("%d ranks: %s (max |dx| %.3g m, |dv| %.3g m/s after %llu steps; %g migrated, "
                  "%g ghost pairs, imbalance %.3f; roller |dx| %.3g m, rank %g then %g; pyramid top "
                  "|dx| %.3g m, rank %g then %g)\n",
                  ranks, failures == 0 ? "PASS" : "FAIL", dx, dv,
                  static_cast<unsigned long long>(kSteps), totals[0], totals[1],
                  worst_imbalance[0], dx_roller, owner[0], owner_end[0], dx_top, owner[1],
                  owner_end[1]);
    }
    check_fed_box(comm);
    check_restart(comm);
    check_insertion(comm);
    check_skin_levels(comm);
    std::vector<double> failed{double(failures)};
    comm->sum(failed);
    failures = int(failed[0]);
  }
  MPI_Finalize();
  return failures == 0 ? 0 : 1;
}
