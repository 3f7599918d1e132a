// Virtual instruments (dem/instruments) against synthetic streams with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "dem/instruments/chute_frame.hpp"
#include "dem/instruments/flow_width.hpp"
#include "dem/instruments/instruments_summary.hpp"
#include "dem/instruments/landing_distribution.hpp"
#include "dem/instruments/metering_rod.hpp"
#include "dem/instruments/outlet_mass_flow.hpp"
#include "dem/instruments/outlet_piv.hpp"
#include "dem/instruments/percentiles.hpp"
#include "dem/instruments/trajectory_band.hpp"

using namespace burden::dem;

namespace {

constexpr double kSinterDensity = 3300.0;
constexpr double kGravity = 9.81;

ParticleId add(ParticleStore& s, const Vec3& x, const Vec3& v, double r,
               double rho = kSinterDensity) {
  NewParticle p;
  p.position = x;
  p.velocity = v;
  p.radius_m = r;
  p.density_kg_per_m3 = rho;
  return s.add(p);
}

double deg(double a) { return a * kPi / 180.0; }

/// A chute at tilt 51.1° from the vertical pointing outwards at azimuth `az`.
ChuteFrame tilted_frame(double az) {
  const double tilt = deg(51.1);
  const Vec3 er(std::cos(az), std::sin(az), 0.0);
  const Vec3 flow = std::sin(tilt) * er - std::cos(tilt) * Vec3::UnitZ();
  const Vec3 normal = std::cos(tilt) * er + std::sin(tilt) * Vec3::UnitZ();
  return ChuteFrame::make(Vec3(1.2 * er.x(), 1.2 * er.y(), 6.0), flow, normal, az);
}

Vec3 at(const ChuteFrame& f, double along, double lateral, double normal) {
  return f.outlet_centre + along * f.flow_direction + lateral * f.lateral + normal * f.chute_normal;
}

// --- designed stream for the PIV tests -----------------------------------------------------
constexpr double kD = 0.01;          // particle diameter [m]
constexpr double kPitch = 1.2 * kD;  // lattice spacing, > one diameter: layers are distinct
constexpr int kLayers = 5;           // k = 0 (chute bottom) .. 4 (free surface)
constexpr int kHalfColumns = 3;      // j = -3 .. 3 across the chute
double profile(int k, int j) { return 2.0 + 0.25 * k + 0.05 * j; }  // along-flow velocity
double layer_density(int k) { return 2000.0 + 500.0 * k; }
constexpr double kLateralVelocity = 0.3;
constexpr double kLateralOffset = 0.3 * kD;  // keeps columns away from image-bin edges

/// Lattice stream in the slab (three planes along the flow) plus decoys outside the window
/// moving at 100 m/s. Velocities are scaled by `scale`.
ParticleStore designed_stream(const ChuteFrame& f, double scale = 1.0) {
  ParticleStore s;
  for (double along : {-kD, 0.0, kD})
    for (int k = 0; k < kLayers; ++k)
      for (int j = -kHalfColumns; j <= kHalfColumns; ++j)
        add(s, at(f, along, kLateralOffset + j * kPitch, 0.5 * kD + k * kPitch),
            scale * (profile(k, j) * f.flow_direction + kLateralVelocity * f.lateral), 0.5 * kD,
            layer_density(k));
  add(s, at(f, 4 * kD, 0.0, 0.5 * kD), 100.0 * f.flow_direction, 0.5 * kD);  // past the slab
  add(s, at(f, 0.0, 0.5, 0.5 * kD), 100.0 * f.flow_direction, 0.5 * kD);     // beside window
  return s;
}

OutletWindow piv_window() { return {1.5 * kD, 0.2, -0.05, 0.2}; }

OutletPIVSettings piv_settings(double view_angle_rad) {
  OutletPIVSettings s;
  s.window = piv_window();
  s.view_angle_rad = view_angle_rad;
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------- percentiles
TEST(InstrumentPercentiles, EqualMassesFollowTheMidpointRule) {
  // Records at c = 0.125, 0.375, 0.625, 0.875; input deliberately unsorted.
  const auto p = mass_percentiles({3, 1, 4, 2}, {1, 1, 1, 1}, {0.0, 0.125, 0.25, 0.5, 0.8, 1.0});
  const std::vector<double> expected = {1.0, 1.0, 1.5, 2.5, 3.7, 4.0};
  for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_NEAR(p[k], expected[k], 1e-12) << k;
}

TEST(InstrumentPercentiles, WeightedAndDegenerateCases) {
  // values {0, 10}, masses {1, 3}: c = 1/8 and 5/8.
  const auto p = mass_percentiles({10, 0}, {3, 1}, {0.1, 0.5, 0.7});
  EXPECT_DOUBLE_EQ(p[0], 0.0);
  EXPECT_NEAR(p[1], 7.5, 1e-12);
  EXPECT_DOUBLE_EQ(p[2], 10.0);
  // Zero-mass records are ignored; one record gives its value everywhere.
  const auto q = mass_percentiles({5, 100}, {2, 0}, {0.0, 0.5, 1.0});
  for (double x : q) EXPECT_DOUBLE_EQ(x, 5.0);
  EXPECT_TRUE(std::isnan(mass_percentiles({}, {}, {0.5})[0]));
  EXPECT_THROW(mass_percentiles({1, 2}, {1}, {0.5}), std::invalid_argument);
  EXPECT_THROW(mass_percentiles({1}, {-1}, {0.5}), std::invalid_argument);
  EXPECT_THROW(mass_percentiles({1}, {1}, {1.5}), std::invalid_argument);
}

TEST(InstrumentPercentiles, LargeUniformSetMatchesClosedForm) {
  // Values k = 0..N-1 of equal mass: the p-percentile is p N - 1/2 (type-5 quantile).
  const int n = 1000;
  std::vector<double> v, m;
  for (int k = n - 1; k >= 0; --k) {
    v.push_back(k);
    m.push_back(2.5);
  }
  const auto band = mass_band(v, m);
  EXPECT_NEAR(band[0], kBandLowerFraction * n - 0.5, 1e-9);
  EXPECT_NEAR(band[1], 0.5 * n - 0.5, 1e-9);
  EXPECT_NEAR(band[2], kBandUpperFraction * n - 0.5, 1e-9);
}

// ---------------------------------------------------------------------------- chute frame
TEST(InstrumentChuteFrame, MakeGivesRightHandedFrameAndWrapsAngles) {
  const ChuteFrame f = tilted_frame(0.0);
  EXPECT_TRUE(f.is_orthonormal());
  EXPECT_NEAR((f.lateral - Vec3::UnitY()).norm(), 0.0, 1e-12);  // direction of increasing φ
  EXPECT_NEAR(wrap_angle_rad(deg(355) - deg(5)), deg(-10), 1e-12);
  EXPECT_NEAR(wrap_angle_rad(deg(5) - deg(355)), deg(10), 1e-12);
}

// ---------------------------------------------------------------------------- outlet PIV
TEST(InstrumentPIV, SurfaceLayerAndSlabMeanOfDesignedProfile) {
  const ChuteFrame f = tilted_frame(deg(20));
  const ParticleStore s = designed_stream(f);
  OutletPIV piv(piv_settings(0.0));
  ASSERT_TRUE(piv.sample(s, 0.5, f));
  const PIVFrame& fr = piv.frames().at(0);
  EXPECT_EQ(fr.slab_count, 3u * kLayers * (2 * kHalfColumns + 1));
  EXPECT_EQ(fr.surface_count, 3u * (2 * kHalfColumns + 1));  // the top layer only
  // Top layer k = 4: mean over symmetric j of 2 + 0.25·4 + 0.05 j = 3.
  EXPECT_NEAR(fr.surface_velocity_m_per_s, 3.0, 1e-12);
  EXPECT_NEAR(fr.surface_speed_m_per_s, std::hypot(3.0, kLateralVelocity), 1e-3);
  // Mass-weighted slab mean: Σ ρ_k v_k / Σ ρ_k (equal volumes; j terms cancel).
  double srv = 0, sr = 0;
  for (int k = 0; k < kLayers; ++k) {
    srv += layer_density(k) * profile(k, 0);
    sr += layer_density(k);
  }
  EXPECT_NEAR(fr.mean_velocity_m_per_s, srv / sr, 1e-12) << srv / sr;
  EXPECT_NEAR(piv.results().surface_velocity_m_per_s, 3.0, 1e-12);
  EXPECT_GT(fr.surface_velocity_m_per_s, fr.mean_velocity_m_per_s + 0.4);
}

TEST(InstrumentPIV, CameraSideFollowsViewAngle) {
  const ChuteFrame f = tilted_frame(deg(-40));
  const ParticleStore s = designed_stream(f);
  // Chute bottom (π): layer 0; +lateral side (π/2): column j = +3, all layers; −lateral side.
  const double mean_layers = 2.0 + 0.25 * 0.5 * (kLayers - 1);
  const std::vector<std::pair<double, double>> cases = {
      {kPi, 2.0},
      {0.5 * kPi, mean_layers + 0.05 * kHalfColumns},
      {-0.5 * kPi, mean_layers - 0.05 * kHalfColumns}};
  for (const auto& [angle, expected] : cases) {
    OutletPIV piv(piv_settings(angle));
    ASSERT_TRUE(piv.sample(s, 0.0, f));
    EXPECT_NEAR(piv.frames()[0].surface_velocity_m_per_s, expected, 1e-12) << angle;
  }
}

TEST(InstrumentPIV, AzimuthGateCountsOnlyFramesBesideTheCamera) {
  OutletPIVSettings set = piv_settings(0.0);
  set.gate = {deg(355), deg(10)};
  OutletPIV piv(set);
  // (chute azimuth, velocity scale): 350° and 3° (across 0°) are inside ±10° of 355°.
  const std::vector<std::pair<double, double>> frames = {
      {deg(350), 1.0}, {deg(3), 2.0}, {deg(30), 100.0}, {deg(180), 100.0}, {deg(-25), 100.0}};
  double t = 0.0;
  for (const auto& [az, scale] : frames) {
    const ChuteFrame f = tilted_frame(az);
    piv.sample(designed_stream(f, scale), t, f);
    t += 0.001;
  }
  const PIVResults r = piv.results();
  EXPECT_EQ(r.frames, 2u);
  EXPECT_EQ(r.frames_outside_gate, 3u);
  EXPECT_NEAR(r.surface_velocity_m_per_s, 0.5 * (3.0 + 6.0), 1e-12);
  EXPECT_NEAR(r.surface_velocity_std_m_per_s, std::sqrt(4.5), 1e-12);
}

TEST(InstrumentPIV, ImagePlaneSpeedOfSingleParticles) {
  // Camera at the origin looking along +x (issue 8, item 5: what PIV measures).
  const Vec3 C = Vec3::Zero(), d = Vec3::UnitX();
  EXPECT_NEAR(image_plane_speed({2, 0, 0}, {3, 4, 0}, C, d), 4.0, 1e-12);    // v − (v·d) d
  EXPECT_NEAR(image_plane_speed({2, 1, 0}, {-4, -2, 0}, C, d), 0.0, 1e-12);  // towards C
  EXPECT_NEAR(image_plane_speed({2, 1, 0}, {0, 0, 1.5}, C, d), 1.5, 1e-12);  // in the plane
  // Off the axis, receding along x: the image drifts towards the centre, −(v·d) X/(X·d).
  EXPECT_NEAR(image_plane_speed({2, 1, 0}, {1, 0, 0}, C, d), 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(image_plane_speed({-1, 0, 0}, {0, 1, 0}, C, d)));  // behind
}

TEST(InstrumentPIV, ImagePlaneSpeedHoldsTheLateralSpeedTheAlongChuteValueLeavesOut) {
  const ChuteFrame f = tilted_frame(deg(20));
  const ParticleStore s = designed_stream(f);
  OutletPIVSettings set = piv_settings(0.0);
  set.camera_position_m = f.outlet_centre + 2.0 * f.chute_normal;  // facing the free surface
  set.camera_view_direction = -3.0 * f.chute_normal;               // made unit by the PIV
  OutletPIV piv(set);
  ASSERT_TRUE(piv.sample(s, 0.0, f));
  const PIVFrame& fr = piv.frames().at(0);
  // Every velocity lies in the free-surface plane (v·d = 0): v_image = v for every particle.
  double surface = 0.0, slab = 0.0, mass = 0.0;
  for (int j = -kHalfColumns; j <= kHalfColumns; ++j) {
    surface += std::hypot(profile(kLayers - 1, j), kLateralVelocity) / (2 * kHalfColumns + 1);
    for (int k = 0; k < kLayers; ++k) {
      slab += layer_density(k) * std::hypot(profile(k, j), kLateralVelocity);
      mass += layer_density(k);
    }
  }
  EXPECT_NEAR(fr.surface_image_speed_m_per_s, surface, 1e-12);
  EXPECT_NEAR(fr.mean_image_speed_m_per_s, slab / mass, 1e-12);
  EXPECT_NEAR(fr.surface_velocity_m_per_s, 3.0, 1e-12);  // along the chute: unchanged
  EXPECT_GT(piv.results().surface_image_speed_m_per_s, 3.0 + 0.01);
  EXPECT_NEAR(piv.summary()["camera_view_direction"][2].get<double>(), -f.chute_normal.z(), 1e-12);
}

TEST(InstrumentPIV, StreamComingStraightAtTheCameraHasNoImageSpeed) {
  const ChuteFrame f = tilted_frame(deg(-60));
  const Vec3 C = f.outlet_centre + 3.0 * f.flow_direction;  // downstream, in the stream's path
  ParticleStore s;
  for (int k = 0; k < kLayers; ++k)
    for (int j = -kHalfColumns; j <= kHalfColumns; ++j) {
      const Vec3 x = at(f, 0.0, kLateralOffset + j * kPitch, 0.5 * kD + k * kPitch);
      add(s, x, 3.0 * (C - x).normalized(), 0.5 * kD);
    }
  OutletPIVSettings set = piv_settings(0.0);
  set.camera_position_m = C;
  set.camera_view_direction = -f.flow_direction;
  OutletPIV piv(set);
  ASSERT_TRUE(piv.sample(s, 0.0, f));
  EXPECT_NEAR(piv.results().surface_image_speed_m_per_s, 0.0, 1e-12);
  EXPECT_NEAR(piv.results().mean_image_speed_m_per_s, 0.0, 1e-12);
  EXPECT_GT(piv.results().surface_velocity_m_per_s, 2.9);
}

// ---------------------------------------------------------------------------- flow width
TEST(InstrumentFlowWidth, UniformStreamOfKnownWidthAndHeight) {
  // N = 20000 centres uniform over a W × H section; f = 1 % stragglers each side.
  // Definition's expectation: (1 − 2f)(W − d) + d; standard error of each edge ≈ 1.3e-4 m.
  const double W = 0.2, H = 0.06, d = 0.01, f_strag = 0.01;
  const int n = 20000;
  const ChuteFrame f = tilted_frame(deg(75));
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> lat(-0.5 * W + 0.5 * d, 0.5 * W - 0.5 * d);
  std::uniform_real_distribution<double> nor(0.5 * d, H - 0.5 * d);
  std::uniform_real_distribution<double> along(-1.5 * d, 1.5 * d);
  FlowWidthSettings set;
  set.window = {1.5 * d, 0.5, -0.1, 0.3};
  set.straggler_fraction = f_strag;
  FlowWidthSettings height_set = set;
  height_set.view_angle_rad = 0.5 * kPi;  // camera beside the chute: the stream's height
  FlowWidth width(set), height(height_set);
  for (int frame = 0; frame < 3; ++frame) {
    ParticleStore s;
    for (int i = 0; i < n; ++i)
      add(s, at(f, along(rng), lat(rng), nor(rng)), f.flow_direction, 0.5 * d);
    for (int i = 0; i < 20; ++i)  // stragglers far out, fewer than 1 %
      add(s, at(f, 0.0, 0.45, 0.25), f.flow_direction, 0.5 * d);
    ASSERT_TRUE(width.sample(s, frame * 0.001, f));
    ASSERT_TRUE(height.sample(s, frame * 0.001, f));
  }
  const double tol_m = 1e-3;
  EXPECT_NEAR(width.results().width_m, (1 - 2 * f_strag) * (W - d) + d, tol_m);
  EXPECT_NEAR(width.results().width_m, W, 0.025 * W);
  EXPECT_NEAR(height.results().width_m, (1 - 2 * f_strag) * (H - d) + d, tol_m);
  EXPECT_EQ(width.results().frames, 3u);
  // A stream lying on the bottom: its long axis is the lateral one, and the two readings agree
  // (the stragglers sit off the axis, at 1 % they tilt it by well under a degree).
  EXPECT_NEAR(width.results().long_axis_angle_deg, 0.0, 1.0);
  EXPECT_NEAR(width.results().long_width_m, width.results().width_m, tol_m);
  EXPECT_EQ(width.results().long_axis_frames, 3u);
}

TEST(InstrumentFlowWidth, StreamPressedUpTheSideWallHasItsLongAxisAlongTheWall) {
  // Centres uniform over an L × T band whose long side leans phi = −47° from the lateral axis
  // (towards the bottom: a stream lying on the trailing wall, as in the report's Fig. 9). The
  // long-axis width is then (1 − 2f)(L − d) + d as for a stream on the bottom; the lateral one
  // only sees the band's projection, about L cos(phi) + T sin|phi|.
  const double L = 0.19, T = 0.03, d = 0.01, f_strag = 0.01, phi = deg(-47.0);
  const int n = 20000;
  const ChuteFrame f = tilted_frame(deg(60));
  std::mt19937 rng(777);
  std::uniform_real_distribution<double> along_band(-0.5 * (L - d), 0.5 * (L - d));
  std::uniform_real_distribution<double> across_band(-0.5 * (T - d), 0.5 * (T - d));
  std::uniform_real_distribution<double> along(-1.5 * d, 1.5 * d);
  FlowWidthSettings set;
  set.window = {1.5 * d, 0.5, -0.3, 0.3};
  set.straggler_fraction = f_strag;
  FlowWidth width(set);
  for (int frame = 0; frame < 2; ++frame) {
    ParticleStore s;
    for (int i = 0; i < n; ++i) {
      const double a = along_band(rng), b = across_band(rng);
      const double lateral = a * std::cos(phi) - b * std::sin(phi);
      const double normal = 0.1 + a * std::sin(phi) + b * std::cos(phi);
      add(s, at(f, along(rng), lateral, normal), f.flow_direction, 0.5 * d);
    }
    ASSERT_TRUE(width.sample(s, frame * 0.001, f));
  }
  const FlowWidthResults r = width.results();
  EXPECT_NEAR(r.long_axis_angle_deg, -47.0, 0.5);
  EXPECT_NEAR(r.long_width_m, (1 - 2 * f_strag) * (L - d) + d, 1e-3);
  EXPECT_LT(r.width_m, L * std::cos(phi) + T * std::sin(std::abs(phi)) + 1e-3);
  EXPECT_GT(r.long_width_m - r.width_m, 0.04);
}

TEST(InstrumentFlowWidth, FramesOfAFormat4CheckpointHaveNoLongAxis) {
  // A checkpoint of format 4 holds frames without the long axis (its layout written out here).
  struct FrameV4 {
    double time_s, azimuth_rad;
    std::size_t count;
    double edge_low_m, edge_high_m, mean_diameter_m, width_m;
  };
  StateWriter w;
  w.array(std::vector<FrameV4>{{0.1, 0.0, 50, -0.07, 0.06, 0.01, 0.14}});
  w.pod(static_cast<std::uint8_t>(1));
  w.pod(0.05);
  const std::string bytes = w.release();
  FlowWidthSettings set;
  set.window = {0.015, 0.5, -0.1, 0.3};
  FlowWidth width(set);
  StateReader r(bytes, "test");
  r.set_format_version(4);
  width.load_state(r);
  r.finish();
  EXPECT_DOUBLE_EQ(width.results().width_m, 0.14);
  EXPECT_EQ(width.results().long_axis_frames, 0u);
  EXPECT_TRUE(std::isnan(width.results().long_width_m));
  // Today's layout goes round, the (NaN) long axis included.
  FlowWidth again(set);
  StateWriter w5;
  width.save_state(w5);
  const std::string bytes5 = w5.release();
  StateReader r5(bytes5, "test");
  again.load_state(r5);
  r5.finish();
  EXPECT_EQ(again.frames().size(), 1u);
  EXPECT_DOUBLE_EQ(again.frames()[0].width_m, 0.14);
  EXPECT_TRUE(std::isnan(again.frames()[0].long_width_m));
}

// ---------------------------------------------------------------------------- mass flow
TEST(InstrumentMassFlow, KnownRateIsExactToOneParticle) {
  // A column of particles spaced ds along the flow moving at u: rate = m u / ds.
  const double ds = 0.013, u = 3.1, r = 0.005, dt = 1e-3, t_end = 1.0;
  const ChuteFrame f = tilted_frame(deg(130));
  ParticleStore s;
  const int n = 400;
  for (int k = 0; k < n; ++k) add(s, at(f, -0.004 - k * ds, 0.01, 0.02), u * f.flow_direction, r);
  for (int k = 0; k < 50; ++k)  // a second column outside the section: never counted
    add(s, at(f, -k * ds, 2.0, 0.02), u * f.flow_direction, r);
  OutletMassFlowSettings set;
  set.window = {0.0, 0.3, -0.05, 0.3};
  set.bin_width_s = 0.1;
  OutletMassFlow flow(set);
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int step = 0; step <= steps; ++step) {
    if (step > 0)
      for (std::size_t i = 0; i < s.size(); ++i) s.x[i] += dt * s.v[i];
    flow.sample(s, step * dt, f);
  }
  const double m = s.mass[0];
  const OutletMassFlowResults res = flow.results();
  // Brute force: particle k crosses when -0.004 - k ds + u t_end >= 0.
  std::size_t expected = 0;
  for (int k = 0; k < n; ++k) expected += (-0.004 - k * ds + u * t_end >= 0.0) ? 1 : 0;
  EXPECT_EQ(res.forward_count, expected);
  EXPECT_EQ(res.backward_count, 0u);
  EXPECT_LE(std::abs(res.forward_mass_kg - m * u / ds * t_end), m);
  ASSERT_EQ(res.bins.size(), 11u);  // [0, 0.1) ... [1.0, 1.1)
  for (std::size_t b = 0; b + 1 < res.bins.size(); ++b)
    EXPECT_LE(std::abs(res.bins[b].net_mass_kg() - m * u / ds * set.bin_width_s), m) << b;
  EXPECT_NEAR(res.mean_mass_flow_kg_per_s, m * u / ds, m / t_end);
}

TEST(InstrumentMassFlow, BackwardCrossingIsSubtracted) {
  const ChuteFrame f = tilted_frame(0.0);
  ParticleStore s;
  add(s, at(f, -0.01, 0.0, 0.02), Vec3::Zero(), 0.005);
  OutletMassFlowSettings set;
  set.window = {0.0, 0.3, -0.05, 0.3};
  OutletMassFlow flow(set);
  for (double along : {-0.01, 0.01, -0.01, 0.01}) {
    s.x[0] = at(f, along, 0.0, 0.02);
    flow.sample(s, 0.0, f);
  }
  const OutletMassFlowResults r = flow.results();
  EXPECT_EQ(r.forward_count, 2u);
  EXPECT_EQ(r.backward_count, 1u);
  EXPECT_NEAR(r.forward_mass_kg - r.backward_mass_kg, s.mass[0], 1e-15);
}

// ---------------------------------------------------------------------------- metering rod
namespace {
constexpr double kWallRadius = 2.0;
constexpr double kRodZ = 3.0;

MeteringRodSettings rod_settings(double angle_deg) {
  MeteringRodSettings s;
  s.name = "rod" + std::to_string(static_cast<int>(angle_deg)) + "deg";
  s.wall_end_m = Vec3(kWallRadius, 0.0, kRodZ);  // azimuth 0: the rod points along −x
  s.azimuth_rad = 0.0;
  s.insertion_angle_deg = angle_deg;
  s.length_m = 1.0;
  s.rod_diameter_m = 0.03;
  s.bin_width_m = 0.1;
  return s;
}

/// Drops particles vertically through the horizontal rod at distances `h` from the wall,
/// in one sample interval (from 0.5 m above to 0.5 m below the rod).
void drop_through(MeteringRod& rod, const std::vector<double>& h, const std::vector<double>& r) {
  ParticleStore s;
  for (std::size_t i = 0; i < h.size(); ++i)
    add(s, Vec3(kWallRadius - h[i], 0.0, kRodZ + 0.5), Vec3(0, 0, -5), r[i]);
  rod.sample(s, 0.0);
  for (auto& x : s.x) x.z() -= 1.0;
  rod.sample(s, 0.2);
}
}  // namespace

TEST(InstrumentRod, DeterministicBandIsExact) {
  MeteringRod rod(rod_settings(0.0));
  // Radii 5 mm and 10 mm: masses 1, 1, 1, 8 (times m0). c = 1/22, 3/22, 5/22, 14/22.
  drop_through(rod, {0.15, 0.25, 0.35, 0.45}, {0.005, 0.005, 0.005, 0.01});
  const MeteringRodResults r = rod.results();
  ASSERT_EQ(r.impacts, 4u);
  EXPECT_DOUBLE_EQ(r.band_m[0], 0.15);
  EXPECT_NEAR(r.band_m[1], 0.35 + (0.5 - 5.0 / 22) / (9.0 / 22) * 0.1, 1e-12);
  EXPECT_DOUBLE_EQ(r.band_m[2], 0.45);
  ASSERT_EQ(r.histogram.size(), 10u);
  EXPECT_EQ(r.histogram[1].count, 1u);
  EXPECT_EQ(r.histogram[4].count, 1u);
  EXPECT_NEAR(r.histogram[4].mass_kg, 8.0 * r.histogram[1].mass_kg, 1e-15);
  EXPECT_NEAR(rod.impacts()[0].diameter_m, 0.01, 1e-15);
  const nlohmann::json j = rods_summary({rod});
  EXPECT_EQ(j[0]["name"], "rod0deg");
  EXPECT_EQ(j[0]["band_m"].size(), 3u);
}

TEST(InstrumentRod, NormalDistributionGivesTwoSigmaBand) {
  // N = 20000 positions ~ N(0.45, 0.08) m, radii 2.5/5/10 mm at random (mass weights 1:8:64,
  // effective sample ≈ 8500). Standard errors: tails ≈ 0.03σ, median ≈ 0.014σ; tolerances
  // 0.15σ (tails) and 0.07σ (median) are five of them.
  const double mu = 0.45, sigma = 0.08;
  std::mt19937 rng(2024);
  std::normal_distribution<double> pos(mu, sigma);
  std::uniform_int_distribution<int> size(0, 2);
  const double radii[3] = {0.0025, 0.005, 0.01};
  std::vector<double> h, r;
  for (int i = 0; i < 20000; ++i) {
    h.push_back(pos(rng));
    r.push_back(radii[size(rng)]);
  }
  MeteringRod rod(rod_settings(0.0));
  drop_through(rod, h, r);
  const MeteringRodResults res = rod.results();
  EXPECT_EQ(res.impacts, 20000u);
  EXPECT_NEAR(res.band_m[0], mu - 2 * sigma, 0.15 * sigma);
  EXPECT_NEAR(res.band_m[1], mu, 0.07 * sigma);
  EXPECT_NEAR(res.band_m[2], mu + 2 * sigma, 0.15 * sigma);
}

TEST(InstrumentRod, FastParticlesBetweenSamplesAreCaughtOnce) {
  MeteringRod rod(rod_settings(0.0));
  const double reach = 0.015 + 0.005;  // rod radius + particle radius
  ParticleStore s;
  add(s, Vec3(1.5, 0.0, kRodZ + 1.0), Vec3(0, 0, -2000), 0.005);           // jumps across
  add(s, Vec3(1.5, reach + 1e-3, kRodZ + 1.0), Vec3(0, 0, -2000), 0.005);  // just misses
  add(s, Vec3(1.5, reach - 1e-3, kRodZ + 1.0), Vec3(0, 0, -2000), 0.005);  // just touches
  rod.sample(s, 0.0);
  for (auto& x : s.x) x.z() -= 2.0;
  rod.sample(s, 1e-3);
  for (auto& x : s.x) x.z() += 2.0;  // back up across the rod: not a second impact
  rod.sample(s, 2e-3);
  ASSERT_EQ(rod.impacts().size(), 2u);
  const RodImpact& a = rod.impacts()[0];
  EXPECT_NEAR(a.position_m, 0.5, 1e-12);
  // Contact when the centre is `reach` above the axis: τ = (1 − reach) / 2.
  EXPECT_NEAR(a.time_s, 1e-3 * (1.0 - reach) / 2.0, 1e-12);
  EXPECT_EQ(rod.impacts()[1].id, 2u);
}

TEST(InstrumentRod, InclinedRodPositionAndEnds) {
  // 30° rod descending inwards; a particle falling at horizontal distance h from the wall
  // touches above the axis: position s = h / cos θ − R tan θ (R = contact distance).
  const double theta = deg(30.0), h = 0.4, reach = 0.015 + 0.005;
  MeteringRod rod(rod_settings(30.0));
  EXPECT_NEAR((rod.direction() - Vec3(-std::cos(theta), 0, -std::sin(theta))).norm(), 0, 1e-12);
  ParticleStore s;
  add(s, Vec3(kWallRadius - h, 0.0, kRodZ + 0.5), Vec3(0, 0, -5), 0.005);
  // Beyond the side's end, over the hemispherical tip (tip at cos θ from the wall).
  add(s, Vec3(kWallRadius - std::cos(theta) - 0.015, 0.0, kRodZ + 0.5), Vec3(0, 0, -5), 0.005);
  rod.sample(s, 0.0);
  for (auto& x : s.x) x.z() -= 2.0;
  rod.sample(s, 0.1);
  ASSERT_EQ(rod.impacts().size(), 2u);
  EXPECT_NEAR(rod.impacts()[0].position_m, h / std::cos(theta) - reach * std::tan(theta), 1e-12);
  EXPECT_DOUBLE_EQ(rod.impacts()[1].position_m, 1.0);
  MeteringRodSettings bad = rod_settings(0.0);
  bad.length_m = 0.0;
  try {
    MeteringRod r(bad);
    FAIL() << "a rod of zero length was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("length_m"), std::string::npos);
  }
}

// ---------------------------------------------------------------------------- trajectory
TEST(InstrumentTrajectory, ParabolicStreamBandMatchesBallistics) {
  // N = 1000 particles leave the tip (r0, z0) horizontally with radial speed u_k = a + kδ;
  // at depth h they cross at r = r0 + u sqrt(2h/g), so the percentile p is
  // r0 + sqrt(2h/g) (a + δ (pN − 1/2)). Linear interpolation between samples 2 ms apart
  // errs by < 1e-5 m.
  const int n = 1000;
  const double r0 = 1.0, z0 = 10.0, a = 2.0, delta = 0.002, dt = 2e-3, wall = 3.5;
  TrajectoryBandSettings set;
  set.tip_z_m = z0;
  set.planes = {{0.5, wall}, {1.0, wall}, {2.0, wall}};
  TrajectoryBand band(set);
  ParticleStore s;
  for (int k = 0; k < n; ++k) add(s, Vec3::Zero(), Vec3::Zero(), 0.005);
  for (int step = 0; step <= 400; ++step) {
    const double t = step * dt;
    for (int k = 0; k < n; ++k) {
      const double phi = 2.0 * kPi * k / n;  // spread round the axis
      const double r = r0 + (a + delta * k) * t;
      s.x[k] = Vec3(r * std::cos(phi), r * std::sin(phi), z0 - 0.5 * kGravity * t * t);
    }
    band.sample(s, t);
  }
  const auto res = band.results();
  ASSERT_EQ(res.size(), 3u);
  for (const TrajectoryPlaneResult& p : res) {
    EXPECT_EQ(p.count, static_cast<std::size_t>(n));
    const double tf = std::sqrt(2.0 * p.depth_below_tip_m / kGravity);
    auto expect = [&](double frac) { return r0 + tf * (a + delta * (frac * n - 0.5)); };
    EXPECT_NEAR(p.lower_radius_m, expect(kBandLowerFraction), 1e-4);
    EXPECT_NEAR(p.main_radius_m, expect(kBandMainFraction), 1e-4);
    EXPECT_NEAR(p.upper_radius_m, expect(kBandUpperFraction), 1e-4);
    EXPECT_NEAR(p.upper_from_wall_m, wall - p.upper_radius_m, 1e-12);
    EXPECT_LT(p.upper_from_wall_m, p.lower_from_wall_m);  // upper line is nearer the wall
  }
}

TEST(InstrumentTrajectory, EachPlaneCountsAParticleOnce) {
  TrajectoryBandSettings set;
  set.tip_z_m = 5.0;
  set.planes = {{1.0, 3.0}};
  TrajectoryBand band(set);
  ParticleStore s;
  add(s, Vec3(1, 0, 4.5), Vec3::Zero(), 0.005);
  for (double z : {4.5, 3.5, 4.5, 3.5}) {  // down, up, down again
    s.x[0].z() = z;
    band.sample(s, 0.0);
  }
  EXPECT_EQ(band.crossings().size(), 1u);
  EXPECT_NEAR(band.crossings()[0].position.z(), 4.0, 1e-12);
}

// ---------------------------------------------------------------------------- landing
TEST(InstrumentLanding, RadialBinsClassesAndMeanDiameters) {
  LandingDistributionSettings set;
  set.radial_bin_width_m = 0.1;
  set.max_radius_m = 1.0;
  set.size_class_diameters_m = {0.005, 0.02};
  LandingDistribution dist(set);
  auto landing = [](double x, double y, double d, double m) {
    Landing l;
    l.position = Vec3(x, y, 0.0);
    l.radius_m = 0.5 * d;
    l.mass_kg = m;
    return l;
  };
  dist.add({landing(0.15, 0.0, 0.005, 1.0), landing(0.0, -0.15, 0.02, 3.0),
            landing(0.3, 0.4, 0.0049, 2.0),  // r = 0.5: bin 5, class 5 mm
            landing(1.5, 0.0, 0.02, 7.0)});  // outside the furnace radius
  const LandingDistributionResults r = dist.results();
  ASSERT_EQ(r.bins.size(), 10u);
  EXPECT_DOUBLE_EQ(r.mass_kg, 6.0);
  EXPECT_EQ(r.outside_count, 1u);
  EXPECT_DOUBLE_EQ(r.bins[1].mass_kg, 4.0);
  EXPECT_DOUBLE_EQ(r.bins[1].class_mass_kg[0], 1.0);
  EXPECT_DOUBLE_EQ(r.bins[1].class_mass_kg[1], 3.0);
  EXPECT_NEAR(r.bins[1].mean_diameter_m, (1 * 0.005 + 3 * 0.02) / 4.0, 1e-15);
  EXPECT_NEAR(r.bins[1].harmonic_mean_diameter_m, 4.0 / (1 / 0.005 + 3 / 0.02), 1e-15);
  EXPECT_DOUBLE_EQ(r.bins[5].class_mass_kg[0], 2.0);
  EXPECT_NEAR(r.bins[1].mass_fraction, 4.0 / 6.0, 1e-15);
  EXPECT_TRUE(std::isnan(r.bins[0].mean_diameter_m));
  EXPECT_NEAR(r.mean_radius_m, (4 * 0.15 + 2 * 0.5) / 6.0, 1e-12);
}

// ---------------------------------------------------------------------------- output
TEST(InstrumentOutput, CsvFollowsOpenFoamLayoutAndSummaryHasHeadlineKeys) {
  const std::filesystem::path root =
      std::filesystem::path(BURDEN_BINARY_DIR) / "test_instruments_case";
  std::filesystem::remove_all(root);
  const ChuteFrame f = tilted_frame(0.0);
  OutletPIV piv(piv_settings(0.0));
  FlowWidthSettings ws;
  ws.window = piv_window();
  ws.min_particles = 1;
  FlowWidth width(ws);
  for (int i = 0; i < 3; ++i) {
    piv.sample(designed_stream(f), 0.25 + 0.01 * i, f);
    width.sample(designed_stream(f), 0.25 + 0.01 * i, f);
  }
  piv.write_csv(root);
  const auto file = root / "postProcessing/burden/outletPIV/0.25/frames.csv";
  std::ifstream in(file);
  ASSERT_TRUE(in.good()) << file;
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("time_s,azimuth_rad,", 0), 0u);
  EXPECT_NE(line.find("surface_velocity_m_per_s"), std::string::npos);
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 3);
  const nlohmann::json outlet = outlet_summary(&piv, &width, nullptr);
  EXPECT_NEAR(outlet["surface_velocity_m_per_s"].get<double>(), 3.0, 1e-12);
  EXPECT_TRUE(outlet.contains("mean_velocity_m_per_s"));
  // Both definitions of what the PIV measures; no camera set: the image-plane speed is null.
  EXPECT_TRUE(outlet.contains("surface_image_speed_m_per_s"));
  EXPECT_TRUE(outlet["surface_image_speed_m_per_s"].is_null() ||
              std::isnan(outlet["surface_image_speed_m_per_s"].get<double>()));
  EXPECT_TRUE(outlet.contains("mean_image_speed_m_per_s"));
  EXPECT_TRUE(outlet.contains("flow_width_m"));
  EXPECT_FALSE(outlet.contains("mass_flow_kg_per_s"));
  std::filesystem::remove_all(root);
}
