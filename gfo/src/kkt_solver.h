#pragma once

// The Newton systems of the interior-point method. With the Nesterov-Todd
// scaling W, Gt = W^-1 G and dzt = W dz, every Newton step solves
//
//   [ P   A'  Gt' ] [ dx  ]   [ bx  ]
//   [ A   0   0   ] [ dy  ] = [ by  ]
//   [ Gt  0   -I  ] [ dzt ]   [ bzt ]
//
// A KktSolver factors a regularised form of this matrix (ECOS: +delta on the
// x block, -delta on the y block, so that it is quasi-definite) once per
// iteration and level, and solves with it; Solve() then removes the
// regularisation's error by iterative refinement against the exact matrix.
// Implementations: StructuredKktSolver (per-block elimination, linear in the
// number of blocks) and DenseKktSolver (a dense LU, the reference).

#include <Eigen/Core>

#include "bigrasp/gfo/cone_program.h"
#include "block_operators.h"

namespace bigrasp::gfo::internal {

class KktSolver {
 public:
  virtual ~KktSolver() = default;

  // Sizes the workspace; operators and options must outlive the solver's use.
  void Setup(const BlockOperators& operators, const ConeSolverOptions& options);

  // Factors the regularised matrix for the current scaled rows (operators'
  // ScaleRows). Levels: 0 static_regularization; 1 the same plus a
  // regularised Schur complement (structured path); 2 fallback_regularization
  // (and the Schur regularisation). False when the factorisation fails.
  virtual bool Factor(int regularization_level) = 0;

  // Solves the system with iterative refinement on all three block rows (ECOS):
  // residuals of the unreduced system, so that the large terms Gt'bzt of a
  // reduced right-hand side cannot hide an error in bx. False when the solution
  // is not finite or no better than zero.
  bool Solve(const Eigen::VectorXd& bx, const Eigen::VectorXd& by, const Eigen::VectorXd& bzt,
             Eigen::VectorXd* dx, Eigen::VectorXd* dy, Eigen::VectorXd* dzt);

  // Residual / (1 + |rhs|) of the last Solve.
  double last_error() const { return last_error_; }

 protected:
  // Implementation-specific sizes (called by Setup after the common ones).
  virtual void Resize() = 0;
  // (cx, cy, cz) = K_reg^-1 (ex, ey, ez) with the current factorisation;
  // ez_is_zero: ez = 0 (its products may be skipped).
  virtual void SolveRegularized(const Eigen::VectorXd& ex, const Eigen::VectorXd& ey,
                                const Eigen::VectorXd& ez, bool ez_is_zero, Eigen::VectorXd* cx,
                                Eigen::VectorXd* cy, Eigen::VectorXd* cz) = 0;
  // True when SolveRegularized computes cz = Gt cx - ez with the product
  // MultiplyScaledG, so that the third block row's residual of a first solve is
  // exactly zero and need not be computed.
  virtual bool SolvesThirdRowExactly() const = 0;

  double regularization(int level) const {
    return level < 2 ? options_->static_regularization : options_->fallback_regularization;
  }

  const BlockOperators* operators_ = nullptr;
  const ConeSolverOptions* options_ = nullptr;
  int n_ = 0, p_ = 0, m_ = 0;

 private:
  Eigen::VectorXd residual_x_, residual_y_, residual_z_;        // of the exact system
  Eigen::VectorXd correction_x_, correction_y_, correction_z_;  // K_reg^-1 residual
  Eigen::VectorXd trial_x_, trial_y_, trial_z_;                 // solution + correction
  Eigen::VectorXd p_times_trial_x_;
  double last_error_ = 0.0;
};

}  // namespace bigrasp::gfo::internal
