// The decomposition's exchange on real MPI ranks (mpirun -np 1, 2, 3): particles spread over
// the ranks at random are cut by recursive bisection, migrate to their owners and send their
// ghosts. Checked on every rank: it owns exactly the particles in its cell (by id), every
// particle is owned once over all ranks, and the ghosts it received are exactly the other
// ranks' particles within reach of its cell (brute force over the whole set, which every rank
// can regenerate from the seed); then the owners move their particles and every ghost follows
// along the same lists. Exit status 0 only when every rank passes.
#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "dem/parallel/exchange_plan.hpp"
#include "dem/parallel/mpi/mpi_communicator.hpp"
#include "dem/parallel/particle_packing.hpp"
#include "tests/mpi/mpi_checks.hpp"

using namespace burden::dem;
using namespace burden::dem::parallel;

namespace {

constexpr int kParticles = 6000;
constexpr double kBeyondRadius = 0.025 + 0.004;  // largest radius + skin

struct Global {
  std::vector<Vec3> x;
  std::vector<double> r;
};

Global all_particles() {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Global g;
  for (int i = 0; i < kParticles; ++i) {
    g.x.emplace_back(2.0 * u(rng), u(rng), 0.5 * u(rng));
    g.r.push_back(0.005 + 0.01 * (i % 3));
  }
  return g;
}

using burden::test_mpi::expect;
using burden::test_mpi::failures;

std::set<ParticleId> ids(const ParticleStore& p) { return {p.id.begin(), p.id.end()}; }

std::vector<std::string> pack_each(const ParticleStore& p,
                                   const std::vector<std::vector<Index>>& lists) {
  std::vector<std::string> out;
  for (const auto& l : lists) out.push_back(pack_particles(p, l));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  {
    const MpiCommunicator comm;
    const int me = comm.rank(), ranks = comm.size();
    const Global g = all_particles();
    // Rank k starts with every particle i with i % ranks == k: nowhere near its cell.
    ParticleStore p;
    for (int i = me; i < kParticles; i += ranks) {
      NewParticle q;
      q.position = g.x[i];
      q.radius_m = g.r[i];
      q.density_kg_per_m3 = 3300.0;
      p.add(q);
      p.id.back() = static_cast<ParticleId>(i);
    }
    const std::vector<double> work(p.size(), 1.0);
    const Bisection cells = Bisection::build(p.x.data(), work.data(), p.size(), ranks, comm);
    const double imbalance_before = imbalance(cells, p.x.data(), work.data(), p.size(), comm);

    // Migration: send the particles of other cells, keep the rest, append what arrives.
    const auto leaving = leaving_particles(p, p.size(), cells, me);
    const auto arrived = comm.exchange(pack_each(p, leaving));
    std::vector<Index> keep;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (cells.owner(p.x[i]) == me) keep.push_back(static_cast<Index>(i));
    p.permute(keep);
    for (int r = 0; r < ranks; ++r)
      if (r != me) unpack_particles(arrived[r], p, "particles from rank " + std::to_string(r));

    std::set<ParticleId> expected_owned;
    for (int i = 0; i < kParticles; ++i)
      if (cells.owner(g.x[i]) == me) expected_owned.insert(static_cast<ParticleId>(i));
    expect(ids(p) == expected_owned, me, "owns exactly the particles of its cell");
    std::vector<double> count{double(p.size())};
    comm.sum(count);
    expect(count[0] == kParticles, me, "every particle owned once over the ranks");
    for (std::size_t i = 0; i < p.size(); ++i) {
      const ParticleId id = p.id[i];
      if (p.x[i] != g.x[id] || p.radius[i] != g.r[id]) {
        expect(false, me, "a migrated particle kept its position and radius");
        break;
      }
    }

    // Ghosts: a copy of each owned particle to every other cell within its reach.
    const auto ghost_send = ghost_lists(p, p.size(), cells, me, kBeyondRadius);
    const auto ghost_in = comm.exchange(pack_each(p, ghost_send));
    ParticleStore ghosts;
    std::vector<std::size_t> block(ranks, 0);  // each rank's ghosts, in rank order
    for (int r = 0; r < ranks; ++r)
      if (r != me)
        block[r] = unpack_particles(ghost_in[r], ghosts, "ghosts from rank " + std::to_string(r));
    std::set<ParticleId> expected_ghosts;
    for (int i = 0; i < kParticles; ++i)
      if (cells.owner(g.x[i]) != me &&
          cells.boxes()[me].distance(g.x[i]) <= g.r[i] + kBeyondRadius)
        expected_ghosts.insert(static_cast<ParticleId>(i));
    expect(ids(ghosts) == expected_ghosts && ghosts.size() == expected_ghosts.size(), me,
           "received exactly the other ranks' particles within reach");
    expect(ranks == 1 || !expected_ghosts.empty(), me, "the reach crosses a cell face");

    // Between rebuilds: the owners move their particles, the ghosts follow along the same
    // lists, each rank's block where the rebuild put it.
    const auto moved = [](ParticleId id) { return Vec3(1e-3 * double(id % 7), -2e-3, 5e-4); };
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.x[i] += moved(p.id[i]);
      p.v[i] = Vec3(double(p.id[i]), 0.0, 1.0);
    }
    std::vector<std::string> motion;
    for (const auto& l : ghost_send) motion.push_back(pack_ghost_motion(p, l));
    const auto motion_in = comm.exchange(motion);
    std::size_t first = 0;
    for (int r = 0; r < ranks; ++r) {
      if (r == me) continue;
      first += unpack_ghost_motion(motion_in[r], ghosts, first, block[r],
                                   "ghost motion from rank " + std::to_string(r));
    }
    bool followed = first == ghosts.size();
    for (std::size_t i = 0; i < ghosts.size(); ++i) {
      const ParticleId id = ghosts.id[i];
      followed &= ghosts.x[i] == g.x[id] + moved(id) && ghosts.v[i] == Vec3(double(id), 0.0, 1.0);
    }
    expect(followed, me, "every ghost follows its owner's motion between rebuilds");

    std::vector<double> failed{double(failures)};
    comm.sum(failed);
    if (me == 0)
      std::printf("%d ranks: %s (imbalance %.4f, %zu ghosts on rank 0)\n", ranks,
                  failed[0] == 0 ? "PASS" : "FAIL", imbalance_before, ghosts.size());
    failures = int(failed[0]);
  }
  MPI_Finalize();
  return failures == 0 ? 0 : 1;
}
