#pragma once
// Contiguous blocks of rows of about equal estimated work, one per thread. The blocks depend
// on the costs only, never on timing, so a threaded pass stays deterministic for a fixed
// thread count. And chunks of rows that threads claim at run time (ChunkQueue), for passes
// whose results do not depend on which thread ran a chunk.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace burden::dem {

/// bounds[t] .. bounds[t + 1] is the block of part t (bounds.size() == parts + 1);
/// cost(i) >= 0 is the estimated work of row i.
template <class Cost>
void split_by_cost(std::size_t n, int parts, Cost&& cost, std::vector<std::size_t>& bounds) {
  bounds.assign(static_cast<std::size_t>(parts) + 1, n);
  bounds[0] = 0;
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) total += cost(i);
  double sum = 0.0;
  int t = 1;
  for (std::size_t i = 0; i < n && t < parts; ++i) {
    sum += cost(i);
    while (t < parts && sum >= total * double(t) / double(parts)) bounds[t++] = i + 1;
  }
}

/// How many chunks to cut `rows` rows into for `threads` threads claiming them (ChunkQueue):
/// one for one thread; else eight per thread, so that the last claims are small beside a
/// thread's share, but no fewer than `min_rows` rows a chunk (and at least one per thread).
inline std::size_t chunk_count(int threads, std::size_t rows, std::size_t min_rows) {
  constexpr std::size_t kChunksPerThread = 8;
  const auto team = static_cast<std::size_t>(threads);
  return threads <= 1 ? 1 : std::max(team, std::min(kChunksPerThread * team, rows / min_rows));
}

/// Chunks handed out to the threads at run time. Threads go in pairs over a contiguous range
/// of chunks, the first of a pair from its low end up and the second from its high end down,
/// each claiming a third of what is left at a time (so few claims, few cache lines crossing
/// between the cores), until they meet; a thread without a partner runs its range alone. A
/// thread whose pair's range is used up helps the other pairs from their low ends.
/// Each thread's chunks stay about where they were the step before, and with them its cache.
class ChunkQueue {
 public:
  /// Chunks [0, chunks) for `threads` threads: pair q (threads 2q, 2q + 1) gets the chunks of
  /// its two threads' equal shares, chunks × 2q / threads up to chunks × (2q + 2) / threads.
  void reset(int threads, std::size_t chunks);
  /// The next chunks [lo, hi) for thread t; false when every range is used up.
  bool claim(int t, std::size_t& lo, std::size_t& hi);

 private:
  struct alignas(64) Range {
    std::atomic<std::uint64_t> lo_hi{0};  // lo in the high 32 bits, hi in the low 32
  };
  std::unique_ptr<Range[]> ranges_;
  std::size_t size_ = 0;
  int threads_ = 0;
};

inline void ChunkQueue::reset(int threads, std::size_t chunks) {
  const auto team = static_cast<std::size_t>(threads);
  const std::size_t pairs = (team + 1) / 2;
  if (size_ < pairs) {
    ranges_ = std::make_unique<Range[]>(pairs);
    size_ = pairs;
  }
  threads_ = threads;
  for (std::size_t q = 0; q < pairs; ++q) {
    const std::uint64_t lo = chunks * std::min(2 * q, team) / team;
    const std::uint64_t hi = chunks * std::min(2 * q + 2, team) / team;
    ranges_[q].lo_hi.store((lo << 32) | hi, std::memory_order_relaxed);
  }
}

inline bool ChunkQueue::claim(int t, std::size_t& lo, std::size_t& hi) {
  const std::size_t pairs = static_cast<std::size_t>(threads_ + 1) / 2;
  const auto own = static_cast<std::size_t>(t / 2);
  for (std::size_t k = 0; k < pairs; ++k) {
    // Its own pair's range first; then the others' from their low ends (so that a team
    // smaller than the one the queue was reset for still runs every chunk).
    std::atomic<std::uint64_t>& range = ranges_[(own + k) % pairs].lo_hi;
    const bool alone = k == 0 && t + 1 == threads_ && t % 2 == 0;
    const bool from_top = k == 0 && t % 2 == 1;
    std::uint64_t r = range.load(std::memory_order_relaxed);
    for (;;) {
      const std::uint64_t a = r >> 32, z = r & 0xffffffffu;
      if (a >= z) break;
      const std::uint64_t take = alone ? z - a : (z - a + 2) / 3;
      const std::uint64_t next = from_top ? (a << 32) | (z - take) : ((a + take) << 32) | z;
      if (range.compare_exchange_weak(r, next, std::memory_order_relaxed)) {
        lo = from_top ? z - take : a;
        hi = from_top ? z : a + take;
        return true;
      }
    }
  }
  return false;
}

}  // namespace burden::dem
