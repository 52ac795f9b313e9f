bigrasp_add_library(plugin DEPS bigrasp::gfo bigrasp::physics PRIVATE_DEPS nlohmann_json::nlohmann_json yaml-cpp)

# The command-line tool, built to build/bin/bigrasp.
file(GLOB _cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cc)
add_executable(bigrasp_cli ${_cli_sources})
set_target_properties(bigrasp_cli PROPERTIES OUTPUT_NAME bigrasp)
target_include_directories(bigrasp_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(bigrasp_cli PRIVATE BIGRASP_VERSION="${PROJECT_VERSION}")
target_link_libraries(bigrasp_cli PRIVATE bigrasp::plugin CLI11::CLI11 nlohmann_json::nlohmann_json
                      yaml-cpp bigrasp_warnings)
install(TARGETS bigrasp_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
