#include "dem/instruments/instruments_summary.hpp"

namespace burden::dem {

nlohmann::json outlet_summary(const OutletPIV* piv, const FlowWidth* width,
                              const OutletMassFlow* mass_flow) {
  nlohmann::json out = nlohmann::json::object();
  if (piv) {
    const PIVResults r = piv->results();
    out["surface_velocity_m_per_s"] = r.surface_velocity_m_per_s;
    out["surface_velocity_std_m_per_s"] = r.surface_velocity_std_m_per_s;
    out["mean_velocity_m_per_s"] = r.mean_velocity_m_per_s;
    // The same surface layer and slab, speed in the camera's image plane (docs/instruments.md).
    out["surface_image_speed_m_per_s"] = r.surface_image_speed_m_per_s;
    out["mean_image_speed_m_per_s"] = r.mean_image_speed_m_per_s;
    const Vec3& C = piv->settings().camera_position_m;
    const Vec3& d = piv->settings().camera_view_direction;
    out["piv_camera_position_m"] = {C.x(), C.y(), C.z()};
    out["piv_camera_view_direction"] = {d.x(), d.y(), d.z()};
    out["piv_frames"] = r.frames;
  }
  if (width) {
    const FlowWidthResults r = width->results();
    out["flow_width_m"] = r.width_m;
    out["flow_width_frames"] = r.frames;
    // The section's long axis, the second reading (docs/instruments.md, FlowWidth).
    out["flow_width_long_axis_m"] = r.long_width_m;
    out["flow_width_long_axis_angle_deg"] = r.long_axis_angle_deg;
  }
  if (mass_flow) out["mass_flow_kg_per_s"] = mass_flow->results().mean_mass_flow_kg_per_s;
  return out;
}

nlohmann::json rods_summary(const std::vector<MeteringRod>& rods) {
  nlohmann::json out = nlohmann::json::array();
  for (const MeteringRod& rod : rods) out.push_back(rod.summary());
  return out;
}

}  // namespace burden::dem
