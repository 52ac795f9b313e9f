#include "cone_algebra.h"

#include "bigrasp/gfo/cone_program.h"
#include "bigrasp/gfo/internal/max_step_in_cone.h"

namespace bigrasp::gfo {

double internal::MaxStepInCone(const Eigen::VectorXd& u, const Eigen::VectorXd& d, int num_linear,
                               const std::vector<int>& cone_sizes) {
  const ConeLayout K = MakeLayout(num_linear, cone_sizes);
  StepToBoundary step;
  return step.Reset(u, K) ? step.Max(d) : 0.0;
}

double ConeViolation(const Eigen::VectorXd& u, int num_linear, const std::vector<int>& cone_sizes) {
  return -internal::MinEigen(u, internal::MakeLayout(num_linear, cone_sizes));
}

}  // namespace bigrasp::gfo
