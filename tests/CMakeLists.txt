find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per module: tests/<module>/*_test.cc -> bigrasp_<module>_tests.
# Tests find checked-in data through BIGRASP_SOURCE_DIR.
function(bigrasp_add_module_tests module)
  file(GLOB _sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cc)
  if(NOT _sources)
    return()
  endif()
  add_executable(bigrasp_${module}_tests ${_sources})
  target_link_libraries(bigrasp_${module}_tests PRIVATE ${ARGN} GTest::gtest GTest::gtest_main
                        bigrasp_warnings)
  target_compile_definitions(bigrasp_${module}_tests PRIVATE
    BIGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BIGRASP_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(bigrasp_${module}_tests TEST_PREFIX "${module}." DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS "unit;${module}"
                       ENVIRONMENT "BIGRASP_CACHE_DIR=${PROJECT_BINARY_DIR}/decomposition_cache")
endfunction()

bigrasp_add_module_tests(gfo bigrasp::gfo)
bigrasp_add_module_tests(physics bigrasp::physics)
bigrasp_add_module_tests(plugin bigrasp::plugin nlohmann_json::nlohmann_json)
bigrasp_add_module_tests(view bigrasp::plugin_view bigrasp::plugin_formats
                         nlohmann_json::nlohmann_json)

# The grasp view in headless Chromium (Debian's chromium, chromium-driver, python3-selenium,
# run by the Python CMake found): every page loads without console error, draws the object and the
# arrows, and its time slider moves the object. Screenshots go to the build tree; the
# committed ones in docs/figures come from the same script with --figures docs/figures.
add_test(NAME view.browser
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/view/view_browser_test.py
                 $<TARGET_FILE:bigrasp_cli> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/view
                 --figures ${CMAKE_CURRENT_BINARY_DIR}/view/figures)
set_tests_properties(view.browser PROPERTIES LABELS "view" TIMEOUT 900)

# The installed package works for a downstream project.
add_test(NAME consumer.find_package
         COMMAND ${CMAKE_COMMAND} -DBIGRASP_BINARY_DIR=${PROJECT_BINARY_DIR}
                 -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(consumer.find_package PROPERTIES LABELS "package" TIMEOUT 600)

# Checked-in assets and fixtures equal their generators' output and pass the generators' checks.
foreach(_generator assets/hands/generate_hands.py assets/objects/generate_bottle.py
                   assets/objects/generate_mug.py
                   tests/physics/data/generate_fixtures.py
                   tests/physics/data/generate_mesh_tip_hand.py
                   tests/scenario/data/generate_objects.py)
  get_filename_component(_name ${_generator} NAME_WE)
  add_test(NAME assets.${_name} COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/${_generator} --check)
  set_tests_properties(assets.${_name} PROPERTIES LABELS "assets" TIMEOUT 120)
endforeach()
add_test(NAME assets.hand_grasp_design
         COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/assets/hands/generate_hands.py --grasp-check)
set_tests_properties(assets.hand_grasp_design PROPERTIES LABELS "assets" TIMEOUT 120)

# Bad input on every CLI entry point: one-line message naming file and field, exit code 2.
add_test(NAME robustness.cli COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/robustness/run_cases.py
                                     $<TARGET_FILE:bigrasp_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(robustness.cli PROPERTIES LABELS "robustness" TIMEOUT 900)

add_subdirectory(fuzz)  # libFuzzer targets; only with -DBIGRASP_BUILD_FUZZERS=ON (default OFF)

# configs/*.yaml with an `expect:` block: the CTest scenario suites (label "scenario").
add_subdirectory(scenario)

# `bigrasp solve` on the examples and on bad input: exit codes 0 / 2, answer JSON fields.
add_test(NAME plugin.cli_solve
         COMMAND ${CMAKE_COMMAND} -DBIGRASP_CLI=$<TARGET_FILE:bigrasp_cli>
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli_solve
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/plugin/cli_solve_test.cmake)
set_tests_properties(plugin.cli_solve PROPERTIES LABELS "cli;plugin" TIMEOUT 300)

# bigrasp validate on several scenarios in parallel: same reports as one thread.
add_test(NAME plugin.validate_jobs
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/plugin/validate_jobs.py
                 $<TARGET_FILE:bigrasp_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/validate_jobs)
set_tests_properties(plugin.validate_jobs PROPERTIES LABELS "cli;plugin" TIMEOUT 600)

# pybullet's step, 1/240 s, in `bigrasp validate` (the auto joint impedance law is implicit
# there): the rugby and the first bottle grasp hold through the gravity hold (exit 0).
add_test(NAME plugin.validate_240hz
         COMMAND $<TARGET_FILE:bigrasp_cli> validate ${PROJECT_SOURCE_DIR}/configs/rugby_symmetric.yaml
                 ${PROJECT_SOURCE_DIR}/configs/detergent_a.yaml --time-step-s 0.004166666666666667)
set_tests_properties(plugin.validate_240hz PROPERTIES LABELS "cli;plugin" TIMEOUT 300)

# `bigrasp hand-info` on the shipped hands (against their generator's stated values) and on the
# public-description-style fixture (missing inertials and efforts named, then supplied).
add_test(NAME plugin.hand_info_cli
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/plugin/hand_info_cli.py
                 $<TARGET_FILE:bigrasp_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(plugin.hand_info_cli PROPERTIES LABELS "cli;plugin" TIMEOUT 120)

# The reduced load sweep through the CLI: one scenario, three steps, both
# costs, the exact method; its CSV is checked by ReducedSweepCsv.ShapeAndCostInvariants.
add_test(NAME sweep.reduced
         COMMAND ${CMAKE_COMMAND} -DBIGRASP=$<TARGET_FILE:bigrasp_cli>
                 -DPLUGIN_TESTS=$<TARGET_FILE:bigrasp_plugin_tests>
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/sweep
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/plugin/reduced_sweep.cmake)
set_tests_properties(sweep.reduced PROPERTIES LABELS "sweep" TIMEOUT 300)

# The post-processing Python (scripts/*.py) on the small committed sweep in tests/scripts/data/.
add_test(NAME scripts.post_processing
         COMMAND Python3::Interpreter -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/scripts -v)
set_tests_properties(scripts.post_processing PROPERTIES LABELS "scripts" TIMEOUT 600)

# The Python package (tests/python, pytest) with Debian's interpreter, the one the module is
# built for: bindings equal to the CLI, bad input, threads, and grasp batches on local processes
# and a Dask LocalCluster (2 worker processes over loopback), a worker killed mid-run.
if(TARGET bigrasp_python)
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.pytest PROPERTIES LABELS "python" TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python:${CMAKE_CURRENT_SOURCE_DIR}/python;BIGRASP_CLI=$<TARGET_FILE:bigrasp_cli>;BIGRASP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()

# A computed convex decomposition: export-problem and hand-info never compute one (no cache
# entry), and a limit it exceeds is one line naming object.decomposition.max_pieces, exit 2.
add_test(NAME plugin.decomposition_cli
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/plugin/decomposition_cli.py
                 $<TARGET_FILE:bigrasp_cli> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/decomposition_cli)
set_tests_properties(plugin.decomposition_cli PROPERTIES LABELS "cli;plugin" TIMEOUT 300)

# Every test of this directory caches computed convex decompositions in the build tree, not in
# the user's cache (a test that needs another directory sets its own).
get_property(_bigrasp_dir_tests DIRECTORY PROPERTY TESTS)
foreach(_test IN LISTS _bigrasp_dir_tests)
  set_property(TEST ${_test} APPEND PROPERTY ENVIRONMENT
               "BIGRASP_CACHE_DIR=${PROJECT_BINARY_DIR}/decomposition_cache")
endforeach()
