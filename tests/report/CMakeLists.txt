# Python tests of scripts/burden_report.py (`burden report` / `burden compare`). They need an
# interpreter with Debian's python3-matplotlib and python3-numpy: the python3 on PATH may be
# another one (e.g. a pyenv shim), so take the first candidate that imports both.
find_package(Python3 COMPONENTS Interpreter QUIET)
set(BURDEN_REPORT_PYTHON "")
foreach(candidate ${Python3_EXECUTABLE} /usr/bin/python3)
  if(NOT BURDEN_REPORT_PYTHON AND EXISTS "${candidate}")
    execute_process(COMMAND "${candidate}" -c "import matplotlib, numpy"
                    RESULT_VARIABLE import_failed OUTPUT_QUIET ERROR_QUIET)
    if(NOT import_failed)
      set(BURDEN_REPORT_PYTHON "${candidate}")
    endif()
  endif()
endforeach()
if(NOT BURDEN_REPORT_PYTHON)
  message(WARNING "no python3 with matplotlib and numpy: report tests not registered "
                  "(apt-get install python3-matplotlib python3-numpy)")
  return()
endif()
foreach(module test_report_units test_report_cli test_compare_classes test_gas_study)
  add_test(NAME report_${module}
           COMMAND "${BURDEN_REPORT_PYTHON}" -m unittest -v ${module}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(report_${module} PROPERTIES TIMEOUT 120 ENVIRONMENT "MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
endforeach()
