#pragma once
// Structure-of-arrays particle storage. Indices change on insertion, deletion and re-sort;
// the global id never does, and contact history is keyed by it.
#include <cstdint>
#include <functional>
#include <vector>

#include "dem/core/types.hpp"

namespace burden::dem {

/// What a caller gives to insert one particle.
struct NewParticle {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();
  double radius_m = 0.0;
  int material = 0;                  // index into the material table
  double rolling_friction = 0.0;     // α of eq. (6), drawn per particle at insertion
  double density_kg_per_m3 = 0.0;    // mass and inertia follow (solid sphere)
};

class ParticleStore {
 public:
  // --- state, one entry per particle ---
  std::vector<Vec3> x;        // position [m]
  std::vector<Vec3> v;        // velocity [m/s]
  std::vector<Vec3> omega;    // angular velocity [rad/s]
  std::vector<Vec3> force;    // total force of the current step [N]
  std::vector<Vec3> torque;   // total torque of the current step [N m]
  /// Σ 3/8 α_i b |F_n| of eq. (6) over the particle's contacts this step [N m]: the magnitude
  /// of the rolling torque −M ω̂ applied at integration. Kept with the particle (permuted and
  /// removed with it), so an insertion or deletion never hands it to another particle.
  std::vector<double> rolling_torque;
  std::vector<double> radius;   // [m]
  std::vector<double> mass;     // [kg]
  std::vector<double> inertia;  // moment of inertia, 2/5 m r^2 [kg m^2]
  std::vector<double> alpha;    // rolling-friction coefficient α_i of eq. (6) [-]
  std::vector<int> material;
  std::vector<ParticleId> id;
  /// The particle's neighbor-list skin, in steps of a quarter of the base skin above it
  /// (particle_skin(): dem/particles/particle_skin.hpp), chosen from its speed at each rebuild;
  /// 0 for a particle inserted since. Kept in checkpoints, so a restart lists the same pairs.
  std::vector<std::uint8_t> skin_level;
  // Coupling hook (implicit drag): F_drag = drag_K (drag_u - v), evaluated with the current v
  // every step. drag_K [kg/s], drag_u [m/s]; extra_force is an explicit extra force [N].
  // These four arrays are empty (no memory, no work in the integrator) until
  // enable_coupling(); a gas-off run never pays for them.
  std::vector<double> drag_K;
  std::vector<Vec3> drag_u;
  std::vector<Vec3> extra_force;
  /// Impulse the drag gave each particle since the coupling last reset it [N s]: the exact
  /// momentum the gas must lose (two-way coupling balance).
  std::vector<Vec3> drag_impulse;

  std::size_t size() const { return x.size(); }
  bool coupled() const { return coupled_; }
  /// Sizes the coupling arrays (zero drag) and keeps them sized from now on.
  void enable_coupling();
  /// Every array holds size() entries (the coupling arrays: or none, while not coupled).
  bool consistent() const;
  bool empty() const { return x.empty(); }

  /// Appends a particle and returns its new global id. Throws InputError on r <= 0 or
  /// a non-positive density.
  ParticleId add(const NewParticle& p);

  /// Removes every particle for which remove(i) is true; survivors keep their relative order.
  /// Returns the number removed.
  std::size_t remove_if(const std::function<bool(std::size_t)>& remove);

  /// Reorders all arrays: new position k holds old particle order[k]. `order` may be shorter
  /// than the store (the particles it leaves out are removed) but names each index once.
  void permute(const std::vector<Index>& order);

  /// After the arrays were written directly (all of them, to one size: particles received
  /// from another rank): marks the lists built for the store as stale, as an insertion or a
  /// re-sort does.
  void arrays_changed() {
    ++generation_;
    ++layout_;
  }
  /// After particles were appended to every array directly (all arrays to one size, the
  /// earlier entries untouched): as an insertion, the lists built for the prefix stay valid
  /// for it (NeighborList::can_append), so their history carries by index, not by id.
  void arrays_appended() { ++generation_; }

  void reserve(std::size_t n);
  ParticleId next_id() const { return next_id_; }
  void set_next_id(ParticleId next) { next_id_ = next; }  // for checkpoints

  /// Bumped on every insertion, deletion or re-sort: neighbor lists built for an older
  /// generation are invalid unless they absorbed the change (NeighborList::append).
  std::uint64_t generation() const { return generation_; }
  /// Bumped only on deletion or re-sort, when the index of an existing particle changes; an
  /// insertion (append) leaves it, so lists built for the prefix stay valid for it.
  std::uint64_t layout() const { return layout_; }

  /// Calls f(array) for every per-particle array (checkpoints, permutation).
  template <class F>
  void for_each_array(F&& f);
  template <class F>
  void for_each_array(F&& f) const;

 private:
  ParticleId next_id_ = 0;
  std::uint64_t generation_ = 0;
  std::uint64_t layout_ = 0;
  bool coupled_ = false;
};

template <class F>
void ParticleStore::for_each_array(F&& f) {
  f(x); f(v); f(omega); f(force); f(torque); f(rolling_torque);
  f(radius); f(mass); f(inertia); f(alpha); f(material); f(id); f(skin_level);
  f(drag_K); f(drag_u); f(extra_force); f(drag_impulse);
}

template <class F>
void ParticleStore::for_each_array(F&& f) const {
  const_cast<ParticleStore*>(this)->for_each_array(
      [&](const auto& a) { f(a); });
}

}  // namespace burden::dem
