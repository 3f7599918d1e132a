# Smoke tests through the real `burden` binary on the demo case (checker: demo_smoke.py).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(BURDEN_EXE ${CMAKE_BINARY_DIR}/bin/burden)
set(DEMO ${PROJECT_SOURCE_DIR}/cases/pour)
set(SMOKE ${CMAKE_CURRENT_SOURCE_DIR}/demo_smoke.py)
set(WORK ${CMAKE_CURRENT_BINARY_DIR}/work)

add_test(NAME demo_check COMMAND ${BURDEN_EXE} check ${DEMO})
add_test(NAME demo_version COMMAND ${BURDEN_EXE} --version)
set_tests_properties(demo_version PROPERTIES PASS_REGULAR_EXPRESSION "burden [0-9]+\\.[0-9]+")
foreach(mode run bad_input interrupt out_folder)
  add_test(NAME demo_${mode}
           COMMAND ${Python3_EXECUTABLE} ${SMOKE} ${mode} ${BURDEN_EXE} ${DEMO} ${WORK}/${mode})
  set_tests_properties(demo_${mode} PROPERTIES TIMEOUT 300)
endforeach()

# `burden check` on every shipped case (and the validation's reduced cases): each must pass
# validation through the real binary, as a user would first run it.
file(GLOB BURDEN_CASE_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cases/*/case.toml
     ${PROJECT_SOURCE_DIR}/cases/*/*/case.toml)
foreach(case_file ${BURDEN_CASE_FILES})
  get_filename_component(case_dir ${case_file} DIRECTORY)
  file(RELATIVE_PATH case_name ${PROJECT_SOURCE_DIR}/cases ${case_dir})
  string(REPLACE "/" "_" case_test ${case_name})
  add_test(NAME case_check_${case_test} COMMAND ${BURDEN_EXE} check ${case_dir})
  set_tests_properties(case_check_${case_test} PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
endforeach()

# The chute-charging demo end to end through the binary, shortened: feed, chute, instruments,
# stock-line sink, summary with the mass ledger closed and the outlet/rod keys present.
add_test(NAME charging_demo_run
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/charging_smoke.py ${BURDEN_EXE}
                 ${PROJECT_SOURCE_DIR}/cases/demo ${WORK}/charging)
set_tests_properties(charging_demo_run PROPERTIES TIMEOUT 600 ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")

# Physics regression of the step loop, insertion, deletion and neighbor lists (issue 7): the
# inclined-trough case through the binary, hold-up and exit-slab velocity against the values
# of the code before the speed work, within the seed-to-seed scatter (trough_regression.py).
find_program(BURDEN_NUMPY_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME trough_regression
         COMMAND ${BURDEN_NUMPY_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/trough_regression.py check
                 ${BURDEN_EXE} ${PROJECT_SOURCE_DIR}/bench/cases/trough ${WORK}/trough)
set_tests_properties(trough_regression PROPERTIES TIMEOUT 600 ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")

# `burden export-liggghts`: key lines of the trough and demo decks, and (when LIGGGHTS is
# installed; otherwise skipped) 200 LIGGGHTS steps of the trough deck that insert particles.
foreach(mode deck run)
  add_test(NAME export_liggghts_${mode}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/export_liggghts_smoke.py
                   ${mode} ${BURDEN_EXE} ${PROJECT_SOURCE_DIR} ${WORK}/export-liggghts)
  set_tests_properties(export_liggghts_${mode} PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endforeach()

# Issue 9, "nothing lost, ever": refusals before step 0, signals, failed writes, the run-folder
# lock, reruns (checker: reliability_smoke.py).
foreach(mode unit_mistake zero_steps absurd out_untouched signals write_failure lock rerun cli stl
             wait_policy)
  add_test(NAME reliability_${mode}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/reliability_smoke.py ${mode}
                   ${BURDEN_EXE} ${DEMO} ${PROJECT_SOURCE_DIR}/cases/demo ${WORK}/reliability_${mode})
  set_tests_properties(reliability_${mode} PROPERTIES TIMEOUT 300
                       ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
endforeach()

# Issue 9, exact restart: a run stopped by SIGINT / SIGTERM at a random step and restarted
# (twice) ends byte for byte as the uninterrupted run, at 1 and 2 threads, on the pour and the
# charging demo; a restart with a later end time; refused checkpoints; a stop with no rebuild
# ahead and a restart with another thread count (restart_smoke.py).
foreach(mode exact_pour_1 exact_pour_2 exact_charging_1 exact_charging_2 extend refusals
             fallbacks)
  add_test(NAME restart_${mode}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/restart_smoke.py ${mode}
                   ${BURDEN_EXE} ${DEMO} ${PROJECT_SOURCE_DIR}/cases/demo ${WORK}/restart_${mode})
  set_tests_properties(restart_${mode} PROPERTIES TIMEOUT 300
                       ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
endforeach()

# The catalogue of bad inputs (docs/errors.md, scripts/errors_catalogue): every entry through
# the binary with its exit code and message fragment asserted, then the docs section compared
# with what the entries print now.
add_test(NAME error_catalogue
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/error_catalogue.py check
                 ${BURDEN_EXE} ${PROJECT_SOURCE_DIR} ${WORK}/error_catalogue)
set_tests_properties(error_catalogue PROPERTIES TIMEOUT 600 ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
