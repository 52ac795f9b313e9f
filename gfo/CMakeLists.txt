bigrasp_add_library(gfo DEPS Eigen3::Eigen PRIVATE_DEPS NLopt::nlopt_cxx Qhull::qhull_r)
# The cone solver takes square roots in its inner loops and never reads errno:
# without errno, sqrt is one instruction (no branch to a libm call per root).
set_source_files_properties(
  src/block_operators.cc src/cone_algebra.cc src/cone_program.cc src/dense_kkt_solver.cc
  src/interior_point_solver.cc src/kkt_solver.cc src/structured_kkt_solver.cc
  PROPERTIES COMPILE_OPTIONS -fno-math-errno)
