# libFuzzer harnesses (BURDEN_FUZZ builds; scripts/fuzz runs each for a while). Each feeds one
# kind of user input through the path `burden check` / `burden run` take; only InputError is an
# expected outcome. As ctest tests, each replays its seeds once: tests/fuzz/corpus/<name>/ (real
# inputs, and every input that once found a bug) or, for checkpoints, real checkpoints that
# fuzz_checkpoint_seeds writes with this build's encoder into fuzz/seeds/checkpoint.
set(BURDEN_CHECKPOINT_SEEDS ${PROJECT_BINARY_DIR}/fuzz/seeds/checkpoint)
add_executable(fuzz_checkpoint_seeds checkpoint_seeds.cpp)
target_link_libraries(fuzz_checkpoint_seeds PRIVATE burden_dem)
add_test(NAME fuzz_checkpoint_seeds COMMAND fuzz_checkpoint_seeds ${BURDEN_CHECKPOINT_SEEDS})
set_tests_properties(fuzz_checkpoint_seeds PROPERTIES FIXTURES_SETUP checkpoint_seeds LABELS fuzz)

foreach(name case_file set stl sizes_csv checkpoint)
  add_executable(fuzz_${name} fuzz_${name}.cpp fuzz_init.cpp)
  target_link_libraries(fuzz_${name} PRIVATE burden_app)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${name} PRIVATE BURDEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(name STREQUAL "checkpoint")
    set(seeds ${BURDEN_CHECKPOINT_SEEDS})
    add_dependencies(fuzz_checkpoint fuzz_checkpoint_seeds)
  else()
    set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
  add_test(NAME fuzz_${name}_corpus COMMAND fuzz_${name} -runs=0 ${seeds})
  set_tests_properties(fuzz_${name}_corpus PROPERTIES TIMEOUT 300 LABELS fuzz
                       ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;OMP_NUM_THREADS=1")
endforeach()
set_tests_properties(fuzz_checkpoint_corpus PROPERTIES FIXTURES_REQUIRED checkpoint_seeds)
