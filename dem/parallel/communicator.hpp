#pragma once
// The ranks as the decomposition talks to them: the reductions of Bisection (Reduction) and a
// point-to-point exchange of byte buffers. MpiCommunicator (mpi/, the one file that calls MPI)
// is the real one; SerialCommunicator is one rank alone, for a run without mpirun and tests.
#include <string>
#include <vector>

#include "dem/parallel/bisection.hpp"

namespace burden::dem::parallel {

class Communicator : public Reduction {
 public:
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// Sends send[r] to rank r, for every rank r, and returns what each rank sent to this one,
  /// by rank (send[rank()] comes back as it is). Collective.
  virtual std::vector<std::string> exchange(const std::vector<std::string>& send) const = 0;
  /// As exchange(), where every rank knows already how many bytes each other rank sends it
  /// (`expected[r]`; 0: nothing, and nothing is sent either): the sizes do not travel. A
  /// buffer longer than expected is an error. Collective.
  virtual std::vector<std::string> exchange_known(const std::vector<std::string>& send,
                                                  const std::vector<std::size_t>& expected) const = 0;
};

/// One rank: reductions do nothing and a buffer sent comes back to its sender.
class SerialCommunicator final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void sum(std::vector<double>&) const override {}
  void max(std::vector<double>&) const override {}
  std::vector<std::string> exchange(const std::vector<std::string>& send) const override {
    return send;
  }
  std::vector<std::string> exchange_known(const std::vector<std::string>& send,
                                          const std::vector<std::size_t>&) const override {
    return send;
  }
};

}  // namespace burden::dem::parallel
