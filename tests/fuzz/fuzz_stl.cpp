// Fuzzes the STL reader (ASCII and binary) and what a wall does with the mesh: the input is
// chute.stl of a copy of cases/pour, checked as `burden check` does.
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  burden::fuzz::check_pour_with("chute.stl", data, size);
  return 0;
}
