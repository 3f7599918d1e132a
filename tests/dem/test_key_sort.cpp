// The cell index's stable key sort (dem/neighbor/key_sort.hpp) against std::stable_sort:
// every size from empty to several blocks per thread, keys that need one to six radix passes,
// many equal keys (the stability), and 1 to 5 threads (the blocks and merge rounds, a lone
// last run included). The thread counts go from the most down: LLVM 14's libomp leaks two thread
// descriptors each time a process's hot team grows past its first size (a region of 2 threads,
// then one of 5), which the sanitizer stage reports as a leak of the test's.
#include "dem/neighbor/key_sort.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <utility>

namespace burden::dem {
namespace {

struct Sorted {
  std::vector<std::uint64_t> keys;
  std::vector<std::uint32_t> values;
};

Sorted reference(const std::vector<std::uint64_t>& keys) {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> pairs;
  for (std::size_t k = 0; k < keys.size(); ++k) pairs.push_back({keys[k], std::uint32_t(k)});
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  Sorted s;
  for (const auto& [key, value] : pairs) {
    s.keys.push_back(key);
    s.values.push_back(value);
  }
  return s;
}

TEST(KeySort, StableAndTheSameForAnyThreadCount) {
  std::mt19937_64 rng(42);
  for (const std::size_t n : {0u, 1u, 2u, 7u, 100u, 4097u, 30011u}) {
    for (const std::uint64_t range : {std::uint64_t(1), std::uint64_t(50), std::uint64_t(1) << 20,
                                      std::uint64_t(1) << 40, ~std::uint64_t(0)}) {
      std::vector<std::uint64_t> keys(n);
      for (auto& k : keys) k = range == ~std::uint64_t(0) ? rng() : rng() % range;
      const Sorted want = reference(keys);
      for (int threads = 5; threads >= 1; --threads) {
        std::vector<std::uint64_t> k = keys, k_tmp{99};
        std::vector<std::uint32_t> v(n), v_tmp;
        std::iota(v.begin(), v.end(), 0u);
        stable_sort_by_key(k, v, k_tmp, v_tmp, threads);
        ASSERT_EQ(k, want.keys) << "n " << n << ", range " << range << ", threads " << threads;
        ASSERT_EQ(v, want.values) << "n " << n << ", range " << range << ", threads " << threads;
      }
    }
  }
}

TEST(KeySort, NearlySortedInputWithTheNewAtTheEnd) {
  // A rebuild's input: the last build's order with a few particles moved by a cell or a row,
  // and the inserted particles appended with keys anywhere.
  std::mt19937_64 rng(7);
  std::vector<std::uint64_t> keys(20000);
  for (std::size_t k = 0; k < keys.size(); ++k) keys[k] = 3 * k / 10;
  for (int moved = 0; moved < 500; ++moved) keys[rng() % 19000] += rng() % 400;
  for (std::size_t k = 19000; k < keys.size(); ++k) keys[k] = rng() % 6000;
  const Sorted want = reference(keys);
  for (int threads = 4; threads >= 1; --threads) {
    std::vector<std::uint64_t> k = keys, k_tmp;
    std::vector<std::uint32_t> v(keys.size()), v_tmp;
    std::iota(v.begin(), v.end(), 0u);
    stable_sort_by_key(k, v, k_tmp, v_tmp, threads);
    EXPECT_EQ(k, want.keys) << threads << " threads";
    EXPECT_EQ(v, want.values) << threads << " threads";
  }
}

}  // namespace
}  // namespace burden::dem
