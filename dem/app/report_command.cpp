// `burden report RUN...` and `burden compare RUN_A RUN_B`: the plots and Markdown are made by
// scripts/burden_report.py (matplotlib); `burden render RUN` by scripts/burden_render.py
// (ParaView). This finds the script and hands the arguments over.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "dem/app/commands.hpp"
#include "dem/core/types.hpp"

namespace burden::app {

namespace fs = std::filesystem;

namespace {

// The script: $<env_var>, else next to the source tree this binary was built from.
fs::path script_path(const char* env_var, const std::string& name) {
  if (const char* env = std::getenv(env_var)) return env;
  return fs::path(BURDEN_SOURCE_DIR) / "scripts" / name;
}

// Runs `python3 SCRIPT ARGS...` and returns its exit status. BURDEN_EXE tells the script which
// burden started it (burden render calls export-liggghts for a coupled run's walls).
int run_script(const char* env_var, const std::string& name, const std::vector<std::string>& args) {
  const fs::path script = script_path(env_var, name);
  if (!fs::exists(script))
    throw dem::InputError(
        fmt::format("script {} not found: set {} to scripts/{} of the burden "
                    "source tree",
                    script.string(), env_var, name));
  std::vector<std::string> argv_s{"python3", script.string()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  spdlog::info("{}", fmt::join(args, " "));
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  const pid_t pid = fork();
  if (pid == 0) {
    if (!ec) setenv("BURDEN_EXE", self.c_str(), 1);
    execvp("python3", argv.data());
    std::perror("burden: cannot start python3");
    std::_Exit(kExitFailure);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) < 0) return kExitFailure;
  return WIFEXITED(status) ? WEXITSTATUS(status) : kExitFailure;
}

}  // namespace

int report_command(const std::string& verb, const std::vector<std::string>& args) {
  std::vector<std::string> script_args{verb};
  script_args.insert(script_args.end(), args.begin(), args.end());
  return run_script("BURDEN_REPORT_SCRIPT", "burden_report.py", script_args);
}

int render_command(const std::vector<std::string>& args) {
  return run_script("BURDEN_RENDER_SCRIPT", "burden_render.py", args);
}

}  // namespace burden::app
