# The embedding API: hands and an object attached to a user's Bullet world, and the controller
# that holds the grasp there. It reads scenarios (formats) only to configure a controller.
bigrasp_add_library(plugin_embed DIR plugin/embed
                    DEPS bigrasp::gfo bigrasp::physics bigrasp::plugin_formats)
