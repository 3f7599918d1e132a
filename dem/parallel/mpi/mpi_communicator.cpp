#include "dem/parallel/mpi/mpi_communicator.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <limits>
#include <stdexcept>

namespace burden::dem::parallel {

namespace {

void check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(fmt::format("{} failed (MPI error {})", what, code));
}

/// A buffer's size as one MPI message's count (an int).
int message_count(std::uint64_t bytes, int rank, const char* direction, int other) {
  if (bytes > static_cast<std::uint64_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error(fmt::format("rank {}: a buffer of {} bytes {} rank {} is beyond one "
                                         "MPI message", rank, bytes, direction, other));
  return static_cast<int>(bytes);
}

}  // namespace

MpiCommunicator::MpiCommunicator(MPI_Comm comm) : comm_(comm) {
  check(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
  check(MPI_Comm_size(comm_, &size_), "MPI_Comm_size");
}

std::shared_ptr<MpiCommunicator> MpiCommunicator::duplicate_of(MPI_Comm comm) {
  MPI_Comm own = MPI_COMM_NULL;
  check(MPI_Comm_dup(comm, &own), "MPI_Comm_dup");
  return std::make_shared<MpiCommunicator>(own);
}

void MpiCommunicator::sum(std::vector<double>& values) const {
  check(MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE,
                      MPI_SUM, comm_), "MPI_Allreduce (sum)");
}

void MpiCommunicator::max(std::vector<double>& values) const {
  check(MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE,
                      MPI_MAX, comm_), "MPI_Allreduce (max)");
}

std::vector<std::string> MpiCommunicator::exchange(const std::vector<std::string>& send) const {
  if (static_cast<int>(send.size()) != size_)
    throw std::invalid_argument(fmt::format("MpiCommunicator::exchange: {} buffers for {} ranks",
                                            send.size(), size_));
  // The sizes first (every rank to every rank: P numbers each, cheap against the particles
  // for the rank counts a charging case uses), then only the non-empty buffers.
  std::vector<std::uint64_t> out_bytes(size_), in_bytes(size_);
  for (int r = 0; r < size_; ++r) out_bytes[r] = send[r].size();
  check(MPI_Alltoall(out_bytes.data(), 1, MPI_UINT64_T, in_bytes.data(), 1, MPI_UINT64_T, comm_),
        "MPI_Alltoall (buffer sizes)");
  return send_and_receive(send, in_bytes);
}

std::vector<std::string> MpiCommunicator::exchange_known(
    const std::vector<std::string>& send, const std::vector<std::size_t>& expected) const {
  if (static_cast<int>(send.size()) != size_ || static_cast<int>(expected.size()) != size_)
    throw std::invalid_argument(fmt::format("MpiCommunicator::exchange_known: {} buffers and {} "
                                            "sizes for {} ranks", send.size(), expected.size(),
                                            size_));
  return send_and_receive(send, std::vector<std::uint64_t>(expected.begin(), expected.end()));
}

std::vector<std::string> MpiCommunicator::send_and_receive(
    const std::vector<std::string>& send, const std::vector<std::uint64_t>& in_bytes) const {
  std::vector<std::string> received(size_);
  std::vector<MPI_Request> requests;
  constexpr int kTag = 7401;
  for (int r = 0; r < size_; ++r) {
    if (r == rank_ || in_bytes[r] == 0) continue;
    const int count = message_count(in_bytes[r], rank_, "from", r);
    received[r].resize(in_bytes[r]);
    requests.emplace_back();
    check(MPI_Irecv(received[r].data(), count, MPI_BYTE, r, kTag, comm_, &requests.back()),
          "MPI_Irecv");
  }
  for (int r = 0; r < size_; ++r) {
    if (r == rank_ || send[r].empty()) continue;
    const int count = message_count(send[r].size(), rank_, "for", r);
    requests.emplace_back();
    check(MPI_Isend(send[r].data(), count, MPI_BYTE, r, kTag, comm_, &requests.back()),
          "MPI_Isend");
  }
  check(MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE),
        "MPI_Waitall");
  received[rank_] = send[rank_];
  return received;
}

}  // namespace burden::dem::parallel
