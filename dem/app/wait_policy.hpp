#pragma once
#include <string>

// How the OpenMP threads of `burden` wait at a barrier, chosen before the runtime starts.
//
// GNU OpenMP spins by default (up to GOMP_SPINCOUNT = 300 000 iterations) before it sleeps.
// On a machine with idle cores that is the fastest, but when another process takes a core,
// a thread spinning for a descheduled partner burns the very core the partner needs, at
// every one of the step's barriers: measured on the 2-core development machine with a
// compiler running beside it, the trough bench case (2 threads) ran 35x slower than with the
// passive policy, and the rig case 4.4x (docs/performance.md, "Waiting threads").
// Sleeping at once (OMP_WAIT_POLICY=PASSIVE) cures that but pays a wake-up at every barrier,
// and on this kind of virtual machine a wake-up is dear (an inter-processor interrupt through
// the hypervisor): with a short spin (GOMP_SPINCOUNT=300) the threads of the 1/3-scale rig
// case sleep ~3 times per step, and a spin of 30 000 made the rig 7.5-8.6 % faster and the
// trough 10-25 % faster at 2 threads on an idle machine (docs/performance.md, "The wait at
// the barriers again"). So `burden` looks at the machine when it starts: when nothing else
// is runnable it takes the long spin (kIdleSpinCount), else the short one (kShortSpinCount,
// which on the same trough with a compute job on one core ran 2.32 s against 2.15 passive).
// A job started beside a run later still meets the long spin: set GOMP_SPINCOUNT=300 or
// OMP_WAIT_POLICY=PASSIVE for a run that will share its cores. burdenFoam chooses the same
// way when serial (its gas solve runs on the master thread while the workers spin out their
// count and sleep: the coupled demo's DEM part, five rounds summed, 108 s passive and 82 s
// with the long spin, the gas solve no slower, docs/performance.md "Coupling overhead") and
// takes the short spin with -parallel, whose ranks share the cores.
// libgomp reads these once, when it is loaded, so the program sets GOMP_SPINCOUNT and
// executes itself again — unless the user chose: OMP_WAIT_POLICY or GOMP_SPINCOUNT in the
// environment always win.

namespace burden::app {

/// The spin counts the programs start with (see above).
inline constexpr const char* kShortSpinCount = "300";
inline constexpr const char* kIdleSpinCount = "30000";

/// The spin count for a machine with `other_runnable` threads runnable besides this process
/// (negative: unknown), and why, for the summary's openmp.spin_choice.
struct SpinChoice {
  const char* spin_count;
  std::string why;
};
SpinChoice choose_spin(int other_runnable, bool long_spin_when_idle);

/// Threads runnable on the machine now besides the caller: the median of five reads of
/// /proc/loadavg ("running/total", the caller included) 2 ms apart; -1 when unreadable.
int other_runnable_threads();

/// From main, before anything else: re-executes the program with GOMP_SPINCOUNT =
/// choose_spin(other_runnable_threads(), long_spin_when_idle) and BURDEN_SPIN_CHOICE saying
/// why, when neither OMP_WAIT_POLICY nor GOMP_SPINCOUNT is set. Returns (and the
/// program runs with the runtime's default) when the user set either, or when re-executing
/// fails.
void choose_omp_wait_policy(char** argv, bool long_spin_when_idle = true);

}  // namespace burden::app
