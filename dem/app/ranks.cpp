#include "dem/app/ranks.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <numeric>
#include <unordered_map>

#include "dem/app/assemble.hpp"
#include "dem/parallel/domain_decomposition.hpp"
#include "dem/parallel/particle_packing.hpp"
#include "dem/simulation/simulation.hpp"

namespace burden::app {

Ranks::Ranks() : comm_(std::make_shared<dem::parallel::SerialCommunicator>()) {}

double Ranks::max(double x) const {
  std::vector<double> v{x};
  comm_->max(v);
  return v[0];
}

Ranks& ranks() {
  static Ranks r;
  return r;
}

void tune_mpi_transport() { setenv("OMPI_MCA_btl_vader_eager_limit", "65536", 0); }

void decompose_for_ranks(AssembledCase& a) {
  const Ranks& r = ranks();
  if (!r.many()) return;
  const dem::ContactSettings& c = a.sim->settings().contact;
  a.sim->set_domain(std::make_shared<dem::parallel::DomainDecomposition>(
      r.shared(), c.normal, c.tangential, c.rolling));
}

namespace {

/// Every rank's bytes on the root, in rank order; nothing elsewhere. Collective.
std::vector<std::string> gather_bytes(std::string mine) {
  const Ranks& r = ranks();
  std::vector<std::string> send(static_cast<std::size_t>(r.size()));
  send[0] = std::move(mine);
  std::vector<std::string> got = r.comm().exchange(send);
  if (!r.root()) got.clear();
  return got;
}

}  // namespace

dem::ParticleStore gather_to_root(const dem::ParticleStore& p) {
  const std::vector<std::string> got = gather_bytes(dem::parallel::pack_all_particles(p));
  if (!ranks().root()) {
    dem::ParticleStore none;
    if (p.coupled()) none.enable_coupling();
    return none;
  }
  return dem::parallel::unpack_in_id_order(got, p.coupled(), "output");
}

dem::Checkpoint gather_checkpoint(const dem::Simulation& sim, dem::Checkpoint local) {
  if (!ranks().many()) return local;
  // A pair across a face is held by both of its ranks: the side whose particle has the
  // smaller id gives it (seen by that particle, as a list row of one process would).
  if (const dem::Domain* d = sim.domain())
    for (const dem::Domain::FaceHistory& f : d->face_histories(sim.particles()))
      if (f.owned < f.ghost) local.history.push_back({f.owned, f.ghost, f.displacement});
  dem::StateWriter w;
  w.text(dem::parallel::pack_all_particles(local.particles));
  w.array(local.history);
  w.array(local.wall_history);
  const std::vector<std::string> got = gather_bytes(w.release());
  if (!ranks().root()) return local;
  std::vector<std::string> particles;
  local.history.clear();
  local.wall_history.clear();
  for (std::size_t k = 0; k < got.size(); ++k) {
    dem::StateReader r(got[k], fmt::format("rank {} (checkpoint)", k));
    particles.push_back(r.text());
    std::vector<dem::ContactHistoryEntry> h;
    std::vector<dem::WallContactHistory> wh;
    r.array(h);
    r.array(wh);
    local.history.insert(local.history.end(), h.begin(), h.end());
    local.wall_history.insert(local.wall_history.end(), wh.begin(), wh.end());
  }
  const dem::ParticleId next_id = local.particles.next_id();  // every rank's counter alike
  local.particles =
      dem::parallel::unpack_in_id_order(particles, local.particles.coupled(), "checkpoint");
  local.particles.set_next_id(next_id);
  return local;
}

std::string sink_state_over_ranks(const dem::DeletionSink& sink) {
  dem::StateWriter own;
  sink.save_state(own);
  std::string mine = own.release();
  if (!ranks().many()) return mine;
  const std::vector<std::string> got = gather_bytes(mine);
  if (!ranks().root()) return mine;
  dem::DeletionSink merged = sink;
  merged.merge_rank_states(got, 1);
  dem::StateWriter w;
  merged.save_state(w);
  return w.release();
}

void restore_on_ranks(dem::Simulation& sim, const dem::Checkpoint& c, const std::string& source) {
  dem::ParticleStore& p = sim.particles();
  if (ranks().root()) {
    p = c.particles;
  } else {
    p = dem::ParticleStore();
    if (c.particles.coupled()) p.enable_coupling();
    p.set_next_id(c.particles.next_id());
  }
  sim.set_time(c.time_s);
  sim.set_step_count(c.step_count);
  if (!sim.initialised()) sim.initialise();
  dem::check_time_step(sim, c, source);
  sim.walls().update(c.time_s);
  // A collective rebuild (the sinks' flush rebuilds on every rank): the cut, the migration
  // from the root, the lists, the ghosts. The sinks took what they could at the checkpoint's
  // own rebuild, so they find nothing here.
  sim.flush_sinks();
  dem::restore_history(p, sim.neighbors(), c.history);
  std::unordered_map<std::uint64_t, std::vector<const dem::ContactHistoryEntry*>> by_owner;
  for (const dem::ContactHistoryEntry& e : c.history) {
    by_owner[e.owner].push_back(&e);
    by_owner[e.partner].push_back(&e);
  }
  if (dem::Domain* d = sim.domain())
    d->restore_face_histories(p, [&](dem::ParticleId a, dem::ParticleId b) -> dem::Vec3 {
      const auto it = by_owner.find(a);
      if (it == by_owner.end()) return dem::Vec3::Zero();
      for (const dem::ContactHistoryEntry* e : it->second) {
        if (e->owner == a && e->partner == b) return e->displacement;
        if (e->owner == b && e->partner == a) return -e->displacement;  // seen from b
      }
      return dem::Vec3::Zero();
    });
  sim.walls().restore_contact_history(c.wall_history);
  sim.neighbors().restore_counters(c.neighbor_builds, c.neighbor_appends);
}

void restore_case_on_ranks(AssembledCase& a, const dem::Checkpoint& c, const std::string& source) {
  if (!ranks().root()) {
    if (a.charging) a.charging->clear_sink_state();
    if (a.domain_sink) a.domain_sink->clear_state();
  }
  restore_on_ranks(*a.sim, c, source);
}

}  // namespace burden::app
