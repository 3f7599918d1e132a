#pragma once
// Internal state of WallSet (dem/walls only): the walls and the per-particle candidate lists.
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/walls/wall_set.hpp"

namespace burden::dem {

enum class WallKind { Plane, Cylinder, Cone, Mesh };

struct WallData {
  WallKind kind = WallKind::Plane;
  int material = 0;
  WallMotion motion;
  std::string name;
  // Body-frame geometry (only the member of `kind` is used) and its world-frame copy.
  PlaneWall plane{}, plane_world{};
  CylinderWall cylinder{}, cylinder_world{};
  ConeWall cone{}, cone_world{};
  TriangleMesh body_mesh, world_mesh;
  bool world_valid = false;  // the world copy matches `pose`
  Pose pose, pose_at_build;
  // The wall points that can matter lie within reach_radius of reach_centre (body frame): all
  // mesh vertices, or for a primitive the region around the particles at the last build.
  Vec3 reach_centre = Vec3::Zero();
  double reach_radius_m = 0.0;
};

/// One candidate wall element of a particle; the history is the eq. (5) tangential
/// displacement of the contact with that element.
struct WallCandidate {
  std::uint32_t wall;
  std::uint32_t element;  // triangle index, 0 for a primitive
  Vec3 history;
};

/// Triangles of one mesh binned on a uniform grid in the mesh's body frame
/// (wall_candidates.cpp): every triangle within `reach` of a point is in the point's cell.
struct TriangleGrid {
  double reach = -1.0;  // [m]; < 0: not built
  Vec3 lo = Vec3::Zero();
  double h = 1.0;
  std::array<long long, 3> n{0, 0, 0};
  std::vector<Index> start;         // CSR over cells
  std::vector<std::uint32_t> tris;  // triangle indices per cell

  /// Cell of x, or -1 outside the grid.
  long long cell(const Vec3& x) const {
    std::array<long long, 3> c;
    for (int k = 0; k < 3; ++k) {
      const double f = std::floor((x[k] - lo[k]) / h);
      if (!(f >= 0.0) || f >= static_cast<double>(n[k])) return -1;
      c[k] = static_cast<long long>(f);
    }
    return (c[2] * n[1] + c[1]) * n[0] + c[0];
  }
};

struct WallSet::Impl {
  std::vector<WallData> walls;
  std::vector<TriangleGrid> grids;  // one per wall (empty for primitives), body frame
  double radius_bound_m = 0.0;
  double time_s = 0.0;
  bool built = false;
  // CSR: candidates of row i are candidates[offsets[i] .. offsets[i+1]); row_id[i] is the
  // global id of the particle that was at index i at the build.
  std::vector<Index> offsets;
  std::vector<WallCandidate> candidates;
  std::vector<ParticleId> row_id;
};

/// Moves one wall to its pose at t (world primitive or world mesh vertices).
void place_wall(WallData& w, double t_s);

}  // namespace burden::dem
