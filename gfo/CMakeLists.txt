bigrasp_add_library(gfo DEPS Eigen3::Eigen PRIVATE_DEPS NLopt::nlopt_cxx)
