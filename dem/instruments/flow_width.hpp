#pragma once
// Width of the stream at the chute outlet (the report's 191 mm at 51.1°, section 5.1).
//
// Definition (what a camera user measures on an image): inside the outlet slab, take the
// coordinate of every particle centre along the image axis across the stream,
//     w = −sin(view_angle_rad) · chute_normal + cos(view_angle_rad) · lateral
// (view_angle_rad = 0, the default: w is the lateral direction, camera looking at the free
// surface; the same convention as OutletPIV). Discard the straggler_fraction outermost
// particles on each side (by count: an image shows particles, not mass): the edges are the
// count-weighted percentiles f and 1 − f of w (mass_percentiles with unit weights). The width
// is the distance between these edge centres plus one mean particle diameter of the slab
// (so it spans particle surfaces, not centres). One value per accepted frame; the result is
// the mean over frames.
//
// For a uniform stream of width W and particle diameter d the expected value is
// (1 − 2f)(W − d) + d, i.e. 2f (W − d) short of W (2 % for the default f = 1 %).
//
// Second reading, reported beside it: the width along the section's LONG AXIS. The same slab's
// centres, in the outlet section (lateral, normal), have a principal axis (the eigenvector of
// the larger eigenvalue of their covariance, by count; taken again over the centres inside the
// straggler-trimmed range along it and across it, so that a few bounced particles do not tilt
// it); the same straggler-trimmed extent plus one mean diameter is taken along it. For a
// stream lying on the trough's bottom the two agree; for one pressed up a side wall (the
// report's Fig. 9) the long axis runs from the bottom up the wall, the stream's extent as a
// camera sees it when the particles come towards it. No camera position is needed.
// docs/instruments.md says which one the validation compares.
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dem/core/state_stream.hpp"
#include "dem/instruments/outlet_window.hpp"
#include "dem/particles/particle_store.hpp"

namespace burden::dem {

struct FlowWidthSettings {
  std::string name = "flowWidth";
  OutletWindow window;
  AzimuthGate gate;
  double view_angle_rad = 0.0;       // image axis, see above
  double straggler_fraction = 0.01;  // discarded on each side, in [0, 0.5)
  std::size_t min_particles = 10;    // frames with fewer particles in the slab are skipped
};

struct FlowWidthFrame {
  double time_s = 0.0;
  double azimuth_rad = 0.0;
  std::size_t count = 0;
  double edge_low_m = 0.0;   // centre coordinate of the low edge along w
  double edge_high_m = 0.0;  // centre coordinate of the high edge along w
  double mean_diameter_m = 0.0;
  double width_m = 0.0;
  // The long axis: its angle in the section from the lateral axis towards the chute normal,
  // in (−π/2, π/2], and the trimmed edges and width along it.
  double long_axis_angle_rad = 0.0;
  double long_edge_low_m = 0.0;
  double long_edge_high_m = 0.0;
  double long_width_m = 0.0;
};

struct FlowWidthResults {
  std::size_t frames = 0;
  double width_m = 0.0;      // mean over frames (NaN without frames)
  double width_std_m = 0.0;  // scatter between frames
  // The long axis (see above): mean width and angle over the frames that have one (a run
  // restarted from a checkpoint of format 4 has none for its frames before the restart).
  std::size_t long_axis_frames = 0;
  double long_width_m = 0.0;
  double long_width_std_m = 0.0;
  double long_axis_angle_deg = 0.0;
};

class FlowWidth {
 public:
  explicit FlowWidth(FlowWidthSettings settings);
  bool sample(const ParticleStore& particles, double t_s, const ChuteFrame& frame);
  const std::vector<FlowWidthFrame>& frames() const { return frames_; }
  FlowWidthResults results() const;
  /// {flow_width_m, flow_width_std_m, frames, flow_width_long_axis_m,
  ///  flow_width_long_axis_std_m, flow_width_long_axis_angle_deg, long_axis_frames}
  nlohmann::json summary() const;
  void write_csv(const std::filesystem::path& case_root) const;  // frames.csv

  /// Everything sampled so far (checkpoints: a restarted run writes the same CSVs).
  void save_state(StateWriter& w) const;
  void load_state(StateReader& r);

 private:
  FlowWidthSettings settings_;
  std::vector<FlowWidthFrame> frames_;
  bool started_ = false;
  double start_time_s_ = 0.0;
};

}  // namespace burden::dem
