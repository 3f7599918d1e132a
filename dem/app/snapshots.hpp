#pragma once
// VTK snapshots of a run: VTK/particles_<step>.vtp and VTK/walls_<step>.vtp, listed with their
// times in VTK/particles.pvd and VTK/walls.pvd (open the .pvd in ParaView).
#include <filesystem>

#include "dem/app/assemble.hpp"
#include "dem/io/vtk_writer.hpp"

namespace burden::app {

class Snapshots {
 public:
  Snapshots(std::filesystem::path dir, const AssembledCase& a);
  /// Writes both files and lists them; throws WriteError (the failed file removed).
  void write(const Simulation& sim);
  std::size_t count() const { return particles_.size(); }
  /// The snapshots listed so far (a checkpoint keeps them).
  const PvdCollection::Entries& particle_entries() const { return particles_.entries(); }
  const PvdCollection::Entries& wall_entries() const { return walls_.entries(); }
  /// Restart: lists what the checkpoint listed and removes the snapshot files it does not
  /// (written after the checkpoint by the stopped run; the restarted run writes them again).
  void restore(PvdCollection::Entries particles, PvdCollection::Entries walls);

 private:
  /// Lists `file` in the collection; if the collection cannot be rewritten, removes the file.
  void add_or_remove(PvdCollection& pvd, double time_s, const std::string& file);

  std::filesystem::path dir_;
  const AssembledCase& case_;
  PvdCollection particles_, walls_;
};

}  // namespace burden::app
