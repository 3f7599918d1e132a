// What keeps a run's results: limits checked before step 0, stop signals, the run folder (lock,
// validate-then-write, earlier outputs kept until the new run starts), failed writes that name
// the file and leave no temporary behind.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include "dem/app/assemble.hpp"
#include "dem/app/fatal_errors.hpp"
#include "dem/app/run_folder.hpp"
#include "dem/app/run_limits.hpp"
#include "dem/app/stop_signals.hpp"
#include "dem/app/wait_policy.hpp"
#include "dem/io/atomic_file.hpp"
#include "dem/io/csv.hpp"

namespace fs = std::filesystem;
using namespace burden::app;
using burden::dem::InputError;
using burden::dem::WriteError;

namespace {

fs::path test_dir() {
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const fs::path d = fs::path(BURDEN_BINARY_DIR) / "test_run_safety_output" / test;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A copy of cases/pour in `dir`/case.
fs::path pour_case(const fs::path& dir) {
  const fs::path c = dir / "case";
  fs::copy(fs::path(BURDEN_SOURCE_DIR) / "cases" / "pour", c, fs::copy_options::recursive);
  return c;
}

void write_text(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

template <class E, class F>
std::string message_of(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

/// Limits the size of any file this process writes, for the duration of a scope.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    ::getrlimit(RLIMIT_FSIZE, &old_);
    rlimit r = old_;
    r.rlim_cur = bytes;
    ::setrlimit(RLIMIT_FSIZE, &r);
    std::signal(SIGXFSZ, SIG_IGN);  // as burden does: a failed write, not a killed process
  }
  ~FileSizeLimit() { ::setrlimit(RLIMIT_FSIZE, &old_); }

 private:
  rlimit old_{};
};

}  // namespace

TEST(RunLimits, TooManyParticlesForTheMemoryAreRefusedWithTheNumbers) {
  const fs::path c = pour_case(test_dir());
  const AssembledCase a = assemble_case(c.string(), {});
  EXPECT_NO_THROW(check_particles_fit(a, 1e12));
  const std::string m =
      message_of<InputError>([&] { check_particles_fit(a, 1e6); });  // 1 MB: 1000 particles
  EXPECT_NE(m.find("case.toml"), std::string::npos) << m;
  EXPECT_NE(m.find("2.5e+03 particles"), std::string::npos) << m;
  EXPECT_NE(m.find("1 MB"), std::string::npos) << m;
  EXPECT_NE(m.find("diameters_mm"), std::string::npos) << m;
  EXPECT_DOUBLE_EQ(particle_capacity(1e9), 1e9 / kBytesPerParticleEstimate);
  EXPECT_LE(particle_capacity(1e30), kMaxParticlesByIndex);
}

TEST(RunLimits, MetresTypedAsMillimetresCannotStart) {
  // The case: 15 mm typed as 0.015 makes 1e9 times the particles.
  const fs::path c = pour_case(test_dir());
  std::string text = read_text(c / "case.toml");
  text.replace(text.find("count = 2500"), 12, "mass_kg = 50.0");
  write_text(c / "case.toml", text);
  const AssembledCase a = assemble_case(
      c.string(), {"pour.sizes.diameters_mm=[0.015, 0.02]", "pour.sizes.mass_fractions=[0.5, 0.5]"});
  EXPECT_GT(expected_peak_particles(a), 1e12);
  EXPECT_THROW(check_particles_fit(a, usable_memory_bytes()), InputError);
}

TEST(RunLimits, UsableMemoryIsFiniteAndFollowsTheAddressSpaceLimit) {
  const double m = usable_memory_bytes();
  EXPECT_GT(m, 1e8);
  EXPECT_TRUE(std::isfinite(m));
  rlimit old{};
  ::getrlimit(RLIMIT_AS, &old);
  rlimit r = old;
  r.rlim_cur = 8ull << 30;  // 8 GiB: `ulimit -v 8388608`
  if (old.rlim_max != RLIM_INFINITY && old.rlim_max < r.rlim_cur) GTEST_SKIP();
  ::setrlimit(RLIMIT_AS, &r);
  const double limited = usable_memory_bytes();
  ::setrlimit(RLIMIT_AS, &old);
  EXPECT_LE(limited, double(8ull << 30));
}

TEST(RunLimits, FewerThanOneStepIsRefused) {
  const fs::path c = pour_case(test_dir());
  const AssembledCase fine = assemble_case(c.string(), {});
  EXPECT_NO_THROW(check_steps(fine));
  const AssembledCase none = assemble_case(c.string(), {"simulation.end_time_s=1e-7"});
  const std::string m = message_of<InputError>([&] { check_steps(none); });
  EXPECT_NE(m.find("simulation.end_time_s"), std::string::npos) << m;
  EXPECT_NE(m.find("no step"), std::string::npos) << m;
}

TEST(StopSignals, TermAndHupAreRecordedLikeInt) {
  for (int s : {SIGTERM, SIGHUP, SIGINT}) {
    StopSignals signals;
    EXPECT_EQ(StopSignals::received(), 0);
    std::raise(s);
    EXPECT_EQ(StopSignals::received(), s);
  }
  EXPECT_EQ(StopSignals::exit_code(SIGTERM), 143);
  EXPECT_EQ(StopSignals::exit_code(SIGHUP), 129);
  EXPECT_EQ(StopSignals::exit_code(SIGINT), 130);
  EXPECT_EQ(StopSignals::name(SIGTERM), "SIGTERM");
}

TEST(RunFolder, NonEmptyOutWithoutForceIsRefusedAndUntouched) {
  const fs::path d = test_dir(), c = pour_case(d), out = d / "out";
  write_text(out / "keep.txt", "results");
  EXPECT_THROW(RunFolder(c.string(), out.string(), false), InputError);
  EXPECT_EQ(read_text(out / "keep.txt"), "results");
}

TEST(RunFolder, ForceKeepsTheOldRunUntilTheNewOneStarts) {
  const fs::path d = test_dir(), c = pour_case(d), out = d / "out";
  write_text(out / "summary.json", "old");
  {
    RunFolder f(c.string(), out.string(), true);  // fails before its first step
    EXPECT_TRUE(fs::exists(out / "case.toml"));
    EXPECT_FALSE(fs::exists(out / "summary.json"));
    write_text(out / "summary.json", "new, failed");
  }
  EXPECT_EQ(read_text(out / "summary.json"), "old");
  EXPECT_FALSE(fs::exists(out / "case.toml"));
  {
    RunFolder f(c.string(), out.string(), true);
    write_text(out / "summary.json", "new");
    f.commit();
  }
  EXPECT_EQ(read_text(out / "summary.json"), "new");
  for (const auto& e : fs::directory_iterator(d))  // nothing left aside
    EXPECT_EQ(e.path().filename().string().find(".burden-previous"), std::string::npos);
}

TEST(RunFolder, ANewOutFolderIsRemovedWhenTheRunFailsBeforeStarting) {
  const fs::path d = test_dir(), c = pour_case(d), out = d / "fresh";
  { RunFolder f(c.string(), out.string(), false); }
  EXPECT_FALSE(fs::exists(out));
}

TEST(RunFolder, ASecondWriterIsRefused) {
  const fs::path d = test_dir(), c = pour_case(d), out = d / "out";
  RunFolder first(c.string(), out.string(), false);
  first.commit();
  write_text(out / "summary.json", "running");
  const std::string m = message_of<RunFolderBusy>([&] { RunFolder(c.string(), out.string(), true); });
  EXPECT_NE(m.find("another `burden run`"), std::string::npos) << m;
  EXPECT_EQ(read_text(out / "summary.json"), "running");  // --force moved nothing
  EXPECT_NO_THROW(RunFolder(c.string(), "", false));  // the case folder itself is not locked
}

TEST(RunFolder, RerunInPlaceClearsStaleOutputsOnlyOnceStarted) {
  const fs::path d = test_dir(), c = pour_case(d);
  write_text(c / "VTK" / "particles_999.vtp", "stale");
  write_text(c / "checkpoints" / "checkpoint_999.bin", "stale");
  write_text(c / "postProcessing" / "burden" / "x.csv", "stale");
  {
    RunFolder f(c.string(), "", false);
    EXPECT_FALSE(fs::exists(c / "VTK"));
    EXPECT_FALSE(fs::exists(c / "checkpoints"));
  }  // failed before its first step: the old outputs are back
  EXPECT_EQ(read_text(c / "VTK" / "particles_999.vtp"), "stale");
  {
    RunFolder f(c.string(), "", false);
    f.commit();
  }
  EXPECT_FALSE(fs::exists(c / "VTK" / "particles_999.vtp"));
  EXPECT_FALSE(fs::exists(c / "checkpoints" / "checkpoint_999.bin"));
  EXPECT_FALSE(fs::exists(c / "postProcessing" / "burden" / "x.csv"));
  EXPECT_TRUE(fs::exists(c / "case.toml"));
}

TEST(RunFolder, RunFoldersInsideTheCaseFolderAreNotCopied) {
  const fs::path d = test_dir(), c = pour_case(d);
  write_text(c / "run1" / "summary.json", "{}");
  write_text(c / "run1" / "case.toml", "");
  write_text(c / "notes" / "readme.txt", "mine");
  RunFolder f(c.string(), (c / "run2").string(), false);
  f.commit();
  EXPECT_FALSE(fs::exists(c / "run2" / "run1"));
  EXPECT_TRUE(fs::exists(c / "run2" / "notes" / "readme.txt"));
  EXPECT_TRUE(fs::exists(c / "run2" / "chute.stl"));
}

TEST(WriteFailure, NamesTheFileAndReasonAndLeavesNoTemporary) {
  const fs::path d = test_dir(), f = d / "snapshot.vtp";
  burden::dem::write_file_atomic(f.string(), "good");
  std::string m;
  {
    FileSizeLimit limit(1024);
    m = message_of<WriteError>([&] { burden::dem::write_file_atomic(f.string(), std::string(4096, 'x')); });
  }
  EXPECT_NE(m.find("snapshot.vtp.tmp"), std::string::npos) << m;
  EXPECT_NE(m.find("File too large"), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(d / "snapshot.vtp.tmp"));
  EXPECT_EQ(read_text(f), "good");  // the last good file is intact
  const std::string full =
      message_of<WriteError>([] { burden::dem::overwrite_file("/dev/full", "x"); });
  EXPECT_NE(full.find("No space left on device"), std::string::npos) << full;
}

TEST(WriteFailure, CsvRowsThatCannotBeWrittenThrow) {
  const fs::path d = test_dir();
  burden::dem::CsvWriter csv((d / "t.csv").string(), {{"time", "s"}});
  FileSizeLimit limit(64);
  EXPECT_THROW(for (int k = 0; k < 100; ++k) csv.row({1.0 * k}), WriteError);
}

/// Throws std::bad_alloc in an OpenMP region with the handler and a hook installed (a function:
/// a #pragma cannot stand inside a macro argument such as EXPECT_EXIT's).
void bad_alloc_in_parallel_region() {
  install_terminate_handler();
  const FailureHook hook([](const std::string& reason, int code) {
    std::fprintf(stderr, "recorded %d: %s\n", code, reason.c_str());
  });
#pragma omp parallel num_threads(2)
  { throw std::bad_alloc(); }
}

TEST(FatalErrors, BadAllocInsideAParallelRegionIsRecordedAndExitsWithThree) {
  // An exception may not leave an OpenMP region: it calls std::terminate, which used to abort
  // (134) with summary.json left "running".
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(bad_alloc_in_parallel_region(), ::testing::ExitedWithCode(3),
              "recorded 3: out of memory");
}

// The wait policy `burden` starts with (dem/app/wait_policy.hpp): the long spin only when
// nothing else was runnable, never for burdenFoam, the short one when the load is unknown;
// the load read from /proc/loadavg is a count (this test itself is not counted).
namespace burden::app {
TEST(WaitPolicy, LongSpinOnlyOnAnIdleMachine) {
  EXPECT_STREQ(choose_spin(0, true).spin_count, kIdleSpinCount);
  EXPECT_STREQ(choose_spin(1, true).spin_count, kShortSpinCount);
  EXPECT_STREQ(choose_spin(-1, true).spin_count, kShortSpinCount);
  EXPECT_STREQ(choose_spin(0, false).spin_count, kShortSpinCount);
  // The reason agrees with the count (the smoke test checks the summary by its first words).
  EXPECT_EQ(choose_spin(0, true).why.rfind("long spin", 0), 0u);
  EXPECT_EQ(choose_spin(2, true).why, "short spin (2 other runnable thread(s) at start)");
  EXPECT_GE(other_runnable_threads(), 0);
}
}  // namespace burden::app
