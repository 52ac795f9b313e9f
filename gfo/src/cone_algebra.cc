#include "cone_algebra.h"

#include "bigrasp/gfo/cone_program.h"

namespace bigrasp::gfo {

double MaxStepInCone(const Eigen::VectorXd& u, const Eigen::VectorXd& d, int num_linear,
                     const std::vector<int>& cone_sizes) {
  const internal::ConeLayout K = internal::MakeLayout(num_linear, cone_sizes);
  internal::StepToBoundary step;
  return step.Reset(u, K) ? step.Max(d) : 0.0;
}

double ConeViolation(const Eigen::VectorXd& u, int num_linear, const std::vector<int>& cone_sizes) {
  return -internal::MinEigen(u, internal::MakeLayout(num_linear, cone_sizes));
}

}  // namespace bigrasp::gfo
