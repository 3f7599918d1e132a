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
//
// In parallel (burdenFoam -parallel) the DEM is decomposed over the mesh's processors, each
// rank owning the particles of its own cut (dem/parallel; the gas decomposition is
// decomposePar's): collect() sends each of a rank's particles, point to point, to the
// processors whose part of the mesh it may touch (their bounding boxes); each processor does
// the work of its cells for the particles it received (its parcels), and hand_back() sends the
// results to the particles' ranks. No processor holds every particle, and what a rank sends is
// proportional to its own particles (docs/coupling.md, "Parallel exchange").
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "fvCFD.H"
#include "cfd_coupling/lib/cell_point_tets.H"
#include "cfd_coupling/lib/coupling_settings.H"
#include "cfd_coupling/lib/dem_side/dem_bridge.hpp"
#include "cfd_coupling/lib/particle_locator.H"

namespace burden::coupling {

class CouplingCloud {
 public:
  /// A particle as the processor whose cells it is in sees it in one exchange (collect to
  /// hand_back): what the DEM rank owning it sent, and what this processor computed for it.
  struct Parcel {
    std::uint64_t id = 0;
    int source = 0;            // the DEM rank that owns the particle
    std::uint32_t index = 0;   // its index there (DemBridge)
    bool frozen = false;
    Foam::vector position = Foam::Zero;
    Foam::vector velocity = Foam::Zero;  // as sent; from finish_step on with the implicit part
    double radius = 0.0, mass = 0.0;
    double drag_K = 0.0;                 // the K of the sub-steps just run: its share of A
    Foam::vector impulse = Foam::Zero;   // drag impulse of those sub-steps [N s]
    Foam::label cell = -1;               // here; -1: not in this processor's cells
    Foam::vector kick = Foam::Zero;      // implicit part K (U - U*) dt_f [N s] (finish_step)
    Foam::vector gas_velocity = Foam::Zero;  // handed back to the DEM (hand_back)
    Foam::vector drag_force = Foam::Zero;    // K (u - v) with them [N]
  };

  CouplingCloud(const Foam::fvMesh& mesh, const CouplingSettings& settings, DemBridge& dem);

  /// Step 2: the particles to the processors of their cells, located; void fraction into
  /// `voidfraction`, drag impulses of the last `dt_fluid` into the momentum sink. Collective.
  void collect(Foam::volScalarField& voidfraction, double dt_fluid);
  /// Step 3: the coupling term of the gas momentum equation [m/s2, kinematic].
  Foam::tmp<Foam::fvVectorMatrix> momentum_source(Foam::volVectorField& U);
  /// After the PIMPLE loop: with implicit yes the gas equation removed rho V dt A (U - U*)
  /// beyond S (U final, U* the last linearisation point); that part is given to the
  /// particles of the cell (impulse K_i (U - U*) dt each, handed to the DEM by hand_back), so
  /// each exchange balances exactly. Logs "coupling balance: ... relative error e".
  void finish_step(const Foam::volVectorField& U, double dt_fluid);
  /// Step 4: K, u (and the model A pressure force) and the implicit part for every particle
  /// back to its DEM rank. Collective.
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
  /// Particles of all ranks that no processor located (outside the mesh).
  Foam::label particles_outside() const { return outside_; }

  /// The particles this processor received in the last exchange (those in its cells have
  /// cell >= 0; the others only touch its cells with the divided void fraction, or its
  /// bounding box).
  const std::vector<Parcel>& parcels() const { return parcels_; }
  const Foam::volScalarField& implicit_coefficient() const { return A_; }
  /// The exchange's volume over the run (name, value), for summary.json: exchanges, bytes a
  /// rank sent per exchange (largest rank and mean), per particle it owned, parcels sent per
  /// particle owned. Collective.
  std::vector<std::pair<std::string, double>> exchange_volume() const;

 private:
  /// The DEM side of collect(): each own particle (with its drag impulse) to the processors
  /// whose bounding box it may touch; fills parcels_ with what this processor received.
  void send_particles();
  void build_void_fraction(Foam::volScalarField& voidfraction);
  const Foam::fvMesh& mesh_;
  CouplingSettings settings_;
  DemBridge& dem_;
  ParticleLocator locator_;
  CellPointTets tets_;  // the gas velocity at the particles (cellPoint)
  Foam::List<Foam::boundBox> processor_bounds_;  // every processor's part of the mesh
  std::vector<Parcel> parcels_;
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
  // This rank's exchange volume, summed over the exchanges (exchange_volume()).
  double exchanges_ = 0, bytes_sent_ = 0, parcels_sent_ = 0, own_particles_ = 0;
};

/// Writes the particles in this processor's cells as the lagrangian cloud "burdenCloud" of the
/// current time folder: positions, U, d, dragForce, demId (the DEM id).
void write_particle_cloud(const Foam::fvMesh& mesh, const CouplingCloud& cloud);

}  // namespace burden::coupling
