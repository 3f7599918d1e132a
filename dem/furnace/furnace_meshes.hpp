#pragma once
// Triangle meshes of the charging equipment: the chute trough (semicircular or rectangular),
// the feeder pipe and the throat (open cylinders).
//
// Orientation convention (the one TriangleMesh::finalize and the walls use): triangles are
// counter-clockwise seen from the side their right-hand-rule normal points to, and every
// normal here points INTO the flow region (into the trough, towards a pipe's axis). Vertices
// are shared between neighbouring triangles (the meshes are welded by construction), so the
// only boundary edges are the open ends and the upper rims.
//
// Chute body frame (pivot at the origin, tilt 0): the chute points straight down, flow
// direction d = -z; the chute normal (bottom -> free surface) is n = +x; lateral = n x d = +y.
// The chute bottom centreline is the line x = -bottom_offset_m, y = 0, z in [-length_m, 0]:
// the trough hangs below its pivot by bottom_offset_m.
#include <vector>

#include "dem/core/types.hpp"
#include "dem/walls/triangle_mesh.hpp"

namespace burden::dem {

/// Cross-section profiles of the troughs in the plane z = 0, rim to rim (y = -half width
/// first), ordered so that extruding them along -z gives normals into the trough.
std::vector<Vec3> semicircular_profile(double radius_m, double bottom_offset_m, int n_around);
std::vector<Vec3> rectangular_profile(double width_m, double side_wall_height_m,
                                      double bottom_offset_m, int n_width, int n_wall);

/// Extrudes a polyline profile along `step` (its length is the extrusion length) in m_along
/// segments; the normal of each strip is step × (profile tangent). A closed profile reuses its
/// first column as the last (welded seam).
TriangleMesh extrude_profile(const std::vector<Vec3>& profile, bool closed, const Vec3& step,
                             int m_along);

/// Appends `part` to `mesh` (vertices copied; coincident ones are welded by finalize()).
void append_mesh(TriangleMesh& mesh, const TriangleMesh& part);

/// Half-cylinder trough of radius_m: axis x = radius - bottom_offset, y = 0; the profile runs
/// from the rim at y = -radius through the bottom to the rim at y = +radius in n_around
/// segments, and along the chute in m_along segments.
TriangleMesh semicircular_trough_mesh(double radius_m, double length_m, double bottom_offset_m,
                                      int n_around, int m_along);

/// Flat bottom of width_m with two side walls of side_wall_height_m (segments: n_width across
/// the bottom, n_wall up each wall, m_along along the chute).
TriangleMesh rectangular_trough_mesh(double width_m, double side_wall_height_m, double length_m,
                                     double bottom_offset_m, int n_width, int n_wall,
                                     int m_along);

/// Open cylinder (no end caps) around the line base + s·axis, s in [0, length_m], normals
/// pointing inwards (towards the axis). n_around segments around, m_along along.
TriangleMesh open_cylinder_mesh(const Vec3& base_centre, const Vec3& axis, double radius_m,
                                double length_m, int n_around, int m_along);

}  // namespace burden::dem
