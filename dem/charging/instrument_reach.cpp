#include "dem/charging/instrument_reach.hpp"

#include <algorithm>
#include <cmath>

namespace burden::dem {

namespace {

/// The world position of outlet coordinates (along, lateral, normal) in `f`.
Vec3 world(const ChuteFrame& f, double along, double lateral, double normal) {
  return f.outlet_centre + along * f.flow_direction + lateral * f.lateral + normal * f.chute_normal;
}

double distance_to_segment(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double len2 = d.squaredNorm();
  const double s = len2 > 0 ? std::clamp((x - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (x - (a + s * d)).norm();
}

}  // namespace

InstrumentReach::InstrumentReach(const ChargingSettings& s, const std::vector<MeteringRod>& rods,
                                 const ChuteKinematics& kinematics, double t_s,
                                 double interval_s, double max_speed, double max_radius,
                                 double gravity)
    : frame_(kinematics.frame(t_s)), windows_{s.piv.window, s.flow_width.window, s.mass_flow.window} {
  // The windows' corners: how far they travel over a sample interval, either way (the chute
  // turns, and the charging matrix may step its tilt).
  const ChuteFrame before = kinematics.frame(t_s - interval_s);
  const ChuteFrame after = kinematics.frame(t_s + interval_s);
  double window_travel = 0.0;
  for (const OutletWindow& w : windows_)
    for (const double along : {-w.half_thickness_m, w.half_thickness_m})
      for (const double lateral : {-w.lateral_half_width_m, w.lateral_half_width_m})
        for (const double normal : {w.normal_min_m, w.normal_max_m}) {
          const Vec3 now = world(frame_, along, lateral, normal);
          window_travel = std::max({window_travel, (world(before, along, lateral, normal) - now).norm(),
                                    (world(after, along, lateral, normal) - now).norm()});
        }
  const double travel = 2.0 * (max_speed + gravity * interval_s) * interval_s;
  margin_ = travel + window_travel + max_radius;
  for (const MeteringRod& r : rods)
    rods_.push_back({r.settings().wall_end_m, r.tip(), 0.5 * r.settings().rod_diameter_m});
  if (!s.trajectory.planes.empty()) {
    below_plane_ = true;
    double shallowest = s.trajectory.planes.front().depth_below_tip_m;
    for (const TrajectoryPlane& p : s.trajectory.planes)
      shallowest = std::min(shallowest, p.depth_below_tip_m);
    z_top_ = s.trajectory.tip_z_m - shallowest;
  }
}

bool InstrumentReach::operator()(const Vec3& x) const {
  if (below_plane_ && x.z() <= z_top_ + margin_) return true;
  const OutletCoords c = to_outlet_coords(frame_, x);
  for (const OutletWindow& w : windows_)
    if (std::abs(c.along) <= w.half_thickness_m + margin_ &&
        std::abs(c.lateral) <= w.lateral_half_width_m + margin_ &&
        c.normal >= w.normal_min_m - margin_ && c.normal <= w.normal_max_m + margin_)
      return true;
  for (const Segment& r : rods_)
    if (distance_to_segment(x, r.a, r.b) <= r.reach + margin_) return true;
  return false;
}

}  // namespace burden::dem
