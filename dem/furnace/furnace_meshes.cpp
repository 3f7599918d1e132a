#include "dem/furnace/furnace_meshes.hpp"

#include <cassert>
#include <cmath>
#include <vector>

namespace burden::dem {

// Triangle (P(k,j), P(k,j+1), P(k+1,j)) has the normal step × tangent, where the tangent runs
// from profile point k to k+1; callers order their profiles so that this is the flow side.
TriangleMesh extrude_profile(const std::vector<Vec3>& profile, bool closed, const Vec3& step,
                             int m_along) {
  assert(profile.size() >= 2 && m_along >= 1);
  const int columns = static_cast<int>(profile.size());
  const int rows = m_along + 1;
  TriangleMesh mesh;
  mesh.vertices.reserve(static_cast<std::size_t>(columns) * rows);
  for (int k = 0; k < columns; ++k)
    for (int j = 0; j < rows; ++j)
      mesh.vertices.push_back(profile[k] + (static_cast<double>(j) / m_along) * step);
  auto index = [&](int k, int j) { return (k % columns) * rows + j; };
  const int segments = closed ? columns : columns - 1;
  mesh.triangles.reserve(2 * static_cast<std::size_t>(segments) * m_along);
  for (int k = 0; k < segments; ++k)
    for (int j = 0; j < m_along; ++j) {
      mesh.triangles.push_back({index(k, j), index(k, j + 1), index(k + 1, j)});
      mesh.triangles.push_back({index(k + 1, j), index(k, j + 1), index(k + 1, j + 1)});
    }
  return mesh;
}

void append_mesh(TriangleMesh& mesh, const TriangleMesh& part) {
  const int base = static_cast<int>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), part.vertices.begin(), part.vertices.end());
  for (const auto& t : part.triangles)
    mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

namespace {

// Orthonormal pair (u, w) perpendicular to the unit vector a with u × w = a.
void perpendicular_basis(const Vec3& a, Vec3& u, Vec3& w) {
  const Vec3 helper = std::abs(a.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  u = a.cross(helper).normalized();
  w = a.cross(u);
}

}  // namespace

std::vector<Vec3> semicircular_profile(double radius_m, double bottom_offset_m, int n_around) {
  assert(radius_m > 0.0 && n_around >= 1);
  // Centre of curvature at x = radius - offset; the angle ψ runs from -π/2 (rim at
  // y = -radius) through 0 (bottom, x = -offset) to +π/2. With the extrusion along -z the
  // normal (-z) × tangent points towards the centre of curvature.
  const double axis_x = radius_m - bottom_offset_m;
  std::vector<Vec3> profile;
  profile.reserve(n_around + 1);
  for (int k = 0; k <= n_around; ++k) {
    const double psi = -0.5 * kPi + kPi * static_cast<double>(k) / n_around;
    profile.emplace_back(axis_x - radius_m * std::cos(psi), radius_m * std::sin(psi), 0.0);
  }
  return profile;
}

std::vector<Vec3> rectangular_profile(double width_m, double side_wall_height_m,
                                      double bottom_offset_m, int n_width, int n_wall) {
  assert(width_m > 0.0 && side_wall_height_m > 0.0 && n_width >= 1 && n_wall >= 1);
  const double x_bottom = -bottom_offset_m;
  const double x_rim = x_bottom + side_wall_height_m;
  const double half = 0.5 * width_m;
  // Down the wall at y = -half, across the bottom, up the wall at y = +half: the corners are
  // single profile points, so the bottom and the walls share their corner edges.
  std::vector<Vec3> profile;
  for (int k = 0; k < n_wall; ++k)
    profile.emplace_back(x_rim - side_wall_height_m * k / n_wall, -half, 0.0);
  for (int k = 0; k < n_width; ++k)
    profile.emplace_back(x_bottom, -half + width_m * k / n_width, 0.0);
  for (int k = 0; k <= n_wall; ++k)
    profile.emplace_back(x_bottom + side_wall_height_m * k / n_wall, half, 0.0);
  return profile;
}

TriangleMesh semicircular_trough_mesh(double radius_m, double length_m, double bottom_offset_m,
                                      int n_around, int m_along) {
  assert(length_m > 0.0);
  return extrude_profile(semicircular_profile(radius_m, bottom_offset_m, n_around), false,
                         Vec3(0.0, 0.0, -length_m), m_along);
}

TriangleMesh rectangular_trough_mesh(double width_m, double side_wall_height_m, double length_m,
                                     double bottom_offset_m, int n_width, int n_wall,
                                     int m_along) {
  return extrude_profile(
      rectangular_profile(width_m, side_wall_height_m, bottom_offset_m, n_width, n_wall), false,
      Vec3(0.0, 0.0, -length_m), m_along);
}

TriangleMesh open_cylinder_mesh(const Vec3& base_centre, const Vec3& axis, double radius_m,
                                double length_m, int n_around, int m_along) {
  assert(radius_m > 0.0 && length_m > 0.0 && n_around >= 3 && axis.norm() > 0.0);
  const Vec3 a = axis.normalized();
  Vec3 u, w;
  perpendicular_basis(a, u, w);
  // Profile anticlockwise about a: the tangent is e_φ and a × e_φ = -e_r (inwards).
  std::vector<Vec3> profile;
  profile.reserve(n_around);
  for (int k = 0; k < n_around; ++k) {
    const double phi = 2.0 * kPi * static_cast<double>(k) / n_around;
    profile.push_back(base_centre + radius_m * (std::cos(phi) * u + std::sin(phi) * w));
  }
  return extrude_profile(profile, true, length_m * a, m_along);
}

}  // namespace burden::dem
