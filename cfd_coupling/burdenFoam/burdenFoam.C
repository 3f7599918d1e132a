// burdenFoam: transient incompressible volume-averaged Navier-Stokes (PIMPLE) for the gas,
// two-way coupled to the burden DEM (DESIGN.md, "Coupled step"). Per fluid step
// dt_f = couplingInterval x dt_DEM: the DEM advances its sub-steps with the last drag
// coefficients, the coupling layer turns the recorded drag impulses into the gas momentum
// sink and the particle volumes into the void fraction, the gas is solved, and the new drag
// coefficients go back to the DEM. Model A or B of Zhou et al. (2010); OpenFOAM turbulence
// models, fvOptions and function objects as in pimpleFoam.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>

#include "fvCFD.H"
#include "fvOptions.H"
#include "pimpleControl.H"
#include "singlePhaseTransportModel.H"
#include "turbulentTransportModel.H"
#include "zeroGradientFvPatchFields.H"
#include "cfd_coupling/lib/coupling_cloud.H"
#include "dem/app/ranks.hpp"
#include "dem/app/wait_policy.hpp"
#ifdef BURDEN_WITH_MPI
#include "dem/parallel/mpi/mpi_communicator.hpp"
#endif

namespace {

/// The coupled step's wall time by part (issue 11: where the coupling's cost goes), charged
/// between marks as the DEM's StageTimes does.
class PartClock {
 public:
  using Clock = std::chrono::steady_clock;
  enum Part { dem, particles_to_gas, gas_solve, gas_to_particles, output, count };
  void mark(Part p) {
    const Clock::time_point now = Clock::now();
    seconds_[p] += std::chrono::duration<double>(now - last_).count();
    last_ = now;
  }
  std::vector<std::pair<std::string, double>> parts() const {
    static const char* const names[count] = {"dem", "particles_to_gas", "gas_solve",
                                             "gas_to_particles", "output"};
    std::vector<std::pair<std::string, double>> out;
    for (int k = 0; k < count; ++k) out.emplace_back(names[k], seconds_[k]);
    return out;
  }

 private:
  double seconds_[count] = {};
  Clock::time_point last_ = Clock::now();
};

// The DEM's state in each time folder burdenFoam writes: what a restart from it reads.
const char* const kDemCheckpoint = "burdenCheckpoint.bin";

/// Restores the DEM from <start time>/burdenCheckpoint.bin when the run starts from a time
/// folder burdenFoam wrote; a later start time without one is refused (the gas and the
/// particles would be at different times). Returns true when restored.
bool restart_dem(const Time& runTime, burden::coupling::DemBridge& dem) {
  const fileName checkpoint = runTime.globalPath() / runTime.timeName() / kDemCheckpoint;
  if (!isFile(checkpoint)) {
    if (runTime.startTime().value() > 0)
      FatalErrorInFunction << "the run starts at t = " << runTime.timeName() << " s but "
                           << checkpoint << " (the DEM state of that time) is missing; start "
                           << "from a time folder burdenFoam wrote (startFrom latestTime), or "
                           << "from 0" << exit(FatalError);
    return false;
  }
  try {
    dem.restore_checkpoint(checkpoint);
  } catch (const std::exception& e) {
    FatalErrorInFunction << e.what() << exit(FatalError);
  }
  const double dt = dem.time_step_s();
  if (std::abs(dem.time_s() - runTime.value()) > 0.5 * dt)
    FatalErrorInFunction << checkpoint << " holds the DEM at t = " << dem.time_s()
                         << " s, not at the folder's time " << runTime.value() << " s"
                         << exit(FatalError);
  Info << "DEM restarted from " << checkpoint << " (t = " << dem.time_s() << " s)" << nl << endl;
  return true;
}

}  // namespace

