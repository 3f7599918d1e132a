#pragma once
// How the OpenMP threads of `burden` wait at a barrier, chosen before the runtime starts.
//
// GNU OpenMP spins by default (up to GOMP_SPINCOUNT = 300 000 iterations) before it sleeps.
// On a machine with idle cores that is the fastest, but when another process takes a core,
// a thread spinning for a descheduled partner burns the very core the partner needs, at
// every one of the step's barriers: measured on the 2-core development machine with a
// compiler running beside it, the trough bench case (2 threads) ran 35x slower than with the
// passive policy, and the rig case 4.4x (docs/performance.md, "Waiting threads").
// libgomp reads the policy once, when it is loaded, so `burden` sets OMP_WAIT_POLICY=PASSIVE
// and executes itself again — unless the user chose: OMP_WAIT_POLICY or GOMP_SPINCOUNT in the
// environment always win.

namespace burden::app {

/// From main, before anything else: re-executes the program with OMP_WAIT_POLICY=PASSIVE
/// when neither OMP_WAIT_POLICY nor GOMP_SPINCOUNT is set. Returns (and the program runs
/// with the runtime's default) when the user set either, or when re-executing fails.
void choose_omp_wait_policy(char** argv);

}  // namespace burden::app
