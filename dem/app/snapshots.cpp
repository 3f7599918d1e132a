#include "dem/app/snapshots.hpp"

#include <fmt/format.h>

#include <set>

#include "dem/app/ranks.hpp"
#include "dem/io/atomic_file.hpp"

namespace burden::app {

Snapshots::Snapshots(std::filesystem::path dir, const AssembledCase& a)
    : dir_(std::move(dir)), case_(a),
      particles_((dir_ / "particles.pvd").string()), walls_((dir_ / "walls.pvd").string()) {
  if (ranks().root()) std::filesystem::create_directories(dir_);  // the others write nothing
}

void Snapshots::write(const Simulation& sim) {
  // On several ranks the root writes every rank's particles, as one process would (collective).
  dem::ParticleStore gathered;
  if (ranks().many()) {
    gathered = gather_to_root(sim.particles());
    if (!ranks().root()) return;
  }
  const std::string pname = fmt::format("particles_{}.vtp", sim.step_count());
  write_particles_vtp((dir_ / pname).string(), ranks().many() ? gathered : sim.particles());
  add_or_remove(particles_, sim.time(), pname);
  if (case_.wall_display.empty()) return;
  // Meshes at their current pose: the wall set's world mesh, or the display mesh of a primitive
  // moved by the wall's pose.
  std::vector<TriangleMesh> moved(case_.wall_display.size());
  std::vector<WallSurface> surfaces;
  for (std::size_t w = 0; w < case_.wall_display.size(); ++w) {
    const int wall = static_cast<int>(w);
    const TriangleMesh* world = sim.walls().world_mesh(wall);
    if (!world) {
      const Pose& pose = sim.walls().pose(wall);
      moved[w] = case_.wall_display[w].transformed(pose.R, pose.T);
      world = &moved[w];
    }
    surfaces.push_back({world, wall});
  }
  const std::string wname = fmt::format("walls_{}.vtp", sim.step_count());
  write_walls_vtp((dir_ / wname).string(), surfaces);
  add_or_remove(walls_, sim.time(), wname);
}

void Snapshots::restore(PvdCollection::Entries particles, PvdCollection::Entries walls) {
  if (!ranks().root()) return;  // the root alone writes the run folder
  std::set<std::string> listed;
  for (const auto& e : particles) listed.insert(e.second);
  for (const auto& e : walls) listed.insert(e.second);
  for (const auto& e : std::filesystem::directory_iterator(dir_))
    if (e.path().extension() == ".vtp" && !listed.count(e.path().filename().string()))
      std::filesystem::remove(e.path());
  particles_.set_entries(std::move(particles));
  walls_.set_entries(std::move(walls));
  particles_.write();
  if (walls_.size() > 0 || std::filesystem::exists(dir_ / "walls.pvd")) walls_.write();
}

void Snapshots::add_or_remove(PvdCollection& pvd, double time_s, const std::string& file) {
  try {
    pvd.add(time_s, file);
  } catch (const WriteError&) {
    // The collection on disk still lists the snapshots before this one; a file it does not
    // list would only take room (and look like a result) in a folder that has none to spare.
    std::error_code ec;
    std::filesystem::remove(dir_ / file, ec);
    throw;
  }
}

}  // namespace burden::app
