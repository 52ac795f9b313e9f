#pragma once
// Internal to bigrasp: the cone solver's step to the boundary, exposed for its tests.

#include <Eigen/Core>
#include <vector>

namespace bigrasp::gfo::internal {

// Largest alpha >= 0 (possibly +inf) with u + alpha d in the cone of the given layout
// (num_linear R+ rows, then the second-order cones), given u in K; 0 when u is not in K.
double MaxStepInCone(const Eigen::VectorXd& u, const Eigen::VectorXd& d, int num_linear,
                     const std::vector<int>& cone_sizes);

}  // namespace bigrasp::gfo::internal
