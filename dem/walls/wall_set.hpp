#pragma once
// All walls of a simulation: analytic primitives and triangle meshes, each with its material and
// prescribed motion, and the per-particle wall-contact history.
//
// Contact detection runs in two stages, like the particle pairs: on rebuild (same moments as
// the neighbor list) every particle gets a list of candidate wall elements within the skin;
// every step only those candidates are tested. Contact history (tangential displacement of
// eq. (5)) lives in the candidate entries and is carried across rebuilds, keyed by
// (particle id, wall, element).
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "dem/core/types.hpp"
#include "dem/particles/particle_store.hpp"
#include "dem/walls/motion.hpp"
#include "dem/walls/triangle_mesh.hpp"

namespace burden::dem {

/// One touching wall element seen by a particle.
struct WallTouch {
  Vec3 normal;         // unit, from the wall towards the particle centre
  double overlap_m;    // > 0
  Vec3 contact_point;  // on the wall surface
  Vec3 wall_velocity;  // velocity of the wall's material point at the contact
  Vec3* history;       // tangential displacement of this contact, persistent across steps
  int material;        // wall material index
  int wall;            // wall index in the set
};

struct PlaneWall {     // half-space boundary: particles live on the side `normal` points to
  Vec3 point, normal;
};
struct CylinderWall {  // infinite or bounded cylinder, particles inside or outside
  Vec3 axis_point, axis;
  double radius_m;
  bool inside;                                  // true: particles are confined inside
  double z_min_m = -1e300, z_max_m = 1e300;     // bounds along the axis, from axis_point
};
struct ConeWall {      // frustum surface between two axial positions
  Vec3 apex, axis;      // axis unit, from the apex into the cone
  double half_angle_rad;
  double s_min_m, s_max_m;  // extent along the axis from the apex
  bool inside;
};

/// Tangential displacement of one particle-wall contact by (particle id, wall, element), as
/// a checkpoint keeps it (the candidate lists themselves are rebuilt on restart).
struct WallContactHistory {
  ParticleId particle = 0;
  std::uint32_t wall = 0;
  std::uint32_t element = 0;
  Vec3 displacement = Vec3::Zero();
};

class WallSet {
 public:
  int add_plane(const PlaneWall& w, int material, WallMotion motion = {}, std::string name = "");
  int add_cylinder(const CylinderWall& w, int material, WallMotion motion = {},
                   std::string name = "");
  int add_cone(const ConeWall& w, int material, WallMotion motion = {}, std::string name = "");
  /// The mesh is given in body coordinates; its pose at time t is motion.pose(t).
  int add_mesh(TriangleMesh mesh, int material, WallMotion motion = {}, std::string name = "");

  std::size_t size() const;
  const std::string& name(int wall) const;

  /// Moves every wall to time t (updates poses and the world-frame mesh vertices).
  void update(double t_s);
  const Pose& pose(int wall) const;
  /// The mesh of wall `wall` at its current pose (world coordinates), or nullptr.
  const TriangleMesh* world_mesh(int wall) const;

  /// Rebuilds candidate lists for all particles (skin as the neighbor list) and carries the
  /// history over. Call after NeighborList::build (particles may have been re-sorted).
  /// `previous_row` (NeighborList::previous_row()): for each particle the row it had in the
  /// last lists, or NeighborList::kNoRow; without it the history is matched by global id.
  void build_candidates(const ParticleStore& p, double skin_m,
                        const std::vector<Index>* previous_row = nullptr);
  /// Candidate lists for the particles appended since the last build (rows [rows, p.size())),
  /// without touching the others. Their range is widened by how far the walls moved since
  /// the build, so the lists stay valid until the next rebuild check.
  void append_candidates(const ParticleStore& p, double skin_m);
  /// Rows of the candidate lists (particles at the last build or append).
  std::size_t candidate_rows() const;
  /// Candidates of row i: [candidate_offsets()[i], candidate_offsets()[i + 1]) (empty before
  /// the first build); the force loop weighs its rows by them.
  const std::vector<Index>& candidate_offsets() const;
  /// Of row i's candidates, how many are mesh triangles (a closest-point test on a triangle
  /// and its mesh's vertex loads, several times the cost of a plane, cylinder or cone test).
  std::size_t triangle_candidates(Index i) const;
  /// Largest particle radius the case can insert: the mesh grids are binned for it, so that
  /// a particle appended between builds finds its triangles [m].
  void set_radius_bound(double r_max_m);
  /// Largest distance any wall point moved since the last build_candidates [m] (bounded).
  double max_displacement_since_build() const;

  /// Writes the touches of particle i into out (capacity max_out) and returns how many.
  /// Thread-safe for distinct i. Seams of a mesh produce one contact, not two.
  int touches(Index i, const ParticleStore& p, WallTouch* out, int max_out);

  std::size_t bytes() const;

  /// (wall, element) of every candidate of particle i at the last build (tests, diagnostics).
  std::vector<std::pair<int, int>> candidates_of(Index i) const;
  /// Total number of candidate entries at the last build.
  std::size_t candidate_count() const;

  /// Non-zero contact histories of the current candidate lists (wall_history.cpp).
  std::vector<WallContactHistory> contact_history() const;
  /// After build_candidates on a restored store: gives every candidate whose (particle id,
  /// wall, element) is in `saved` its displacement. Returns how many were restored.
  std::size_t restore_contact_history(const std::vector<WallContactHistory>& saved);

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_ = nullptr;
  Impl& impl();
  const Impl& impl() const;
};

}  // namespace burden::dem
