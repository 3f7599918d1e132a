#pragma once
// Walls as LIGGGHTS commands: axis-aligned fixed planes and cylinders as `fix wall/gran ...
// primitive`, everything else (tilted planes, bounded or tilted cylinders, cones, STL meshes,
// anything that moves) as STL files read by `fix mesh/surface` and one `fix wall/gran ... mesh`
// over all of them; rigid rotation and translation as `fix move/mesh`.
#include <string>
#include <utility>
#include <vector>

#include "dem/liggghts/liggghts_meshes.hpp"
#include "dem/liggghts/liggghts_types.hpp"

namespace burden::dem::liggghts {

/// A wall's prescribed motion as LIGGGHTS can express it: rotation at rpm about the line
/// through rotation_point_m along rotation_axis (sign by the right-hand rule), then a constant
/// translation.
struct RigidMotion {
  double rpm = 0.0;
  Vec3 rotation_axis = Vec3::UnitZ();
  Vec3 rotation_point_m = Vec3::Zero();
  Vec3 translation_velocity_m_per_s = Vec3::Zero();
  bool is_fixed() const { return rpm == 0.0 && translation_velocity_m_per_s.isZero(); }
};

struct StlFile {
  std::string name;  // file name inside the deck's folder
  TriangleMesh mesh;
};

class WallExporter {
 public:
  /// Box: the simulation box (meshes are clipped to it); min_particle_radius_m sets the
  /// resolution of meshed cylinders and cones.
  WallExporter(TypeTable& types, const Box& box, double min_particle_radius_m);

  void add_plane(const std::string& name, const PlaneWall& w, int material, const RigidMotion& m);
  void add_cylinder(const std::string& name, const CylinderWall& w, int material,
                    const RigidMotion& m);
  void add_cone(const std::string& name, const ConeWall& w, int material, const RigidMotion& m);
  /// `world` is the mesh at t = 0 in world coordinates.
  void add_mesh(const std::string& name, TriangleMesh world, int material, const RigidMotion& m);

  /// The deck's wall section for the contact arguments `model` ("model hertz tangential ...").
  std::vector<std::string> commands(const std::string& model) const;
  const std::vector<StlFile>& stl_files() const { return stl_; }
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  std::string fix_id(const std::string& name) const;
  TypeTable& types_;
  Box box_;
  double min_radius_m_;
  std::vector<std::pair<std::string, std::string>> primitives_;  // (fix id, "primitive ...")
  std::vector<std::string> mesh_fixes_, mesh_ids_, motion_fixes_;
  std::vector<StlFile> stl_;
  std::vector<std::string> notes_;
  int walls_ = 0;
};

}  // namespace burden::dem::liggghts
