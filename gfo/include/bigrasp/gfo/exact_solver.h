#pragma once

#include "bigrasp/gfo/cone_program.h"
#include "bigrasp/gfo/grasp_problem.h"
#include "bigrasp/gfo/grasp_solver.h"

namespace bigrasp::gfo {

/// Conventions of the exact formulation (docs/maths.md):
/// - Hard finger: f_i in the Coulomb cone ||f_i - (n_i'f_i) n_i|| <= mu n_i'f_i,
///   written as c (mu n_i'f, t1_i'f, t2_i'f) in Q^3 (c = max(1, 0.1/mu)) with tangents t1 = unit(n
///   x e_k) (e_k the axis of n's smallest |component|) and t2 = n x t1. mu = 0: f_i = f_n n_i with
///   f_n >= 0 (a linear row, not a degenerate cone).
/// - Soft finger: a moment m_i about n_i (N m) acts on the object besides f_i; it
///   adds n_i m_i to the moment rows of the grasp matrix and |m_i| <= gamma_i n_i'f_i.
///   The finger's torques are tau_i = J_i' f_i + Jr_i' (n_i m_i): Jr_i (3 x m_i,
///   world frame) maps joint rates to the fingertip's angular velocity, so by
///   virtual work Jr_i' maps the moment the fingertip applies to the object to
///   the joint torques that produce it.
/// - Scaling: forces are divided by F = max(|w_force|, |w_moment| / L), lengths by
///   L = max_i |p_i - c| (1 if 0), torques by tau_max (linf, capacity) or by
///   max tau_max (l2); answers are mapped back to SI units. duality_gap and the
///   residuals of GraspSolution are those of the normalised program (relative,
///   dimensionless).
/// - linf: minimise t with |tau_ik| <= t tau_max_ik (t <= 1 is not imposed). t* > 1
///   gives infeasible/torque_limits with phi0 = t* (and the forces of that optimum);
///   a verified certificate of primal infeasibility gives infeasible/no_equilibrium.
/// - l2: solved only when the linf program shows t* <= 1 (+1e-8); minimises
///   sum tau_ik^2 under |tau_ik| <= tau_max_ik * max(1, t*); objective = ||tau||_2.

/// The exact formulation (docs/maths.md) as second-order cone programs, solved by
/// the interior-point method of cone_program.h. Fills status, reason, message,
/// contacts (f, m_n, tau = J^T f [+ Jr^T n m_n]), objective, phi0 (the Phi_0 the
/// grasp needs when infeasible for torque limits), iterations, duality_gap and the
/// residuals. Throws std::invalid_argument (GraspProblem::IsValid's message) for an
/// invalid problem; never throws for a grasp that cannot be held.
GraspSolution SolveExact(const GraspProblem& problem, const SolveOptions& options);

/// What SolveExact did, for tests and diagnostics.
struct ExactSolveDetails {
  ConeProgram linf_program;  ///< the normalised Phi_0 program
  ConeSolverSummary linf;    ///< its solve
  ConeProgram l2_program;    ///< the normalised Phi_1 program (cost l2, when solved)
  ConeSolverSummary l2;
  bool solved_l2 = false;
  double force_scale_N = 1.0;   ///< F
  double length_scale_m = 1.0;  ///< L
  double torque_scale = 1.0;    ///< l2 only: the torque unit (N m), max tau_max
  /// no_equilibrium: a wrench-space certificate y (6, physical units, y'w_e = 1)
  /// with y'(G_i f_i [+ n_i m_i]) >= 0 for every admissible contact force: no
  /// admissible forces can give G f + w_e = 0.
  bool has_certificate = false;
  Vector6d no_equilibrium_y = Vector6d::Zero();
};
GraspSolution SolveExact(const GraspProblem& problem, const SolveOptions& options,
                         ExactSolveDetails* details);

/// The load capacity: the largest s >= 0 such that s * w_e is held within the
/// friction cones and torque limits (one more cone program: maximise s subject to
/// G f + s w_e = 0, the cones and |tau| <= tau_max). +inf, with status optimal and
/// a message, when s is unbounded (a certified ray: forces with zero torque hold any
/// multiple of w_e) and when w_e = 0 (every multiple of a zero load is held).
struct CapacityResult {
  SolveStatus status = SolveStatus::kNumericalError;
  double capacity = 0.0;  ///< s*; +inf when the load can be scaled without bound
  int iterations = 0;
  std::string message;
};
/// Throws std::invalid_argument for an invalid problem, as SolveExact does.
CapacityResult ComputeCapacity(const GraspProblem& problem, const SolveOptions& options);

}  // namespace bigrasp::gfo
