# The batch runner: the load sweep over scenarios, methods and costs, its thread pool, and its
# CSV and summary JSON.
bigrasp_add_library(plugin_batch DIR plugin/batch
                    DEPS bigrasp::gfo bigrasp::physics bigrasp::plugin_formats
                    PRIVATE_DEPS nlohmann_json::nlohmann_json)
