# Installs the build tree into a scratch prefix, then configures, builds and runs
# the consumer project against it with find_package(bigrasp).
set(prefix ${BIGRASP_BINARY_DIR}/consumer/install)
set(build ${BIGRASP_BINARY_DIR}/consumer/build)
file(REMOVE_RECURSE ${prefix} ${build})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}")
  endif()
endfunction()
run(${CMAKE_COMMAND} --install ${BIGRASP_BINARY_DIR} --prefix ${prefix})
run(${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR} -B ${build} -DCMAKE_PREFIX_PATH=${prefix}
    -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${build})
run(${build}/bigrasp_consumer)
