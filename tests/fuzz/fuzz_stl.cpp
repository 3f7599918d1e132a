// Fuzzes the STL reader (ASCII and binary) and what a wall does with the mesh: the input is
// chute.stl of a copy of cases/pour, checked as `burden check` does.
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  burden::fuzz::quiet_output();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const burden::fuzz::ScratchCase scratch("pour");
  scratch.write("chute.stl", data, size);
  burden::fuzz::burden_check(scratch);
  return 0;
}
