// `burden export-liggghts CASE DIR`: the case, assembled exactly as `burden run` does, as a
// LIGGGHTS 3.8 input deck (DIR/in.burden + STL files; docs/export-liggghts.md).
#include <fmt/format.h>

#include "dem/app/assemble.hpp"
#include "dem/app/commands.hpp"
#include "dem/app/version.hpp"
#include "dem/liggghts/liggghts_deck.hpp"

namespace burden::app {

int export_liggghts_command(const std::string& case_path, const std::string& dir,
                            const std::vector<std::string>& overrides) {
  AssembledCase a = assemble_case(case_path, overrides);
  liggghts::ExportInput in;
  in.cf = &a.cf;
  in.walls = &a.walls;
  in.pour = a.pour ? &a.pour->settings() : nullptr;
  in.charging = a.charging ? &a.charging->settings() : nullptr;
  // Without a particle source the time step is unknown; build_deck refuses such a case.
  if (a.sim->initialised()) {
    in.time_step_s = a.sim->time_step();
    in.skin_m = a.sim->neighbors().skin();
  }
  in.end_time_s = a.end_time_s();
  in.generator = std::string("burden ") + kBurdenVersion;
  const liggghts::Deck deck = liggghts::build_deck(in);
  const std::vector<std::string> files = liggghts::write_deck(deck, dir);
  fmt::print("{}: {} steps of {:.6g} s to t = {:.6g} s, {} STL file(s), {} differences noted "
             "in its header\n",
             files.front(), deck.steps, in.time_step_s, in.end_time_s, files.size() - 1,
             deck.notes.size());
  return kExitOk;
}

}  // namespace burden::app
