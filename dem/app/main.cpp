// burden: DEM of blast-furnace top charging. `burden run CASE`, `burden check CASE`,
// `burden export-liggghts CASE DIR`, `burden report`, `burden compare`, `burden render`.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <new>
#include <string>
#include <vector>

#ifdef BURDEN_WITH_MPI
#include <mpi.h>

#include "dem/parallel/mpi/mpi_communicator.hpp"
#endif

#include "dem/app/commands.hpp"
#include "dem/app/ranks.hpp"
#include "dem/app/fatal_errors.hpp"
#include "dem/app/run_folder.hpp"
#include "dem/app/run_limits.hpp"
#include "dem/app/version.hpp"
#include "dem/app/wait_policy.hpp"
#include "dem/core/types.hpp"
#include "dem/io/atomic_file.hpp"

namespace {

/// How many ranks the launcher started (Open MPI's mpirun, or a PMI/PMIx launcher); 1 alone.
int launched_ranks() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* v = std::getenv(name)) return std::max(1, std::atoi(v));
  return 1;
}

/// MPI for the life of the process when the launcher started several ranks (docs/parallel.md);
/// without mpirun nothing of MPI runs and `burden` behaves as a serial program.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv) {
#ifdef BURDEN_WITH_MPI
    if (launched_ranks() <= 1) return;
    burden::app::tune_mpi_transport();
    int provided = 0;  // MPI is called from the thread that started it only
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    active_ = true;
    burden::app::ranks().set(std::make_shared<burden::dem::parallel::MpiCommunicator>());
#else
    (void)argc, (void)argv;
#endif
  }
  ~MpiSession() {
#ifdef BURDEN_WITH_MPI
    if (active_) MPI_Finalize();
#endif
  }
  /// A rank that failed ends the job: the others would wait for it at the next collective.
  int finish(int code) const {
#ifdef BURDEN_WITH_MPI
    if (active_ && code != 0) {
      spdlog::default_logger()->flush();
      MPI_Abort(MPI_COMM_WORLD, code);
    }
#endif
    return code;
  }

 private:
  bool active_ = false;
};

