#pragma once
// Small builders shared by the verification tests: one sinter-like material, one wall
// material, and a Simulation with chosen sub-models.
#include "dem/simulation/simulation.hpp"

namespace burden::dem::testing {

struct TestSetup {
  double restitution = 0.5;
  double friction = 0.5;
  double friction_wall = 0.5;
  double k_n = 1e5;  // N/m
  std::string normal = "linear", tangential = "linear_history", rolling = "none";
  double time_step_s = 0.0;
  double min_radius_m = 0.005, max_radius_m = 0.005;
  double density = 3300.0;
  double youngs_modulus_Pa = 3.5e9;  // sinter (report section 4); Hertz stiffness
  bool youngs_modulus_reduced = false;
  double physical_youngs_modulus_Pa = 0.0;  // with youngs_modulus_reduced only
  Vec3 gravity = Vec3(0, 0, -9.81);
  int threads = 1;
  double skin_m = 0.0;  // 0: the simulation's default
};

/// The sinter (index 0) and steel wall (index 1) materials of a set-up.
inline MaterialTable make_materials(const TestSetup& s) {
  MaterialTable m;
  Material sinter;
  sinter.name = "sinter";
  sinter.density_kg_per_m3 = s.density;
  sinter.youngs_modulus_Pa = s.youngs_modulus_Pa;
  sinter.youngs_modulus_reduced = s.youngs_modulus_reduced;
  sinter.physical_youngs_modulus_Pa = s.physical_youngs_modulus_Pa;
  sinter.poisson_ratio = 0.25;
  sinter.restitution = s.restitution;
  sinter.friction = s.friction;
  sinter.friction_wall = s.friction_wall;
  m.add(sinter);
  Material steel;
  steel.name = "steel";
  steel.is_wall = true;
  steel.youngs_modulus_Pa = 210e9;
  steel.poisson_ratio = 0.3;
  m.add(steel);
  return m;
}

inline Simulation make_simulation(const TestSetup& s) {
  MaterialTable m = make_materials(s);
  SimulationSettings set;
  set.time_step_s = s.time_step_s;
  set.gravity_m_per_s2 = s.gravity;
  set.min_radius_m = s.min_radius_m;
  set.max_radius_m = s.max_radius_m;
  set.min_density_kg_per_m3 = s.density;
  set.threads = s.threads;
  set.contact.normal = s.normal;
  set.contact.tangential = s.tangential;
  set.contact.rolling = s.rolling;
  set.contact.normal_stiffness_N_per_m = s.k_n;
  set.skin_m = s.skin_m;
  return Simulation(std::move(m), set);
}

inline NewParticle sphere(const Vec3& x, double r, const Vec3& v = Vec3::Zero(),
                          double density = 3300.0) {
  NewParticle p;
  p.position = x;
  p.velocity = v;
  p.radius_m = r;
  p.density_kg_per_m3 = density;
  return p;
}

constexpr int kSinter = 0;
constexpr int kSteel = 1;

}  // namespace burden::dem::testing
