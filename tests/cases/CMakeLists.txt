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

# Issue 9, "nothing lost, ever": refusals before step 0, signals, failed writes, the run-folder
# lock, reruns (checker: reliability_smoke.py).
foreach(mode unit_mistake zero_steps absurd out_untouched signals write_failure lock rerun cli stl)
  add_test(NAME reliability_${mode}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/reliability_smoke.py ${mode}
                   ${BURDEN_EXE} ${DEMO} ${PROJECT_SOURCE_DIR}/cases/demo ${WORK}/reliability_${mode})
  set_tests_properties(reliability_${mode} PROPERTIES TIMEOUT 300
                       ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
endforeach()
