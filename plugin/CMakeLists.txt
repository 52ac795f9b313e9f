# plugin/: one job per folder. Each library depends only on gfo/, physics/ and the folders listed
# above it:
#   formats/  problem JSON, answer JSON, report JSON, scenario YAML  bigrasp::plugin_formats
#   embed/    the grasp controller in a user's own Bullet world       bigrasp::plugin_embed
#             (formats: a controller reads a scenario's validate: block)
#   batch/    the load sweep, its thread pool, its CSV and summary     bigrasp::plugin_batch
#   view/     the 3-D grasp view, one self-contained HTML page         bigrasp::plugin_view
#   cli/      the `bigrasp` command line (formats, batch, view)        build/bin/bigrasp
#   python/   the Python package bigrasp (formats, batch; pybind11)    build/python/bigrasp
add_subdirectory(formats)
add_subdirectory(embed)
add_subdirectory(batch)
add_subdirectory(view)

# bigrasp::plugin: the three libraries together, for users who want all of the plugin.
add_library(bigrasp_plugin INTERFACE)
add_library(bigrasp::plugin ALIAS bigrasp_plugin)
set_target_properties(bigrasp_plugin PROPERTIES EXPORT_NAME plugin)
target_link_libraries(bigrasp_plugin INTERFACE bigrasp::plugin_formats bigrasp::plugin_embed
                      bigrasp::plugin_batch)
install(TARGETS bigrasp_plugin EXPORT bigraspTargets)

add_subdirectory(cli)
add_subdirectory(python)
