# Coupling tests. Drag laws and the DEM-side tests need no OpenFOAM; the coupled runs through
# burdenFoam are added only when it is built.
find_package(GTest REQUIRED)
include(GoogleTest)
foreach(name test_drag_laws test_settling_dem)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE burden_coupling_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE BURDEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             BURDEN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endforeach()

# The shipped gas meshes cover the flight from the chute outlet to the stock line (reads the
# blockMeshDicts and the DEM case files; no OpenFOAM needed).
find_program(BURDEN_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(BURDEN_SYSTEM_PYTHON)
  add_test(NAME coupled_mesh_coverage
           COMMAND ${BURDEN_SYSTEM_PYTHON} -m unittest -v test_mesh_coverage
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(coupled_mesh_coverage PROPERTIES TIMEOUT 60 LABELS coupled
                       ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
endif()

# Coupled runs through the real programs (tests/coupling/run_coupled.py): only when burdenFoam is
# built and the OpenFOAM utilities and Debian's python3 (with numpy) are there.
if(NOT TARGET burdenFoam)
  return()
endif()
# The gas velocity at particles against a linear field (run_coupled.py interpolation makes the
# meshes and runs it).
add_executable(test_gas_interpolation test_gas_interpolation.C)
target_link_libraries(test_gas_interpolation PRIVATE burden_coupling)
find_program(BURDEN_BLOCKMESH blockMesh)
find_program(BURDEN_DECOMPOSEPAR decomposePar)
find_program(BURDEN_RECONSTRUCTPAR reconstructPar)
find_program(BURDEN_FOAMTOVTK foamToVTK)
find_program(BURDEN_CHECKMESH checkMesh)
find_program(BURDEN_FOAMDICTIONARY foamDictionary)
find_program(BURDEN_MPIRUN mpirun)
# foamDictionary: every driver reads the case's solver controls to check the linear solves.
if(NOT BURDEN_BLOCKMESH OR NOT BURDEN_FOAMTOVTK OR NOT BURDEN_FOAMDICTIONARY
   OR NOT BURDEN_SYSTEM_PYTHON)
  message(STATUS "coupled tests: blockMesh, foamToVTK, foamDictionary or /usr/bin/python3 "
                 "missing; not added")
  return()
endif()
set(_coupled_env "WM_PROJECT_DIR=/usr/share/openfoam"
    "PATH=$<TARGET_FILE_DIR:burdenFoam>:$ENV{PATH}" "OMP_NUM_THREADS=1"
    "OMP_WAIT_POLICY=PASSIVE")
# demo_solves: the shipped cases/demo-gas whole (~40 s on one core), every solve converged.
set(_coupled_tests settling ergun balance restart interpolation demo_solves)
if(BURDEN_DECOMPOSEPAR AND BURDEN_RECONSTRUCTPAR AND BURDEN_MPIRUN)
  list(APPEND _coupled_tests parallel demo_ranks)
endif()
foreach(name IN LISTS _coupled_tests)
  add_test(NAME coupled_${name}
           COMMAND ${BURDEN_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_coupled.py ${name}
                   ${PROJECT_BINARY_DIR}/tests-coupling/${name})
  set_tests_properties(coupled_${name} PROPERTIES TIMEOUT 300 ENVIRONMENT "${_coupled_env}"
                       LABELS coupled)
endforeach()
if(BURDEN_CHECKMESH)
  add_test(NAME coupled_demo_smoke
           COMMAND bash ${PROJECT_SOURCE_DIR}/cases/demo-gas/smoke_test.sh
                   ${PROJECT_BINARY_DIR}/tests-coupling/demo-gas)
  set_tests_properties(coupled_demo_smoke PROPERTIES TIMEOUT 300 ENVIRONMENT "${_coupled_env}"
                       LABELS coupled)
endif()
