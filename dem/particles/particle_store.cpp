#include "dem/particles/particle_store.hpp"

#include "dem/core/capacity.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <iterator>

namespace burden::dem {

ParticleId ParticleStore::add(const NewParticle& p) {
  if (!(p.radius_m > 0.0))
    throw InputError(fmt::format("particle radius must be positive, got {} m", p.radius_m));
  if (!(p.density_kg_per_m3 > 0.0))
    throw InputError(fmt::format("particle density must be positive, got {} kg/m^3",
                                 p.density_kg_per_m3));
  if (p.rolling_friction < 0.0)
    throw InputError(fmt::format("rolling-friction coefficient must be >= 0, got {}",
                                 p.rolling_friction));
  const double m = p.density_kg_per_m3 * 4.0 / 3.0 * kPi * p.radius_m * p.radius_m * p.radius_m;
  // Full: grow every array by an eighth at once (push_back would double each, for good).
  if (x.size() == x.capacity()) reserve(x.size() + x.size() / 8 + 64);
  x.push_back(p.position);
  v.push_back(p.velocity);
  omega.push_back(p.angular_velocity);
  force.push_back(Vec3::Zero());
  torque.push_back(Vec3::Zero());
  rolling_torque.push_back(0.0);
  radius.push_back(p.radius_m);
  mass.push_back(m);
  inertia.push_back(0.4 * m * p.radius_m * p.radius_m);
  alpha.push_back(p.rolling_friction);
  material.push_back(p.material);
  id.push_back(next_id_);
  skin_level.push_back(0);
  if (coupled_) {
    drag_K.push_back(0.0);
    drag_u.push_back(Vec3::Zero());
    extra_force.push_back(Vec3::Zero());
    drag_impulse.push_back(Vec3::Zero());
  }
  ++generation_;
  return next_id_++;
}

std::size_t ParticleStore::remove_if(const std::function<bool(std::size_t)>& remove) {
  const std::size_t n = size();
  std::vector<Index> keep;
  keep.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (!remove(i)) keep.push_back(static_cast<Index>(i));
  const std::size_t removed = n - keep.size();
  if (removed > 0) permute(keep);
  return removed;
}

void ParticleStore::permute(const std::vector<Index>& order) {
  const std::size_t n = size();
  const auto m = static_cast<std::int64_t>(order.size());
  for_each_array([&](auto& a) {
    if (a.size() != n) return;  // an unused (empty) coupling array
    // Room for the feed batches appended before the next build (an eighth more): an exact
    // size made the first batch after every build re-allocate and copy every array,
    // serially, in the feeder's push_backs (5.5 % of the rig's wall time at 2 threads).
    std::remove_reference_t<decltype(a)> b;
    grow_by_little(b, order.size());
    b.resize(order.size());
#pragma omp parallel for schedule(static) if (m >= 4096)
    for (std::int64_t k = 0; k < m; ++k) b[k] = a[order[k]];
    a.swap(b);
  });
  ++generation_;
  ++layout_;
}

void ParticleStore::enable_coupling() {
  coupled_ = true;
  drag_K.resize(size(), 0.0);
  drag_u.resize(size(), Vec3::Zero());
  extra_force.resize(size(), Vec3::Zero());
  drag_impulse.resize(size(), Vec3::Zero());
}

bool ParticleStore::consistent() const {
  const std::size_t n = size();
  const bool coupling_sized = drag_K.size() == n && drag_u.size() == n &&
                              extra_force.size() == n && drag_impulse.size() == n;
  const bool coupling_empty =
      drag_K.empty() && drag_u.empty() && extra_force.empty() && drag_impulse.empty();
  bool ok = coupled_ ? coupling_sized : coupling_empty;
  const void* coupling[] = {&drag_K, &drag_u, &extra_force, &drag_impulse};
  for_each_array([&](const auto& a) {
    if (std::find(std::begin(coupling), std::end(coupling), static_cast<const void*>(&a)) ==
        std::end(coupling))
      ok = ok && a.size() == n;
  });
  return ok;
}

void ParticleStore::reserve(std::size_t n) {
  const void* coupling[] = {&drag_K, &drag_u, &extra_force, &drag_impulse};
  for_each_array([&](auto& a) {
    if (!coupled_ && std::find(std::begin(coupling), std::end(coupling),
                               static_cast<const void*>(&a)) != std::end(coupling))
      return;
    a.reserve(n);
  });
}

}  // namespace burden::dem
