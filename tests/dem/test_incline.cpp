// Sliding and rolling on an inclined plane wall (VALIDATION.md, section B):
//  - a block (sphere with rotation suppressed) slides at a = g (sin θ − μ cos θ), within 0.5 %;
//    it stays stuck when tan θ < μ;
//  - a sphere rolling without slip accelerates at 5/7 g sin θ, within 0.5 %;
//  - with eq. (6) the rolling sphere decelerates at M r_c / (I + m r_c²), M = 3/8 α b |F_n|;
//  - under a reduced (stiffness) modulus b comes from the physical one, so that deceleration
//    is the same at E = 1e7, 1e8 and 1e9 Pa, within 1 % (VALIDATION.md B).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_support.hpp"

using namespace burden::dem;
using namespace burden::dem::testing;

namespace {

constexpr double kG = 9.81;
constexpr double kR = 0.01;

struct Incline {
  Vec3 down_slope;  // unit vector down the slope
  Vec3 normal;      // unit normal of the plane
};

Incline incline(double theta_rad) {
  return {Vec3(std::cos(theta_rad), 0, -std::sin(theta_rad)),
          Vec3(std::sin(theta_rad), 0, std::cos(theta_rad))};
}

// Puts one sphere at rest on an inclined plane through the origin.
Simulation sphere_on_incline(double theta_rad, TestSetup s, const Vec3& v0 = Vec3::Zero(),
                             double alpha = 0.0) {
  s.min_radius_m = s.max_radius_m = kR;
  s.restitution = 0.3;
  Simulation sim = make_simulation(s);
  const Incline in = incline(theta_rad);
  sim.walls().add_plane({Vec3::Zero(), in.normal}, kSteel);
  const double m = 3300 * 4.0 / 3.0 * kPi * kR * kR * kR;
  const double sag = m * kG * std::cos(theta_rad) / s.k_n;  // static overlap
  NewParticle p = sphere(in.normal * (kR - sag), kR, v0);
  p.rolling_friction = alpha;
  if (v0.norm() > 0) p.angular_velocity = in.normal.cross(v0) / (kR - sag);  // rolling
  sim.particles().add(p);
  return sim;
}

double speed_along(const Simulation& sim, const Vec3& dir) { return sim.particles().v[0].dot(dir); }

// Mean acceleration along dir between two times, after the contact has settled.
double measured_acceleration(Simulation& sim, const Vec3& dir, double t_settle, double t_span) {
  while (sim.time() < t_settle) sim.step();
  const double v1 = speed_along(sim, dir), t1 = sim.time();
  while (sim.time() < t_settle + t_span) sim.step();
  return (speed_along(sim, dir) - v1) / (sim.time() - t1);
}

TEST(Incline, SlidingBlockAcceleratesAtGSinMinusMuCos) {
  for (double theta_deg : {25.0, 35.0, 45.0}) {
    const double th = theta_deg * kPi / 180;
    TestSetup s;
    s.friction_wall = 0.3;
    s.k_n = 1e6;
    Simulation sim = sphere_on_incline(th, s);
    sim.particles().inertia[0] = 1e30;  // rotation suppressed: a sliding block
    const double a = measured_acceleration(sim, incline(th).down_slope, 0.05, 0.2);
    const double expected = kG * (std::sin(th) - 0.3 * std::cos(th));
    EXPECT_NEAR(a, expected, 0.005 * expected) << "theta " << theta_deg;
  }
}

TEST(Incline, BlockStaysStuckWhenTanThetaBelowMu) {
  const double th = 20 * kPi / 180;  // tan 20° = 0.364 < μ = 0.5
  TestSetup s;
  s.friction_wall = 0.5;
  s.k_n = 1e6;
  Simulation sim = sphere_on_incline(th, s);
  sim.particles().inertia[0] = 1e30;
  while (sim.time() < 0.05) sim.step();
  const Vec3 x0 = sim.particles().x[0];
  while (sim.time() < 0.5) sim.step();
  // Only the elastic creep of the tangential spring (F/k_t ~ 1e-6 m) is allowed.
  EXPECT_LT((sim.particles().x[0] - x0).norm(), 1e-6);
  EXPECT_LT(sim.particles().v[0].norm(), 1e-5);
}

TEST(Roll, SphereRollsWithoutSlipAtFiveSeventhsGSinTheta) {
  for (double theta_deg : {10.0, 20.0, 30.0}) {
    const double th = theta_deg * kPi / 180;
    TestSetup s;
    s.friction_wall = 0.8;  // tan θ < 7/2 μ: no slip
    s.k_n = 1e6;
    Simulation sim = sphere_on_incline(th, s);
    const double a = measured_acceleration(sim, incline(th).down_slope, 0.05, 0.2);
    const double expected = 5.0 / 7.0 * kG * std::sin(th);
    EXPECT_NEAR(a, expected, 0.005 * expected) << "theta " << theta_deg;
    // Rolling, not sliding: contact point at rest relative to the plane.
    const auto& p = sim.particles();
    const Vec3 v_contact = p.v[0] + p.omega[0].cross(-incline(th).normal * kR);
    EXPECT_LT(v_contact.norm(), 1e-3 * p.v[0].norm());
  }
}

TEST(Roll, RollingFrictionEq6DeceleratesAsItImplies) {
  // Soft contact (larger b) and a slow start, so the sphere stops within about a second.
  const double alpha = 1.0, k = 1e4, v0 = 0.02;
  TestSetup s;
  s.friction_wall = 0.8;
  s.k_n = k;
  s.rolling = "eq6";
  Simulation sim = sphere_on_incline(0.0, s, Vec3(v0, 0, 0), alpha);
  const double m = sim.particles().mass[0], I = sim.particles().inertia[0];
  const double overlap = m * kG / k;
  const double b = std::sqrt(kR * overlap);     // contact radius, R* = r for a wall
  const double M = 0.375 * alpha * b * m * kG;  // eq. (6)
  const double r_c = kR - overlap;
  const double expected = -M * r_c / (I + m * r_c * r_c);
  const double a = measured_acceleration(sim, Vec3::UnitX(), 0.02, 0.1);
  EXPECT_NEAR(a, expected, 0.005 * std::abs(expected));
  // It comes to rest and stays at rest (eq. (6) stops the spin, never reverses it).
  const double t_stop = v0 / std::abs(expected);
  while (sim.time() < 1.2 * t_stop) sim.step();
  EXPECT_LT(sim.particles().v[0].norm(), 1e-4);
  EXPECT_LT(sim.particles().omega[0].norm(), 1e-2);
}

TEST(Roll, RollingFrictionEq6IsTheSameAtAnyStiffnessModulus) {
  // Hertz stiffness from E (reduced), eq. (6)'s b from the physical 3.5 GPa of sinter: b =
  // (3 F_n R* / (4 E*_phys))^(1/3). A sphere rolls down a 0.2° slope against the rolling torque.
  const double alpha = 4.0, v0 = 0.05, E_phys = 3.5e9, th = 0.2 * kPi / 180;
  const Incline in = incline(th);
  std::vector<double> decelerations;
  for (double E : {1e7, 1e8, 1e9}) {
    TestSetup s;
    s.normal = "hertz";
    s.rolling = "eq6";
    s.friction_wall = 0.8;
    s.restitution = 0.3;
    s.min_radius_m = s.max_radius_m = kR;
    s.youngs_modulus_Pa = E;
    s.youngs_modulus_reduced = true;
    s.physical_youngs_modulus_Pa = E_phys;
    Simulation sim = make_simulation(s);
    sim.walls().add_plane({Vec3::Zero(), in.normal}, kSteel);
    const double m = 3300 * 4.0 / 3.0 * kPi * kR * kR * kR;
    const double F_n = m * kG * std::cos(th);
    auto E_eff = [](double E_sinter) {  // sinter (ν 0.25) on steel (210 GPa, ν 0.3)
      return 1.0 / ((1 - 0.25 * 0.25) / E_sinter + (1 - 0.3 * 0.3) / 210e9);
    };
    const double sag = std::pow(3.0 * F_n / (4.0 * E_eff(E) * std::sqrt(kR)), 2.0 / 3.0);  // Hertz
    NewParticle p = sphere(in.normal * (kR - sag), kR, v0 * in.down_slope);
    p.rolling_friction = alpha;
    p.angular_velocity = in.normal.cross(v0 * in.down_slope) / (kR - sag);
    sim.particles().add(p);
    const double I = sim.particles().inertia[0];
    const double b = std::cbrt(3.0 * F_n * kR / (4.0 * E_eff(E_phys)));
    const double M = 0.375 * alpha * b * F_n;  // eq. (6)
    const double r_c = kR - sag;
    const double expected = (m * kG * std::sin(th) * r_c - M) * r_c / (I + m * r_c * r_c);
    const double a = measured_acceleration(sim, in.down_slope, 0.02, 0.2);
    EXPECT_NEAR(a, expected, 0.01 * std::abs(expected)) << "E " << E;
    decelerations.push_back(a);
  }
  for (double a : decelerations)
    EXPECT_NEAR(a, decelerations.front(), 0.01 * std::abs(decelerations.front()));
}

}  // namespace
