#pragma once
// Geometry of a bell-less furnace top: the feeder pipe below the parallel hopper, the rotating
// chute and the throat wall, read from the case file's [furnace] table and validated there.
//
// World frame: z up along the furnace axis, origin on the axis. At azimuth 0 the chute's
// vertical plane is the x-z plane and its pivot sits at (pivot_radial_offset_m, 0,
// pivot_height_m). The chute body frame used by the wall motion coincides with the world frame
// at tilt 0, azimuth 0 (see chute_kinematics.hpp); the trough profile is described in
// furnace_meshes.hpp.
#include <string>

#include "dem/core/types.hpp"
#include "dem/furnace/chute_head.hpp"
#include "dem/io/toml_access.hpp"
#include "dem/walls/triangle_mesh.hpp"
#include "dem/walls/wall_set.hpp"

namespace burden::dem {

enum class ChuteCrossSection { Semicircular, Rectangular };

/// The vertical pipe (on the furnace axis) that feeds the chute from the parallel hopper.
struct FeederPipeGeometry {
  double inner_diameter_m = 0.0;
  double outlet_height_above_pivot_m = 0.0;  // lower end of the pipe, above the chute pivot
  double length_m = 0.0;                     // from the outlet upwards
  std::string material;                      // wall material name (materials table)
};

struct ChuteGeometry {
  double length_m = 0.0;  // from the pivot's cross-section plane to the tip, along the chute
  ChuteCrossSection cross_section = ChuteCrossSection::Semicircular;
  double radius_m = 0.0;            // semicircular
  double width_m = 0.0;             // rectangular: bottom width
  double side_wall_height_m = 0.0;  // rectangular
  double pivot_height_m = 0.0;      // z of the tilt axis
  double pivot_radial_offset_m = 0.0;  // distance of the tilt axis from the furnace axis
  double bottom_offset_m = 0.0;     // the chute bottom hangs this far below its pivot
  double tilt_min_deg = 0.0;        // mechanical tilt range, from the vertical
  double tilt_max_deg = 70.0;
  std::string liner_material;       // wall material of the liner (its friction_wall is μ)
  int segments_around = 24;         // mesh resolution across the cross-section
  int segments_along = 24;          // mesh resolution along the chute
  ChuteHead head;                   // closed upper end around the impact point (chute_head.hpp)
  /// Depth of the trough from its bottom to the rims (the radius, or the side-wall height).
  double depth_m() const {
    return cross_section == ChuteCrossSection::Semicircular ? radius_m : side_wall_height_m;
  }
};

/// The throat: a vertical cylinder around the furnace axis between z_min_m and z_max_m.
struct ThroatGeometry {
  double radius_m = 0.0;
  double z_min_m = 0.0;
  double z_max_m = 0.0;
  std::string material;
};

struct FurnaceGeometry {
  FeederPipeGeometry feeder;
  ChuteGeometry chute;
  ThroatGeometry throat;
  double stock_line_height_m = 0.0;  // z of the burden surface (where particles land)
  std::string source_file;           // for error messages after reading
  std::string table_path = "furnace";

  /// Reads and validates `furnace` (the [furnace] table; c.path is its dotted path). Throws
  /// InputError naming the file and the key on a missing, mistyped or impossible value.
  static FurnaceGeometry from_toml(const toml::table& furnace, const TomlContext& c);
  /// Reads the [furnace] table of a case file.
  static FurnaceGeometry from_file(const std::string& path);

  /// Refuses (InputError naming the key and the fix) a particle that cannot pass through the
  /// feeder pipe or does not fit into the chute's cross-section.
  void check_particle_fits(double max_diameter_m) const;
  /// Refuses a tilt outside the chute's range, a tilt at which the chute would hit the throat
  /// wall, or one whose tip would lie below the stock line. `key` names where the tilt came from.
  void check_tilt(double tilt_deg, const TomlContext& c, const std::string& key) const;

  Vec3 pivot_position() const;  // at azimuth 0
  /// Width of the chute across its cross-section (2 radius or the bottom width) [m].
  double chute_inner_width_m() const;

  /// Chute trough with its head in the chute body frame (tilt 0, azimuth 0, pivot at
  /// pivot_position()).
  TriangleMesh chute_mesh() const;
  /// Feeder pipe in world coordinates (it does not move).
  TriangleMesh feeder_mesh(int n_around = 24, int m_along = 8) const;
  /// Throat as a meshed cylinder (for STL export and pictures) and as the analytic wall the
  /// simulation uses.
  TriangleMesh throat_mesh(int n_around = 96, int m_along = 8) const;
  CylinderWall throat_wall() const;

  /// World position of a chute body point when the chute stands at tilt_deg, azimuth 0.
  Vec3 body_point_at_tilt(const Vec3& body, double tilt_deg) const;
  /// Highest world z a chute body point reaches at any tilt of the chute's range.
  double highest_z_in_tilt_range(const Vec3& body) const;

 private:
  void validate(const TomlContext& c) const;
  TomlContext chute_context() const { return {source_file, table_path + ".chute"}; }
  TomlContext feeder_context() const { return {source_file, table_path + ".feeder"}; }
};

}  // namespace burden::dem
