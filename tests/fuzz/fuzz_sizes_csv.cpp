// Fuzzes the size-distribution CSV reader: the input is sizes.csv, named by [pour.sizes] file
// in a copy of cases/pour, checked as `burden check` does.
#include <fstream>
#include <sstream>

#include "fuzz_support.hpp"

namespace {

/// cases/pour with its inline size table replaced by `file = "sizes.csv"`, checked once with
/// the report's Table 1 as sizes.csv (else the harness would fuzz a case refused anyway).
const burden::fuzz::ScratchCase& pour_with_sizes_file() {
  static const burden::fuzz::ScratchCase scratch("pour");
  static const bool edited = [] {
    std::ifstream in(scratch.path("case.toml"));
    std::ostringstream out;
    bool in_sizes = false;
    for (std::string line; std::getline(in, line);) {
      if (!line.empty() && line[0] == '[') in_sizes = line.rfind("[pour.sizes]", 0) == 0;
      if (in_sizes) {
        if (line.rfind("[pour.sizes]", 0) == 0) out << "[pour.sizes]\nfile = \"sizes.csv\"\n\n";
        continue;
      }
      out << line << '\n';
    }
    std::ofstream(scratch.path("case.toml")) << out.str();
    std::ifstream table(std::string(BURDEN_SOURCE_DIR) + "/cases/data/table1_onethird_scale.csv");
    std::ostringstream good;
    good << table.rdbuf();
    burden::fuzz::write_file(scratch.path("sizes.csv"), good.str());
    burden::fuzz::require_valid(scratch);
    return true;
  }();
  (void)edited;
  return scratch;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const burden::fuzz::ScratchCase& scratch = pour_with_sizes_file();
  scratch.write("sizes.csv", data, size);
  burden::fuzz::burden_check(scratch);
  return 0;
}
