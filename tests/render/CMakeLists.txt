# Tests of `burden render` (scripts/burden_render.py, scripts/render/). The units need no
# ParaView; render_demo renders the demo through the binary and is skipped (exit 77, with the
# apt command) where ParaView or Xvfb is missing.
# Debian's python3 (matplotlib, numpy and Pillow from python3-matplotlib, tomllib from 3.11),
# as the trough regression in tests/cases takes it.
find_program(BURDEN_RENDER_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT BURDEN_RENDER_PYTHON)
  message(WARNING "no /usr/bin/python3: render tests not registered")
  return()
endif()
add_test(NAME render_test_render_units
         COMMAND "${BURDEN_RENDER_PYTHON}" -m unittest -v test_render_units
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(render_test_render_units PROPERTIES TIMEOUT 120
                     ENVIRONMENT "MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
set(_render_env "MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1;OMP_WAIT_POLICY=PASSIVE")
add_test(NAME render_demo
         COMMAND "${BURDEN_RENDER_PYTHON}" ${CMAKE_CURRENT_SOURCE_DIR}/render_demo.py dem
                 ${CMAKE_BINARY_DIR}/bin/burden ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/work-dem)
set_tests_properties(render_demo PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77
                     ENVIRONMENT "${_render_env}")
# The coupled twin through burdenFoam, where it is built (skipped without OpenFOAM's tools).
if(TARGET burdenFoam)
  add_test(NAME render_coupled_demo
           COMMAND "${BURDEN_RENDER_PYTHON}" ${CMAKE_CURRENT_SOURCE_DIR}/render_demo.py coupled
                   ${CMAKE_BINARY_DIR}/bin/burden ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work-coupled $<TARGET_FILE:burdenFoam>)
  set_tests_properties(render_coupled_demo PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77
                       ENVIRONMENT "${_render_env}" LABELS coupled)
endif()
