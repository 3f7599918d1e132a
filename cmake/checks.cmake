# Checking builds (issue 9), each in a build folder of its own (scripts/sanitize, scripts/fuzz):
#   BURDEN_SANITIZE  AddressSanitizer + UndefinedBehaviorSanitizer on every target; any report
#                    stops the program (no recovery), so a test with a finding fails.
#   BURDEN_FUZZ      the libFuzzer harnesses of tests/fuzz (clang only; implies BURDEN_SANITIZE).
# A checking build leaves out what runs the real programs (OpenFOAM, the Python case tests):
# it builds the unit tests and the harnesses only.
option(BURDEN_SANITIZE "Build with -fsanitize=address,undefined (use a Debug build folder)" OFF)
option(BURDEN_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; implies BURDEN_SANITIZE)"
       OFF)

if(BURDEN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BURDEN_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(BURDEN_SANITIZE ON)
  # Coverage feedback in every library; only the harnesses link the fuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(BURDEN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # -O2: Eigen needs its inlining (at -O1 the charging-run test took 50x its Release time); the
  # Debug build type keeps every assert, -fno-omit-frame-pointer the stacks readable.
  add_compile_options(-O2)
  # The sanitizers' instrumentation keeps clang from vectorising the contact batch's
  # `omp simd` loop, and it says so once per contact model: expected here, not a defect.
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_compile_options(-Wno-pass-failed)
  endif()
endif()
