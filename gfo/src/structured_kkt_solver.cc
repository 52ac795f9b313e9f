#include "structured_kkt_solver.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <type_traits>

namespace bigrasp::gfo::internal {

void StructuredKktSolver::Resize() {
  const BlockOperators& ops = *operators_;
  const ConeProgram& program = ops.program();
  nb_ = program.num_blocks();
  nbv_ = program.num_block_vars();
  ng_ = program.num_globals;
  ns_ = ng_ + p_;
  block_R_.assign(static_cast<size_t>(nb_) * kRStride * kRStride, 0.0);
  block_R_dinv_.assign(static_cast<size_t>(nb_) * kMaxConeBlockSize, 0.0);
  size_t qr_size = 0;
  for (int k = 0; k < nb_; ++k)
    qr_size = std::max(qr_size, static_cast<size_t>(ops.row_count(k) + 2 * program.block_sizes[k] +
                                                    1) *  // + 1: HouseholderFixed's pad row
                                    (program.block_sizes[k] + ng_));
  qr_work_.assign(kLockstep * qr_size, 0.0);  // kLockstep blocks at once (FactorBlocks)
  qr_stride_ = qr_size;
  C_stacked_.resize(nbv_, p_);
  R12_stacked_.resize(nbv_, ng_);
  constexpr int kB2 = kMaxConeBlockSize * kMaxConeBlockSize;
  block_P_factor_.assign(static_cast<size_t>(nb_) * kB2, 0.0);
  if (!program.P_blocks.empty()) {
    for (int k = 0; k < nb_; ++k) {
      const int nk = program.block_sizes[k];
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(program.P_blocks[k]);
      for (int i = 0; i < nk; ++i) {
        const double sq = std::sqrt(std::max(eig.eigenvalues()[i], 0.0));
        for (int j = 0; j < nk; ++j)
          block_P_factor_[static_cast<size_t>(k) * kB2 + i * kMaxConeBlockSize + j] =
              sq * eig.eigenvectors()(j, i);
      }
    }
  }
  schur_rhs_.resize(ns_);
  schur_solution_.resize(ns_);
  schur_.resize(ns_, ns_);
  reduced_rhs_.resize(n_);
  block_u_.resize(n_);
}

// Reduced right-hand side bx + Gt'bz, the reduced solve, then dzt = Gt dx - bz.
void StructuredKktSolver::SolveRegularized(const Eigen::VectorXd& ex, const Eigen::VectorXd& ey,
                                           const Eigen::VectorXd& ez, bool ez_is_zero,
                                           Eigen::VectorXd* cx, Eigen::VectorXd* cy,
                                           Eigen::VectorXd* cz) {
  reduced_rhs_ = ex;
  if (!ez_is_zero) operators_->AddScaledGTranspose(ez, &reduced_rhs_);
  SolveReduced(reduced_rhs_.data(), ey.data(), cx->data(), cy->data());
  operators_->MultiplyScaledG(*cx, cz);
  if (!ez_is_zero) *cz -= ez;
}

// Row count at which HouseholderFixed takes a block's stacked rows (rows_used
// rounded up to even), or 0 when the generic HouseholderR does.
inline int FixedRows(int nc, int rows_used) {
  const int rows = rows_used + (rows_used & 1);
  return (nc == 3 || nc == 4) && rows >= 8 && rows <= 24 ? rows : 0;
}

// The stacked rows [W^-1 G_k; F' 0; sqrt(delta) I 0] of block k into M,
// column-major, padded with a zero row for HouseholderFixed; returns the row
// count. Setup sized qr_work_ for kLockstep of them (each nrows_g + 2 nk + 1 rows).
template <int NK, int NG>
int StructuredKktSolver::StackBlockRows(int k, double sqd, double* M) {
  const BlockOperators& ops = *operators_;
  const ConeProgram& P = ops.program();
  const int nk = NK > 0 ? NK : P.block_sizes[k], ng = NK > 0 ? NG : ng_;
  const int nc = nk + ng;
  const int nrows_g = ops.row_count(k);
  const bool has_p = !P.P_blocks.empty();
  const int rows_used = nrows_g + nk + (has_p ? nk : 0);
  const int fixed = FixedRows(nc, rows_used);
  const int rows = fixed > 0 ? fixed : rows_used;
  const double* C = ops.scaled_rows(k);
  for (int j = 0; j < nc; ++j) {
    double* col = M + static_cast<size_t>(j) * rows;
    const double* src = C + static_cast<size_t>(j) * ops.column_stride(k);
    for (int t = 0; t < nrows_g; ++t) col[t] = src[t];
    for (int i = 0; i < nk; ++i) col[nrows_g + i] = i == j ? sqd : 0.0;
    if (has_p) {
      const double* F =
          &block_P_factor_[static_cast<size_t>(k) * kMaxConeBlockSize * kMaxConeBlockSize];
      for (int i = 0; i < nk; ++i)
        col[nrows_g + nk + i] = j < nk ? F[i * kMaxConeBlockSize + j] : 0.0;
    }
    for (int i = rows_used; i < rows; ++i) col[i] = 0.0;
  }
  return rows;
}

// Blocks k .. k + count - 1 (count 1, 2 or kLockstep blocks of one shape) of
// Factor(): R of each block's stacked rows, then each block's part of the
// Schur complement S (FinishBlock).
bool StructuredKktSolver::FactorBlocks(int k, int count, double sqd) {
  const ConeProgram& P = operators_->program();
  const int ng = ng_, nk = P.block_sizes[k], nc = nk + ng;
  double* Ms[kLockstep];
  double* Rs[kLockstep];
  int rows[kLockstep] = {};
  for (int q = 0; q < count; ++q) {
    Ms[q] = qr_work_.data() + q * qr_stride_;
    Rs[q] = &block_R_[static_cast<size_t>(k + q) * kRStride * kRStride];
  }
  for (int q = 0; q < count; ++q) {
    if (nk == 3 && ng == 1)
      rows[q] = StackBlockRows<3, 1>(k + q, sqd, Ms[q]);
    else if (nk == 3 && ng == 0)
      rows[q] = StackBlockRows<3, 0>(k + q, sqd, Ms[q]);
    else
      rows[q] = StackBlockRows<0, 0>(k + q, sqd, Ms[q]);
  }
  bool fixed = FixedRows(nc, rows[0]) == rows[0];
  for (int q = 1; q < count; ++q) fixed = fixed && rows[q] == rows[0];
  bool done = false;
  auto run = [&](auto nc_c) {
    constexpr int NC = decltype(nc_c)::value;
    if (count == kLockstep) return HouseholderFixedRows<NC, kLockstep>(Ms, rows[0], Rs);
    if (count == 2) return HouseholderFixedRows<NC, 2>(Ms, rows[0], Rs);
    return HouseholderFixedRows<NC, 1>(Ms, rows[0], Rs);
  };
  if (fixed && nc == 4)
    done = run(std::integral_constant<int, 4>());
  else if (fixed && nc == 3)
    done = run(std::integral_constant<int, 3>());
  if (!done)
    for (int q = 0; q < count; ++q) HouseholderR(Ms[q], rows[q], nc, Rs[q]);
  for (int q = 0; q < count; ++q) {
    bool ok;
    if (nk == 3 && ng == 1)
      ok = FinishBlock<3, 1>(k + q);
    else if (nk == 3 && ng == 0)
      ok = FinishBlock<3, 0>(k + q);
    else if (nk == 4 && ng == 1)
      ok = FinishBlock<4, 1>(k + q);
    else
      ok = FinishBlock<0, 0>(k + q);
    if (!ok) return false;
  }
  return true;
}

// The rest of block k's part of Factor() once its R is complete: the
// reciprocal diagonal, the checks, and the block's part of the Schur
// complement. NK, NG > 0: the block and global sizes as compile-time constants
// (the common shapes); 0: read at run time.
template <int NK, int NG>
bool StructuredKktSolver::FinishBlock(int k) {
  const BlockOperators& ops = *operators_;
  const ConeProgram& P = ops.program();
  const int nk = NK > 0 ? NK : P.block_sizes[k], ng = NK > 0 ? NG : ng_;
  const int o = ops.block_offset(k);
  const double* R = &block_R_[static_cast<size_t>(k) * kRStride * kRStride];
  double* dinv = &block_R_dinv_[static_cast<size_t>(k) * kMaxConeBlockSize];
  for (int i = 0; i < nk; ++i) {
    if (!(std::abs(R[i * kRStride + i]) > 0)) return false;
    dinv[i] = 1.0 / R[i * kRStride + i];
  }
  // S_gg += R22'R22 (R22 upper triangular, ng x ng).
  for (int a = 0; a < ng; ++a)
    for (int c = 0; c < ng; ++c) {
      double acc = 0;
      for (int t = 0; t <= std::min(a, c); ++t)
        acc += R[(nk + t) * kRStride + nk + a] * R[(nk + t) * kRStride + nk + c];
      schur_(a, c) += acc;
    }
  // C_k = R11^-T A_k' (nk x p_) into the stacked X, R12 into the stacked Y;
  // Factor() forms S_gy -= Y'X and S_yy -= X'X once for all blocks (long
  // contiguous columns instead of 3-element pieces).
  for (int e = 0; e < p_; ++e) {
    for (int i = 0; i < nk; ++i) C_stacked_(o + i, e) = P.A(e, o + i);
    SolveR11T(R, dinv, nk, &C_stacked_(o, e), 1);
  }
  for (int g = 0; g < ng; ++g)
    for (int i = 0; i < nk; ++i) R12_stacked_(o + i, g) = R[i * kRStride + nk + g];
  return true;
}

// Factors the regularised reduced matrix [H + delta I, A'; A, -delta I]:
// block by block, then the Schur complement on (globals, y).
bool StructuredKktSolver::Factor(int regularization_level) {
  const BlockOperators& ops = *operators_;
  const ConeProgram& P = ops.program();
  const int ng = ng_;
  const double delta = regularization(regularization_level);
  schur_.setZero();
  for (int g = 0; g < ng; ++g) schur_(g, g) += delta;
  for (int i = 0; i < p_; ++i) schur_(ng + i, ng + i) -= delta;
  if (P.P_globals.size() > 0) schur_.topLeftCorner(ng, ng) += P.P_globals;
  if (p_ > 0 && ng > 0) {
    schur_.block(ng, 0, p_, ng) = P.A.rightCols(ng);
    schur_.block(0, ng, ng, p_) = P.A.rightCols(ng).transpose();
  }
  // Rows without a block add their (W^-1 G_g)'(W^-1 G_g); block rows enter through R22 below.
  {
    const int cnt = ops.row_count(nb_), ld = ops.column_stride(nb_);
    const double* C = ops.scaled_rows(nb_);
    for (int a = 0; a < ng; ++a)
      for (int c = 0; c < ng; ++c)
        schur_(a, c) += Dot(C + static_cast<size_t>(a) * ld, C + static_cast<size_t>(c) * ld, cnt);
  }
  const double sqd = std::sqrt(delta);
  for (int k = 0; k < nb_;) {
    // Blocks of one shape together (HouseholderFixed's lockstep): kLockstep, 2 or 1.
    const auto same = [&](int a) {
      return P.block_sizes[a] == P.block_sizes[k] && ops.row_count(a) == ops.row_count(k);
    };
    int run = 1;
    while (run < kLockstep && k + run < nb_ && same(k + run)) ++run;
    const int count = run == kLockstep ? kLockstep : (run >= 2 ? 2 : 1);
    if (!FactorBlocks(k, count, sqd)) return false;
    k += count;
  }
  for (int g = 0; g < ng; ++g)
    for (int e = 0; e < p_; ++e) {
      const double yx = Dot(&R12_stacked_(0, g), &C_stacked_(0, e), nbv_);
      schur_(g, ng + e) -= yx;
      schur_(ng + e, g) -= yx;
    }
  for (int e = 0; e < p_; ++e)
    for (int f = e; f < p_; ++f) {
      schur_(ng + e, ng + f) -= Dot(&C_stacked_(0, e), &C_stacked_(0, f), nbv_);
      schur_(ng + f, ng + e) = schur_(ng + e, ng + f);
    }
  if (!schur_.allFinite()) return false;
  if (ns_ > 0) {
    schur_lu_.Compute(schur_);
    // A (numerically) singular Schur complement, e.g. identical contacts: regularise
    // it more (quasi-definite signs) and let the refinement remove the perturbation.
    if (regularization_level > 0) {
      const double d2 =
          options_->schur_regularization * std::max(1.0, schur_.cwiseAbs().maxCoeff());
      for (int g = 0; g < ng; ++g) schur_(g, g) += d2;
      for (int e = 0; e < p_; ++e) schur_(ng + e, ng + e) -= d2;
      schur_lu_.Compute(schur_);
    }
  }
  return true;
}

void StructuredKktSolver::SolveReduced(const double* rx, const double* ry, double* sx, double* sy) {
  const int block_size = operators_->uniform_block_size(), ng = ng_;
  if (block_size == 3 && ng == 1) return SolveReducedBlocks<3, 1>(rx, ry, sx, sy);
  if (block_size == 3 && ng == 0) return SolveReducedBlocks<3, 0>(rx, ry, sx, sy);
  SolveReducedBlocks<0, 0>(rx, ry, sx, sy);
}

// SolveReduced with compile-time block and global sizes (NK > 0: every block has NK variables).
template <int NK, int NG>
void StructuredKktSolver::SolveReducedBlocks(const double* rx, const double* ry, double* sx,
                                             double* sy) {
  const BlockOperators& ops = *operators_;
  const ConeProgram& P = ops.program();
  const int ng = NK > 0 ? NG : ng_;
  // u_k = R11^-T r_k; rhs2 = [r_g - Y'u; r_y - X'u] (Y, X: R12 and C_k of every block, stacked).
  for (int k = 0; k < nb_; ++k) {
    const int nk = NK > 0 ? NK : P.block_sizes[k], o = ops.block_offset(k);
    const double* R = &block_R_[static_cast<size_t>(k) * kRStride * kRStride];
    double* u = &block_u_[o];
    for (int i = 0; i < nk; ++i) u[i] = rx[o + i];
    SolveR11T(R, &block_R_dinv_[static_cast<size_t>(k) * kMaxConeBlockSize], nk, u, 1);
  }
  for (int g = 0; g < ng; ++g)
    schur_rhs_[g] = rx[nbv_ + g] - Dot(&R12_stacked_(0, g), block_u_.data(), nbv_);
  for (int e = 0; e < p_; ++e)
    schur_rhs_[ng + e] = ry[e] - Dot(&C_stacked_(0, e), block_u_.data(), nbv_);
  if (ns_ > 0) schur_lu_.Solve(schur_rhs_.data(), schur_solution_.data());
  for (int i = 0; i < ng; ++i) sx[nbv_ + i] = schur_solution_[i];
  for (int e = 0; e < p_; ++e) sy[e] = schur_solution_[ng + e];
  // x_k = R11^-1 (u_k - R12 x_g - C_k y)
  double* u = block_u_.data();
  for (int g = 0; g < ng; ++g) {
    const double* Yg = &R12_stacked_(0, g);
    const double v = schur_solution_[g];
    for (int i = 0; i < nbv_; ++i) u[i] -= Yg[i] * v;
  }
  for (int e = 0; e < p_; ++e) {
    const double* Xe = &C_stacked_(0, e);
    const double v = schur_solution_[ng + e];
    for (int i = 0; i < nbv_; ++i) u[i] -= Xe[i] * v;
  }
  for (int k = 0; k < nb_; ++k) {
    const int nk = NK > 0 ? NK : P.block_sizes[k], o = ops.block_offset(k);
    double* xk = sx + o;
    for (int i = 0; i < nk; ++i) xk[i] = u[o + i];
    SolveR11(&block_R_[static_cast<size_t>(k) * kRStride * kRStride],
             &block_R_dinv_[static_cast<size_t>(k) * kMaxConeBlockSize], nk, xk);
  }
}

}  // namespace bigrasp::gfo::internal
