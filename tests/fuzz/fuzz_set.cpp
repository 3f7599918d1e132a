// Fuzzes `burden check CASE --set key=value ...`: each line of the input is one --set
// assignment, applied to a copy of cases/pour before validation.
#include <sstream>
#include <vector>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const burden::fuzz::ScratchCase scratch("pour");
  std::istringstream lines(std::string(reinterpret_cast<const char*>(data), size));
  std::vector<std::string> overrides;
  for (std::string line; std::getline(lines, line);) overrides.push_back(line);
  burden::fuzz::expect_input_error([&] { burden::app::check_command(scratch.dir(), overrides); });
  return 0;
}
