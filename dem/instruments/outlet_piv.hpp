#pragma once
// Virtual PIV at the chute outlet (section A–A of the report's Fig. 10, Table 3).
//
// The camera sits at the furnace wall at azimuth gate.centre_rad and films the stream while
// the chute passes beside it (frames outside the azimuth gate are ignored). PIV sees only the
// stream surface that faces the camera, so the measured "discharge velocity" is the mean
// velocity of the particles in that surface layer, not of the whole stream (VALIDATION.md A).
//
// Camera side: inside section A–A (the plane spanned by lateral and chute_normal) the camera
// looks at the stream from the direction
//     s = cos(view_angle_rad) · chute_normal + sin(view_angle_rad) · lateral.
// view_angle_rad = 0 (default): the camera sees the free surface (the top of the chute flow),
// which is the report's "flow surface (camera side)"; π/2: the camera is on the +lateral side
// (the side of increasing azimuth, see ChuteFrame), −π/2 the other side; π: the chute bottom.
//
// Two velocities (VALIDATION.md A, "open readings"): the component along the chute,
// v · flow_direction, and the speed in the image plane of a pinhole camera fixed in the
// furnace at camera_position_m with optical axis camera_view_direction. For a particle at x
// with velocity v (furnace frame, so it holds the chute's circumferential speed), X = x − C:
//     v_image = v − (v·d) X / (X·d)
// the image motion scaled to metres at the particle's depth X·d (zero for motion along the
// line of sight, v − (v·d) d on the optical axis). Particles behind the camera are not imaged.
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dem/core/state_stream.hpp"
#include "dem/instruments/outlet_window.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem {

struct OutletPIVSettings {
  std::string name = "outletPIV";
  OutletWindow window;               // the slab around the outlet plane
  AzimuthGate gate;                  // camera azimuth ± window
  double view_angle_rad = 0.0;       // camera side, see above
  double surface_bin_width_m = 0.0;  // image bin across the stream; 0: largest diameter in slab
  double surface_depth_m = 0.0;      // surface-layer depth; 0: largest diameter in slab
  std::size_t min_particles = 1;     // frames with fewer particles in the slab are skipped
  Vec3 camera_position_m = Vec3::Zero();      // fixed in the furnace frame [m]
  Vec3 camera_view_direction = Vec3::Zero();  // optical axis; zero: no image-plane speed
};

/// Speed in the image plane of a pinhole camera at C looking along unit d (see above) of a
/// particle at x moving at v; NaN when the particle is not in front of the camera.
double image_plane_speed(const Vec3& x, const Vec3& v, const Vec3& C, const Vec3& d);

/// One accepted frame.
struct PIVFrame {
  double time_s = 0.0;
  double azimuth_rad = 0.0;
  std::size_t slab_count = 0;
  std::size_t surface_count = 0;
  double surface_velocity_m_per_s = 0.0;  // number mean of v·flow_direction, surface layer
  double surface_speed_m_per_s = 0.0;     // number mean of |v|, surface layer
  double mean_velocity_m_per_s = 0.0;     // mass-weighted mean of v·flow_direction, whole slab
  double mean_speed_m_per_s = 0.0;        // mass-weighted mean of |v|, whole slab
  double slab_mass_kg = 0.0;
  double surface_image_speed_m_per_s = 0.0;  // number mean of |v_image|, surface layer
  double mean_image_speed_m_per_s = 0.0;     // mass-weighted mean of |v_image|, whole slab
};

/// Averages over accepted frames, each frame weighing the same ("the mean velocity of
/// multiple images at the A–A line"). NaN when no frame was accepted.
struct PIVResults {
  std::size_t frames = 0;
  std::size_t frames_outside_gate = 0;
  std::size_t frames_too_few_particles = 0;
  double surface_velocity_m_per_s = 0.0;
  double surface_velocity_std_m_per_s = 0.0;  // scatter between frames
  double surface_speed_m_per_s = 0.0;
  double mean_velocity_m_per_s = 0.0;
  double mean_speed_m_per_s = 0.0;
  double surface_image_speed_m_per_s = 0.0;  // NaN without a camera
  double mean_image_speed_m_per_s = 0.0;
};

class OutletPIV {
 public:
  explicit OutletPIV(OutletPIVSettings settings);

  /// Takes one frame at time t. Returns true when the frame was accepted (inside the gate
  /// and enough particles in the slab).
  bool sample(const ParticleStore& particles, double t_s, const ChuteFrame& frame);

  const std::vector<PIVFrame>& frames() const { return frames_; }
  PIVResults results() const;
  /// {surface_velocity_m_per_s, surface_velocity_std_m_per_s, surface_speed_m_per_s,
  ///  mean_velocity_m_per_s, mean_speed_m_per_s, surface_image_speed_m_per_s,
  ///  mean_image_speed_m_per_s, camera_position_m, camera_view_direction, frames}
  nlohmann::json summary() const;
  /// Writes frames.csv under postProcessing/burden/<name>/<first sample time>/.
  void write_csv(const std::filesystem::path& case_root) const;
  const OutletPIVSettings& settings() const { return settings_; }

  /// Everything sampled so far (checkpoints: a restarted run writes the same CSVs).
  void save_state(StateWriter& w) const;
  void load_state(StateReader& r);

 private:
  OutletPIVSettings settings_;
  std::vector<PIVFrame> frames_;
  std::size_t outside_gate_ = 0;
  std::size_t too_few_ = 0;
  bool started_ = false;
  double start_time_s_ = 0.0;
};

}  // namespace burden::dem
