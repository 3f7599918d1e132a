#include "dem/liggghts/liggghts_walls.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cmath>

namespace burden::dem::liggghts {

namespace {

constexpr double kAlignedTolerance = 1e-12;

/// 0, 1, 2 for an axis along ±x, ±y, ±z; -1 otherwise.
int aligned_axis(const Vec3& v) {
  const Vec3 u = v.normalized();
  for (int k = 0; k < 3; ++k)
    if (std::abs(std::abs(u[k]) - 1.0) < kAlignedTolerance) return k;
  return -1;
}

const char* axis_name(int k) { return k == 0 ? "x" : k == 1 ? "y" : "z"; }

std::string vec(const Vec3& v) { return fmt::format("{:.9g} {:.9g} {:.9g}", v.x(), v.y(), v.z()); }

}  // namespace

WallExporter::WallExporter(TypeTable& types, const Box& box, double min_particle_radius_m)
    : types_(types), box_(box), min_radius_m_(min_particle_radius_m) {}

std::string WallExporter::fix_id(const std::string& name) const {
  std::string id = fmt::format("w{}_", walls_);
  for (char c : name) id += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return id;
}

void WallExporter::add_plane(const std::string& name, const PlaneWall& w, int material,
                             const RigidMotion& m) {
  const int k = aligned_axis(w.normal);
  if (k >= 0 && m.is_fixed()) {
    primitives_.push_back({fix_id(name), fmt::format("primitive type {} {}plane {:.9g}",
                                                     types_.wall_type(material), axis_name(k),
                                                     w.point[k])});
    ++walls_;
    return;
  }
  TriangleMesh mesh = plane_in_box(w, box_);
  if (mesh.triangles.empty()) {
    notes_.push_back(fmt::format("wall '{}': the plane misses the simulation box; left out.", name));
    return;
  }
  notes_.push_back(fmt::format("wall '{}': a {} plane, meshed as its polygon inside the box.",
                               name, m.is_fixed() ? "tilted" : "moving"));
  add_mesh(name, std::move(mesh), material, m);
}

void WallExporter::add_cylinder(const std::string& name, const CylinderWall& w, int material,
                                const RigidMotion& m) {
  const Vec3 a = w.axis.normalized();
  const auto [s_lo, s_hi] = box_extent_along(box_, w.axis_point, a);
  const int k = aligned_axis(a);
  if (k >= 0 && m.is_fixed() && w.z_min_m <= s_lo && w.z_max_m >= s_hi) {
    // Unbounded within the box: LIGGGHTS' primitive (two-sided, as burden's 'inside' does not
    // matter while the particles stay on one side).
    const int c1 = k == 0 ? 1 : 0, c2 = k == 2 ? 1 : 2;
    primitives_.push_back({fix_id(name), fmt::format("primitive type {} {}cylinder {:.9g} {:.9g} {:.9g}",
                                                     types_.wall_type(material), axis_name(k),
                                                     w.radius_m, w.axis_point[c1], w.axis_point[c2])});
    ++walls_;
    return;
  }
  const double s0 = std::max(w.z_min_m, s_lo), s1 = std::min(w.z_max_m, s_hi);
  if (!(s1 > s0)) {
    notes_.push_back(fmt::format("wall '{}': the cylinder lies outside the simulation box; left out.", name));
    return;
  }
  const int n = segments_around(w.radius_m, min_radius_m_);
  notes_.push_back(fmt::format(
      "wall '{}': cylinder r = {:g} m meshed ({} segments around, chord error {:.2g} m) over "
      "{:.4g} ... {:.4g} m along its axis (its bounds, clipped to the box).",
      name, w.radius_m, n, w.radius_m * (1.0 - std::cos(kPi / n)), s0, s1));
  add_mesh(name, revolution_band(w.axis_point, a, s0, s1, w.radius_m, w.radius_m, n), material, m);
}

void WallExporter::add_cone(const std::string& name, const ConeWall& w, int material,
                            const RigidMotion& m) {
  const Vec3 a = w.axis.normalized();
  const auto [s_lo, s_hi] = box_extent_along(box_, w.apex, a);
  const double s0 = std::max({w.s_min_m, s_lo, 0.0}), s1 = std::min(w.s_max_m, s_hi);
  if (!(s1 > s0)) {
    notes_.push_back(fmt::format("wall '{}': the cone lies outside the simulation box; left out.", name));
    return;
  }
  const double t = std::tan(w.half_angle_rad);
  const int n = segments_around(s1 * t, min_radius_m_);
  notes_.push_back(fmt::format("wall '{}': cone meshed ({} segments around) over {:.4g} ... {:.4g} m "
                               "from its apex.", name, n, s0, s1));
  add_mesh(name, revolution_band(w.apex, a, s0, s1, s0 * t, s1 * t, n), material, m);
}

void WallExporter::add_mesh(const std::string& name, TriangleMesh world, int material,
                            const RigidMotion& m) {
  const std::string id = fix_id(name);
  ++walls_;
  stl_.push_back({id + ".stl", std::move(world)});
  mesh_ids_.push_back(id);
  mesh_fixes_.push_back(fmt::format("fix {} all mesh/surface file {}.stl type {}", id, id,
                                    types_.wall_type(material)));
  if (m.rpm != 0.0) {
    // LIGGGHTS takes a period; the sense of rotation goes into the axis.
    const Vec3 axis = (m.rpm > 0 ? 1.0 : -1.0) * m.rotation_axis.normalized();
    motion_fixes_.push_back(fmt::format("fix mv_{} all move/mesh mesh {} rotate origin {} axis {} period {:.9g}",
                                        id, id, vec(m.rotation_point_m), vec(axis), 60.0 / std::abs(m.rpm)));
  }
  if (!m.translation_velocity_m_per_s.isZero())
    motion_fixes_.push_back(fmt::format("fix mvt_{} all move/mesh mesh {} linear {}", id, id,
                                        vec(m.translation_velocity_m_per_s)));
}

std::vector<std::string> WallExporter::commands(const std::string& model) const {
  std::vector<std::string> out;
  for (const auto& [id, args] : primitives_)
    out.push_back(fmt::format("fix {} all wall/gran {} {}", id, model, args));
  for (const std::string& f : mesh_fixes_) out.push_back(f);
  if (!mesh_ids_.empty()) {
    std::string ids;
    for (const std::string& id : mesh_ids_) ids += " " + id;
    out.push_back(fmt::format("fix meshwalls all wall/gran {} mesh n_meshes {} meshes{}", model,
                              mesh_ids_.size(), ids));
  }
  // Moving meshes after the wall fix that uses them (LIGGGHTS' own examples' order).
  for (const std::string& f : motion_fixes_) out.push_back(f);
  return out;
}

}  // namespace burden::dem::liggghts
