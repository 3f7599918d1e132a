// Fuzzes the TOML case reader and its validation: the input is case.toml of a copy of
// cases/pour (so [[walls]] file = "chute.stl" resolves), checked as `burden check` does.
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  burden::fuzz::quiet_output();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const burden::fuzz::ScratchCase scratch("pour");
  scratch.write("case.toml", data, size);
  burden::fuzz::burden_check(scratch);
  return 0;
}
