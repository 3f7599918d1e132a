#pragma once
// Small builders shared by the verification tests: one sinter-like material, one wall
// material, and a Simulation with chosen sub-models.
#include <functional>
#include <random>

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

/// The decomposition tests' flow: `count` particles (radii 5-8 mm, eq. (6) rolling friction)
/// on a jittered lattice over a 0.4 x 0.15 m steel box floor (y <= 0.116 m: the rest is a lane
/// for the tests' own particles), thrown along and across at up to
/// 1 m/s, so that they fall, collide, slide on the floor and cross any cut of the box. The same
/// particles, ids and walls on every call; `keep(k)` says which of them this store takes (a
/// rank's share), ids staying those of the whole set.
inline TestSetup box_flow_setup() {
  TestSetup s;
  s.min_radius_m = 0.005;
  s.max_radius_m = 0.008;
  s.rolling = "eq6";
  s.time_step_s = 1e-5;
  return s;
}
inline void add_box_flow(Simulation& sim, int count, const std::function<bool(int)>& keep) {
  const double lx = 0.4, ly = 0.15, lattice_y = 0.12;
  sim.walls().add_plane({Vec3::Zero(), Vec3(0, 0, 1)}, kSteel);
  sim.walls().add_plane({Vec3::Zero(), Vec3(1, 0, 0)}, kSteel);
  sim.walls().add_plane({Vec3(lx, 0, 0), Vec3(-1, 0, 0)}, kSteel);
  sim.walls().add_plane({Vec3::Zero(), Vec3(0, 1, 0)}, kSteel);
  sim.walls().add_plane({Vec3(0, ly, 0), Vec3(0, -1, 0)}, kSteel);
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double pitch = 0.018;
  const int nx = static_cast<int>(lx / pitch) - 1, ny = static_cast<int>(lattice_y / pitch) - 1;
  for (int k = 0; k < count; ++k) {
    const int ix = k % nx, iy = (k / nx) % ny, iz = k / (nx * ny);
    NewParticle q = sphere(Vec3((ix + 1) * pitch + 0.001 * u(rng), (iy + 1) * pitch + 0.001 * u(rng),
                                0.0085 + iz * pitch + 0.001 * u(rng)),
                           0.0065 + 0.0015 * u(rng), Vec3(u(rng), 0.3 * u(rng), 0.2 * u(rng)));
    q.rolling_friction = 4.0;
    const ParticleId id = static_cast<ParticleId>(k);
    if (!keep(k)) continue;
    sim.particles().add(q);
    sim.particles().id.back() = id;
  }
}

}  // namespace burden::dem::testing
