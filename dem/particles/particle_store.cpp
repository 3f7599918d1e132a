#include "dem/particles/particle_store.hpp"

#include "dem/core/capacity.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <memory>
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
  const std::size_t m = order.size();  // <= n: a permutation that may drop particles
  const auto m_signed = static_cast<std::int64_t>(m);
  const Index* from = order.data();
  for_each_array([&](auto& a) {
    using T = typename std::decay_t<decltype(a)>::value_type;
    if (a.size() != n) return;  // an unused (empty) coupling array
    // Gathered into scratch and copied back, both threaded: the array keeps its memory. (A new
    // array per permute was zero-filled on one thread and faulted in afresh: the pass took as
    // long with two threads as with one.) new T[m] leaves the entries uninitialised.
    const std::unique_ptr<T[]> scratch(new T[m]);
    T* b = scratch.get();
    T* data = a.data();
#pragma omp parallel if (m_signed >= 4096)
    {
#pragma omp for schedule(static)
      for (std::int64_t k = 0; k < m_signed; ++k) b[k] = data[from[k]];
#pragma omp for schedule(static)
      for (std::int64_t k = 0; k < m_signed; ++k) data[k] = b[k];
    }
    a.resize(m);
    // Room for the feed batches appended before the next build (an eighth more): without it
    // the first batch after a build re-allocated and copied every array, serially, in the
    // feeder's push_backs (5.5 % of the rig's wall time at 2 threads).
    if (a.capacity() < m + m / 16) a.reserve(m + m / 8);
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
