#pragma once
// Finds the mesh cell of a point: the cell cached at the last exchange, then a walk across
// faces towards the point, then the mesh search (polyMesh::findCell) as the fallback.
// -1 means the point is not in this processor's part of the mesh.
#include <cstdint>
#include <unordered_map>

#include "fvMesh.H"

namespace burden::coupling {

class ParticleLocator {
 public:
  /// The bounds are this processor's own points' (mesh.bounds() is the whole mesh's in
  /// parallel, which sent every particle off this processor's cells to the mesh search).
  /// What the search and the cellPoint interpolation build on first use is built here, on
  /// every processor: the cell tree and the tetrahedra's base points reduce over processors
  /// as they are made, so a processor that first needed them alone would wait for ever.
  explicit ParticleLocator(const Foam::fvMesh& mesh);
  const Foam::boundBox& bounds() const { return bounds_; }

  /// Starts an exchange: the cells found at the last one are the walks' starts, and a
  /// particle not located in this one (gone, or not sent here) is forgotten.
  void begin_exchange();
  /// Cell holding particle `id` at `p`; the answer is cached for the next exchange.
  Foam::label locate(std::uint64_t id, const Foam::point& p);
  /// Cell holding `p`, walking from `start` (-1: search).
  Foam::label locate_from(Foam::label start, const Foam::point& p) const;
  /// Whether a sphere can touch this processor's cells (its box meets the mesh bounds).
  bool may_touch(const Foam::point& p, double radius) const;
  /// Whether every point within `radius` of `p` lies inside cell `c` by the walk's test (no
  /// face plane of `c` closer to `p` than `radius`, with a margin far above round-off): then
  /// locate_from(c, x) is c for each such x, without walking.
  bool ball_inside(Foam::label c, const Foam::point& p, double radius) const;

  /// Searches of this exchange that needed the fallback (for the log).
  Foam::label fallback_searches() const { return fallbacks_; }

 private:
  Foam::label walk(Foam::label start, const Foam::point& p) const;
  /// How far `p` lies beyond face `f` of cell `c`, along the face's normal out of `c`.
  Foam::scalar beyond_face(Foam::label c, Foam::label f, const Foam::point& p) const;
  const Foam::fvMesh& mesh_;
  Foam::boundBox bounds_;
  Foam::vectorField unit_normals_;  // of the faces, owner outwards (the mesh does not move)
  std::unordered_map<std::uint64_t, Foam::label> cached_;    // this exchange's
  std::unordered_map<std::uint64_t, Foam::label> previous_;  // the last exchange's
  mutable Foam::label fallbacks_ = 0;
};

}  // namespace burden::coupling
