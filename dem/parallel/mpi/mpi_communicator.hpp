#pragma once
// The ranks of an MPI job as the decomposition sees them: reductions over ranks and a
// point-to-point exchange of byte buffers. The one place of the DEM that calls MPI
// (docs/parallel.md); it is built only where CMake finds MPI (library burden_mpi).
#include <mpi.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dem/parallel/communicator.hpp"

namespace burden::dem::parallel {

class MpiCommunicator final : public Communicator {
 public:
  /// The ranks of `comm` (MPI_Init must have run).
  explicit MpiCommunicator(MPI_Comm comm = MPI_COMM_WORLD);
  /// The ranks of `comm` on a communicator of their own (MPI_Comm_dup), for a program whose
  /// other parts talk over `comm` too (burdenFoam: OpenFOAM's Pstream on MPI_COMM_WORLD), so
  /// that the DEM's messages never meet theirs. MPI_Finalize frees the duplicate.
  static std::shared_ptr<MpiCommunicator> duplicate_of(MPI_Comm comm);

  int rank() const override { return rank_; }
  int size() const override { return size_; }

  void sum(std::vector<double>& values) const override;
  void max(std::vector<double>& values) const override;

  /// Sends send[r] to rank r, for every rank r, and returns what each rank sent to this one,
  /// by rank (send[rank()] comes back as it is). Collective; empty buffers cost no message.
  std::vector<std::string> exchange(const std::vector<std::string>& send) const override;
  std::vector<std::string> exchange_known(const std::vector<std::string>& send,
                                          const std::vector<std::size_t>& expected) const override;

 private:
  /// The messages of both: receive in_bytes[r] from each rank r, send each non-empty buffer.
  std::vector<std::string> send_and_receive(const std::vector<std::string>& send,
                                            const std::vector<std::uint64_t>& in_bytes) const;
  MPI_Comm comm_;
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace burden::dem::parallel
