// WallSet: adding walls, moving them, and the displacement bound (candidate lists live in
// wall_candidates.cpp, contacts in wall_touches.cpp).
#include "dem/walls/wall_set.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "dem/walls/wall_set_impl.hpp"

namespace burden::dem {

namespace {

// Unit-vector inputs are normalised; anything shorter than this is a user error.
constexpr double kMinDirectionNorm = 1e-12;

Vec3 unit(const Vec3& v, const std::string& wall, const char* what) {
  const double n = v.norm();
  if (!(n > kMinDirectionNorm) || !v.allFinite())
    throw InputError(fmt::format("wall '{}': expected a non-zero {}, found ({}, {}, {})", wall,
                                 what, v.x(), v.y(), v.z()));
  return v / n;
}

// A template so the private WallSet::Impl need not be named here.
template <class WallSetImpl>
int append(WallSetImpl& s, WallData w) {
  place_wall(w, s.time_s);
  w.pose_at_build = w.pose;
  s.walls.push_back(std::move(w));
  s.built = false;
  return static_cast<int>(s.walls.size()) - 1;
}

}  // namespace

void place_wall(WallData& w, double t_s) {
  if (w.world_valid && w.motion.is_fixed()) return;
  w.pose = w.motion.pose(t_s);
  const Mat3& R = w.pose.R;
  const Vec3& T = w.pose.T;
  switch (w.kind) {
    case WallKind::Plane:
      w.plane_world = {R * w.plane.point + T, R * w.plane.normal};
      break;
    case WallKind::Cylinder:
      w.cylinder_world = w.cylinder;
      w.cylinder_world.axis_point = R * w.cylinder.axis_point + T;
      w.cylinder_world.axis = R * w.cylinder.axis;
      break;
    case WallKind::Cone:
      w.cone_world = w.cone;
      w.cone_world.apex = R * w.cone.apex + T;
      w.cone_world.axis = R * w.cone.axis;
      break;
    case WallKind::Mesh:
      if (w.world_mesh.vertices.size() != w.body_mesh.vertices.size()) {
        w.world_mesh = w.body_mesh.transformed(R, T);
      } else {
        for (std::size_t v = 0; v < w.body_mesh.vertices.size(); ++v)
          w.world_mesh.vertices[v] = R * w.body_mesh.vertices[v] + T;
        for (std::size_t f = 0; f < w.body_mesh.normals.size(); ++f)
          w.world_mesh.normals[f] = R * w.body_mesh.normals[f];
      }
      break;
  }
  w.world_valid = true;
}

WallSet::Impl& WallSet::impl() {
  if (!impl_) impl_ = std::make_shared<Impl>();
  return *impl_;
}

const WallSet::Impl& WallSet::impl() const {
  static const Impl empty;
  return impl_ ? *impl_ : empty;
}

int WallSet::add_plane(const PlaneWall& w, int material, WallMotion motion, std::string name) {
  WallData d;
  d.kind = WallKind::Plane;
  d.plane = {w.point, unit(w.normal, name, "normal")};
  d.material = material;
  d.motion = std::move(motion);
  d.name = std::move(name);
  return append(impl(), std::move(d));
}

int WallSet::add_cylinder(const CylinderWall& w, int material, WallMotion motion,
                          std::string name) {
  if (!(w.radius_m > 0.0) || !(w.z_max_m > w.z_min_m))
    throw InputError(fmt::format("cylinder wall '{}': expected radius > 0 and z_max > z_min, "
                                 "found radius {} m, z range [{}, {}] m",
                                 name, w.radius_m, w.z_min_m, w.z_max_m));
  WallData d;
  d.kind = WallKind::Cylinder;
  d.cylinder = w;
  d.cylinder.axis = unit(w.axis, name, "axis");
  d.material = material;
  d.motion = std::move(motion);
  d.name = std::move(name);
  return append(impl(), std::move(d));
}

int WallSet::add_cone(const ConeWall& w, int material, WallMotion motion, std::string name) {
  if (!(w.half_angle_rad > 0.0 && w.half_angle_rad < kPi / 2) ||
      !(w.s_min_m >= 0.0 && w.s_max_m > w.s_min_m))
    throw InputError(fmt::format("cone wall '{}': expected 0 < half angle < pi/2 and "
                                 "0 <= s_min < s_max, found half angle {} rad, s range [{}, {}] m",
                                 name, w.half_angle_rad, w.s_min_m, w.s_max_m));
  WallData d;
  d.kind = WallKind::Cone;
  d.cone = w;
  d.cone.axis = unit(w.axis, name, "axis");
  d.material = material;
  d.motion = std::move(motion);
  d.name = std::move(name);
  return append(impl(), std::move(d));
}

int WallSet::add_mesh(TriangleMesh mesh, int material, WallMotion motion, std::string name) {
  if (mesh.normals.size() != mesh.triangles.size() ||
      mesh.edge_neighbour.size() != mesh.triangles.size())
    mesh.finalize();
  if (mesh.triangles.empty())
    throw InputError(fmt::format("mesh wall '{}': expected at least one non-degenerate "
                                 "triangle, found none", name));
  WallData d;
  d.kind = WallKind::Mesh;
  Eigen::AlignedBox3d box;
  for (const Vec3& v : mesh.vertices) box.extend(v);
  d.reach_centre = box.center();
  for (const Vec3& v : mesh.vertices)
    d.reach_radius_m = std::max(d.reach_radius_m, (v - d.reach_centre).norm());
  d.body_mesh = std::move(mesh);
  d.material = material;
  d.motion = std::move(motion);
  d.name = std::move(name);
  return append(impl(), std::move(d));
}

std::size_t WallSet::size() const { return impl().walls.size(); }

const std::string& WallSet::name(int wall) const { return impl().walls.at(wall).name; }

void WallSet::update(double t_s) {
  Impl& s = impl();
  s.time_s = t_s;
  for (WallData& w : s.walls) place_wall(w, t_s);
}

const Pose& WallSet::pose(int wall) const { return impl().walls.at(wall).pose; }

const TriangleMesh* WallSet::world_mesh(int wall) const {
  const WallData& w = impl().walls.at(wall);
  return w.kind == WallKind::Mesh ? &w.world_mesh : nullptr;
}

// A body point b moves by (R1 - R0) b + (T1 - T0) since the build. Around the reach centre c
// this is at most |(R1 - R0) c + ΔT| + ||R1 - R0|| |b - c|, and ||R1 - R0|| = 2 sin(θ/2) for the
// rotation angle θ of R1 R0^T, which is 2 |q.vec| of its unit quaternion (robust for small θ).
double WallSet::max_displacement_since_build() const {
  double worst = 0.0;
  for (const WallData& w : impl().walls) {
    if (w.motion.is_fixed()) continue;
    const Pose& now = w.pose;
    const Pose& then = w.pose_at_build;
    const Eigen::Quaterniond q(Mat3(now.R * then.R.transpose()));
    const double rotation_norm = 2.0 * q.normalized().vec().norm();
    const Vec3 centre_moved = (now.R - then.R) * w.reach_centre + (now.T - then.T);
    worst = std::max(worst, centre_moved.norm() + rotation_norm * w.reach_radius_m);
  }
  return worst;
}

std::size_t WallSet::bytes() const {
  const Impl& s = impl();
  std::size_t b = sizeof(Impl) + s.offsets.capacity() * sizeof(Index) +
                  s.candidates.capacity() * sizeof(WallCandidate) +
                  s.row_id.capacity() * sizeof(ParticleId);
  for (const WallData& w : s.walls)
    for (const TriangleMesh* m : {&w.body_mesh, &w.world_mesh})
      b += m->vertices.capacity() * sizeof(Vec3) + m->normals.capacity() * sizeof(Vec3) +
           m->triangles.capacity() * sizeof(std::array<int, 3>) +
           m->edge_neighbour.capacity() * sizeof(std::array<int, 3>);
  for (const TriangleGrid& g : s.grids)
    b += g.start.capacity() * sizeof(Index) + g.tris.capacity() * sizeof(std::uint32_t);
  return b + s.walls.capacity() * sizeof(WallData);
}

}  // namespace burden::dem
