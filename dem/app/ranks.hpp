#pragma once
// The ranks `burden run` runs on (issue 10; docs/parallel.md): one process, unless mpirun
// started several, in which case main() puts an MPI communicator here. Everything of the run
// that is not the step itself asks this: the root rank (0) writes the run folder, the others
// write nothing; totals for summary.json are reduced over the ranks; snapshots gather the
// particles to the root, which writes them as one process would.
#include <memory>
#include <string>
#include <vector>

#include "dem/feed/sink.hpp"
#include "dem/io/checkpoint.hpp"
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

/// Before MPI_Init: Open MPI's shared-memory transport sends messages above 4 kB by a
/// rendezvous and a single copy through system calls, which a virtual machine makes slow: the
/// ghost motion of a step (~15 kB a rank on the trough) took 7.8 us so, 1.1 us eagerly (Open
/// MPI 4.1, a 2-core KVM guest). Raises the eager limit to 64 kB unless the user set it
/// (mpirun --mca, or the environment).
void tune_mpi_transport();

/// On several ranks: gives the simulation its DomainDecomposition. Nothing on one rank.
void decompose_for_ranks(AssembledCase& a);

/// Every rank's particles on the root, in id order; an empty store elsewhere. Collective.
dem::ParticleStore gather_to_root(const dem::ParticleStore& p);

/// On several ranks, the simulation's part of a checkpoint made whole on the root from each
/// rank's `local` (capture_simulation): every particle in id order, the owned lists'
/// histories and those of the pairs across faces (each pair once), every wall history. The
/// other ranks get `local` back (they write nothing). Collective.
dem::Checkpoint gather_checkpoint(const dem::Simulation& sim, dem::Checkpoint local);

/// A sink's state for a checkpoint or the outputs: on the root its own merged with every other
/// rank's (DeletionSink::merge_state), elsewhere its own. Collective on several ranks.
std::string sink_state_over_ranks(const dem::DeletionSink& sink);

/// Restarts a checkpoint (written on any number of ranks, or by one process) on these ranks:
/// the root takes every particle, the others none; the first rebuild hands them to their
/// ranks, then each rank gives its lists, pairs across faces and wall candidates their
/// histories from the checkpoint. Not bit for bit the stopped run (the cut and the skin levels
/// are chosen anew). Collective.
void restore_on_ranks(dem::Simulation& sim, const dem::Checkpoint& c, const std::string& source);

/// The case's restart on several ranks: the checkpoint's sinks (load_run_state has given every
/// rank them) hold the whole run, so rank 0 keeps them and the others start empty; then
/// restore_on_ranks. Collective.
void restore_case_on_ranks(AssembledCase& a, const dem::Checkpoint& c, const std::string& source);

}  // namespace burden::app
