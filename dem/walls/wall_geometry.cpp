#include "dem/walls/wall_geometry.hpp"

#include <algorithm>
#include <cmath>

namespace burden::dem {

namespace {

// A unit vector perpendicular to the unit vector u (for a point exactly on an axis).
Vec3 any_perpendicular(const Vec3& u) {
  const Vec3 trial = std::abs(u.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return (trial - trial.dot(u) * u).normalized();
}

// Rim contact: the surface ends at `rim`; it acts as a two-sided edge.
SurfacePoint rim_point(const Vec3& rim, const Vec3& x, const Vec3& fallback_normal) {
  const Vec3 d = x - rim;
  const double dist = d.norm();
  return {rim, dist > 0.0 ? Vec3(d / dist) : fallback_normal, dist};
}

}  // namespace

// Voronoi-region walk of Ericson, "Real-Time Collision Detection", sec. 5.1.5.
TrianglePoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                        const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, TriangleFeature::Vertex, 0};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, TriangleFeature::Vertex, 1};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
    return {a + (d1 / (d1 - d3)) * ab, TriangleFeature::Edge, 0};
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, TriangleFeature::Vertex, 2};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
    return {a + (d2 / (d2 - d6)) * ac, TriangleFeature::Edge, 2};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {b + w * (c - b), TriangleFeature::Edge, 1};
  }
  // Inside the face: project onto the plane (exact to round-off, unlike the barycentric sum).
  const Vec3 n = ab.cross(ac).normalized();
  return {p - n.dot(ap) * n, TriangleFeature::Face, 0};
}

double distance_to_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return (p - closest_point_on_triangle(p, a, b, c).point).norm();
}

SurfacePoint closest_on_cylinder(const CylinderWall& w, const Vec3& x) {
  const Vec3 rel = x - w.axis_point;
  const double s = w.axis.dot(rel);
  const Vec3 radial = rel - s * w.axis;
  const double rho = radial.norm();
  const Vec3 out = rho > 0.0 ? Vec3(radial / rho) : any_perpendicular(w.axis);
  const double s_on = std::clamp(s, w.z_min_m, w.z_max_m);
  const Vec3 surface = w.axis_point + s_on * w.axis + w.radius_m * out;
  if (s_on != s) return rim_point(surface, x, s > s_on ? w.axis : Vec3(-w.axis));
  if (w.inside) return {surface, -out, w.radius_m - rho};
  return {surface, out, rho - w.radius_m};
}

SurfacePoint closest_on_cone(const ConeWall& w, const Vec3& x) {
  const Vec3 rel = x - w.apex;
  const double s = w.axis.dot(rel);
  const Vec3 radial = rel - s * w.axis;
  const double rho = radial.norm();
  const Vec3 out_dir = rho > 0.0 ? Vec3(radial / rho) : any_perpendicular(w.axis);
  const double cos_a = std::cos(w.half_angle_rad), sin_a = std::sin(w.half_angle_rad);
  // In the half-plane (s, rho) through x the surface is the generator t (cos a, sin a).
  const Vec3 generator = cos_a * w.axis + sin_a * out_dir;
  const Vec3 outward = -sin_a * w.axis + cos_a * out_dir;
  const double t = s * cos_a + rho * sin_a;
  const double t_on = std::clamp(t, w.s_min_m / cos_a, w.s_max_m / cos_a);
  const Vec3 surface = w.apex + t_on * generator;
  if (t_on != t) return rim_point(surface, x, t > t_on ? generator : Vec3(-generator));
  const double d_out = rho * cos_a - s * sin_a;
  if (w.inside) return {surface, -outward, -d_out};
  return {surface, outward, d_out};
}

}  // namespace burden::dem
