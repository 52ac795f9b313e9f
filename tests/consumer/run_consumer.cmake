# Installs the build tree into a scratch prefix, then configures and builds the consumer
# project against it with find_package(bigrasp), and runs it: it holds a ball with the
# embedding API in its own Bullet world and detaches.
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
# The hands' URDFs are the source tree's (assets are not part of the installed package).
get_filename_component(hands ${CONSUMER_SOURCE_DIR}/../../assets/hands ABSOLUTE)
run(${build}/bigrasp_consumer ${hands})
