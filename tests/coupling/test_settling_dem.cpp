// A single sphere settling in still air, DEM side only: the coupling loop (drag coefficient
// from the law every exchange, implicit drag in the DEM sub-steps) must reach the law's
// terminal velocity, m g = K(v_t) v_t, solved here by bisection. Also checks that the drag
// impulse the DEM reports is the particle's whole momentum change when drag is the only force.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>

#include "cfd_coupling/lib/dem_side/dem_bridge.hpp"
#include "cfd_coupling/lib/drag/drag_laws.hpp"

using namespace burden::coupling;

namespace {
constexpr double kGravity = 9.81;
constexpr double kAirDensity = 1.2, kAirViscosity = 1.8e-5;
constexpr double kSinterDensity = 3300.0;
constexpr double kPi = 3.14159265358979323846;

// A case file as `burden run` reads it (no walls, no pour) and a placement file with the one
// sphere at the origin; returns the case path, the placement file lies next to it.
std::string write_case(const std::string& name, double diameter, double gravity, double dt) {
  const auto dir = std::filesystem::path(BURDEN_BINARY_DIR) / "tests-coupling" / name;
  std::filesystem::create_directories(dir);
  const auto file = dir / "case.toml";
  std::ofstream out(file);
  out << "[simulation]\nend_time_s = 100.0\ntime_step_s = " << dt
      << "\ngravity_m_per_s2 = [0.0, 0.0, " << -gravity
      << "]\nthreads = 1\n[[materials]]\nname = \"sinter\"\ndensity_kg_per_m3 = " << kSinterDensity
      << "\nyoungs_modulus_Pa = 1e5\nyoungs_modulus_reduced = true\n"
      << "physical_youngs_modulus_Pa = 3.5e9\n"
      << "[contact]\nnormal = \"linear\"\ntangential = \"none\"\nrolling = \"none\"\n"
      << "normal_stiffness_N_per_m = 1e-4\n";
  std::ofstream place(dir / "particles.toml");
  place << "[[particles]]\nposition_m = [0.0, 0.0, 0.0]\ndiameter_m = " << diameter
        << "\nmaterial = \"sinter\"\n";
  return file.string();
}

std::unique_ptr<DemBridge> open_case(const std::string& case_path) {
  const auto placement = std::filesystem::path(case_path).parent_path() / "particles.toml";
  return DemBridge::from_case_file(case_path, {}, placement.string());
}

drag::DragInput still_air(double d, double slip) {
  drag::DragInput in;
  in.diameter_m = d;
  in.gas_density_kg_per_m3 = kAirDensity;
  in.gas_viscosity_Pa_s = kAirViscosity;
  in.void_fraction = 1.0;
  in.slip_speed_m_per_s = slip;
  return in;
}

double terminal_velocity(const drag::DragSelection& law, double d) {
  const double weight = kSinterDensity * kPi * d * d * d / 6.0 * kGravity;
  double lo = 0.0, hi = 1e3;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (drag::k_model_a(law, still_air(d, mid)) * mid < weight ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Runs the exchange loop for `duration_s` and returns the final settling speed.
double settle(const drag::DragSelection& law, double d, double dt, int interval, double duration_s) {
  auto dem = open_case(write_case("settling", d, kGravity, dt));
  const int exchanges = static_cast<int>(duration_s / (dt * interval));
  for (int e = 0; e < exchanges; ++e) {
    const Vector3 v = dem->velocity(0);
    const double slip = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    dem->set_coupling(0, drag::k_model_a(law, still_air(d, slip)), {0, 0, 0}, {0, 0, 0});
    dem->advance(interval);
  }
  return -dem->velocity(0)[2];
}
}  // namespace

// Two regimes of the same law: Re ~ 4 (near Stokes) and Re ~ 400 (inertial).
TEST(SettlingDem, SchillerNaumannTerminalVelocityTwoReynoldsNumbers) {
  drag::DragSelection law;
  law.law = drag::DragLaw::schiller_naumann;
  for (double d : {1e-4, 1e-3}) {  // Re ~ 4 and ~ 400
    const double vt = terminal_velocity(law, d);
    const double tau = vt / kGravity;  // the relaxation time scale
    const double dt = tau / 200.0;
    const double v = settle(law, d, dt, 10, 8.0 * tau);
    const double re = kAirDensity * vt * d / kAirViscosity;
    EXPECT_NEAR(v / vt, 1.0, 0.01) << "d " << d << " Re " << re;
  }
}

TEST(SettlingDem, DiFeliceTerminalVelocity) {
  drag::DragSelection law;
  law.law = drag::DragLaw::di_felice;
  const double d = 5e-4;
  const double vt = terminal_velocity(law, d);
  const double tau = vt / kGravity;
  EXPECT_NEAR(settle(law, d, tau / 200.0, 10, 8.0 * tau) / vt, 1.0, 0.01);
}

TEST(SettlingDem, DragImpulseIsTheMomentumChange) {
  const double d = 1e-3, dt = 1e-4;
  auto dem = open_case(write_case("impulse", d, 0.0, dt));
  dem->set_coupling(0, 1e-3, {2.0, -1.0, 0.5}, {0, 0, 0});
  const Vector3 p0 = dem->total_momentum();
  dem->advance(50);
  const Vector3 p1 = dem->total_momentum();
  const Vector3 impulse = dem->take_drag_impulse(0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(p1[k] - p0[k], impulse[k], 1e-10 * std::abs(impulse[k]) + 1e-300);
  }
  EXPECT_GT(std::abs(impulse[0]), 0.0);
  const Vector3 zero = dem->take_drag_impulse(0);
  EXPECT_EQ(zero[0], 0.0);
}
