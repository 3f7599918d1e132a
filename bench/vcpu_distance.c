/* How far apart two CPUs are, as the time a cache line takes from one to the other.
 *
 *   cc -O2 -pthread bench/vcpu_distance.c -o vcpu_distance && ./vcpu_distance [cpu_a cpu_b]
 *
 * Two threads, pinned to cpu_a and cpu_b (default 0 and 1), hand a counter back and forth
 * through one cache line; the time per hand-over is printed as "vcpu distance: N ns one way".
 * On a virtual machine the figure changes with where the host places the vCPUs (50-85 ns on
 * one die, 210-240 ns apart on the development machine, docs/performance.md), and with it
 * what a second thread is worth: bench/cases_vs_liggghts.sh prints it before and after. */
#define _GNU_SOURCE
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static _Atomic long line __attribute__((aligned(64)));
static const long kRounds = 200000;

static int pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set);
}

static void* partner(void* arg) {
  if (pin(*(int*)arg) != 0) return (void*)1;
  for (long i = 0; i < kRounds; ++i) {
    while (atomic_load_explicit(&line, memory_order_acquire) != 2 * i + 1) {
    }
    atomic_store_explicit(&line, 2 * i + 2, memory_order_release);
  }
  return NULL;
}

int main(int argc, char** argv) {
  int a = argc > 2 ? atoi(argv[1]) : 0, b = argc > 2 ? atoi(argv[2]) : 1;
  pthread_t t;
  if (pin(a) != 0) {
    fprintf(stderr, "vcpu_distance: cannot run on cpu %d\n", a);
    return 2;
  }
  if (pthread_create(&t, NULL, partner, &b) != 0) return 2;
  struct timespec t0, t1;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  for (long i = 0; i < kRounds; ++i) {
    atomic_store_explicit(&line, 2 * i + 1, memory_order_release);
    while (atomic_load_explicit(&line, memory_order_acquire) != 2 * i + 2) {
    }
  }
  clock_gettime(CLOCK_MONOTONIC, &t1);
  void* failed = NULL;
  pthread_join(t, &failed);
  if (failed) {
    fprintf(stderr, "vcpu_distance: cannot run on cpu %d\n", b);
    return 2;
  }
  const double ns = ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / (2.0 * kRounds);
  printf("vcpu distance: %.0f ns one way (cpu %d - cpu %d)\n", ns, a, b);
  return 0;
}
