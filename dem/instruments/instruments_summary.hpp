#pragma once
// The instruments' pieces of a run's summary.json.
#include <nlohmann/json.hpp>
#include <vector>

#include "dem/instruments/flow_width.hpp"
#include "dem/instruments/metering_rod.hpp"
#include "dem/instruments/outlet_mass_flow.hpp"
#include "dem/instruments/outlet_piv.hpp"

namespace burden::dem {

/// The "outlet" object: {surface_velocity_m_per_s, surface_velocity_std_m_per_s,
/// mean_velocity_m_per_s (along the chute), surface_image_speed_m_per_s,
/// mean_image_speed_m_per_s (in the camera's image plane), piv_camera_position_m,
/// piv_camera_view_direction, piv_frames, flow_width_m, flow_width_frames, mass_flow_kg_per_s}.
/// Keys of an instrument that is absent (nullptr) are left out.
nlohmann::json outlet_summary(const OutletPIV* piv, const FlowWidth* width,
                              const OutletMassFlow* mass_flow);

/// The "rods" list: one {name, band_m: [p2.275, p50, p97.725], impacts, mass_kg,
/// insertion_angle_deg} per rod.
nlohmann::json rods_summary(const std::vector<MeteringRod>& rods);

}  // namespace burden::dem
