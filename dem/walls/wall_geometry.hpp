#pragma once
// Closest points on the wall elements (triangles and analytic primitives), in world frame.
// Internal to dem/walls; WallSet builds its contacts from these.
#include "dem/core/types.hpp"
#include "dem/walls/wall_set.hpp"

namespace burden::dem {

/// Where on a triangle the closest point lies: inside the face, on edge k (vertex k -> k+1),
/// or at vertex k.
enum class TriangleFeature { Face, Edge, Vertex };

struct TrianglePoint {
  Vec3 point;
  TriangleFeature feature;
  int index;  // edge or vertex number 0..2 (unused for Face)
};

/// Closest point of triangle (a, b, c) to p, classified by the Voronoi region of p.
TrianglePoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                        const Vec3& c);

/// Closest point of a primitive surface to a sphere centre x. `gap` is the signed distance of
/// x from the surface along `normal` (positive on the particles' side); the sphere of radius r
/// touches when -r < gap < r, with overlap r - gap. At a rim (the end circle of a bounded
/// cylinder or cone) the surface is a thin edge: gap >= 0 and the normal points from the rim
/// to x.
struct SurfacePoint {
  Vec3 point;
  Vec3 normal;
  double gap;
};

/// Inline: the trough's and the stock line's planes are tested for every particle each step.
inline SurfacePoint closest_on_plane(const PlaneWall& w, const Vec3& x) {
  const double gap = w.normal.dot(x - w.point);
  return {x - gap * w.normal, w.normal, gap};
}
SurfacePoint closest_on_cylinder(const CylinderWall& w, const Vec3& x);
SurfacePoint closest_on_cone(const ConeWall& w, const Vec3& x);

/// Distance from p to the triangle (a, b, c).
double distance_to_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace burden::dem
