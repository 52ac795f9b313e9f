#pragma once

// The Newton systems solved by eliminating the blocks (what makes a solve
// linear in the number of blocks). Eliminating dzt = Gt dx - bzt leaves the
// reduced system
//
//   [ H + delta I   A'        ] [ dx ]   [ bx + Gt'bzt ]
//   [ A             -delta I  ] [ dy ] = [ by          ],   H = P + Gt'Gt,
//
// where H is block diagonal apart from the globals. For block k, a Householder
// QR of its stacked rows [Gt_k; F_k' 0; sqrt(delta) I 0] (P_k = F_k F_k') gives
// R_k = [R11 R12; 0 R22] with R_k'R_k = the block's part of H + delta I, so the
// normal matrix is never formed. Eliminating each block's x_k through R11
// leaves the small Schur complement S on (x_g, y), factored by a pivoted LU.

#include <Eigen/Core>
#include <vector>

#include "dense_kernels.h"
#include "kkt_solver.h"

namespace bigrasp::gfo::internal {

class StructuredKktSolver final : public KktSolver {
 public:
  bool Factor(int regularization_level) override;

 protected:
  void Resize() override;
  void SolveRegularized(const Eigen::VectorXd& ex, const Eigen::VectorXd& ey,
                        const Eigen::VectorXd& ez, bool ez_is_zero, Eigen::VectorXd* cx,
                        Eigen::VectorXd* cy, Eigen::VectorXd* cz) override;
  bool SolvesThirdRowExactly() const override { return true; }

 private:
  static constexpr int kLockstep = 4;  // blocks factored together (FactorBlocks)

  bool FactorBlocks(int k, int count, double sqd);
  template <int NK, int NG>
  int StackBlockRows(int k, double sqd, double* M);
  template <int NK, int NG>
  bool FinishBlock(int k);
  // (sx, sy) = K_reg^-1 (rx, ry) for the reduced system: rx has n entries, ry p.
  void SolveReduced(const double* rx, const double* ry, double* sx, double* sy);
  template <int NK, int NG>
  void SolveReducedBlocks(const double* rx, const double* ry, double* sx, double* sy);

  int nb_ = 0, nbv_ = 0, ng_ = 0, ns_ = 0;  // blocks, block variables, globals, ng + p
  std::vector<double> block_R_;             // per block: R of its stacked rows (kRStride square)
  std::vector<double> block_R_dinv_;        // per block: 1 / R_ii, i < block size
  std::vector<double> block_P_factor_;      // per block: rows F' with P_k = F F'
  size_t qr_stride_ = 0;                    // qr_work_ per block of a FactorBlocks group
  std::vector<double> qr_work_;             // kLockstep blocks' stacked rows (column-major)
  Eigen::MatrixXd C_stacked_;               // nbv x p: C_k = R11^-T A_k' of every block
  Eigen::MatrixXd R12_stacked_;             // nbv x ng: R12 of every block
  Eigen::VectorXd schur_rhs_, schur_solution_;  // ns
  Eigen::MatrixXd schur_;                       // ns x ns Schur complement on (globals, y)
  SmallLu schur_lu_;
  Eigen::VectorXd reduced_rhs_;  // n: bx + Gt'bzt
  Eigen::VectorXd block_u_;      // n: R11^-T of the reduced right-hand side, block by block
};

}  // namespace bigrasp::gfo::internal
