# CTest scenario suites: every configs/*.yaml and tests/scenario/*.yaml with a top-level `expect:` key is
# the test scenario.<name> (label `scenario`), run by scenario_check. Drop a file into configs/
# and re-run cmake (the glob and every scenario file are configure dependencies, so editing or
# adding one re-runs cmake at the next build).
add_executable(bigrasp_scenario_check scenario_check.cc)
target_link_libraries(bigrasp_scenario_check PRIVATE bigrasp::plugin bigrasp_warnings)

# Test-only scenarios (fixture hands, objects that are not in configs/) live beside this file.
file(GLOB _bigrasp_scenarios CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/configs/*.yaml
     ${CMAKE_CURRENT_SOURCE_DIR}/*.yaml)
foreach(_file IN LISTS _bigrasp_scenarios)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_file})
  file(STRINGS ${_file} _expect REGEX "^expect:")
  if(NOT _expect)
    continue()
  endif()
  # The test is named after the scenario's `name:` (as the scenario loader names it), or the
  # file's stem when it has none.
  get_filename_component(_name ${_file} NAME_WE)
  file(STRINGS ${_file} _name_line REGEX "^name:[ \t]*[A-Za-z0-9_.-]+")
  if(_name_line)
    string(REGEX REPLACE "^name:[ \t]*([A-Za-z0-9_.-]+).*$" "\\1" _name "${_name_line}")
  endif()
  add_test(NAME scenario.${_name} COMMAND bigrasp_scenario_check ${_file})
  # Computed convex decompositions are cached in the build tree, not in the user's cache.
  set_tests_properties(scenario.${_name} PROPERTIES LABELS "scenario" TIMEOUT 300
                       ENVIRONMENT "BIGRASP_CACHE_DIR=${PROJECT_BINARY_DIR}/decomposition_cache")
endforeach()
