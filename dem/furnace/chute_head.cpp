#include "dem/furnace/chute_head.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>

#include "dem/furnace/furnace_meshes.hpp"

namespace burden::dem {

namespace {

// Default head, in trough depths (docs/cases.md, "chute head"): at the rig (R = 0.135 m)
// 0.10 m of trough behind the pivot plane, a 0.08 m back plate, 0.10 m side walls reaching
// 0.40 m down the chute (past the far edge of the stream's landing at 41.2°).
constexpr double kDefaultLengthDepths = 0.75;
constexpr double kDefaultBackWallDepths = 0.6;
constexpr double kDefaultSideWallDepths = 0.75;
constexpr double kDefaultReachDepths = 3.0;

int rows_for(double extent_m, double spacing_m) {
  return std::max(1, static_cast<int>(std::lround(extent_m / spacing_m)));
}

// The profile with the side walls continued `height` upwards (+x) at both ends; `step` is
// about the spacing of the wall's profile points.
std::vector<Vec3> with_side_walls(const std::vector<Vec3>& profile, double height, double step) {
  if (!(height > 0.0)) return profile;
  const int n = rows_for(height, step);
  std::vector<Vec3> out;
  const Vec3 first = profile.front(), last = profile.back();
  for (int k = n; k >= 1; --k) out.push_back(first + Vec3(height * k / n, 0.0, 0.0));
  out.insert(out.end(), profile.begin(), profile.end());
  for (int k = 1; k <= n; ++k) out.push_back(last + Vec3(height * k / n, 0.0, 0.0));
  return out;
}

// The part of the (convex, U-shaped) profile at x <= x_cut, closed by the chord x = x_cut, as
// a triangle fan in its plane, normals along `normal`.
TriangleMesh end_plate(const std::vector<Vec3>& profile, double x_cut, const Vec3& normal) {
  std::vector<Vec3> polygon;
  for (std::size_t k = 0; k < profile.size(); ++k) {
    const Vec3& a = profile[k];
    if (a.x() <= x_cut) polygon.push_back(a);
    if (k + 1 == profile.size()) break;
    const Vec3& b = profile[k + 1];
    if ((a.x() - x_cut) * (b.x() - x_cut) < 0.0)
      polygon.push_back(a + (x_cut - a.x()) / (b.x() - a.x()) * (b - a));
  }
  TriangleMesh plate;
  if (polygon.size() < 3) return plate;
  Vec3 centre = Vec3::Zero();
  for (const Vec3& v : polygon) centre += v;
  plate.vertices.push_back(centre / static_cast<double>(polygon.size()));
  plate.vertices.insert(plate.vertices.end(), polygon.begin(), polygon.end());
  const int n = static_cast<int>(polygon.size());
  for (int k = 1; k <= n; ++k) {
    std::array<int, 3> t{0, k, k % n + 1};  // the last one closes the chord
    const Vec3 nk =
        (plate.vertices[t[1]] - plate.vertices[0]).cross(plate.vertices[t[2]] - plate.vertices[0]);
    if (nk.dot(normal) < 0.0) std::swap(t[1], t[2]);
    plate.triangles.push_back(t);
  }
  return plate;
}

}  // namespace

const std::vector<std::string>& chute_head_keys() {
  static const std::vector<std::string> keys{"head", "head_length_m", "head_back_wall_height_m",
                                             "head_side_wall_height_m", "head_side_wall_reach_m"};
  return keys;
}

ChuteHead read_chute_head(const toml::table& t, const TomlContext& c, double depth_m,
                          double chute_length_m) {
  ChuteHead h;
  h.closed = get_choice(t, "head", "closed", {"closed", "open"}, c) == "closed";
  if (!h.closed) {
    // The dimensions of a head that is not there are a mistake, not something to ignore.
    for (const std::string& key : chute_head_keys())
      if (key != "head" && t.contains(key))
        throw_input_error(c, key,
                          "no head dimensions for head = \"open\" (drop the key or set "
                          "head = \"closed\")",
                          "the key is set");
    return h;
  }
  const double inf = std::numeric_limits<double>::infinity();
  h.length_m = get_double_in(t, "head_length_m", kDefaultLengthDepths * depth_m, 0.0, inf, c);
  h.side_wall_height_m =
      get_double_in(t, "head_side_wall_height_m", kDefaultSideWallDepths * depth_m, 0.0, inf, c);
  // The plate spans the trough and the side walls above it, no more.
  h.back_wall_height_m =
      get_double_in(t, "head_back_wall_height_m", kDefaultBackWallDepths * depth_m, 0.0,
                    depth_m + h.side_wall_height_m, c);
  // Up to the whole chute (side walls to the tip: a U-shaped chute).
  h.side_wall_reach_m = get_double_in(t, "head_side_wall_reach_m",
                                      std::min(kDefaultReachDepths * depth_m, chute_length_m), 0.0,
                                      chute_length_m, c);
  return h;
}

TriangleMesh chute_mesh_with_head(const std::vector<Vec3>& profile, double bottom_x_m,
                                  double length_m, int segments_along, const ChuteHead& head) {
  assert(profile.size() >= 2 && length_m >= head.side_wall_reach_m && segments_along >= 1);
  const double spacing = length_m / segments_along;
  const double profile_step = (profile[1] - profile[0]).norm();
  const std::vector<Vec3> hooded = with_side_walls(profile, head.side_wall_height_m, profile_step);
  // Head: the hooded profile from the back wall (z = head length) down to the side walls' end.
  const double top = head.length_m, split = -head.side_wall_reach_m;
  TriangleMesh mesh;
  if (top - split > 0.0) {
    std::vector<Vec3> at_top = hooded;
    for (Vec3& v : at_top) v.z() = top;
    append_mesh(mesh, extrude_profile(at_top, false, Vec3(0.0, 0.0, split - top),
                                      rows_for(top - split, spacing)));
  }
  if (length_m + split > 0.0) {  // the plain trough below the side walls, if any is left
    std::vector<Vec3> at_split = profile;
    for (Vec3& v : at_split) v.z() = split;
    append_mesh(mesh, extrude_profile(at_split, false, Vec3(0.0, 0.0, -length_m - split),
                                      rows_for(length_m + split, spacing)));
  }
  if (head.back_wall_height_m > 0.0) {
    std::vector<Vec3> rim = hooded;
    for (Vec3& v : rim) v.z() = top;
    // The plate faces down the chute (-z), into the flow region.
    append_mesh(mesh, end_plate(rim, bottom_x_m + head.back_wall_height_m, -Vec3::UnitZ()));
  }
  mesh.finalize();  // weld the parts' shared edges (one contact across a seam, not two)
  return mesh;
}

}  // namespace burden::dem
