#pragma once

#include <Eigen/Core>

#include "bigrasp/gfo/grasp_problem.h"
#include "bigrasp/gfo/grasp_solver.h"

namespace bigrasp::gfo {

/// The formulation of the paper (section IV, eq. 12), reproduced as published
/// (docs/maths.md), in the space of the stacked joint torques T (N m, contact order):
///
///     minimise    Phi(T)
///     subject to  -tau_max <= T <= tau_max                      (bounds)
///                 c1(T) = T' B T <= 0                            (eq. 11)
///                 c2(T) = ||G (J+)' T + w_e||^2 - eps <= 0       (eq. 7, relaxed)
///
/// with f = (J+)' T (eq. 6; J+ = blockdiag(pinv(J_i)), each pinv by Eigen's
/// CompleteOrthogonalDecomposition) and B = J+ (I - (1 + mu^2) N) (J+)'.
///
/// Relaxed equality: NLopt's MMA (LD_MMA) accepts no equality constraints, so the
/// published ||G (J+)' T + w_e||^2 = 0 becomes ||.||^2 <= eps with
/// eps = SolveOptions::paper_equality_eps (default 1e-6 N^2, i.e. a wrench residual
/// of at most 1e-3 N, about the accuracy of the paper's Table I). This keeps the
/// published algorithm (MMA) and the published constraint gradient (eq. 17)
/// unchanged; AUGLAG_EQ would wrap MMA in an augmented Lagrangian, a different
/// algorithm. Measured trade-off: with eps = 1e-8 the feasible shell is so thin that
/// MMA's conservative separable approximations stop within ~10 evaluations of the
/// start; with 1e-6 it reaches the analytic optimum of the antipodal pinch (l2).
///
/// Gradients, exactly as printed:
///  - eq. 15, Phi_0 = max_k |T_k| / tau_max_k: the printed gradient is T_k / tau_max_k
///    at the component k that attains the maximum ("tau_i = tau_max", read as the
///    component at the normalised maximum; the first one on ties) and 0 elsewhere.
///    The sub-gradient of |T_k| / tau_max_k is sign(T_k) / tau_max_k: the sign term is
///    missing from eq. 15 and T_k stands in its place, so the printed value has the
///    right sign but is |T_k| times too large (they agree only where |T_k| = 1 N m).
///    We implement it as printed and do not repair it.
///  - eq. 16, "grad Phi_1 = 2T", is the gradient of ||T||^2, not of Phi_1 = ||T||
///    (eq. 14). For the cost l2, MMA therefore minimises ||T||^2 (the same minimiser),
///    so that the printed gradient is the gradient of the function NLopt sees; the
///    reported objective is Phi_1 = ||T|| (not squared).
///  - eq. 17: grad c1 = 2 B T and grad c2 = 2 (G (J+)')' (G (J+)' T + w_e); both exact.
///
/// Known flaws of the published method (docs/maths.md), which this reproduction
/// keeps and which GraspSolution's diagnostics (cone_violations, pulling_contacts,
/// null_space_torque) expose: the summed cone form lets one finger leave its cone
/// while another compensates; f' M f <= 0 admits -f (pulling); components of T in
/// null(J_i') produce no modelled force.
///
/// Starting point (the paper states none): SolveOptions::paper_start, by default
/// kFeasibleGuess, built from the paper's own quantities only: the minimum-norm
/// solution T0 of eq. 7, then, if T0'BT0 > 0, a step along the internal torque
/// v (null(G (J+)')) of most negative curvature v'Bv, oriented to squeeze (to raise
/// sum_i n_i.f_i; eq. 11 accepts -v as well), 10% past where T'BT = 0. Why not
/// T = 0: it is the apex of the double cone, where grad c1 = 0, and on the antipodal
/// pinch T0 is a saddle of c1 in the squeeze direction; from either, MMA (first order)
/// never learns to squeeze and ends infeasible. The torques of SolveOptions::warm_start
/// replace the start when it has the problem's contact and joint counts. Every start
/// is clamped to the bounds.
///
/// Status: kOptimal when NLopt returns a success code (SUCCESS, STOPVAL_REACHED,
/// FTOL_REACHED or XTOL_REACHED) and the answer satisfies c1 <= paper_constraint_tol
/// and c2 <= paper_constraint_tol; otherwise kNumericalError, with NLopt's result
/// code in the message (MAXEVAL_REACHED included). MMA gives no certificate, so this
/// method never reports kInfeasible. Soft-finger contacts are not part of the
/// published formulation: SolvePaper throws std::invalid_argument for them.
class PaperFormulation {
 public:
  /// `problem` must be valid and have hard-finger contacts only (throws
  /// std::invalid_argument otherwise). Keeps a copy of what it needs.
  explicit PaperFormulation(const GraspProblem& problem);

