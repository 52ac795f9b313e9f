#pragma once

// The reference solver of the Newton systems: the whole regularised matrix
//   [P + delta I, A', Gt'; A, -delta I, 0; Gt, 0, -I]
// assembled densely and factored by Eigen's partial-pivoting LU. Cubic in the
// size of the program; it checks the structured path (the tests compare them).

#include <Eigen/Core>
#include <Eigen/LU>

#include "kkt_solver.h"

namespace bigrasp::gfo::internal {

class DenseKktSolver final : public KktSolver {
 public:
  bool Factor(int regularization_level) override;

 protected:
  void Resize() override;
  void SolveRegularized(const Eigen::VectorXd& ex, const Eigen::VectorXd& ey,
                        const Eigen::VectorXd& ez, bool ez_is_zero, Eigen::VectorXd* cx,
                        Eigen::VectorXd* cy, Eigen::VectorXd* cz) override;
  bool SolvesThirdRowExactly() const override { return false; }

 private:
  Eigen::MatrixXd P_dense_;
  Eigen::MatrixXd kkt_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  Eigen::VectorXd rhs_, solution_;  // n + p + m
};

}  // namespace bigrasp::gfo::internal
