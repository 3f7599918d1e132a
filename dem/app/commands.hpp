#pragma once
// The `burden` sub-commands and their exit codes (docs/errors.md has the table):
//   0 done, 1 an internal error, 2 bad input (the message names file and key; also a bad
//   command line), 3 out of memory, 4 a file could not be written (disk full, size limit,
//   read-only folder: the message names the file and the reason), 5 the run folder is locked
//   by another `burden run`, 128 + N stopped by signal N after writing summary, snapshot and
//   checkpoint: 129 SIGHUP, 130 SIGINT (Ctrl-C), 143 SIGTERM.
#include <string>
#include <vector>

namespace burden::app {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitInputError = 2;
constexpr int kExitOutOfMemory = 3;
constexpr int kExitWriteFailed = 4;
constexpr int kExitRunFolderBusy = 5;
constexpr int kExitInterrupted = 130;  // 128 + SIGINT, the shell convention

struct RunOptions {
  std::string case_path;
  std::string out_dir;  // empty: run in the case folder itself
  bool force = false;   // allow a non-empty out_dir (its contents are replaced)
  std::vector<std::string> overrides;
  std::string restart_dir;  // --restart: continue the run in this folder from its checkpoint
};

int run_command(const RunOptions& options);
/// `burden run --restart RUN_DIR`: continues a stopped run from its newest checkpoint, bit for
/// bit as it would have gone on (docs/restart.md).
int restart_command(const RunOptions& options);
int check_command(const std::string& case_path, const std::vector<std::string>& overrides);
/// Writes the case as a LIGGGHTS 3.8 input deck into dir (in.burden + STL files).
int export_liggghts_command(const std::string& case_path, const std::string& dir,
                            const std::vector<std::string>& overrides);
/// verb "report" (args: RUN... [--out DIR] ...) or "compare" (RUN_A RUN_B [--out DIR]).
int report_command(const std::string& verb, const std::vector<std::string>& args);
/// args: RUN [--out DIR] [--time T | --all] [--view side|top|camera] (docs/render.md).
int render_command(const std::vector<std::string>& args);

}  // namespace burden::app