int main(int argc, char* argv[]) {
  // How the DEM's OpenMP threads wait at barriers, unless the user chose
  // (dem/app/wait_policy.hpp). Serial on an idle machine: the long spin, as `burden run`
  // takes it. The gas solve runs on the master thread while the workers spin out their count
  // (well under a millisecond) and sleep, so they do not take its core, and the DEM's own
  // barriers stay cheap (the demo's DEM part, five rounds summed: 108 s passive, 82 s). With
  // -parallel several ranks share the cores: the short spin. May execute the program again.
  const bool parallel = std::any_of(argv + 1, argv + argc,
                                    [](const char* a) { return std::strcmp(a, "-parallel") == 0; });
  burden::app::choose_omp_wait_policy(argv, /*long_spin_when_idle=*/!parallel);
  burden::app::tune_mpi_transport();  // before OpenFOAM starts MPI (setRootCase)
  argList::addNote("Transient incompressible volume-averaged gas solver two-way coupled to the "
                   "burden DEM (constant/couplingProperties).");
  argList::addOption("demThreads", "N",
                     "the DEM's OpenMP threads on each rank, instead of demCase's "
                     "simulation.threads (Allrun.parallel: the cores over the ranks)");
#include "setRootCase.H"
#ifdef BURDEN_WITH_MPI
  // burdenFoam -parallel: the DEM is decomposed over the same ranks as the mesh, on a
  // communicator of its own (docs/coupling.md, "Parallel exchange").
  if (Pstream::parRun())
    burden::app::ranks().set(burden::dem::parallel::MpiCommunicator::duplicate_of(MPI_COMM_WORLD));
#endif
#include "createTime.H"
#include "createMesh.H"
  pimpleControl pimple(mesh);
#include "createFields.H"

  // Fluid step = couplingInterval DEM steps (the DEM step is set by its case file).
  const double dtFluid = coupling.interval * dem->time_step_s();
  if (mag(runTime.deltaTValue() - dtFluid) > 1e-9 * dtFluid) {
    Info << "burdenFoam: deltaT " << runTime.deltaTValue() << " replaced by couplingInterval x "
         << "DEM time step = " << dtFluid << " s" << endl;
  }
  // adjust = false: an adjustableRunTime writeControl would shorten the gas step to hit write
  // times and the gas clock would drift from the DEM's (which always advances whole sub-steps).
  runTime.setDeltaT(dtFluid, false);
  // DEM sub-steps left until endTime, counted as `burden run` counts its steps (it stops once
  // time + dt/2 >= end): the last fluid step is shortened to them, so both twins end together.
  const double endTime = runTime.endTime().value();
  const auto demStepsLeft = [&]() -> label {
    const double left = (endTime - dem->time_s()) / dem->time_step_s() - 0.5;
    return left > 0 ? label(std::ceil(left - 1e-9)) : 0;
  };

  // Restart (startFrom latestTime): the DEM goes on from the checkpoint written with the
  // start time's folder; the gas from that folder's fields (phi included, as solved).
  const bool restarted = restart_dem(runTime, *dem);

  // Initial exchange: void fraction of the initial particles, flux of eps U, first K.
  cloud.collect(voidfraction, dtFluid);
  voidfraction.oldTime();
  if (!restarted) phi = fvc::flux(volVectorField("epsU", voidfraction * U));
  cloud.hand_back(U, p, nuGas);
  turbulence->validate();

  const auto wallStart = std::chrono::steady_clock::now();
  const auto wallSeconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
  };
  // summary.json of the DEM in `burden run`'s layout, in the (undecomposed) case folder.
  const std::string summaryPath = runTime.globalPath() / "summary.json";

  PartClock clock;
  Info << "\nStarting time loop\n" << endl;
  label subSteps = min(label(coupling.interval), demStepsLeft());
  double dtStep = subSteps * dem->time_step_s();
  if (subSteps > 0 && subSteps < label(coupling.interval)) runTime.setDeltaT(dtStep, false);
  while (subSteps > 0 && runTime.run()) {
    ++runTime;
    Info << "Time = " << runTime.timeName() << nl << endl;

    clock.mark(PartClock::output);
    dem->advance(subSteps);
    clock.mark(PartClock::dem);
    cloud.collect(voidfraction, dtStep);
    clock.mark(PartClock::particles_to_gas);

    while (pimple.loop()) {
#include "UEqn.H"
      while (pimple.correct()) {
#include "pEqn.H"
      }
      if (pimple.turbCorr()) {
        laminarTransport.correct();
        turbulence->correct();
      }
    }
    clock.mark(PartClock::gas_solve);
    cloud.finish_step(U, dtStep);
    cloud.hand_back(U, p, nuGas);
    clock.mark(PartClock::gas_to_particles);

    if (runTime.writeTime()) {
      burden::coupling::write_particle_cloud(mesh, cloud);
      // Every rank's particles in one file and one checkpoint, in the case folder's time
      // folder, which the master writes (collective).
      const fileName timeDir = runTime.globalPath() / runTime.timeName();
      if (Pstream::master()) mkDir(timeDir);
      dem->write_particles_csv(timeDir / "burdenParticles.csv");
      dem->write_checkpoint(timeDir / kDemCheckpoint);
      dem->write_summary(summaryPath, "running", wallSeconds(), clock.parts(),
                         cloud.exchange_volume());
    }
    runTime.write();
    runTime.printExecutionTime(Info);
    subSteps = min(label(coupling.interval), demStepsLeft());
    if (subSteps > 0 && subSteps < label(coupling.interval)) {
      dtStep = subSteps * dem->time_step_s();
      runTime.setDeltaT(dtStep, false);
    }
  }
  // The charging run's instruments (postProcessing/burden/) in the gas case, as burden run
  // (collective; the master writes).
  clock.mark(PartClock::output);
  dem->finish(runTime.globalPath());
  dem->write_summary(summaryPath, "completed", wallSeconds(), clock.parts(),
                     cloud.exchange_volume());
  // Where the coupled loop's time went, as `burden run` ends its log with its stages.
  Info << "coupled wall time by part:";
  for (const auto& [name, seconds] : clock.parts())
    Info << " " << name.c_str() << " " << seconds << " s";
  Info << nl;
  Info << "DEM summary: " << summaryPath << nl << "End\n" << endl;
  return 0;
}
