#pragma once
// The DEM as the coupling layer sees it: the Simulation `burden run` would build from the same
// case file (burden::app::assemble_case: materials, contact, walls, pour, domain), read and
// written through plain arrays so that OpenFOAM translation units never include Eigen or the
// DEM internals.
//
// Tests and fixed beds can add particles placed by hand from a small placement file (TOML;
// not a case file: materials, time step and contact come from the case file):
//   [[particles]] position_m, velocity_m_per_s, diameter_m, material, frozen
//   [[lattices]]  min_m, max_m, spacing_m, diameter_m, material, frozen (a simple cubic block
//                 whose first centre is min_m + spacing/2, filling the box)
// A frozen particle keeps zero velocity (reset after every DEM step): a fixed packed bed.
//
// On several ranks (burdenFoam -parallel, docs/coupling.md "Parallel exchange") the DEM is
// decomposed as `mpirun burden run` decomposes it (dem/parallel): the particles i = 0 .. size()
// of this bridge are this rank's own, and the calls marked collective must be made by every
// rank alike.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace burden::coupling {

using Vector3 = std::array<double, 3>;

class DemBridge {
 public:
  /// Assembles the case (with `burden run`'s --set overrides) and adds the particles of the
  /// placement file (empty: none). Throws burden::dem::InputError naming file and key. On
  /// several ranks (app::ranks(), set by the program) the DEM is decomposed over them; the
  /// placed particles start on rank 0 and go to their ranks at the first step. Collective.
  static std::unique_ptr<DemBridge> from_case_file(const std::string& case_path,
                                                   const std::vector<std::string>& overrides,
                                                   const std::string& placement_path);
  ~DemBridge();

  std::size_t size() const;
  Vector3 position(std::size_t i) const;
  Vector3 velocity(std::size_t i) const;
  double radius(std::size_t i) const;
  double mass(std::size_t i) const;
  std::uint64_t id(std::size_t i) const;
  /// Whether particle i is held still (placement file, `frozen`).
  bool frozen(std::size_t i) const;

  /// The DEM's ranks (one without mpirun): this one and how many. The same numbering as the
  /// MPI job's (OpenFOAM's processor numbers).
  int rank() const;
  int rank_count() const;
  /// Sends send[r] to rank r and returns what each rank sent here, by rank (one rank: `send`).
  /// Point to point; collective.
  std::vector<std::string> exchange(const std::vector<std::string>& send) const;

  /// Implicit drag F = K (u - v) for the next sub-steps, and an explicit extra force [N].
  void set_coupling(std::size_t i, double drag_K_kg_per_s, const Vector3& gas_velocity,
                    const Vector3& extra_force_N);
  /// Whether set_coupling's extra forces are applied at all (default yes): off where the
  /// coupling never sets one (model B), so the DEM's kicks do not stream them.
  void apply_extra_forces(bool applied);
  /// The K of the drag particle i feels (set_coupling; 0 for one never given one) [kg/s].
  double drag_K(std::size_t i) const;
  /// The drag impulse of particle i since the last call [N s], and resets it to zero.
  Vector3 take_drag_impulse(std::size_t i);
  /// Adds an impulse [N s] to particle i's momentum at once (the implicit gas-side part of
  /// the exchange, see CouplingCloud::finish_step). A frozen particle does not move.
  void apply_impulse(std::size_t i, const Vector3& impulse_N_s);

  /// Collective.
  void advance(std::uint64_t n_steps);
  double time_step_s() const;
  double time_s() const;
  double end_time_s() const;
  /// Total linear momentum of the particles of all ranks [kg m/s] (momentum-balance checks).
  /// Collective.
  Vector3 total_momentum() const;
  /// Every particle of every rank as a CSV line "id,x,y,z,vx,vy,vz,d" [m, m/s] (with a header
  /// line), in id order; rank 0 writes. Collective.
  void write_particles_csv(const std::string& path) const;
  /// End of a charging run (a case with [charging]; nothing otherwise), as `burden run` ends:
  /// writes the instruments' CSVs under <case_dir>/postProcessing/burden/ and keeps their
  /// summary pieces (rods, outlet, landing, ...) for write_summary. Call once, after the loop.
  /// Collective (rank 0 writes).
  void finish(const std::string& case_dir);
  /// summary.json in `burden run`'s layout (the keys a DEM-only run writes, with the charging
  /// run's pieces where the case has one) plus `coupled`.
  /// `parts`: the coupled loop's wall time by part (name, seconds), written as
  /// `coupled_wall_time_by_part_s`; `exchange`: the coupling exchange's volume (name, value),
  /// written as `coupled_exchange`. Collective (totals over the ranks; rank 0 writes).
  using Entries = std::vector<std::pair<std::string, double>>;
  void write_summary(const std::string& path, const std::string& status, double wall_time_s,
                     const Entries& parts = {}, const Entries& exchange = {}) const;

  /// The DEM state now (particles with their coupling arrays, contact histories, feeder,
  /// sinks, instruments), as `burden run` checkpoints it (docs/restart.md), for a restart of
  /// the coupled run from this time (burdenFoam writes it into each time folder it writes).
  /// Collective: every rank's particles go into the one file, which rank 0 writes.
  void write_checkpoint(const std::string& path) const;
  /// Restart: the DEM as `path` holds it. Throws burden::dem::InputError naming the file when
  /// it is damaged or comes from another case or other settings. On several ranks (written on
  /// any number): rank 0 takes the particles and the next step hands them to their ranks, as
  /// `burden run --restart` does. Collective.
  void restore_checkpoint(const std::string& path);

 private:
  struct Impl;
  explicit DemBridge(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace burden::coupling
