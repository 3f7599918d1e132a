#pragma once
// A whole case as a LIGGGHTS 3.8 input deck (`in.burden` + STL files): simulation box and
// sinks, atom types, contact law, walls, feed, gravity, time step, skin, run length, thermo
// output every 500 steps and optional CPU-time stamps for benchmarks. The deck's header lists
// every difference between the two codes. Reference: docs/export-liggghts.md.
#include <filesystem>
#include <string>
#include <vector>

#include "dem/charging/charging_settings.hpp"
#include "dem/io/case_file.hpp"
#include "dem/io/case_pour.hpp"
#include "dem/io/case_walls.hpp"
#include "dem/liggghts/liggghts_walls.hpp"

namespace burden::dem::liggghts {

/// What the exporter reads: the case as `burden run` assembles it.
struct ExportInput {
  const CaseFile* cf = nullptr;
  const std::vector<WallSpec>* walls = nullptr;  // [[walls]]
  const PourSettings* pour = nullptr;            // [pour], or nullptr
  const ChargingSettings* charging = nullptr;    // [furnace]/[charging]/[feed], or nullptr
  double time_step_s = 0.0;  // as the Simulation computed or checked it
  double skin_m = 0.0;       // as the Simulation set it
  double end_time_s = 0.0;
  std::string generator;     // "burden 0.x" for the header
};

struct Deck {
  std::string input;            // in.burden
  std::vector<StlFile> meshes;  // written beside it
  std::vector<std::string> notes;
  long long steps = 0;          // `run` steps to the end time
};

/// Throws InputError naming the file and key for what LIGGGHTS cannot express (no domain box,
/// no particle source, an insertion cylinder not along an axis).
Deck build_deck(const ExportInput& in);

/// Writes in.burden and the STL files into dir (created); returns the paths written.
std::vector<std::string> write_deck(const Deck& deck, const std::filesystem::path& dir);

}  // namespace burden::dem::liggghts
