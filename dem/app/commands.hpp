#pragma once
// The `burden` sub-commands. Exit codes: 0 done, 2 bad input (the message names file and key),
// 130 interrupted by Ctrl-C (after writing summary, snapshot and checkpoint), 1 anything else.
#include <string>
#include <vector>

namespace burden::app {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitInputError = 2;
constexpr int kExitInterrupted = 130;  // 128 + SIGINT, the shell convention

struct RunOptions {
  std::string case_path;
  std::string out_dir;  // empty: run in the case folder itself
  bool force = false;   // allow a non-empty out_dir (its contents are replaced)
  std::vector<std::string> overrides;
};

int run_command(const RunOptions& options);
int check_command(const std::string& case_path, const std::vector<std::string>& overrides);
/// Writes the case as a LIGGGHTS 3.8 input deck into dir (in.burden + STL files).
int export_liggghts_command(const std::string& case_path, const std::string& dir,
                            const std::vector<std::string>& overrides);
/// verb "report" (args: RUN... [--out DIR] ...) or "compare" (RUN_A RUN_B [--out DIR]).
int report_command(const std::string& verb, const std::vector<std::string>& args);

/// Copies the case folder of `case_path` (minus earlier outputs) into out_dir and returns the
/// case file path there. Refuses a non-empty out_dir unless force.
std::string prepare_output_folder(const std::string& case_path, const std::string& out_dir,
                                  bool force);

}  // namespace burden::app
