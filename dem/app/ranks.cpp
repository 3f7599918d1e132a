#include "dem/app/ranks.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>

#include "dem/app/assemble.hpp"
#include "dem/parallel/domain_decomposition.hpp"
#include "dem/parallel/particle_packing.hpp"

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

void decompose_for_ranks(AssembledCase& a) {
  const Ranks& r = ranks();
  if (!r.many()) return;
  const std::string file = a.cf.file.string();
  const auto refuse = [&](const std::string& what, const std::string& key) {
    throw dem::InputError(fmt::format(
        "{}: {} is not yet run decomposed over MPI ranks ({}; docs/parallel.md lists what is): "
        "run this case without mpirun, or leave {} out", file, what, key, key));
  };
  if (a.cf.run.checkpoint_every_steps > 0 || a.cf.run.checkpoint_interval_s > 0)
    refuse("checkpointing", "simulation.checkpoint_every_steps / simulation.checkpoint_interval_s");
  const dem::ContactSettings& c = a.sim->settings().contact;
  a.sim->set_domain(std::make_shared<dem::parallel::DomainDecomposition>(
      r.shared(), c.normal, c.tangential, c.rolling));
}

dem::ParticleStore gather_to_root(const dem::ParticleStore& p) {
  const Ranks& r = ranks();
  std::vector<std::string> send(static_cast<std::size_t>(r.size()));
  send[0] = dem::parallel::pack_all_particles(p);
  const std::vector<std::string> got = r.comm().exchange(send);
  if (!r.root()) {
    dem::ParticleStore none;
    if (p.coupled()) none.enable_coupling();
    return none;
  }
  return dem::parallel::unpack_in_id_order(got, p.coupled(), "output");
}

}  // namespace burden::app
