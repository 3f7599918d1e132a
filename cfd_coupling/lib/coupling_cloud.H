#pragma once
// The two-way coupling layer of burdenFoam (CFDEMcoupling's scheme, DESIGN.md "Coupled step").
// Per fluid step:
//   1. the DEM has advanced N sub-steps with the K, u of the last exchange;
//   2. collect(): locate the particles, build the void fraction field, and turn the drag
//      impulse every particle received (recorded by the DEM) into the gas momentum sink of
//      its cell: exactly what the particles gained is what the gas loses;
//   3. the gas solve uses momentum_source(U) (implicit part -A U in the matrix, A = sum K /
//      (rho V), plus the explicit remainder A U* - S; at convergence only -S remains);
//   4. hand_back(U, p): fluid velocity at each particle (interpolated to its position with
//      the `interpolation` scheme), drag coefficient K from the law, and (model A) the
//      pressure-gradient force, back to the DEM for the next sub-steps.
// Every processor runs the same DEM; each computes the particles in its own cells and the
// per-particle results are summed over processors.
#include <unordered_map>
#include <vector>

#include "fvCFD.H"
#include "cfd_coupling/lib/coupling_settings.H"
#include "cfd_coupling/lib/dem_side/dem_bridge.hpp"
#include "cfd_coupling/lib/particle_locator.H"

namespace burden::coupling {

class CouplingCloud {
 public:
  CouplingCloud(const Foam::fvMesh& mesh, const CouplingSettings& settings, DemBridge& dem);

  /// Step 2: locate, void fraction into `voidfraction`, drag impulses of the last `dt_fluid`
  /// into the momentum sink. `first`: no sub-steps ran yet (initialisation).
  void collect(Foam::volScalarField& voidfraction, double dt_fluid);
  /// Step 3: the coupling term of the gas momentum equation [m/s2, kinematic].
  Foam::tmp<Foam::fvVectorMatrix> momentum_source(Foam::volVectorField& U);
  /// After the PIMPLE loop: with implicit yes the gas equation removed rho V dt A (U - U*)
  /// beyond S (U final, U* the last linearisation point); that part is given to the
  /// particles of the cell (impulse K_i (U - U*) dt each), so each exchange balances exactly.
  /// Logs "coupling balance: ... relative error e".
  void finish_step(const Foam::volVectorField& U, double dt_fluid);
  /// Step 4: K, u (and the model A pressure force) for every particle back to the DEM.
  void hand_back(const Foam::volVectorField& U, const Foam::volScalarField& p, double nu);

  /// Momentum the particles gained from drag in the last exchange, summed over processors,
  /// and what the gas equation's sink removes for it [kg m/s]: equal up to round-off.
  Foam::vector particle_momentum_gain() const { return particle_gain_; }
  Foam::vector gas_momentum_loss() const { return gas_loss_; }
  /// The part of the gain the gas did not see (particles outside the mesh).
  Foam::vector lost_momentum() const { return lost_; }
  /// The last exchange after finish_step: particles' gain (DEM impulses + implicit part),
  /// gas loss from the field integrals, and |difference| / larger magnitude.
  Foam::vector particle_exchange() const { return particle_exchange_; }
  Foam::vector gas_exchange() const { return gas_exchange_; }
  double balance_error() const { return balance_error_; }
  Foam::label particles_outside() const { return outside_; }

  /// Per-particle cell (this processor; -1 if not here), last drag force [N] and the gas
  /// velocity handed to the DEM with it [m/s] (zero for particles outside the mesh).
  const std::vector<Foam::label>& cells() const { return cell_; }
  const std::vector<Foam::vector>& drag_force() const { return drag_force_; }
  const std::vector<Foam::vector>& gas_velocity() const { return gas_velocity_; }
  const Foam::volScalarField& implicit_coefficient() const { return A_; }

 private:
  void build_void_fraction(Foam::volScalarField& voidfraction);
  const Foam::fvMesh& mesh_;
  CouplingSettings settings_;
  DemBridge& dem_;
  ParticleLocator locator_;
  std::vector<Foam::label> cell_;
  std::vector<Foam::vector> drag_force_;
  std::vector<Foam::vector> gas_velocity_;
  std::unordered_map<std::uint64_t, double> k_used_;  // K handed to the DEM, by particle id
  Foam::volScalarField A_;         // sum K / (rho V) of the finished sub-steps [1/s]
  Foam::volVectorField S_;         // sum impulse / (rho V dt) [m/s2]
  Foam::volVectorField Ustar_;     // U the implicit part was linearised about
  Foam::vector particle_gain_ = Foam::Zero;
  Foam::vector gas_loss_ = Foam::Zero;
  Foam::vector lost_ = Foam::Zero;
  Foam::vector particle_exchange_ = Foam::Zero;
  Foam::vector gas_exchange_ = Foam::Zero;
  double balance_error_ = 0.0;
  Foam::label outside_ = 0;
  Foam::label clamped_ = 0;
};

/// Writes the particles as the lagrangian cloud "burdenCloud" of the current time folder:
/// positions, U, d, dragForce, origId (the DEM id).
void write_particle_cloud(const Foam::fvMesh& mesh, const DemBridge& dem,
                          const CouplingCloud& cloud);

}  // namespace burden::coupling
