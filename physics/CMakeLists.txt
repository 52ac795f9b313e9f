bigrasp_add_library(physics DEPS bigrasp::gfo bigrasp_bullet_float64
                    PRIVATE_DEPS fcl urdfdom::urdfdom_model yaml-cpp)
