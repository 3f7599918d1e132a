# The bridge between the DEM and OpenFOAM (DESIGN.md, "Coupled step").
#   burden_coupling_core   drag laws and the DEM bridge; plain C++, no OpenFOAM header
#   burden_coupling        the OpenFOAM-side coupling layer (locate, void fraction, exchange)
#   burdenFoam             the coupled volume-averaged PIMPLE solver (+ the roundOffFloored
#                          linear solver, lib/round_off_floored_solver.H)
# The last two are built only when OpenFOAM v1912 is found (cmake/OpenFOAMv1912.cmake).

add_library(burden_coupling_core STATIC lib/drag/drag_laws.cpp lib/dem_side/dem_bridge.cpp)
target_include_directories(burden_coupling_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(burden_coupling_core PUBLIC burden_app burden_dem)
target_compile_options(burden_coupling_core PRIVATE -Wall -Wextra)
set_target_properties(burden_coupling_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# A checking build (cmake/checks.cmake) stops here: OpenFOAM's libraries are not instrumented.
if(BURDEN_SANITIZE)
  return()
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/OpenFOAMv1912.cmake)
if(NOT BURDEN_OPENFOAM_FOUND)
  return()
endif()

# OpenFOAM translation units are expensive (15-25 s, 0.5 GB each): keep them few.
add_library(burden_coupling STATIC lib/coupling_cloud.C lib/cloud_output.C lib/cell_point_tets.C)
# No fused multiply-adds in the coupling's arithmetic: it rounds as OpenFOAM's library does
# (cell_point_tets.C needs that), and a particle's drag does not change with what the inliner
# made of the code around it (with -march=native, which products GCC fused into adds
# depended on unrelated edits of coupling_cloud.C).
target_compile_options(burden_coupling PRIVATE -ffp-contract=off)
target_include_directories(burden_coupling PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(burden_coupling PUBLIC burden_coupling_core burden::openfoam)

# round_off_floored_solver.C registers a linear solver by static objects: linked into the
# executable, as an archive member nothing refers to would be dropped.
add_executable(burdenFoam burdenFoam/burdenFoam.C lib/round_off_floored_solver.C)
target_include_directories(burdenFoam PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/burdenFoam)
target_link_libraries(burdenFoam PRIVATE burden_coupling)
# burdenFoam -parallel decomposes the DEM over the same ranks (docs/coupling.md).
if(TARGET burden_mpi)
  target_link_libraries(burdenFoam PRIVATE burden_mpi)
  target_compile_definitions(burdenFoam PRIVATE BURDEN_WITH_MPI=1)
endif()
