#include "dem/neighbor/key_sort.hpp"

#include <omp.h>

#include <algorithm>
#include <array>

namespace burden::dem {
namespace {

// Bits per radix pass: 2048 counters (8 KB) stay in L1 beside the block being sorted.
constexpr int kRadixBits = 11;
constexpr std::size_t kBuckets = std::size_t(1) << kRadixBits;

/// The two buffers a block moves between: the pass count decides which holds the result.
struct Buffers {
  std::uint64_t* key[2];
  std::uint32_t* value[2];
};

/// LSD radix sort of positions [lo, hi) through `passes` passes; the sorted block ends in
/// buffer passes % 2. Serial: the block is the calling thread's alone.
void radix_sort_block(const Buffers& b, std::size_t lo, std::size_t hi, int passes) {
  std::array<std::uint32_t, kBuckets> count;
  for (int pass = 0; pass < passes; ++pass) {
    const int shift = pass * kRadixBits;
    const std::uint64_t* key_in = b.key[pass % 2];
    const std::uint32_t* value_in = b.value[pass % 2];
    std::uint64_t* key_out = b.key[(pass + 1) % 2];
    std::uint32_t* value_out = b.value[(pass + 1) % 2];
    count.fill(0);
    for (std::size_t k = lo; k < hi; ++k) ++count[(key_in[k] >> shift) & (kBuckets - 1)];
    auto at = static_cast<std::uint32_t>(lo);
    for (auto& c : count) {
      const std::uint32_t here = c;
      c = at;
      at += here;
    }
    for (std::size_t k = lo; k < hi; ++k) {
      const std::uint32_t to = count[(key_in[k] >> shift) & (kBuckets - 1)]++;
      key_out[to] = key_in[k];
      value_out[to] = value_in[k];
    }
  }
}

/// How many of the first `d` outputs of the stable merge of a[0, na) and b[0, nb) come from a
/// (the merge path): equal keys take a's first.
std::size_t merge_split(const std::uint64_t* a, std::size_t na, const std::uint64_t* b,
                        std::size_t nb, std::size_t d) {
  std::size_t lo = d > nb ? d - nb : 0, hi = std::min(d, na);
  // i is too small while a[i] would come before b[d - i - 1], the last of b taken.
  while (lo < hi) {
    const std::size_t i = lo + (hi - lo) / 2;
    if (a[i] <= b[d - i - 1])
      lo = i + 1;
    else
      hi = i;
  }
  return lo;
}

/// Outputs [d0, d1) of the stable merge of the sorted runs [s, m) and [m, e) of `in`, written
/// at positions s + d0 ... of `out`.
void merge_part(const Buffers& b, int in, std::size_t s, std::size_t m, std::size_t e,
                std::size_t d0, std::size_t d1) {
  const std::uint64_t* key = b.key[in];
  const std::uint32_t* value = b.value[in];
  std::uint64_t* key_out = b.key[1 - in];
  std::uint32_t* value_out = b.value[1 - in];
  const std::size_t na = m - s, nb = e - m;
  std::size_t i = s + merge_split(key + s, na, key + m, nb, d0);
  std::size_t j = m + (d0 - (i - s));
  for (std::size_t o = s + d0; o < s + d1; ++o) {
    const bool from_a = j == e || (i < m && key[i] <= key[j]);
    const std::size_t from = from_a ? i++ : j++;
    key_out[o] = key[from];
    value_out[o] = value[from];
  }
}

/// The sort on thread `t` of `team`: its block, then the merge rounds (the team's barriers
/// between them). Returns the buffer that holds the result.
int sort_on_thread(const Buffers& b, std::size_t n, int passes, std::size_t t, std::size_t team) {
  const auto block_start = [&](std::size_t u) { return n * u / team; };
  radix_sort_block(b, block_start(t), block_start(t + 1), passes);
  int in = passes % 2;
  // Round r merges runs of 2^r blocks pairwise; a lone last run is copied across.
  for (std::size_t width = 1; width < team; width *= 2) {
#pragma omp barrier
    const std::size_t o_lo = block_start(t), o_hi = block_start(t + 1);
    for (std::size_t first = 0; first < team; first += 2 * width) {
      const std::size_t s = block_start(first);
      const std::size_t m = block_start(std::min(team, first + width));
      const std::size_t e = block_start(std::min(team, first + 2 * width));
      const std::size_t lo = std::max(o_lo, s), hi = std::min(o_hi, e);
      if (lo < hi) merge_part(b, in, s, m, e, lo - s, hi - s);
    }
    in = 1 - in;
  }
  return in;
}

}  // namespace

void stable_sort_by_key(std::vector<std::uint64_t>& keys, std::vector<std::uint32_t>& values,
                        std::vector<std::uint64_t>& keys_tmp,
                        std::vector<std::uint32_t>& values_tmp, int threads) {
  const std::size_t n = keys.size();
  keys_tmp.resize(n);
  values_tmp.resize(n);
  std::uint64_t all_max = 0;
  for (const std::uint64_t k : keys) all_max = std::max(all_max, k);
  int passes = 0;
  while (passes * kRadixBits < 64 && (all_max >> (passes * kRadixBits)) != 0) ++passes;
  const Buffers b{{keys.data(), keys_tmp.data()}, {values.data(), values_tmp.data()}};
  int in = 0;
  if (threads <= 1) {
    radix_sort_block(b, 0, n, passes);
    in = passes % 2;
  } else {
#pragma omp parallel num_threads(threads)
    {
      // The team the runtime gave (fewer threads than asked, e.g. nested): its blocks.
      const auto team = static_cast<std::size_t>(omp_get_num_threads());
      const int mine = sort_on_thread(b, n, passes, std::size_t(omp_get_thread_num()), team);
#pragma omp single
      in = mine;
    }
  }
  if (in == 1) {
    keys.swap(keys_tmp);
    values.swap(values_tmp);
  }
}

}  // namespace burden::dem
