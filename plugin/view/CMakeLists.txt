# The 3-D grasp view (bigrasp::plugin_view): one self-contained HTML page per grasp.
# web/ holds the page and its script; embed.mjs bundles the script with three.js from
# web/node_modules (installed by scripts/setup with `npm ci`) and writes them into a generated
# source, so the library and the installed `bigrasp` binary carry them: no file is read and
# nothing is downloaded when a page is written or opened.
set(_web ${CMAKE_CURRENT_SOURCE_DIR}/web)
find_program(BIGRASP_NODE NAMES node nodejs)
if(NOT BIGRASP_NODE OR NOT EXISTS ${_web}/node_modules/three/package.json
   OR NOT EXISTS ${_web}/node_modules/esbuild/package.json)
  message(FATAL_ERROR "bigrasp: the grasp view needs node and the npm packages of "
                      "plugin/view/web: run scripts/setup (or `npm ci` in ${_web})")
endif()
set(_generated ${CMAKE_CURRENT_BINARY_DIR}/grasp_view_assets.cc)
add_custom_command(
  OUTPUT ${_generated}
  COMMAND ${BIGRASP_NODE} ${_web}/embed.mjs ${_generated}
  DEPENDS ${_web}/embed.mjs ${_web}/view.js ${_web}/page.html ${_web}/package-lock.json
          ${_web}/node_modules/three/package.json
  COMMENT "Bundling three.js and the grasp view's page"
  VERBATIM)

bigrasp_add_library(plugin_view DIR plugin/view DEPS bigrasp::gfo bigrasp::physics
                    PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_sources(bigrasp_plugin_view PRIVATE ${_generated})
target_include_directories(bigrasp_plugin_view PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
