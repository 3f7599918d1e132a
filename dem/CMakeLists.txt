# The DEM core library: every .cpp under dem/<concern>/ except the CLI in dem/app.
file(GLOB_RECURSE BURDEN_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER BURDEN_DEM_SOURCES EXCLUDE REGEX "/app/|/parallel/mpi/")
add_library(burden_dem STATIC ${BURDEN_DEM_SOURCES})
target_include_directories(burden_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(burden_dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX fmt::fmt spdlog::spdlog
                                        nlohmann_json::nlohmann_json PkgConfig::TOMLPP)
target_compile_options(burden_dem PRIVATE -Wall -Wextra)
set_target_properties(burden_dem PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The MPI communicator of the decomposition (docs/parallel.md): the only code that calls MPI,
# built where MPI is found; everything else of dem/parallel is in burden_dem.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  add_library(burden_mpi STATIC ${CMAKE_CURRENT_SOURCE_DIR}/parallel/mpi/mpi_communicator.cpp)
  target_link_libraries(burden_mpi PUBLIC burden_dem MPI::MPI_CXX)
  target_compile_options(burden_mpi PRIVATE -Wall -Wextra)
endif()

# The case assembly and sub-commands of the CLI, as a library so that burdenFoam builds its
# DEM from the same case file the same way `burden run` does; the executable is main.cpp.
file(GLOB BURDEN_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
list(FILTER BURDEN_APP_SOURCES EXCLUDE REGEX "/app/main\\.cpp$")
add_library(burden_app STATIC ${BURDEN_APP_SOURCES})
target_link_libraries(burden_app PUBLIC burden_dem CLI11::CLI11)
target_compile_definitions(burden_app PRIVATE BURDEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(burden_app PRIVATE -Wall -Wextra)
set_target_properties(burden_app PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_executable(burden ${CMAKE_CURRENT_SOURCE_DIR}/app/main.cpp)
target_link_libraries(burden PRIVATE burden_app)
# Under mpirun the run is decomposed over the ranks (dem/app/ranks.hpp, docs/parallel.md).
if(TARGET burden_mpi)
  target_link_libraries(burden PRIVATE burden_mpi)
  target_compile_definitions(burden PRIVATE BURDEN_WITH_MPI=1)
endif()
