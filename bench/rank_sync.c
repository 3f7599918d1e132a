/* What a step's synchronisation between two MPI ranks costs on this machine, whatever the code:
 * the floor under burden's (or any DEM's) scaling at a given step length (docs/scaling.md).
 *
 *   mpicc -O2 bench/rank_sync.c -o rank_sync
 *   ./rank_sync                                   (one process: the work's own time)
 *   mpirun -np 2 --bind-to core ./rank_sync       (two ranks: the four schemes below)
 *
 * Each "step" is a fixed amount of arithmetic (a dependent chain of multiply-adds, calibrated
 * once to STEP microseconds on one rank alone) and, on two ranks, one of:
 *   independent  no message at all: what the two cores give side by side (the host's share);
 *   blocking     the work, then a 14 kB message each way (the trough's ghost motion) and a
 *                2-double MPI_Allreduce (the rebuild vote): burden's step now;
 *   merged       the work, then one message each way carrying the vote too (the vote folded
 *                into the ghost motion, possible where every rank is a neighbour);
 *   overlapped   the message posted, 80 % of the work (a rank's own pairs), the wait, the
 *                other 20 % (the pairs with ghosts): the best any overlap of the ghost motion
 *                with the owned forces can do, the vote left out.
 * Efficiency = (the work's time alone) / (a step's time in the scheme). Steps of 150 us (a
 * trough rank of burden), 600 us (LIGGGHTS' trough rank) and 2 ms (the rig) are run; each
 * scheme runs `kSteps` steps, and the schemes alternate over `kRounds` rounds (the host's speed
 * drifts within minutes). */
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const int kSteps = 4000;
static const int kRounds = 3;
static const int kMessageBytes = 14000;

static volatile double sink;

/* A dependent chain of multiply-adds: `n` of them. */
static void work(long n) {
  double x = 1.0, y = 0.999999;
  for (long i = 0; i < n; ++i) x = x * y + 1e-9;
  sink = x;
}

/* Iterations of work() taking `us` microseconds here (median of five timings). */
static long calibrate(double us) {
  long n = 100000;
  for (;;) {
    double t[5];
    for (int k = 0; k < 5; ++k) {
      const double t0 = MPI_Wtime();
      work(n);
      t[k] = MPI_Wtime() - t0;
    }
    for (int a = 0; a < 5; ++a)
      for (int b = a + 1; b < 5; ++b)
        if (t[b] < t[a]) { const double s = t[a]; t[a] = t[b]; t[b] = s; }
    if (t[2] > 0.05) return (long)(n * us * 1e-6 / t[2]);
    n *= 4;
  }
}

enum Scheme { kIndependent, kBlocking, kMerged, kOverlapped, kSchemes };
static const char* kNames[kSchemes] = {"independent", "blocking", "merged", "overlapped"};

/* Seconds per step of `scheme` with `n` iterations of work a step. */
static double run_scheme(int scheme, long n, int other, char* out, char* in) {
  MPI_Barrier(MPI_COMM_WORLD);
  const double t0 = MPI_Wtime();
  for (int s = 0; s < kSteps; ++s) {
    MPI_Request r[2];
    double vote[2] = {(double)s, 0.0};
    switch (scheme) {
      case kIndependent: work(n); break;
      case kBlocking:
      case kMerged:
        work(n);
        if (scheme == kMerged) memcpy(out, vote, sizeof vote);
        MPI_Irecv(in, kMessageBytes, MPI_BYTE, other, 1, MPI_COMM_WORLD, &r[0]);
        MPI_Isend(out, kMessageBytes, MPI_BYTE, other, 1, MPI_COMM_WORLD, &r[1]);
        MPI_Waitall(2, r, MPI_STATUSES_IGNORE);
        if (scheme == kBlocking)
          MPI_Allreduce(MPI_IN_PLACE, vote, 2, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
        break;
      case kOverlapped:
        MPI_Irecv(in, kMessageBytes, MPI_BYTE, other, 1, MPI_COMM_WORLD, &r[0]);
        MPI_Isend(out, kMessageBytes, MPI_BYTE, other, 1, MPI_COMM_WORLD, &r[1]);
        work(n * 8 / 10);
        MPI_Waitall(2, r, MPI_STATUSES_IGNORE);
        work(n - n * 8 / 10);
        break;
    }
  }
  double t = (MPI_Wtime() - t0) / kSteps, slowest = 0.0;
  MPI_Allreduce(&t, &slowest, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return slowest;
}

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size > 2) {
    if (rank == 0) fprintf(stderr, "rank_sync: run on 1 or 2 ranks\n");
    MPI_Finalize();
    return 2;
  }
  const double steps_us[] = {150.0, 600.0, 2000.0};
  char* out = calloc(kMessageBytes, 1);
  char* in = calloc(kMessageBytes, 1);
  for (int k = 0; k < 3; ++k) {
    /* One calibration for both ranks (rank 0's), so that they do the same work. */
    long n = calibrate(steps_us[k]);
    MPI_Bcast(&n, 1, MPI_LONG, 0, MPI_COMM_WORLD);
    double alone = 0.0, sum[kSchemes] = {0};
    for (int round = 0; round < kRounds; ++round) {
      /* The work alone, timed on each rank in turn while the other waits. */
      double mine = 0.0;
      for (int r = 0; r < size; ++r) {
        MPI_Barrier(MPI_COMM_WORLD);
        if (r == rank) {
          const double t0 = MPI_Wtime();
          for (int s = 0; s < kSteps / 4; ++s) work(n);
          mine = (MPI_Wtime() - t0) / (kSteps / 4);
        }
      }
      double mean = 0.0;
      MPI_Allreduce(&mine, &mean, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
      alone += mean / size;
      if (size == 2)
        for (int scheme = 0; scheme < kSchemes; ++scheme)
          sum[scheme] += run_scheme(scheme, n, 1 - rank, out, in);
    }
    alone /= kRounds;
    if (rank == 0) {
      printf("step %4.0f us: alone %.1f us", steps_us[k], alone * 1e6);
      for (int scheme = 0; size == 2 && scheme < kSchemes; ++scheme) {
        const double t = sum[scheme] / kRounds;
        printf(", %s %.1f us (efficiency %.3f)", kNames[scheme], t * 1e6, alone / t);
      }
      printf("\n");
      fflush(stdout);
    }
  }
  free(out);
  free(in);
  MPI_Finalize();
  return 0;
}
