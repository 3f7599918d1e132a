#pragma once
// The half kick of velocity Verlet, shared by the step's first pass (kick + drift) and the
// force loop's last pass (reduction + second kick).
#include <algorithm>

#include "dem/particles/particle_store.hpp"

namespace burden::dem {

/// What a half kick needs besides the particle: h = Δt/2, gravity, and whether the store has
/// coupling arrays (implicit drag) and rolling torques (eq. (6)) to apply.
struct HalfKick {
  double h = 0.0;
  Vec3 g = Vec3::Zero();
  bool drag = false;
  bool rolling = false;
};

// v += h (F/m + g), with the coupling drag K (u − v) taken implicitly (v at the end of the half
// kick), so any K is stable, and the impulse it applied recorded. ω += h T/I, then eq. (6)'s
// rolling torque −M ω̂ (M = p.rolling_torque), limited so that it stops the spin but never
// reverses it.
inline void half_kick_one(ParticleStore& p, std::size_t i, const HalfKick& k) {
  const double inv_m = 1.0 / p.mass[i];
  const double h = k.h;
  if (k.drag) {
    const Vec3 a = (p.force[i] + p.extra_force[i]) * inv_m + k.g;
    const double K = p.drag_K[i];
    if (K > 0) {
      const double c = h * K * inv_m;
      const Vec3 v_new = (p.v[i] + h * a + c * p.drag_u[i]) / (1.0 + c);
      p.drag_impulse[i] += h * K * (p.drag_u[i] - v_new);
      p.v[i] = v_new;
    } else {
      p.v[i] += h * a;
    }
  } else {
    p.v[i] += h * (p.force[i] * inv_m + k.g);
  }
  const double h_over_I = h / p.inertia[i];
  p.omega[i] += h_over_I * p.torque[i];
  if (k.rolling) {
    const double M = p.rolling_torque[i];
    if (M > 0) {
      const double w = p.omega[i].norm();
      if (w > 0) p.omega[i] *= std::max(0.0, w - h_over_I * M) / w;
    }
  }
}

}  // namespace burden::dem
