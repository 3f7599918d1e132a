cmake_minimum_required(VERSION 3.20)
project(burden VERSION 0.1.0 LANGUAGES CXX)

# C++17: OpenFOAM v1912 headers do not compile as C++20 (see ../shared/notes).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BURDEN_BUILD_TESTS "Build the test suite" ON)
option(BURDEN_BUILD_COUPLING "Build cfd_coupling and burdenFoam when OpenFOAM is found" ON)
option(BURDEN_BUILD_BENCH "Build the benchmarks in bench/ (not part of the tests)" OFF)
option(BURDEN_NATIVE "Compile for this machine's processor (-march=native): the contact loop is
  vectorised with its widest vectors (AVX2, AVX-512)" ON)
include(cmake/checks.cmake)

# For every target alike: Eigen's alignment follows the instruction set, so objects that share
# its types must share the flags. Built on the machine that runs it, as users build burden.
include(CheckCXXCompilerFlag)
if(BURDEN_NATIVE)
  check_cxx_compiler_flag(-march=native BURDEN_HAS_MARCH_NATIVE)
  if(BURDEN_HAS_MARCH_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()
# sqrt without the errno branch, so that it vectorises (burden never reads errno after math).
add_compile_options(-fno-math-errno)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)

add_subdirectory(dem)
if(BURDEN_BUILD_COUPLING)
  add_subdirectory(cfd_coupling)
endif()
if(BURDEN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(BURDEN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
