#pragma once
// The stable sort of (key, value) pairs behind the cell index (CellIndex::sort_by_key).
//
// Each thread sorts its own contiguous block of the pairs by LSD radix, then adjacent sorted
// runs are merged, round by round, each round's output shared among the threads in equal
// parts (a part finds where it starts in the two runs by bisection: the merge path). A thread
// writes only its own block, or its own part of the output, so no cache line of the output is
// written by two threads but at the parts' ends. The earlier scheme (a shared histogram per
// radix digit, every thread scattering into every digit's range) wrote into lines the other
// thread wrote too at almost every position for the ~10^4 keys of a rebuild, and ran no
// faster on two threads than on one. Stable: equal keys keep their input order, so the
// result is the serial sort's whatever the thread count.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace burden::dem {

/// Sorts keys (and values with them) stably by key on `threads` threads (1: serial; more: a
/// parallel region of its own). keys_tmp and values_tmp are scratch, resized here; the result
/// is in keys/values, the same for any thread count.
void stable_sort_by_key(std::vector<std::uint64_t>& keys, std::vector<std::uint32_t>& values,
                        std::vector<std::uint64_t>& keys_tmp,
                        std::vector<std::uint32_t>& values_tmp, int threads);

}  // namespace burden::dem
