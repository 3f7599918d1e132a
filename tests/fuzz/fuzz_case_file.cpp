// Fuzzes the TOML case reader and its validation: the input is case.toml of a copy of
// cases/pour (so [[walls]] file = "chute.stl" resolves), checked as `burden check` does.
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  burden::fuzz::check_pour_with("case.toml", data, size);
  return 0;
}
