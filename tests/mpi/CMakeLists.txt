# The decomposition's exchange on real ranks: mpirun -np 1, 2 and 3 (oversubscribed on a
# 2-core machine; as root in containers, hence --allow-run-as-root).
add_executable(test_mpi_exchange test_mpi_exchange.cpp)
target_link_libraries(test_mpi_exchange PRIVATE burden_mpi)
find_program(BURDEN_MPIEXEC NAMES mpirun mpiexec)
if(BURDEN_MPIEXEC)
  foreach(np 1 2 3)
    add_test(NAME mpi_exchange_${np}_ranks
             COMMAND ${BURDEN_MPIEXEC} -np ${np} --allow-run-as-root --oversubscribe
                     $<TARGET_FILE:test_mpi_exchange>)
    set_tests_properties(mpi_exchange_${np}_ranks PROPERTIES TIMEOUT 120
                         ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
  endforeach()
endif()

# The step on ranks against one process (tests/mpi/test_mpi_step.cpp): 1 to 4 ranks.
add_executable(test_mpi_step test_mpi_step.cpp)
target_link_libraries(test_mpi_step PRIVATE burden_mpi)
if(BURDEN_MPIEXEC)
  foreach(np 1 2 3 4)
    add_test(NAME mpi_step_${np}_ranks
             COMMAND ${BURDEN_MPIEXEC} -np ${np} --allow-run-as-root --oversubscribe
                     $<TARGET_FILE:test_mpi_step>)
    set_tests_properties(mpi_step_${np}_ranks PROPERTIES TIMEOUT 300
                         ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
  endforeach()
endif()

# `mpirun -np 2 burden run` on the trough case against one process, and a charging case
# refused under mpirun (tests/mpi/run_ranks.py).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
if(BURDEN_MPIEXEC)
  add_test(NAME mpi_burden_run_2_ranks
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_ranks.py
                   $<TARGET_FILE:burden> ${BURDEN_MPIEXEC} ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work_run_ranks)
  set_tests_properties(mpi_burden_run_2_ranks PROPERTIES TIMEOUT 600)
endif()
