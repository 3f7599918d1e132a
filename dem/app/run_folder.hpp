#pragma once
// The folder a run writes into (the case folder, or the copy made by --out), locked while the
// run lives (flock: a second writer is refused), and prepared so that nothing is lost: a
// refused input leaves it untouched (the case is validated before this is made), and the
// outputs of an earlier run there (--force, or a rerun in place) are moved aside, deleted once
// the new run has made its first step, and put back if it fails before.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace burden::app {

/// Another `burden run` holds the run folder's lock.
class RunFolderBusy : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RunFolder {
 public:
  /// out_dir empty: run in the case folder; else copy the case folder (minus earlier outputs
  /// and run folders inside it) into out_dir, which must be empty unless force. Throws
  /// InputError (bad --out), RunFolderBusy, or WriteError (the copy failed; rolled back).
  RunFolder(const std::string& case_path, const std::string& out_dir, bool force);
  /// Restart: the run folder as the stopped run left it, only locked (nothing moved aside;
  /// what goes is removed by the restart itself). Throws RunFolderBusy or WriteError.
  struct Resume {};
  RunFolder(const std::string& run_dir, Resume);
  /// Rolls back unless commit() was called: the new outputs go, the old ones come back.
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  const std::filesystem::path& root() const { return root_; }
  /// The case file the run reads: in root().
  std::string case_path() const { return (root_ / case_file_name_).string(); }
  /// The new run has started (first step done): delete the earlier outputs moved aside.
  void commit();

 private:
  void prepare_out(const std::filesystem::path& source, bool force);
  void prepare_in_place();
  void lock_root();
  void rollback() noexcept;

  std::filesystem::path root_;
  std::filesystem::path case_file_name_;
  std::filesystem::path aside_;  // earlier outputs, kept until commit(); empty when none
  std::vector<std::filesystem::path> moved_;  // in place: outputs moved into aside_ (relative)
  bool in_place_ = false;
  bool created_root_ = false;
  bool touched_ = false;  // something in root_ was moved or written: rollback() has work
  bool committed_ = false;
  int lock_fd_ = -1;
};

/// What an earlier run leaves in a run folder (relative paths): never copied into a run folder,
/// moved aside before a rerun in place.
const std::vector<std::filesystem::path>& run_outputs();

}  // namespace burden::app
