# libFuzzer targets. Needs clang: configure a separate build dir with
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DBIGRASP_BUILD_FUZZERS=ON
#   cmake --build build-fuzz --target bigrasp_fuzz_problem_solve bigrasp_fuzz_scenario_parse
# (scripts/test --fuzz does this and runs `ctest -L fuzz`).
option(BIGRASP_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
if(NOT BIGRASP_BUILD_FUZZERS)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BIGRASP_BUILD_FUZZERS needs clang (libFuzzer): "
                      "configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

# Coverage instrumentation and sanitizers for all project code (the libraries link
# bigrasp_warnings privately); the fuzz targets add libFuzzer's main at link time.
set(_bigrasp_fuzz_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined
                             -fno-omit-frame-pointer)
target_compile_options(bigrasp_warnings INTERFACE
  $<BUILD_INTERFACE:-fsanitize=fuzzer-no-link ${_bigrasp_fuzz_sanitizers}>)
target_link_options(bigrasp_warnings INTERFACE
  $<BUILD_INTERFACE:-fsanitize=address,undefined>)

# Fixed seed and time so that the CTest run is reproducible in what it explores
# (wall time still varies with machine load); -timeout flags any single input
# that takes longer than 10 s as a hang.
set(BIGRASP_FUZZ_SECONDS 30 CACHE STRING "max_total_time of each CTest fuzz run (s)")

foreach(_target problem_solve scenario_parse)
  add_executable(bigrasp_fuzz_${_target} ${CMAKE_CURRENT_SOURCE_DIR}/${_target}_fuzzer.cc)
  target_link_libraries(bigrasp_fuzz_${_target} PRIVATE bigrasp::plugin bigrasp_warnings)
  target_compile_definitions(bigrasp_fuzz_${_target} PRIVATE
    BIGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(bigrasp_fuzz_${_target} PRIVATE -fsanitize=fuzzer)
  # libFuzzer writes new inputs into the first corpus directory: give it a scratch
  # copy so the checked-in corpus (read-only second directory) stays as committed.
  set(_scratch ${CMAKE_CURRENT_BINARY_DIR}/corpus_${_target})
  add_test(NAME fuzz.${_target}
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
                   UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
                   sh -c "rm -rf '${_scratch}' && mkdir -p '${_scratch}' && exec \"$0\" \"$@\""
                   $<TARGET_FILE:bigrasp_fuzz_${_target}> -seed=1
                   -max_total_time=${BIGRASP_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                   -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/crash_${_target}-
                   ${_scratch} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${_target})
  set_tests_properties(fuzz.${_target} PROPERTIES LABELS "fuzz" TIMEOUT 300)
endforeach()
