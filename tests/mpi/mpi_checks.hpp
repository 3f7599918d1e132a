#pragma once
// What the MPI test programs share: every rank runs every check; a failed one is printed with
// its rank and counted in `failures`, which decides the program's exit status.
#include <cstdio>
#include <string>

namespace burden::test_mpi {

inline int failures = 0;

inline void expect(bool ok, int rank, const std::string& what) {
  if (!ok) {
    ++failures;
    std::fprintf(stderr, "rank %d: FAILED: %s\n", rank, what.c_str());
  }
}

}  // namespace burden::test_mpi
