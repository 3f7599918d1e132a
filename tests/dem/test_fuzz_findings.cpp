// Inputs the fuzz harnesses of tests/fuzz (or reading for them) found to end in something else
// than the documented InputError (exit 2): each is refused as bad input now.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <string>

#include "../fuzz/checkpoint_checksum.hpp"
#include "dem/feed/size_distribution.hpp"
#include "dem/io/case_file.hpp"
#include "dem/io/checkpoint.hpp"
#include "dem/walls/triangle_mesh.hpp"

using namespace burden::dem;

namespace {

/// Offset of the 8 bytes equal to `marker` in `bytes` (the test plants them).
std::size_t offset_of(const std::string& bytes, std::uint64_t marker) {
  const std::string needle(reinterpret_cast<const char*>(&marker), sizeof marker);
  const std::size_t at = bytes.find(needle);
  EXPECT_NE(at, std::string::npos);
  return at;
}

void overwrite_u64(std::string& bytes, std::size_t at, std::uint64_t value) {
  std::memcpy(bytes.data() + at, &value, sizeof value);
  burden::fuzz::reseal_checkpoint(bytes);
}

std::string message_of_decode(const std::string& bytes) {
  try {
    decode_checkpoint(bytes, "damaged.bin");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// A particle count n with n * sizeof(Vec3) just past 2^64 wrapped the byte count to 8: the
// bounds check passed and resize() asked for 7.7e17 positions (std::length_error, exit 1;
// under ASan an allocation-size-too-big abort).
TEST(FuzzFindings, CheckpointParticleCountThatWrapsTheByteCountIsRefused) {
  constexpr std::uint64_t kNextId = 0x5EED5EED5EED5EEDULL;    // planted just before the count
  constexpr std::uint64_t kWrapping = 768614336404564651ULL;  // * 24 = 2^64 + 8
  Checkpoint c;
  c.particles.set_next_id(kNextId);
  std::string bytes = encode_checkpoint(c);
  // The particle count, then (after the coupling flag byte) the first array's (positions) own.
  const std::size_t count_at = offset_of(bytes, kNextId) + sizeof kNextId;
  overwrite_u64(bytes, count_at, kWrapping);
  overwrite_u64(bytes, count_at + sizeof(std::uint64_t) + 1, kWrapping);
  EXPECT_NE(message_of_decode(bytes).find("corrupt checkpoint"), std::string::npos);
}

// fuzz_checkpoint: a format-3 checkpoint (before the skin levels) whose particle count is
// huge while its arrays are empty (an uncoupled store's arrays may be): the base skin levels
// were assigned for the header's count, a 4 GB allocation (libFuzzer out-of-memory).
TEST(FuzzFindings, OldFormatCheckpointWithAHugeCountAndNoArraysAllocatesNothing) {
  constexpr std::uint64_t kNextId = 0x5EED5EED5EED5EEDULL;  // planted just before the count
  Checkpoint c;
  c.particles.set_next_id(kNextId);
  std::string bytes = encode_checkpoint(c);
  // Format 3 had no skin-level array: the 13th array count after the particle count and the
  // coupling flag goes, and the version (after the 8-byte magic) becomes 3.
  const std::size_t count_at = offset_of(bytes, kNextId) + sizeof kNextId;
  bytes.erase(count_at + sizeof(std::uint64_t) + 1 + 12 * sizeof(std::uint64_t),
              sizeof(std::uint64_t));
  const std::uint32_t version = 3;
  std::memcpy(bytes.data() + 8, &version, sizeof version);
  overwrite_u64(bytes, count_at, std::uint64_t(1) << 40);
  try {
    const Checkpoint r = decode_checkpoint(bytes, "old.bin");
    EXPECT_TRUE(r.particles.consistent());
    EXPECT_EQ(r.particles.skin_level.size(), r.particles.size());
  } catch (const InputError&) {
    // refused as damaged: as good
  }
}

// A contact-history count of 2^60 went straight to reserve() (std::length_error, exit 1).
TEST(FuzzFindings, CheckpointHistoryCountBeyondTheFileIsRefused) {
  constexpr ParticleId kOwner = 0x0DDBA11C0FFEE000ULL;  // the first entry, after the count
  Checkpoint c;
  c.history.push_back({kOwner, 2, Vec3(1e-5, 0, 0)});
  std::string bytes = encode_checkpoint(c);
  overwrite_u64(bytes, offset_of(bytes, kOwner) - sizeof(std::uint64_t), std::uint64_t(1) << 60);
  EXPECT_NE(message_of_decode(bytes).find("corrupt checkpoint"), std::string::npos);
}

// `--set materials[99999999999999999999].friction=0.1`: std::stoll threw std::out_of_range
// (exit 1, "internal error") instead of bad input.
TEST(FuzzFindings, OverrideIndexTooLargeForAnyArrayIsBadInput) {
  toml::table t = toml::parse("[[materials]]\nname = \"sinter\"\n");
  try {
    apply_override(t, "materials[99999999999999999999].friction=0.1", "case.toml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("existing entry"), std::string::npos) << e.what();
  }
}

// fuzz_sizes_csv: a count_in_report of 1e300 is a whole number >= 0, and its conversion to
// long long was undefined behaviour (UBSan: outside the range of representable values).
TEST(FuzzFindings, SizesCsvCountBeyondAnyReportIsRefused) {
  const std::string path = ::testing::TempDir() + "fuzz_findings_sizes.csv";
  std::ofstream(path) << "diameter_mm,mass_fraction,count_in_report\n10.5,0.5,1e300\n15,0.5,4\n";
  try {
    SizeDistribution::from_csv(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("count_in_report: expected a whole number in [0, 1e+15]"),
              std::string::npos)
        << e.what();
  }
}

// fuzz_checkpoint: the checkpoint of an empty store (a run before its first insertion) copied
// its empty arrays with memcpy(nullptr, ..., 0), undefined behaviour (UBSan: null pointer
// passed as argument 1). The test is meaningful in the sanitizer build (scripts/sanitize).
TEST(FuzzFindings, CheckpointOfAnEmptyStoreReadsBack) {
  const Checkpoint r = decode_checkpoint(encode_checkpoint(Checkpoint{}), "empty.bin");
  EXPECT_EQ(r.particles.size(), 0u);
}

// fuzz_stl: a binary STL vertex at 2.6e30 mm overflowed the weld's integer cell key
// (UBSan: outside the range of representable values of type 'long long').
TEST(FuzzFindings, StlVertexFarBeyondAnyFurnaceIsRefused) {
  const std::string path = ::testing::TempDir() + "fuzz_findings_far.stl";
  std::ofstream(path) << "solid far\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n"
                         "      vertex 2.6e30 0 0\n      vertex 0 1 0\n    endloop\n  endfacet\n"
                         "endsolid far\n";
  try {
    read_stl(path, 1e-3);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a vertex coordinate of 2.6e+27 m"), std::string::npos)
        << e.what();
  }
}
