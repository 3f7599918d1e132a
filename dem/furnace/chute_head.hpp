#pragma once
// The chute head: the closed upper end of a bell-less top's chute around the point where the
// stream from the feeder pipe lands (issue 8, item 4; assumed dimensions: docs/cases.md).
//
// A trough that starts at the pivot's cross-section plane with an open upper end lets part of
// the falling stream pass behind it (the bottom's upper edge lies inside the feeder's
// footprint at working tilts) and lets rebounds out of the end and over the rims (≈ 8 % of
// the rig's feed). Real chutes (Paul Wurth type) are closed behind and around the impact
// point. Modelled, in the chute body frame of furnace_meshes.hpp (flow along -z, the bottom at
// x = -bottom_offset, pivot plane z = 0):
//   - the trough continues head_length_m above the pivot plane (behind the impact point);
//   - a back wall closes that upper end, a plate in the plane z = head_length_m from the
//     bottom up to head_back_wall_height_m: the upper part stays open, because the stream
//     from the feeder comes in from behind that plane at working tilts (a plate reaching the
//     rim would be a roof the stream lands on);
//   - side walls continue the rims head_side_wall_height_m upwards (along the chute normal),
//     from the back wall down to head_side_wall_reach_m below the pivot plane (the impact
//     zone; they stand beside the feeder's footprint, never in it).
// All of it is part of the chute's mesh, so it tilts and rotates with the trough.
#include <string>
#include <vector>

#include "dem/core/types.hpp"
#include "dem/io/toml_access.hpp"
#include "dem/walls/triangle_mesh.hpp"

namespace burden::dem {

struct ChuteHead {
  bool closed = true;               // false: the open-ended trough of before (head = "open")
  double length_m = 0.0;            // trough above the pivot's cross-section plane
  double back_wall_height_m = 0.0;  // end plate, from the bottom up (0: none)
  double side_wall_height_m = 0.0;  // above the rims (0: none)
  double side_wall_reach_m = 0.0;   // below the pivot plane, along the chute
};

/// The [furnace.chute] keys of the head (for reject_unknown_keys).
const std::vector<std::string>& chute_head_keys();

/// Reads `head` and its dimensions; the defaults scale with the trough's depth (the radius, or
/// the side-wall height of a rectangular chute): 0.75, 0.6, 0.75 and 3 depths, which are the
/// rig's values (docs/cases.md). Throws InputError naming the key on an impossible value.
ChuteHead read_chute_head(const toml::table& t, const TomlContext& c, double depth_m,
                          double chute_length_m);

/// Chute mesh with its head, pivot at the origin (the frame of furnace_meshes.hpp).
/// `profile` is the trough's cross-section (rim to rim, semicircular_profile or
/// rectangular_profile, at z = 0), `bottom_x_m` the x of its bottom; rows along the chute are
/// spaced about length_m / segments_along.
TriangleMesh chute_mesh_with_head(const std::vector<Vec3>& profile, double bottom_x_m,
                                  double length_m, int segments_along, const ChuteHead& head);

}  // namespace burden::dem
