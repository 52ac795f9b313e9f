# CTest `sweep.reduced`: runs the reduced load sweep through the CLI and
# checks its CSV with the gtest ReducedSweepCsv.ShapeAndCostInvariants.
# Variables: BIGRASP (the bigrasp executable), PLUGIN_TESTS (bigrasp_plugin_tests),
# SOURCE_DIR (the source tree), OUT_DIR (where the CSV and JSON go).
foreach(_var BIGRASP PLUGIN_TESTS SOURCE_DIR OUT_DIR)
  if(NOT DEFINED ${_var})
    message(FATAL_ERROR "reduced_sweep.cmake: ${_var} is not set")
  endif()
endforeach()
file(MAKE_DIRECTORY ${OUT_DIR})
set(_csv ${OUT_DIR}/reduced_sweep.csv)
set(_json ${OUT_DIR}/reduced_sweep.json)
file(REMOVE ${_csv} ${_json})

# The same arguments as ReducedOptions() in load_sweep_test.cc.
execute_process(
  COMMAND ${BIGRASP} sweep ${SOURCE_DIR}/configs/rugby_symmetric.yaml --steps 3
          --increment-kg 0.1 --method exact --hold-s 0.5 --min-normal-force 0
          --csv ${_csv} --json ${_json}
  RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "bigrasp sweep exited with ${_rc}")
endif()
if(NOT EXISTS ${_json})
  message(FATAL_ERROR "bigrasp sweep wrote no --json summary")
endif()

execute_process(
  COMMAND ${CMAKE_COMMAND} -E env BIGRASP_SWEEP_CSV=${_csv}
          ${PLUGIN_TESTS} --gtest_filter=ReducedSweepCsv.ShapeAndCostInvariants
  RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _err)
message("${_out}${_err}")
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "the CSV check failed")
endif()
# A filter that matches nothing also exits 0: require that exactly one test passed.
if(NOT _out MATCHES "\\[  PASSED  \\] 1 test")
  message(FATAL_ERROR "the CSV check did not run")
endif()
