#include "kkt_solver.h"

#include <algorithm>
#include <cstdio>

#include "dense_kernels.h"

namespace bigrasp::gfo::internal {

void KktSolver::Setup(const BlockOperators& operators, const ConeSolverOptions& options) {
  operators_ = &operators;
  options_ = &options;
  const ConeProgram& program = operators.program();
  n_ = program.num_vars();
  p_ = program.num_equalities();
  m_ = program.num_rows();
  for (Eigen::VectorXd* v : {&residual_x_, &correction_x_, &p_times_trial_x_, &trial_x_})
    v->resize(n_);
  for (Eigen::VectorXd* v : {&residual_y_, &correction_y_, &trial_y_}) v->resize(p_);
  for (Eigen::VectorXd* v : {&residual_z_, &correction_z_, &trial_z_}) v->resize(m_);
  Resize();
}

bool KktSolver::Solve(const Eigen::VectorXd& bx, const Eigen::VectorXd& by,
                      const Eigen::VectorXd& bzt, Eigen::VectorXd* dx, Eigen::VectorXd* dy,
                      Eigen::VectorXd* dzt) {
  const ConeProgram& P = operators_->program();
  const ConeSolverOptions& opt = *options_;
  const int p = p_;
  const double bz_norm = bzt.lpNorm<Eigen::Infinity>();
  const double bnorm =
      std::max({bx.lpNorm<Eigen::Infinity>(), p > 0 ? by.lpNorm<Eigen::Infinity>() : 0.0, bz_norm});
  const double tolerance = opt.refinement_tolerance * (1.0 + bnorm);
  // err: residual of the current solution. A refinement correction is kept only
  // when it lowers the residual: near the optimum the regularised factorisation
  // can make a correction worse, and the better solution before it is the one to
  // return. (The first solve is always taken: refinement may still repair it.)
  double err = kInf;
  for (int it = 0; it <= opt.max_refinement_steps; ++it) {
    // The first solve takes the right-hand side itself, the later ones the residuals.
    if (it == 0) {
      // bz_norm == 0: e.g. W^-1 h of a program with h = 0.
      SolveRegularized(bx, by, bzt, bz_norm == 0.0, &correction_x_, &correction_y_, &correction_z_);
      // The solution so far is zero: the correction is the solution.
      trial_x_.swap(correction_x_);
      trial_y_.swap(correction_y_);
      trial_z_.swap(correction_z_);
    } else {
      SolveRegularized(residual_x_, residual_y_, residual_z_, false, &correction_x_, &correction_y_,
                       &correction_z_);
      trial_x_ = *dx + correction_x_;
      trial_y_ = *dy + correction_y_;
      trial_z_ = *dzt + correction_z_;
    }
    // Residuals of the exact (unregularised) system: the next right-hand side.
    residual_x_ = bx;
    if (P.has_quadratic()) {
      operators_->MultiplyP(trial_x_, &p_times_trial_x_);
      residual_x_ -= p_times_trial_x_;
    }
    if (p > 0) SubtractATransposeTimes(P.A, trial_y_, &residual_x_);
    operators_->SubtractScaledGTranspose(trial_z_, &residual_x_);
    if (p > 0) {
      residual_y_ = by;
      SubtractATimes(P.A, trial_x_, &residual_y_);
    }
    if (it == 0 && SolvesThirdRowExactly()) {
      // trial_x = cx and trial_z = Gt cx - bzt with the same product Gt cx that
      // this residual would recompute: bzt - Gt trial_x + trial_z is exactly zero.
      residual_z_.setZero();
    } else {
      operators_->MultiplyScaledG(trial_x_, &residual_z_);
      residual_z_ = bzt - residual_z_ + trial_z_;
    }
    const double e = std::max({residual_x_.lpNorm<Eigen::Infinity>(),
                               p > 0 ? residual_y_.lpNorm<Eigen::Infinity>() : 0.0,
                               residual_z_.lpNorm<Eigen::Infinity>()});
    if (opt.verbose) std::fprintf(stderr, "    refine %d: |res| %.3e |rhs| %.3e\n", it, e, bnorm);
    // A correction that is worse (or not finite) is dropped: keep the previous solution.
    if (it > 0 && !(e < err)) break;
    dx->swap(trial_x_);
    dy->swap(trial_y_);
    dzt->swap(trial_z_);
    const double previous = err;
    err = e;
    // Accurate enough, or converging too slowly to go on.
    if (err <= tolerance || (it > 0 && err > opt.refinement_stall_ratio * previous)) break;
  }
  last_error_ = err / (1.0 + bnorm);
  // Failure: a non-finite solution, or a residual no smaller than that of the
  // zero solution (the factorisation has broken down, as with a nearly singular
  // Schur complement).
  return AllFinite(*dx) && AllFinite(*dy) && AllFinite(*dzt) && (err < bnorm || err <= tolerance);
}

}  // namespace bigrasp::gfo::internal
