#pragma once
// What the libFuzzer harnesses share: a scratch copy of a real case folder per fuzzing process,
// `burden check`'s own path through it, and the rule that only the project's documented input
// errors are expected outcomes. Anything else (another exception, a crash, a sanitizer report,
// a leak, a hang) is a finding.
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "dem/app/commands.hpp"
#include "dem/core/types.hpp"

namespace burden::fuzz {

namespace fs = std::filesystem;

/// Messages are still formatted (a bad format string is a finding) but go nowhere; stdout,
/// where `burden check` prints what would run, goes to /dev/null.
inline void quiet_output() {
  auto logger =
      std::make_shared<spdlog::logger>("fuzz", std::make_shared<spdlog::sinks::null_sink_mt>());
  logger->set_level(spdlog::level::trace);
  spdlog::set_default_logger(logger);
  if (!std::freopen("/dev/null", "w", stdout)) std::abort();
}

/// Writes bytes to a file (the fuzzer's input as a user's file).
inline void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) std::abort();
}

/// A temporary folder holding a copy of cases/<name> (case.toml and its files), removed at exit.
class ScratchCase {
 public:
  explicit ScratchCase(const std::string& source_case) {
    std::string tmpl = (fs::temp_directory_path() / "burden-fuzz-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) std::abort();
    root_ = tmpl;
    dir_ = root_ / "case";
    fs::copy(fs::path(BURDEN_SOURCE_DIR) / "cases" / source_case, dir_,
             fs::copy_options::recursive);
  }
  ~ScratchCase() {
    std::error_code ignored;
    fs::remove_all(root_, ignored);
  }
  ScratchCase(const ScratchCase&) = delete;
  ScratchCase& operator=(const ScratchCase&) = delete;

  std::string dir() const { return dir_.string(); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  /// Replaces (or adds) one file of the case with the fuzzer's bytes.
  void write(const std::string& name, const std::uint8_t* data, std::size_t size) const {
    write_file(path(name), std::string(reinterpret_cast<const char*>(data), size));
  }

 private:
  fs::path root_, dir_;
};

/// Runs f; an InputError (exit 2, "bad input", docs/errors.md) is an expected outcome.
template <class F>
void expect_input_error(F&& f) {
  try {
    f();
  } catch (const burden::dem::InputError&) {
  }
}

/// `burden check CASE`: the case read, assembled and held against the limits exactly as
/// before a run's step 0.
inline void burden_check(const ScratchCase& scratch) {
  expect_input_error([&] { burden::app::check_command(scratch.dir(), {}); });
}

/// Aborts unless the scratch case passes `burden check` as it is: a harness whose base case is
/// refused would only ever exercise that refusal.
inline void require_valid(const ScratchCase& scratch) {
  try {
    burden::app::check_command(scratch.dir(), {});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: the base case %s is refused: %s\n", scratch.dir().c_str(),
                 e.what());
    std::abort();
  }
}

/// The harness of one file of a copy of cases/pour: that file replaced by the fuzzer's bytes,
/// then `burden check`.
inline void check_pour_with(const std::string& file, const std::uint8_t* data, std::size_t size) {
  static const ScratchCase scratch("pour");
  scratch.write(file, data, size);
  burden_check(scratch);
}

}  // namespace burden::fuzz
