#pragma once
// The ranks `burden run` runs on (issue 10; docs/parallel.md): one process, unless mpirun
// started several, in which case main() puts an MPI communicator here. Everything of the run
// that is not the step itself asks this: the root rank (0) writes the run folder, the others
// write nothing; totals for summary.json are reduced over the ranks; snapshots gather the
// particles to the root, which writes them as one process would.
#include <memory>
#include <vector>

#include "dem/parallel/communicator.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::app {

struct AssembledCase;

class Ranks {
 public:
  Ranks();
  const dem::parallel::Communicator& comm() const { return *comm_; }
  std::shared_ptr<const dem::parallel::Communicator> shared() const { return comm_; }
  int rank() const { return comm_->rank(); }
  int size() const { return comm_->size(); }
  bool root() const { return rank() == 0; }
  bool many() const { return size() > 1; }
  void set(std::shared_ptr<const dem::parallel::Communicator> comm) { comm_ = std::move(comm); }
  /// Element-wise sums and maxima over the ranks (nothing on one rank). Collective.
  void sum(std::vector<double>& v) const { comm_->sum(v); }
  double max(double x) const;

 private:
  std::shared_ptr<const dem::parallel::Communicator> comm_;
};

/// The process's ranks.
Ranks& ranks();

/// On several ranks: refuses, before any work, what burden run does not yet run decomposed (the
/// charging cases' feeder and instruments, checkpoints), naming the key and the way out; then
/// gives the simulation its DomainDecomposition. Nothing on one rank.
void decompose_for_ranks(AssembledCase& a);

/// Every rank's particles on the root, in id order; an empty store elsewhere. Collective.
dem::ParticleStore gather_to_root(const dem::ParticleStore& p);

}  // namespace burden::app
