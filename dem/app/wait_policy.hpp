#pragma once
// How the OpenMP threads of `burden` wait at a barrier, chosen before the runtime starts.
//
// GNU OpenMP spins by default (up to GOMP_SPINCOUNT = 300 000 iterations) before it sleeps.
// On a machine with idle cores that is the fastest, but when another process takes a core,
// a thread spinning for a descheduled partner burns the very core the partner needs, at
// every one of the step's barriers: measured on the 2-core development machine with a
// compiler running beside it, the trough bench case (2 threads) ran 35x slower than with the
// passive policy, and the rig case 4.4x (docs/performance.md, "Waiting threads").
// Sleeping at once (OMP_WAIT_POLICY=PASSIVE) cures that but pays a wake-up at every barrier:
// the trough's short steps (~14 000 particles) ran 15 % slower than spinning on the idle
// machine. A short spin (GOMP_SPINCOUNT=300, a few microseconds) keeps most of both: on the
// same trough window at 2 threads, idle 2.80 s against 3.02 passive and 3.24 spinning; with
// a compute job on one core 2.32 s against 2.15 passive (300 000 spins: 35x slower).
// libgomp reads these once, when it is loaded, so `burden` sets GOMP_SPINCOUNT=300 and
// executes itself again — unless the user chose: OMP_WAIT_POLICY or GOMP_SPINCOUNT in the
// environment always win.

namespace burden::app {

/// The spin count `burden` and `burdenFoam` start with (see above).
inline constexpr const char* kDefaultSpinCount = "300";

/// From main, before anything else: re-executes the program with GOMP_SPINCOUNT =
/// kDefaultSpinCount when neither OMP_WAIT_POLICY nor GOMP_SPINCOUNT is set. Returns (and the
/// program runs with the runtime's default) when the user set either, or when re-executing
/// fails.
void choose_omp_wait_policy(char** argv);

}  // namespace burden::app
