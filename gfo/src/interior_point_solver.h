#pragma once

// The primal-dual interior-point method behind ConeProgramSolver
// (Vandenberghe 2010; Domahidi, Chu, Boyd 2013). One iteration:
//   1. residuals of the iterate and the termination test (optimal, or a
//      certificate of infeasibility);
//   2. the Nesterov-Todd scaling W of (s, z) and lambda = W z;
//   3. the Newton solves: for the homogeneous self-dual embedding (P = 0) the
//      tau-direction, then Mehrotra's predictor (affine) and corrector
//      (centred, second-order) directions, each one KktSolver::Solve;
//   4. the step length, a fraction of the longest step that keeps (s, z, tau,
//      kappa) in the interior;
//   5. the update.
// The fallback strategy wraps 3-4: the smallest regularisation of the Newton
// systems first, larger ones when its systems cannot be solved accurately or
// its step stalls (ChooseDirection).

#include <Eigen/Core>
#include <memory>

#include "bigrasp/gfo/cone_program.h"
#include "block_operators.h"
#include "cone_algebra.h"
#include "kkt_solver.h"
#include "nesterov_todd_scaling.h"

namespace bigrasp::gfo::internal {

class InteriorPointSolver {
 public:
  InteriorPointSolver();
  ~InteriorPointSolver();

  // The program and options must be valid (ConeProgramSolver::Solve checks them).
  ConeSolverSummary Solve(const ConeProgram& program, const ConeSolverOptions& options,
                          const ConeWarmStart& warm_start);

 private:
  // The primal-dual point (x, s, y, z) and, for the embedding, (tau, kappa).
  struct Iterate {
    Eigen::VectorXd x, y, s, z;
    double tau = 1, kappa = 1;
  };
  // Residuals of the iterate, and what the termination test and the Newton
  // right-hand sides need.
  struct Residuals {
    // Embedding: A'y + G'z + tau c, A x - tau b, G x + s - tau h;
    // QP: A'y + G'z + P x + c, A x - b, G x + s - h.
    Eigen::VectorXd dual, equality, inequality;
    Eigen::VectorXd P_times_x;
    double dual_homogeneous = 0;      // |A'y + G'z|
    double equality_homogeneous = 0;  // |A x|
    double cone_homogeneous = 0;      // |G x + s|
    double cx = 0, by = 0, hz = 0, sz = 0;
    double tau_row = 0;  // kappa + c'x + b'y + h'z: the embedding's tau row
    double pcost = 0, dcost = 0, gap = 0, relgap = 0, pres = 0, dres = 0;
  };
  // A search direction: dz_scaled = W dz, ds_scaled = W^-1 ds.
  struct Direction {
    Eigen::VectorXd dx, dy, ds, dz_scaled, ds_scaled;
    double dtau = 0, dkappa = 0;
    double sigma = 0;  // centring parameter of the corrector
    double step = 0;   // step length along it
    double error = 0;  // largest relative residual of its Newton solves
  };

  void Setup(const ConeProgram& program, const ConeSolverOptions& options);
  // Operators' scaled rows for the current W, then the KKT factorisation.
  bool FactorNewtonSystem(int regularization_level);
  // Cold start (CVXOPT coneqp / conelp) or the warm start; false with a message.
  bool InitialPoint(const ConeWarmStart& warm_start, const char** failure);
  // The initial point's Newton system, at rising regularisation until it solves.
  bool SolveInitialSystem(Eigen::VectorXd* x, Eigen::VectorXd* y, Eigen::VectorXd* z);
  void ComputeResiduals();
  // Fills the summary's progress fields; true when the iteration ends here.
  bool CheckTermination(int iteration, ConeSolverSummary* summary) const;
  // The direction of the first regularisation level that solves accurately and
  // moves, or the best one; false when no level gives a direction.
  bool ChooseDirection(double mu);
  // The full predictor-corrector direction at one regularisation level.
  bool ComputeDirection(int regularization_level, double mu);
  // One Newton solve of Mehrotra's method and the direction's longest step to
  // the boundary: the predictor (affine) or the corrector (centred) direction.
  enum class Pass { kPredictor, kCorrector };
  bool SolveNewtonPass(Pass pass, double mu, double tau_direction_z_norm2);
  // Largest step along the direction that keeps s, z, tau and kappa in the cone.
  double MaxStep() const;
  void TakeStep();
  // The iterate as the summary's answer: divided by tau for the embedding.
  void ReportIterate(ConeSolverSummary* summary) const;

  const ConeProgram* program_ = nullptr;
  ConeSolverOptions options_;
  ConeLayout K_;
  int n_ = 0, p_ = 0, m_ = 0;
  bool qp_ = false;         // P != 0: the path-following method of coneqp
  bool h_is_zero_ = false;  // h = 0 (linf and capacity programs): W^-1 h = 0 needs no work
  double dual_scale_ = 1, equality_scale_ = 1, cone_scale_ = 1;  // max(1, |c|), |b|, |h|
  BlockOperators operators_;
  NesterovToddScaling scaling_;
  StepToBoundary step_to_boundary_;
  std::unique_ptr<KktSolver> structured_kkt_, dense_kkt_;
  KktSolver* kkt_ = nullptr;  // one of the two
  int regularization_level_ = 0;

  Iterate iterate_;
  Residuals residuals_;
  Direction direction_;
  Eigen::VectorXd identity_;  // e of K
  Eigen::VectorXd minus_c_;
  // Cold start.
  Eigen::VectorXd initial_rhs_x_, initial_rhs_y_, initial_rhs_z_;
  Eigen::VectorXd initial_dual_x_;  // x of the dual start's system (unused)
  // The embedding's tau-direction: the Newton system with right-hand side
  // (-c, b, W^-1 h).
  Eigen::VectorXd scaled_h_;  // W^-1 h
  Eigen::VectorXd tau_direction_x_, tau_direction_y_, tau_direction_z_;
  // A predictor or corrector pass.
  Eigen::VectorXd scaled_inequality_residual_;  // W^-1 rz
  Eigen::VectorXd lambda_squared_;              // lambda o lambda
  Eigen::VectorXd complementarity_rhs_;         // d_s of lambda o (W^-1 ds + W dz) = d_s
  Eigen::VectorXd second_order_term_;           // W^-1 ds_a o W dz_a of the predictor
  Eigen::VectorXd lambda_divides_rhs_;          // lambda \ d_s
  Eigen::VectorXd newton_rhs_x_, newton_rhs_y_, newton_rhs_z_;
  Eigen::VectorXd pass_x_, pass_y_, pass_z_;  // the pass's solution (without the tau part)
  Eigen::VectorXd predictor_ds_scaled_, predictor_dz_scaled_;
  Eigen::VectorXd dz_;  // W^-1 dz_scaled: the unscaled dz of the step
};

}  // namespace bigrasp::gfo::internal
