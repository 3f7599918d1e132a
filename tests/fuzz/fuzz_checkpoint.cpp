// Fuzzes the checkpoint reader (dem/io/checkpoint.hpp) through read_checkpoint(), the call a
// restart makes. Each input is read twice: as it is (the checksum refuses nearly every
// mutation), and with its trailing checksum recomputed, so that the parser behind the checksum
// meets every mutation too (a file damaged by a program, not by the disk).
#include "checkpoint_checksum.hpp"
#include "dem/io/checkpoint.hpp"
#include "fuzz_support.hpp"

namespace {

std::string scratch_file() {
  static const burden::fuzz::ScratchCase scratch("pour");
  return scratch.path("checkpoint_0.bin");
}

void read(const std::string& bytes) {
  const std::string path = scratch_file();
  burden::fuzz::write_file(path, bytes);
  burden::fuzz::expect_input_error([&] { burden::dem::read_checkpoint(path); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  read(bytes);
  if (bytes.size() >= sizeof(std::uint64_t)) {
    burden::fuzz::reseal_checkpoint(bytes);
    read(bytes);
  }
  return 0;
}