  int num_variables() const { return static_cast<int>(tau_max_.size()); }
  const Eigen::VectorXd& tau_max() const { return tau_max_; }  ///< stacked limits (N m)
  const Eigen::MatrixXd& JpinvT() const { return JpinvT_; }    ///< (J+)', 3n x N
  const Eigen::MatrixXd& B() const { return B_; }              ///< eq. 11, N x N
  const Eigen::MatrixXd& GJpinvT() const { return GJpinvT_; }  ///< G (J+)', 6 x N

  /// f = (J+)' T, stacked contact forces (N) (eq. 6).
  Eigen::VectorXd Forces(const Eigen::Ref<const Eigen::VectorXd>& T) const;

  /// Phi_0 = max_k |T_k| / tau_max_k (eq. 13) and its gradient as printed (eq. 15).
  double Phi0(const Eigen::Ref<const Eigen::VectorXd>& T) const;
  Eigen::VectorXd Phi0PublishedGradient(const Eigen::Ref<const Eigen::VectorXd>& T) const;
  /// The true sub-gradient sign(T_k) / tau_max_k e_k at the same k, for comparison only.
  Eigen::VectorXd Phi0SubGradient(const Eigen::Ref<const Eigen::VectorXd>& T) const;

  /// ||T||^2, the function whose gradient eq. 16 prints, and that gradient 2T.
  double Phi1Squared(const Eigen::Ref<const Eigen::VectorXd>& T) const;
  Eigen::VectorXd Phi1SquaredPublishedGradient(const Eigen::Ref<const Eigen::VectorXd>& T) const;

  /// c1 = T' B T (N^2) (eq. 11) and its gradient 2 B T (eq. 17).
  double ConeForm(const Eigen::Ref<const Eigen::VectorXd>& T) const;
  Eigen::VectorXd ConeFormPublishedGradient(const Eigen::Ref<const Eigen::VectorXd>& T) const;

  /// ||G (J+)' T + w_e||^2 (N^2) and its gradient (eq. 17); c2 subtracts eps.
  double EqualityResidualSquared(const Eigen::Ref<const Eigen::VectorXd>& T) const;
  Eigen::VectorXd EqualityResidualSquaredPublishedGradient(
      const Eigen::Ref<const Eigen::VectorXd>& T) const;

 private:
  int ArgMaxNormalised(const Eigen::Ref<const Eigen::VectorXd>& T) const;

  Eigen::VectorXd tau_max_;
  Eigen::MatrixXd JpinvT_;
  Eigen::MatrixXd B_;
  Eigen::MatrixXd GJpinvT_;
  Vector6d w_e_;
};

/// The starting point of SolvePaper for `start` (before clamping to the bounds).
Eigen::VectorXd PaperStartingPoint(const PaperFormulation& formulation, const GraspProblem& problem,
                                   PaperStart start);

/// Solves the published formulation with NLopt MMA (see PaperFormulation). Fills
/// status, message, contacts (f = (J+)' T, tau = T), objective (Phi_0 or Phi_1 of
/// T), iterations (NLopt evaluations) and GraspSolution::paper. The common metrics
/// (phi0, hand_force, fdi, cone_violations, ...) are filled by Solve(). The problem
/// and options must be valid.
GraspSolution SolvePaper(const GraspProblem& problem, const SolveOptions& options);

}  // namespace bigrasp::gfo
