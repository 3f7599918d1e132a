#pragma once
// The checksum that ends a checkpoint file (dem/io/checkpoint.hpp): FNV-1a 64 of every byte
// before it. For tests and the fuzz harness that damage a checkpoint on purpose and re-seal it,
// so that the parser behind the checksum sees the damage.
#include <cstdint>
#include <cstring>
#include <string>

namespace burden::fuzz {

/// Recomputes the trailing checksum of `bytes` (at least 8 bytes long) in place.
inline void reseal_checkpoint(std::string& bytes) {
  const std::size_t body = bytes.size() - sizeof(std::uint64_t);
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t i = 0; i < body; ++i)
    h = (h ^ static_cast<unsigned char>(bytes[i])) * 1099511628211ULL;
  std::memcpy(bytes.data() + body, &h, sizeof h);
}

}  // namespace burden::fuzz
