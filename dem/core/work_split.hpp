#pragma once
// Contiguous blocks of rows of about equal estimated work, one per thread. The blocks depend
// on the costs only, never on timing, so a threaded pass stays deterministic for a fixed
// thread count.
#include <cstddef>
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

}  // namespace burden::dem
