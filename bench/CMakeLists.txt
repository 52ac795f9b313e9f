find_package(benchmark REQUIRED)
# One benchmark program per bench/*_bench.cc, built to build/bin/.
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(_src ${_benches})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE bigrasp::plugin benchmark::benchmark bigrasp_warnings)
  target_compile_definitions(${_name} PRIVATE BIGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
