#pragma once

#include "bigrasp/gfo/grasp_problem.h"
#include "bigrasp/gfo/grasp_solver.h"

namespace bigrasp::gfo {

/// The exact formulation (design.md 2.2) as second-order cone programs, solved by
/// the interior-point method of cone_program.h. Fills status, reason, message,
/// contacts (f, m_n, tau = J^T f [+ Jr^T n m_n]), objective, phi0 (the Phi_0 the
/// grasp needs when infeasible for torque limits), iterations, duality_gap and the
/// residuals. The problem must already be valid. Never throws for a grasp that
/// cannot be held.
GraspSolution SolveExact(const GraspProblem& problem, const SolveOptions& options);

/// The load capacity: the largest s >= 0 such that s * w_e is held within the
/// friction cones and torque limits (one more cone program).
struct CapacityResult {
  SolveStatus status = SolveStatus::kNumericalError;
  double capacity = 0.0;  ///< s*; +inf when the load can be scaled without bound
  int iterations = 0;
  std::string message;
};
CapacityResult ComputeCapacity(const GraspProblem& problem, const SolveOptions& options);

}  // namespace bigrasp::gfo
