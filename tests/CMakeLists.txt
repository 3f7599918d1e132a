# One GoogleTest executable per tests/**/test_*.cpp; every TEST is registered with ctest.
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB_RECURSE BURDEN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dem/test_*.cpp)
foreach(src ${BURDEN_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  # burden_app (case assembly, run support) includes burden_dem.
  target_link_libraries(${name} PRIVATE burden_app GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE BURDEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             BURDEN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # ctest runs two executables at once on two cores: threads must sleep, not spin, while waiting.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600 ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE;OMP_NUM_THREADS=1")
endforeach()
# A checking build (cmake/checks.cmake) runs the unit tests and the fuzz harnesses' corpora only.
if(BURDEN_FUZZ)
  add_subdirectory(fuzz)
endif()
if(NOT BURDEN_SANITIZE)
  # Smoke tests through the real binaries live in tests/cases/CMakeLists.txt.
  add_subdirectory(cases)
  # Tests of the Python report/compare scripts, and of burden render.
  add_subdirectory(report)
  add_subdirectory(render)
  # The decomposition's exchange on MPI ranks (where MPI is found).
  if(TARGET burden_mpi)
    add_subdirectory(mpi)
  endif()
endif()
# Coupling tests (drag laws, DEM side; burdenFoam runs when it is built).
if(TARGET burden_coupling_core)
  add_subdirectory(coupling)
endif()
