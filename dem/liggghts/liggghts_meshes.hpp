#pragma once
// Triangle meshes LIGGGHTS needs where burden has analytic walls: a plane clipped to the
// simulation box, and cylinder or cone bands clipped to the box's extent along their axis.
// LIGGGHTS drops mesh elements whose centre lies outside the box, so every mesh is made to
// lie inside it (the clipped plane exactly; bands along the axis).
#include "dem/core/types.hpp"
#include "dem/walls/triangle_mesh.hpp"
#include "dem/walls/wall_set.hpp"

namespace burden::dem::liggghts {

struct Box {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
};

/// The polygon where the plane cuts the box, fan-triangulated (normals along the plane's
/// normal); empty when the plane misses the box.
TriangleMesh plane_in_box(const PlaneWall& w, const Box& box);

/// Range [s_lo, s_hi] of (x − origin) · axis over the box's corners.
std::pair<double, double> box_extent_along(const Box& box, const Vec3& origin, const Vec3& axis);

/// Surface of revolution around origin + s · axis for s in [s0, s1] with radius r0 at s0 and
/// r1 at s1 (a cylinder band when r0 = r1, a cone band otherwise). n_around segments around
/// (chord error ~ r π² / (2 n²)), enough segments along for near-square elements.
TriangleMesh revolution_band(const Vec3& origin, const Vec3& axis, double s0, double s1, double r0,
                             double r1, int n_around);

/// Segments around a circle of radius_m so that the chord error stays below 10 % of the
/// smallest particle radius (24 ... 720).
int segments_around(double radius_m, double min_particle_radius_m);

}  // namespace burden::dem::liggghts
