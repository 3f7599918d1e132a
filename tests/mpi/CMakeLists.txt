# Tests on real MPI ranks (oversubscribed on a 2-core machine; as root in containers, hence
# --allow-run-as-root).
find_program(BURDEN_MPIEXEC NAMES mpirun mpiexec)

# An MPI test program tests/mpi/<name>.cpp, run as ctest <label>_<np>_ranks for each rank
# count given, one thread per rank.
function(burden_mpi_test name label timeout)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE burden_mpi)
  if(NOT BURDEN_MPIEXEC)
    return()
  endif()
  foreach(np ${ARGN})
    add_test(NAME ${label}_${np}_ranks
             COMMAND ${BURDEN_MPIEXEC} -np ${np} --allow-run-as-root --oversubscribe
                     $<TARGET_FILE:${name}>)
    set_tests_properties(${label}_${np}_ranks PROPERTIES TIMEOUT ${timeout}
                         ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
  endforeach()
endfunction()

# The decomposition's exchange (tests/mpi/test_mpi_exchange.cpp): 1 to 3 ranks.
burden_mpi_test(test_mpi_exchange mpi_exchange 120 1 2 3)
# The step on ranks against one process (tests/mpi/test_mpi_step.cpp): 1 to 4 ranks; also a
# checkpoint made whole and restarted on the ranks (burden_app's, as `burden run` does it).
burden_mpi_test(test_mpi_step mpi_step 300 1 2 3 4)
target_link_libraries(test_mpi_step PRIVATE burden_app)

# `mpirun -np 2 burden run` on the trough case against one process, and checkpoints refused
# under mpirun (tests/mpi/run_ranks.py).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
if(BURDEN_MPIEXEC)
  add_test(NAME mpi_burden_run_2_ranks
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_ranks.py
                   $<TARGET_FILE:burden> ${BURDEN_MPIEXEC} ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work_run_ranks)
  set_tests_properties(mpi_burden_run_2_ranks PROPERTIES TIMEOUT 600)
  # The charging demo on 2 ranks against one process (tests/mpi/charging_ranks.py).
  add_test(NAME mpi_charging_demo_2_ranks
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/charging_ranks.py
                   $<TARGET_FILE:burden> ${BURDEN_MPIEXEC} ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work_charging_ranks)
  set_tests_properties(mpi_charging_demo_2_ranks PROPERTIES TIMEOUT 900)
endif()
