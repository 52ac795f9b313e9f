# The files bigrasp reads and writes: problem and answer JSON, report JSON, scenario YAML.
bigrasp_add_library(plugin_formats DIR plugin/formats DEPS bigrasp::gfo bigrasp::physics
                    PRIVATE_DEPS nlohmann_json::nlohmann_json yaml-cpp)
