find_package(benchmark REQUIRED)
# One benchmark program per bench/*_bench.cc, built to build/bin/.
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(_src ${_benches})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE bigrasp::plugin benchmark::benchmark bigrasp_warnings)
  target_compile_definitions(${_name} PRIVATE BIGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# The validator's accuracy study (validator_accuracy.cc): the defaults against 200 fixed solver
# iterations on every paper grasp; scripts/speed_study runs it with validator_bench.
add_executable(validator_accuracy validator_accuracy.cc)
target_link_libraries(validator_accuracy PRIVATE bigrasp::plugin bigrasp_warnings)
target_compile_definitions(validator_accuracy PRIVATE BIGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# gfo_solution_dump (built only on request): the gfo tests, linked with a wrapper
# around the cone solver that writes every solve's answer in hex floats to
# $CONE_DUMP (cone_solution_dump.cc). A change to the solver is bit-identical when
# the dumps of the builds before and after it are equal:
#   cmake --build build --target gfo_solution_dump
#   CONE_DUMP=/tmp/before.txt build/bin/gfo_solution_dump   (then after; cmp the files)
find_package(GTest REQUIRED)
file(GLOB _gfo_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/gfo/*_test.cc)
add_executable(gfo_solution_dump EXCLUDE_FROM_ALL ${_gfo_tests} cone_solution_dump.cc)
target_link_libraries(gfo_solution_dump PRIVATE bigrasp::gfo GTest::gtest GTest::gtest_main
                      bigrasp_warnings)
target_compile_definitions(gfo_solution_dump PRIVATE
  BIGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BIGRASP_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_options(gfo_solution_dump PRIVATE
  -Wl,--wrap=_ZN7bigrasp3gfo17ConeProgramSolver5SolveERKNS0_11ConeProgramERKNS0_17ConeSolverOptionsERKNS0_13ConeWarmStartE
  -Wl,--wrap=_ZN7bigrasp3gfo16SolveConeProgramERKNS0_11ConeProgramERKNS0_17ConeSolverOptionsERKNS0_13ConeWarmStartE)

# decomposition_time MESH: the CPU time of one convex decomposition (docs/measurements.md).
add_executable(decomposition_time decomposition_time.cc)
target_link_libraries(decomposition_time PRIVATE bigrasp::plugin bigrasp_warnings)
