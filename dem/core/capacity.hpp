#pragma once
// Capacity that follows the size. std::vector doubles when it grows, and the DEM's arrays
// grow by small steps (every feed batch is appended in place), so they would end up holding
// up to twice what they use — for good, as the next builds reuse them. What these leave is
// at most half the size again (the memory per particle of docs/performance.md).
#include <cstddef>
#include <vector>

namespace burden::dem {

/// Room for n in v, at most 1/8 more than n when it has to grow (for arrays that grow again).
template <class T>
void grow_by_little(std::vector<T>& v, std::size_t n) {
  if (n > v.capacity()) v.reserve(n + n / 8);
}

/// v.resize(n) (or with `value` for the new entries) after grow_by_little.
template <class T>
void resize_by_little(std::vector<T>& v, std::size_t n) {
  grow_by_little(v, n);
  v.resize(n);
}
template <class T>
void resize_by_little(std::vector<T>& v, std::size_t n, const T& value) {
  grow_by_little(v, n);
  v.resize(n, value);
}

/// Gives the memory back (`v = {}` would keep it: that is assignment from an empty list).
template <class T>
void release(std::vector<T>& v) {
  std::vector<T>().swap(v);
}

/// Room for n in v, re-allocated (at most 1/8 more than n) when it holds more than 1.5 n:
/// for arrays written anew at each build (the contents are lost when it re-allocates).
template <class T>
void grow_exactly(std::vector<T>& v, std::size_t n) {
  if (n > v.capacity() || v.capacity() > n + n / 2) {
    release(v);
    v.reserve(n + n / 8);
  }
}

/// Releases the capacity beyond 1.5 × the size (a buffer grown ahead), keeping the contents.
template <class T>
void trim_slack(std::vector<T>& v) {
  if (v.capacity() > v.size() + v.size() / 2) {
    std::vector<T> kept;
    kept.reserve(v.size() + v.size() / 8);
    kept.assign(v.begin(), v.end());
    v.swap(kept);
  }
}

}  // namespace burden::dem
