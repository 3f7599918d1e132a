#pragma once
// The case assembler: turns a validated case file into a ready-to-step Simulation, one
// function per case-file section (assemble.cpp). Sections other modules own ([feed],
// [furnace], [chute], [[rods]], [instruments], ...) are added here as further functions.
#include <memory>
#include <string>
#include <vector>

#include "dem/charging/charging_run.hpp"
#include "dem/feed/sink.hpp"
#include "dem/io/case_file.hpp"
#include "dem/io/case_pour.hpp"
#include "dem/io/case_walls.hpp"
#include "dem/simulation/simulation.hpp"

namespace burden::app {

using namespace burden::dem;

struct AssembledCase {
  CaseFile cf;
  std::string case_name;  // the source case's folder name (e.g. onethird-scale), also after --out
  std::vector<WallSpec> walls;
  std::vector<TriangleMesh> wall_display;  // body coordinates, one per wall (VTK output)
  std::unique_ptr<Pour> pour;
  std::unique_ptr<ChargingRun> charging;      // [furnace]/[charging]/[feed]/[[rods]]/...
  std::unique_ptr<DeletionSink> domain_sink;  // particles leaving [simulation] domain
  std::unique_ptr<Simulation> sim;
  /// The most particles in the system at once so far (kept by the run loop): the peak RSS per
  /// particle in summary.json is taken over it.
  std::size_t peak_particles = 0;

  /// End of the run [s]: [simulation] end_time_s, or the charging matrix's end when that is 0.
  double end_time_s() const;
  /// Mass ledger [kg]: inserted = in system + deleted + out of domain (to round-off).
  double inserted_mass_kg() const;
  double deleted_mass_kg() const;
  double out_of_domain_mass_kg() const;
  std::uint64_t inserted_count() const;
  std::uint64_t deleted_count() const;
  /// Particles the case will insert in all (expected value for a pour by mass).
  double expected_particles() const;
};

/// Reads the case (with --set overrides) and builds everything; throws InputError before
/// step 0 on any bad input.
AssembledCase assemble_case(const std::string& case_path, const std::vector<std::string>& overrides);

}  // namespace burden::app