/// Every failure ends in one of the documented exit codes (commands.hpp), with the log flushed;
/// nothing escapes as an abort.
int run_guarded(const std::function<int()>& command) {
  using namespace burden::app;
  int code = kExitFailure;
  try {
    code = command();
  } catch (const burden::dem::InputError& e) {
    spdlog::error("{}", e.what());
    code = kExitInputError;
  } catch (const burden::dem::WriteError& e) {
    spdlog::error("{}", e.what());
    code = kExitWriteFailed;
  } catch (const RunFolderBusy& e) {
    spdlog::error("{}", e.what());
    code = kExitRunFolderBusy;
  } catch (const OutOfMemoryError& e) {
    spdlog::error("{}", e.what());
    code = kExitOutOfMemory;
  } catch (const std::bad_alloc&) {
    spdlog::error("out of memory (std::bad_alloc) while setting up the case");
    code = kExitOutOfMemory;
  } catch (const std::exception& e) {
    spdlog::critical("{}", e.what());
    code = kExitFailure;
  }
  spdlog::default_logger()->flush();
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace burden::app;
  choose_omp_wait_policy(argv);  // may execute the program again (see wait_policy.hpp)
  install_terminate_handler();
  // Logs and progress go to stderr; stdout carries only what a command prints as its result.
  auto logger = spdlog::stderr_color_mt("burden");
  spdlog::set_default_logger(logger);
  spdlog::set_pattern("[%H:%M:%S] [%^%l%$] %v");
  const MpiSession mpi(argc, argv);
  if (ranks().many() && !ranks().root()) {
    // The root logs the run; another rank speaks only of its own trouble.
    spdlog::set_pattern(fmt::format("[%H:%M:%S] [rank {}] [%^%l%$] %v", ranks().rank()));
    spdlog::set_level(spdlog::level::warn);
  }

  CLI::App cli{"burden: DEM simulator of blast-furnace top charging"};
  cli.set_version_flag("--version", std::string("burden ") + kBurdenVersion);
  cli.require_subcommand(1);

  RunOptions run;
  CLI::App* run_cmd = cli.add_subcommand("run", "Run the DEM of a case (gas off)");
  auto* run_case =
      run_cmd->add_option("case", run.case_path, "Case file or folder holding case.toml");
  auto* run_restart = run_cmd->add_option(
      "--restart", run.restart_dir,
      "Continue the stopped run in this folder from its newest checkpoint (docs/restart.md)");
  run_restart->excludes(run_case);
  auto* run_out = run_cmd->add_option(
      "--out", run.out_dir, "Copy the case folder here first and run there (must be empty)");
  auto* run_force =
      run_cmd->add_flag("--force", run.force, "Allow a non-empty --out folder (replaces it)");
  run_cmd->add_option("--set", run.overrides,
                      "Override a case-file key before validation: key=value (TOML value); with "
                      "--restart only simulation.end_time_s and simulation.threads")
      ->expected(1)
      ->take_all();

  run_restart->excludes(run_out);
  run_restart->excludes(run_force);
  run_cmd->callback([&] {
    if (run.case_path.empty() && run.restart_dir.empty())
      throw CLI::RequiredError("a case (or --restart RUN_DIR)");
  });

  std::string check_case;
  std::vector<std::string> check_overrides;
  CLI::App* check_cmd = cli.add_subcommand("check", "Validate a case and print what would run");
  check_cmd->add_option("case", check_case, "Case file or folder holding case.toml")->required();
  check_cmd->add_option("--set", check_overrides, "Override a case-file key: key=value")
      ->expected(1)
      ->take_all();

  std::string export_case, export_dir;
  std::vector<std::string> export_overrides;
  CLI::App* export_cmd =
      cli.add_subcommand("export-liggghts", "Write the case as a LIGGGHTS 3.8 input deck");
  export_cmd->add_option("case", export_case, "Case file or folder holding case.toml")->required();
  export_cmd->add_option("dir", export_dir, "Folder for in.burden and the STL files")->required();
  export_cmd->add_option("--set", export_overrides, "Override a case-file key: key=value")
      ->expected(1)
      ->take_all();

  // Everything after `report` / `compare` goes unchanged to scripts/burden_report.py, after
  // `render` to scripts/burden_render.py; the script parses it (and answers --help).
  CLI::App* report_cmd = cli.add_subcommand(
      "report", "Plots and report.md of runs: RUN... [--out DIR] [--validation JSON ...]");
  report_cmd->prefix_command();
  report_cmd->set_help_flag();
  CLI::App* compare_cmd = cli.add_subcommand(
      "compare", "Two runs side by side (gas on/off, two angles): RUN_A RUN_B [--out DIR]");
  compare_cmd->prefix_command();
  compare_cmd->set_help_flag();
  CLI::App* render_cmd = cli.add_subcommand(
      "render",
      "ParaView pictures of a run (stills, animation): RUN [--out DIR] [--time T|--all] "
      "[--view side|top|camera]");
  render_cmd->prefix_command();
  render_cmd->set_help_flag();

  // A first word that is no command (a typo, a case path without `run`): name the commands.
  // CLI11 alone answers "A subcommand is required", which does not say which there are.
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* sub : cli.get_subcommands([](CLI::App*) { return true; }))
      names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      fmt::print(stderr, "burden: '{}' is not a command; the commands are {} (burden --help, "
                 "burden COMMAND --help)\n", argv[1], fmt::join(names, ", "));
      return kExitInputError;
    }
  }

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every bad command line is bad input (CLI11's own codes,
    // 105-114, are not in burden's set).
    const int cli_code = cli.exit(e);
    return cli_code == 0 ? kExitOk : kExitInputError;
  }

  return mpi.finish(run_guarded([&]() -> int {
    if (*run_cmd) return run.restart_dir.empty() ? run_command(run) : restart_command(run);
    if (*check_cmd) return check_command(check_case, check_overrides);
    if (*export_cmd) return export_liggghts_command(export_case, export_dir, export_overrides);
    if (*report_cmd) return report_command("report", report_cmd->remaining());
    if (*compare_cmd) return report_command("compare", compare_cmd->remaining());
    if (*render_cmd) return render_command(render_cmd->remaining());
    return kExitFailure;
  }));
}
