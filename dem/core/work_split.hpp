#pragma once
// Contiguous blocks of rows of about equal estimated work, one per thread. The blocks depend
// on the costs only, never on timing, so a threaded pass stays deterministic for a fixed
// thread count. And, for passes whose results do not depend on which thread ran a chunk of
// rows: blocks of chunks that stay with their thread and follow its measured rate
// (BlockShares), and chunks that threads claim at run time (ChunkQueue).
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

/// Which thread runs which chunks, when each thread should keep its rows from step to step
/// (their data then stays in its core's cache: moving a block's rows to another core costs more
/// than the imbalance it would cure where the cores are far apart, docs/performance.md): thread
/// t runs the contiguous chunks [first(t), first(t + 1)). The shares start equal; every
/// kWindow steps each thread gets chunks in proportion to its measured rate (chunks per busy
/// second, smoothed over the windows), so that a thread on a slower or shared core takes fewer.
/// Only which thread runs a chunk depends on timing, never the chunks' borders.
class BlockShares {
 public:
  static constexpr int kWindow = 16;  // steps between adjustments
  /// For `threads` threads over `chunks` chunks; keeps the current proportions when only the
  /// chunk count changed.
  void fit(int threads, std::size_t chunks);
  /// Thread t's busy seconds in this step (each thread its own cache line).
  void add_busy(int t, double seconds) { busy_[static_cast<std::size_t>(t)].seconds += seconds; }
  /// Once per step, outside the parallel region: counts the step and every kWindow steps
  /// re-shares the chunks by the rates measured.
  void end_step();
  std::size_t first(int t) const { return first_[static_cast<std::size_t>(t)]; }
  int threads() const { return static_cast<int>(share_.size()); }

 private:
  struct alignas(64) Busy {
    double seconds = 0.0;
  };
  void assign(const std::vector<double>& weight, std::size_t chunks);
  std::vector<std::size_t> share_, first_;
  std::vector<double> rate_;  // smoothed chunks per busy second, per thread
  std::vector<Busy> busy_;
  std::size_t chunks_ = 0;
  int steps_ = 0;
};

inline void BlockShares::assign(const std::vector<double>& weight, std::size_t chunks) {
  // Largest remainders of chunks × weight / Σ weight, at least one chunk each where there are
  // enough; then the first of each thread's block.
  const std::size_t team = weight.size();
  double total = 0.0;
  for (double w : weight) total += w;
  share_.assign(team, 0);
  std::vector<std::pair<double, std::size_t>> rest(team);
  std::size_t given = 0;
  const std::size_t floor = chunks >= team ? 1 : 0;
  for (std::size_t t = 0; t < team; ++t) {
    const double want = double(chunks) * weight[t] / total;
    share_[t] = std::max(floor, static_cast<std::size_t>(want));
    given += share_[t];
    rest[t] = {want - double(share_[t]), t};
  }
  std::stable_sort(rest.begin(), rest.end(),
                   [](const auto& x, const auto& y) { return x.first > y.first; });
  for (std::size_t k = 0; given < chunks; k = (k + 1) % team, ++given) ++share_[rest[k].second];
  for (std::size_t k = 0; given > chunks; k = (k + 1) % team)  // the floors overshot
    if (share_[rest[team - 1 - k].second] > floor) {
      --share_[rest[team - 1 - k].second];
      --given;
    }
  first_.assign(team + 1, 0);
  for (std::size_t t = 0; t < team; ++t) first_[t + 1] = first_[t] + share_[t];
  chunks_ = chunks;
}

inline void BlockShares::fit(int threads, std::size_t chunks) {
  const auto team = static_cast<std::size_t>(std::max(threads, 1));
  if (share_.size() == team && chunks_ == chunks) return;
  std::vector<double> weight(team, 1.0);
  if (share_.size() == team && chunks_ > 0) {
    for (std::size_t t = 0; t < team; ++t) weight[t] = double(share_[t]);
  } else {
    rate_.assign(team, 0.0);
    busy_.assign(team, Busy{});
    steps_ = 0;
  }
  assign(weight, chunks);
}

inline void BlockShares::end_step() {
  if (++steps_ < kWindow) return;
  steps_ = 0;
  const std::size_t team = share_.size();
  bool measured = team > 1;
  for (std::size_t t = 0; t < team; ++t) measured = measured && busy_[t].seconds > 0.0;
  if (measured) {
    for (std::size_t t = 0; t < team; ++t) {
      const double rate = double(share_[t]) / busy_[t].seconds;
      rate_[t] = rate_[t] > 0.0 ? 0.5 * (rate_[t] + rate) : rate;
    }
    assign(rate_, chunks_);
  }
  for (auto& b : busy_) b.seconds = 0.0;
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
