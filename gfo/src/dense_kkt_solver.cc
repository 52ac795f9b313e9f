#include "dense_kkt_solver.h"

namespace bigrasp::gfo::internal {

void DenseKktSolver::Resize() {
  P_dense_ = operators_->program().DenseP();
  const int size = n_ + p_ + m_;
  kkt_.resize(size, size);
  lu_ = Eigen::PartialPivLU<Eigen::MatrixXd>(size);
  rhs_.resize(size);
  solution_.resize(size);
}

bool DenseKktSolver::Factor(int regularization_level) {
  const BlockOperators& ops = *operators_;
  const ConeProgram& P = ops.program();
  const int n = n_, p = p_, m = m_, nb = ops.num_blocks(), nbv = ops.num_block_vars();
  const int ng = ops.num_globals();
  const double delta = regularization(regularization_level);
  // Gt = W^-1 G from the scaled rows, block by block.
  Eigen::MatrixXd Gt = Eigen::MatrixXd::Zero(m, n);
  for (int k = 0; k <= nb; ++k) {
    const int cnt = ops.row_count(k), ld = ops.column_stride(k);
    const int nk = k < nb ? P.block_sizes[k] : 0;
    const int* rows = ops.rows(k);
    const double* C = ops.scaled_rows(k);
    for (int t = 0; t < cnt; ++t) {
      const int r = rows[t];
      for (int i = 0; i < nk; ++i)
        Gt(r, ops.block_offset(k) + i) = C[static_cast<size_t>(i) * ld + t];
      for (int g = 0; g < ng; ++g) Gt(r, nbv + g) = C[static_cast<size_t>(nk + g) * ld + t];
    }
  }
  kkt_.setZero();
  kkt_.topLeftCorner(n, n) = P_dense_;
  kkt_.topLeftCorner(n, n).diagonal().array() += delta;
  if (p > 0) {
    kkt_.block(0, n, n, p) = P.A.transpose();
    kkt_.block(n, 0, p, n) = P.A;
    kkt_.block(n, n, p, p).diagonal().array() -= delta;
  }
  kkt_.block(0, n + p, n, m) = Gt.transpose();
  kkt_.block(n + p, 0, m, n) = Gt;
  kkt_.bottomRightCorner(m, m).diagonal().array() -= 1.0;
  lu_.compute(kkt_);
  return true;
}

void DenseKktSolver::SolveRegularized(const Eigen::VectorXd& ex, const Eigen::VectorXd& ey,
                                      const Eigen::VectorXd& ez, bool /*ez_is_zero*/,
                                      Eigen::VectorXd* cx, Eigen::VectorXd* cy,
                                      Eigen::VectorXd* cz) {
  const int n = n_, p = p_, m = m_;
  rhs_.head(n) = ex;
  rhs_.segment(n, p) = ey;
  rhs_.tail(m) = ez;
  solution_ = lu_.solve(rhs_);
  *cx = solution_.head(n);
  *cy = solution_.segment(n, p);
  *cz = solution_.tail(m);
}

}  // namespace bigrasp::gfo::internal
