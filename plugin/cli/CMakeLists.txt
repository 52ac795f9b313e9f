# The command-line tool, built to build/bin/bigrasp.
file(GLOB _cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_executable(bigrasp_cli ${_cli_sources})
set_target_properties(bigrasp_cli PROPERTIES OUTPUT_NAME bigrasp)
target_compile_definitions(bigrasp_cli PRIVATE BIGRASP_VERSION="${PROJECT_VERSION}")
target_link_libraries(bigrasp_cli PRIVATE bigrasp::plugin_formats bigrasp::plugin_batch
                      bigrasp::plugin_view
                      CLI11::CLI11 nlohmann_json::nlohmann_json yaml-cpp bigrasp_warnings)
install(TARGETS bigrasp_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
