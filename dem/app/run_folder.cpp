#include "dem/app/run_folder.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "dem/core/types.hpp"
#include "dem/io/atomic_file.hpp"
#include "dem/io/case_file.hpp"

namespace burden::app {

namespace fs = std::filesystem;

namespace {

// Earlier outputs moved aside are kept under these names until the new run has started.
constexpr const char* kAsidePrefix = ".burden-previous-";

/// True when `inner` is `outer` or lies inside it.
bool is_within(const fs::path& inner, const fs::path& outer) {
  const fs::path a = fs::weakly_canonical(inner), b = fs::weakly_canonical(outer);
  auto ia = a.begin();
  for (auto ib = b.begin(); ib != b.end(); ++ib, ++ia)
    if (ia == a.end() || *ia != *ib) return false;
  return true;
}

/// Not copied from the case folder into a run folder: earlier outputs, folders moved aside,
/// and run folders inside the case folder (they hold a summary.json or burden.log).
bool skip_when_copying(const fs::directory_entry& e) {
  const std::string name = e.path().filename().string();
  for (const fs::path& p : run_outputs())
    if (name == p.begin()->string()) return true;
  if (name.find(kAsidePrefix) != std::string::npos) return true;
  std::error_code ec;
  return e.is_directory(ec) &&
         (fs::exists(e.path() / "summary.json", ec) || fs::exists(e.path() / "burden.log", ec));
}

[[noreturn]] void throw_fs_error(const fs::filesystem_error& e) {
  throw dem::WriteError(fmt::format("{}: {}", e.path1().string(), e.code().message()));
}

}  // namespace

const std::vector<fs::path>& run_outputs() {
  static const std::vector<fs::path> outputs{"VTK", "checkpoints", "postProcessing/burden",
                                             "summary.json", "burden.log"};
  return outputs;
}

RunFolder::RunFolder(const std::string& case_path, const std::string& out_dir, bool force) {
  const fs::path file = dem::case_file_path(case_path);
  if (!fs::is_regular_file(file))
    throw dem::InputError(fmt::format("{}: case file not found", file.string()));
  case_file_name_ = file.filename();
  const fs::path source = file.has_parent_path() ? file.parent_path() : fs::path(".");
  try {
    if (out_dir.empty()) {
      root_ = source;
      in_place_ = true;
      prepare_in_place();
    } else {
      root_ = fs::path(out_dir);
      prepare_out(source, force);
    }
  } catch (const fs::filesystem_error& e) {
    rollback();
    throw_fs_error(e);
  } catch (...) {
    rollback();
    throw;
  }
}

RunFolder::RunFolder(const std::string& run_dir, Resume) {
  root_ = fs::path(run_dir);
  case_file_name_ = dem::case_file_path(run_dir).filename();
  committed_ = true;  // nothing to roll back: the stopped run's outputs stay
  lock_root();
}

RunFolder::~RunFolder() {
  if (!committed_) rollback();
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

void RunFolder::lock_root() {
  // flock on the folder itself: released by the kernel when the process ends, however it ends,
  // so a crashed run leaves no stale lock.
  const int fd = ::open(root_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0)
    throw dem::WriteError(
        fmt::format("{}: cannot open the run folder: {}", root_.string(), std::strerror(errno)));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd);
    if (err == EWOULDBLOCK)
      throw RunFolderBusy(fmt::format(
          "{}: another `burden run` is writing into this folder (it holds the folder's lock); "
          "wait for it to finish, stop it (Ctrl-C), or choose another --out",
          root_.string()));
    throw dem::WriteError(
        fmt::format("{}: cannot lock the run folder: {}", root_.string(), std::strerror(err)));
  }
  if (lock_fd_ >= 0) ::close(lock_fd_);
  lock_fd_ = fd;
}

void RunFolder::prepare_out(const fs::path& source, bool force) {
  const std::string out = root_.string();
  if (is_within(source, root_))
    throw dem::InputError(fmt::format(
        "--out '{}': the run folder must not contain the case folder '{}'", out, source.string()));
  if (fs::exists(root_) && !fs::is_directory(root_))
    throw dem::InputError(fmt::format("--out '{}': exists and is not a folder", out));
  if (fs::exists(root_)) {
    lock_root();  // refuses while another run writes there, before anything is moved
    if (!fs::is_empty(root_)) {
      if (!force)
        throw dem::InputError(fmt::format(
            "--out '{}': the folder is not empty; choose another one or add --force to replace "
            "its contents", out));
      touched_ = true;
      // Kept beside it until the new run has made its first step.
      aside_ = root_.parent_path() /
               fmt::format("{}{}-{}", kAsidePrefix, root_.filename().string(), ::getpid());
      fs::rename(root_, aside_);
      fs::create_directory(root_);
      lock_root();
    }
  } else {
    fs::create_directories(root_);
    created_root_ = true;
    lock_root();
  }
  touched_ = true;
  for (const auto& entry : fs::directory_iterator(source)) {
    if (skip_when_copying(entry) || fs::equivalent(entry.path(), root_)) continue;
    fs::copy(entry.path(), root_ / entry.path().filename(),
             fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  }
}

void RunFolder::prepare_in_place() {
  lock_root();
  touched_ = true;
  for (const fs::path& p : run_outputs()) {
    if (!fs::exists(root_ / p)) continue;
    if (aside_.empty()) {
      aside_ = root_ / fmt::format("{}{}", kAsidePrefix, ::getpid());
      fs::create_directory(aside_);
    }
    fs::create_directories((aside_ / p).parent_path());
    fs::rename(root_ / p, aside_ / p);
    moved_.push_back(p);
  }
}

void RunFolder::commit() {
  if (committed_) return;
  committed_ = true;
  std::error_code ec;
  if (!aside_.empty()) fs::remove_all(aside_, ec);
}

void RunFolder::rollback() noexcept {
  if (!touched_) return;  // refused before anything was written: nothing to undo
  std::error_code ec;
  if (in_place_) {
    for (const fs::path& p : run_outputs()) fs::remove_all(root_ / p, ec);
    for (const fs::path& p : moved_) fs::rename(aside_ / p, root_ / p, ec);
    if (!aside_.empty()) fs::remove_all(aside_, ec);
    return;
  }
  if (created_root_) {
    fs::remove_all(root_, ec);
  } else if (!aside_.empty()) {
    fs::remove_all(root_, ec);
    fs::rename(aside_, root_, ec);
  } else if (!root_.empty() && fs::is_directory(root_, ec)) {
    // It was there and empty: empty it again.
    for (const auto& e : fs::directory_iterator(root_, ec)) fs::remove_all(e.path(), ec);
  }
}

}  // namespace burden::app
