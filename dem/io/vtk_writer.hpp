#pragma once
// ParaView output: VTK XML PolyData (.vtp, binary appended raw data, UInt64 block headers)
// for particles and wall meshes, and .pvd collections that list the snapshots with their
// simulated times (ParaView's time-series convention).
#include <string>
#include <utility>
#include <vector>

#include "dem/particles/material.hpp"
#include "dem/particles/particle_store.hpp"
#include "dem/walls/triangle_mesh.hpp"

namespace burden::dem {

/// Particles as points (one vertex cell each) with point data: velocity, angular_velocity,
/// radius, diameter, id (UInt64), alpha, material (Int32), mass. Written atomically.
void write_particles_vtp(const std::string& path, const ParticleStore& p);

/// The parallel index of one snapshot written in pieces (a piece per MPI rank, each by
/// write_particles_vtp): a .pvtp that names the point-data arrays and lists the pieces, which
/// ParaView opens as one data set. `pieces`: the piece files, relative to the .pvtp's folder.
/// Written atomically.
void write_particles_pvtp(const std::string& path, const std::vector<std::string>& pieces);

/// One wall mesh (world coordinates) tagged with its wall index, for write_walls_vtp.
struct WallSurface {
  const TriangleMesh* mesh = nullptr;
  int wall = 0;
};

/// All wall surfaces in one file: points = vertices, polys = triangles, cell data `wall`
/// (Int32, wall index). Written atomically.
void write_walls_vtp(const std::string& path, const std::vector<WallSurface>& surfaces);

/// A .pvd collection: the list of snapshot files with their times; rewritten atomically after
/// every add() so an interrupted run leaves a valid collection.
class PvdCollection {
 public:
  explicit PvdCollection(std::string path) : path_(std::move(path)) {}
  /// `file` relative to the .pvd's folder.
  void add(double time_s, const std::string& file);
  void write() const;
  std::size_t size() const { return entries_.size(); }
  /// (time, file) of every snapshot listed, in order (checkpoints keep them for a restart).
  using Entries = std::vector<std::pair<double, std::string>>;
  const Entries& entries() const { return entries_; }
  void set_entries(Entries e) { entries_ = std::move(e); }

 private:
  std::string path_;
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace burden::dem
