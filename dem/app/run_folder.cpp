#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "dem/app/commands.hpp"
#include "dem/core/types.hpp"
#include "dem/io/case_file.hpp"

namespace burden::app {

namespace fs = std::filesystem;

namespace {
/// What an earlier run left in a case folder; not copied into a fresh run folder.
bool is_run_output(const fs::path& name) {
  static const std::vector<std::string> outputs{"VTK", "checkpoints", "postProcessing",
                                                "summary.json", "burden.log"};
  return std::find(outputs.begin(), outputs.end(), name.filename().string()) != outputs.end();
}

/// True when `inner` is `outer` or lies inside it.
bool is_within(const fs::path& inner, const fs::path& outer) {
  const fs::path a = fs::weakly_canonical(inner), b = fs::weakly_canonical(outer);
  auto ia = a.begin();
  for (auto ib = b.begin(); ib != b.end(); ++ib, ++ia)
    if (ia == a.end() || *ia != *ib) return false;
  return true;
}
}  // namespace

std::string prepare_output_folder(const std::string& case_path, const std::string& out_dir,
                                  bool force) {
  const fs::path file = dem::case_file_path(case_path);
  if (!fs::is_regular_file(file))
    throw dem::InputError(fmt::format("{}: case file not found", file.string()));
  const fs::path source = file.has_parent_path() ? file.parent_path() : fs::path(".");
  const fs::path out(out_dir);
  if (is_within(source, out))
    throw dem::InputError(fmt::format("--out '{}': the run folder must not contain the case "
                                      "folder '{}'", out_dir, source.string()));
  if (fs::exists(out) && !fs::is_directory(out))
    throw dem::InputError(fmt::format("--out '{}': exists and is not a folder", out_dir));
  if (fs::exists(out) && !fs::is_empty(out)) {
    if (!force)
      throw dem::InputError(fmt::format(
          "--out '{}': the folder is not empty; choose another one or add --force to replace "
          "its contents", out_dir));
    fs::remove_all(out);
  }
  fs::create_directories(out);
  for (const auto& entry : fs::directory_iterator(source)) {
    if (is_run_output(entry.path()) || fs::equivalent(entry.path(), out)) continue;
    fs::copy(entry.path(), out / entry.path().filename(),
             fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  }
  return (out / file.filename()).string();
}

}  // namespace burden::app
