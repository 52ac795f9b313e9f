#include "interior_point_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "dense_kkt_solver.h"
#include "structured_kkt_solver.h"

namespace bigrasp::gfo::internal {

InteriorPointSolver::InteriorPointSolver() = default;
InteriorPointSolver::~InteriorPointSolver() = default;

ConeSolverSummary InteriorPointSolver::Solve(const ConeProgram& program,
                                             const ConeSolverOptions& options,
                                             const ConeWarmStart& warm_start) {
  Setup(program, options);
  ConeSolverSummary summary;
  auto finish = [&](ConeStatus status, const char* message) {
    summary.status = status;
    summary.message = message;
    return summary;
  };
  const char* failure = "";
  if (!InitialPoint(warm_start, &failure)) return finish(ConeStatus::kNumericalError, failure);
  for (int iteration = 0;; ++iteration) {
    ComputeResiduals();
    if (CheckTermination(iteration, &summary)) return summary;
    // The scaling point of (s, z); the step rule precomputes its part at lambda.
    if (!scaling_.Compute(iterate_.s, iterate_.z) ||
        !step_to_boundary_.Reset(scaling_.lambda(), K_))
      return finish(ConeStatus::kNumericalError, "iterate left the cone interior");
    // mu: the complementarity s'z (+ tau kappa) per degree of K, which the
    // corrector's centring targets.
    const double nu = K_.degree();
    const double sz = residuals_.sz, tau = iterate_.tau, kappa = iterate_.kappa;
    const double mu = qp_ ? sz / nu : (sz + tau * kappa) / (nu + 1);
    if (!ChooseDirection(mu)) return finish(ConeStatus::kNumericalError, "KKT solve failed");
    if (!(direction_.step >= options_.min_step)) {
      ReportIterate(&summary);
      summary.iterations = iteration + 1;
      return finish(ConeStatus::kNumericalError, "step length below min_step (stalled)");
    }
    TakeStep();
  }
}

void InteriorPointSolver::Setup(const ConeProgram& program, const ConeSolverOptions& options) {
  program_ = &program;
  options_ = options;
  K_ = MakeLayout(program.num_linear, program.cone_sizes);
  n_ = program.num_vars();
  p_ = program.num_equalities();
  m_ = program.num_rows();
  qp_ = program.has_quadratic();
  h_is_zero_ = program.h.isZero(0.0);
  dual_scale_ = std::max(1.0, program.c.norm());
  equality_scale_ = std::max(1.0, program.b.norm());
  cone_scale_ = std::max(1.0, program.h.norm());
  operators_.Setup(program, K_);
  scaling_.Resize(K_);
  std::unique_ptr<KktSolver>& kkt = options.use_dense_kkt ? dense_kkt_ : structured_kkt_;
  if (kkt == nullptr) {
    if (options.use_dense_kkt)
      kkt = std::make_unique<DenseKktSolver>();
    else
      kkt = std::make_unique<StructuredKktSolver>();
  }
  kkt_ = kkt.get();
  kkt_->Setup(operators_, options_);
  Iterate& it = iterate_;
  Residuals& r = residuals_;
  Direction& d = direction_;
  for (Eigen::VectorXd* v : {&it.x, &r.dual, &r.P_times_x, &d.dx, &initial_rhs_x_, &initial_dual_x_,
                             &tau_direction_x_, &newton_rhs_x_, &pass_x_})
    v->resize(n_);
  for (Eigen::VectorXd* v :
       {&it.y, &r.equality, &d.dy, &initial_rhs_y_, &tau_direction_y_, &newton_rhs_y_, &pass_y_})
    v->resize(p_);
  for (Eigen::VectorXd* v : {&it.s,
                             &it.z,
                             &r.inequality,
                             &d.ds,
                             &d.dz_scaled,
                             &d.ds_scaled,
                             &initial_rhs_z_,
                             &scaled_h_,
                             &tau_direction_z_,
                             &scaled_inequality_residual_,
                             &lambda_squared_,
                             &complementarity_rhs_,
                             &second_order_term_,
                             &lambda_divides_rhs_,
                             &newton_rhs_z_,
                             &pass_z_,
                             &predictor_ds_scaled_,
                             &predictor_dz_scaled_,
                             &dz_,
                             &identity_})
    v->resize(m_);
  identity_.setZero();
  AddIdentity(1.0, &identity_, K_);
  minus_c_ = -program.c;
}

bool InteriorPointSolver::FactorNewtonSystem(int regularization_level) {
  regularization_level_ = regularization_level;
  operators_.ScaleRows(scaling_);
  return kkt_->Factor(regularization_level);
}

bool InteriorPointSolver::SolveInitialSystem(Eigen::VectorXd* x, Eigen::VectorXd* y,
                                             Eigen::VectorXd* z) {
  // A system the static regularisation cannot solve (rank-deficient G):
  // refactor at the higher levels and solve again.
  if (kkt_->Solve(initial_rhs_x_, initial_rhs_y_, initial_rhs_z_, x, y, z)) return true;
  for (int level = regularization_level_ + 1; level <= 2; ++level)
    if (FactorNewtonSystem(level) &&
        kkt_->Solve(initial_rhs_x_, initial_rhs_y_, initial_rhs_z_, x, y, z))
      return true;
  return false;
}

bool InteriorPointSolver::InitialPoint(const ConeWarmStart& warm_start, const char** failure) {
  const ConeProgram& P = *program_;
  Iterate& it = iterate_;
  scaling_.SetIdentity();
  if (!FactorNewtonSystem(0)) {
    *failure = "initial KKT factorisation failed";
    return false;
  }
  if (!warm_start.empty()) {
    if (warm_start.x.size() != n_) throw std::invalid_argument("ConeWarmStart.x: wrong size");
    it.x = warm_start.x;
    if (warm_start.s.size() == m_) {
      it.s = warm_start.s;
    } else {
      operators_.MultiplyG(it.x, &it.s);
      it.s = P.h - it.s;
    }
    ShiftInto(&it.s, K_, options_.warm_start_margin);
    if (warm_start.z.size() == m_) {
      it.z = warm_start.z;
      ShiftInto(&it.z, K_, options_.warm_start_margin);
    } else {
      it.z = identity_;
    }
    if (warm_start.y.size() == p_)
      it.y = warm_start.y;
    else
      it.y.setZero();
  } else {
    // Primal: minimise |s|^2/2 (+ x'Px/2 + c'x for coneqp) subject to the
    // constraints; with W = I the Newton system's third row is G x - z = h.
    initial_rhs_x_.setZero();
    if (qp_) initial_rhs_x_ = minus_c_;
    initial_rhs_z_ = P.h;
    initial_rhs_y_ = P.b;
    if (!SolveInitialSystem(&it.x, &it.y, &it.z)) {
      *failure = "initial KKT solve failed";
      return false;
    }
    it.s = -it.z;  // s = h - G x
    if (!qp_) {
      // Dual: minimise |z|^2/2 subject to A'y + G'z + c = 0.
      initial_rhs_x_ = minus_c_;
      initial_rhs_y_.setZero();
      initial_rhs_z_.setZero();
      if (!SolveInitialSystem(&initial_dual_x_, &it.y, &it.z)) {
        *failure = "initial KKT solve failed";
        return false;
      }
    }
    // Into the interior: shifted by 1 + the violation unless well inside.
    const double ap = -MinEigen(it.s, K_), ad = -MinEigen(it.z, K_);
    const double margin = options_.initial_interior_margin;
    if (ap >= -margin * std::max(1.0, it.s.norm())) AddIdentity(1.0 + ap, &it.s, K_);
    if (ad >= -margin * std::max(1.0, it.z.norm())) AddIdentity(1.0 + ad, &it.z, K_);
  }
  it.tau = 1.0;
  it.kappa = 1.0;
  return true;
}

void InteriorPointSolver::ComputeResiduals() {
  const ConeProgram& P = *program_;
  const Iterate& it = iterate_;
  Residuals& r = residuals_;
  const double tau = it.tau;
  operators_.MultiplyGTranspose(it.z, &r.dual);
  if (p_ > 0) r.dual.noalias() += P.A.transpose() * it.y;
  r.dual_homogeneous = r.dual.norm();  // |A'y + G'z|
  operators_.MultiplyG(it.x, &r.inequality);
  r.inequality += it.s;  // G x + s
  r.cone_homogeneous = r.inequality.norm();
  if (p_ > 0)
    r.equality.noalias() = P.A * it.x;
  else
    r.equality.resize(0);
  r.equality_homogeneous = r.equality.norm();
  r.cx = P.c.dot(it.x);
  r.by = P.b.dot(it.y);
  r.hz = P.h.dot(it.z);
  r.sz = it.s.dot(it.z);
  if (qp_) {
    operators_.MultiplyP(it.x, &r.P_times_x);
    const double xPx = it.x.dot(r.P_times_x);
    r.dual += r.P_times_x + P.c;
    r.equality -= P.b;
    r.inequality -= P.h;
    r.pcost = 0.5 * xPx + r.cx;
    r.gap = r.sz;
    r.dcost = r.pcost + it.y.dot(r.equality) + it.z.dot(r.inequality) - r.gap;
    r.pres = std::max(r.equality.norm() / equality_scale_, r.inequality.norm() / cone_scale_);
    r.dres = r.dual.norm() / dual_scale_;
  } else {
    r.dual += tau * P.c;
    r.equality -= tau * P.b;
    r.inequality -= tau * P.h;
    r.pcost = r.cx / tau;
    r.dcost = -(r.by + r.hz) / tau;
    r.gap = r.sz / (tau * tau);
    r.pres = std::max(r.equality.norm() / equality_scale_, r.inequality.norm() / cone_scale_) / tau;
    r.dres = r.dual.norm() / dual_scale_ / tau;
  }
  r.tau_row = it.kappa + r.cx + r.by + r.hz;
  r.relgap = kInf;
  if (r.pcost < 0)
    r.relgap = r.gap / -r.pcost;
  else if (r.dcost > 0)
    r.relgap = r.gap / r.dcost;
}

// Optimality, then (embedding only, once kappa > tau) the certificates of
// primal and dual infeasibility (CVXOPT conelp/coneqp, ECOS), then the
// iteration limit. A certificate is verified on the data, independently of
// the iteration, before it is reported.
bool InteriorPointSolver::CheckTermination(int iteration, ConeSolverSummary* summary) const {
  const ConeProgram& P = *program_;
  const ConeSolverOptions& opt = options_;
  const Iterate& w = iterate_;
  const Residuals& r = residuals_;
  ConeSolverSummary& sum = *summary;
  const double tau = w.tau, kappa = w.kappa;
  sum.iterations = iteration;
  sum.primal_objective = r.pcost;
  sum.dual_objective = r.dcost;
  sum.gap = r.gap;
  sum.relative_gap = r.relgap;
  sum.primal_residual = r.pres;
  sum.dual_residual = r.dres;
  auto finish = [&](ConeStatus status, const char* message) {
    sum.status = status;
    sum.message = message;
    return true;
  };
  if (opt.verbose)
    std::fprintf(stderr,
                 "%3d pcost %+.9e dcost %+.9e gap %.2e pres %.2e dres %.2e tau %.2e kap %.2e\n",
                 iteration, r.pcost, r.dcost, r.gap, r.pres, r.dres, tau, kappa);
  if (!(std::isfinite(r.pres) && std::isfinite(r.dres) && std::isfinite(r.gap)))
    return finish(ConeStatus::kNumericalError, "non-finite iterate");

  if (r.pres <= opt.feasibility_tolerance && r.dres <= opt.dual_feasibility_tolerance &&
      (r.gap <= opt.absolute_gap_tolerance || r.relgap <= opt.relative_gap_tolerance)) {
    const double it = qp_ ? 1.0 : 1.0 / tau;
    sum.x = w.x * it;
    sum.s = w.s * it;
    sum.y = w.y * it;
    sum.z = w.z * it;
    return finish(ConeStatus::kOptimal, "");
  }
  if (!qp_ && kappa > tau) {
    const double by_hz = r.by + r.hz;
    if (by_hz < 0) {
      const double pinf = r.dual_homogeneous / dual_scale_ / -by_hz;
      if (pinf <= opt.feasibility_tolerance) {
        // (y, z) / -(b'y + h'z): A'y + G'z ~ 0 with b'y + h'z = -1.
        const double sc = 1.0 / -by_hz;
        sum.y = w.y * sc;
        sum.z = w.z * sc;
        sum.x.setZero(n_);
        sum.s.setZero(m_);
        Eigen::VectorXd res = P.DenseG().transpose() * sum.z;
        if (p_ > 0) res += P.A.transpose() * sum.y;
        sum.certificate_residual = res.norm();
        const double cone = -MinEigen(sum.z, K_);
        const double cert_obj = P.b.dot(sum.y) + P.h.dot(sum.z);
        if (cone <= 0 && cert_obj < 0 &&
            sum.certificate_residual <=
                opt.certificate_tolerance_factor * opt.feasibility_tolerance * dual_scale_)
          return finish(ConeStatus::kPrimalInfeasible, "");
        return finish(ConeStatus::kNumericalError, "infeasibility certificate failed verification");
      }
    }
    if (r.cx < 0) {
      const double dinf =
          std::max(r.equality_homogeneous / equality_scale_, r.cone_homogeneous / cone_scale_) /
          -r.cx;
      if (dinf <= opt.feasibility_tolerance) {
        // (x, s) / -c'x: A x ~ 0, G x + s ~ 0 with c'x = -1.
        const double sc = 1.0 / -r.cx;
        sum.x = w.x * sc;
        sum.s = w.s * sc;
        sum.y.setZero(p_);
        sum.z.setZero(m_);
        Eigen::VectorXd gx = P.DenseG() * sum.x + sum.s;
        double r2 = gx.squaredNorm();
        if (p_ > 0) r2 += (P.A * sum.x).squaredNorm();
        sum.certificate_residual = std::sqrt(r2);
        if (-MinEigen(sum.s, K_) <= 0 &&
            sum.certificate_residual <= opt.certificate_tolerance_factor *
                                            opt.feasibility_tolerance *
                                            std::max(equality_scale_, cone_scale_))
          return finish(ConeStatus::kDualInfeasible, "");
        return finish(ConeStatus::kNumericalError, "unboundedness certificate failed verification");
      }
    }
  }
  if (iteration >= opt.max_iterations) {
    ReportIterate(&sum);
    return finish(ConeStatus::kMaxIterations, "iteration limit reached");
  }
  return false;
}

// The fallback strategy. Levels (KktSolver::Factor): 0 the static
// regularisation, 1 the same plus a regularised Schur complement, 2 the
// fallback regularisation. The tiny static regularisation gives accurate
// directions; when its Newton systems cannot be refined (a nearly singular
// block or Schur complement: coincident contacts, a zero Jacobian row, a block
// whose variables only the equalities fix) or its direction stalls, a larger
// one, whose error the refinement removes. The first level whose Newton
// systems all solve to direction_error_tolerance and whose step does not
// stall is used; otherwise the most accurate moving one (the caller reports a
// stall).
bool InteriorPointSolver::ChooseDirection(double mu) {
  constexpr int kLevels = 3;
  direction_.dtau = direction_.dkappa = direction_.sigma = direction_.step = 0;
  int best = -1, last = -1;
  double best_err = kInf;
  bool best_moves = false;
  for (int level = 0; level < kLevels; ++level) {
    last = level;
    if (!ComputeDirection(level, mu)) continue;
    const double e = direction_.error;
    const bool moves = direction_.step >= options_.min_step;
    if (options_.verbose)
      std::fprintf(stderr, "  level %d: direction error %.2e, sigma %.2e, step %.3e\n", level, e,
                   direction_.sigma, direction_.step);
    if (moves && e <= options_.direction_error_tolerance) {
      best = level;
      break;
    }
    if ((moves && !best_moves) || (moves == best_moves && e < best_err)) {
      best = level;
      best_err = e;
      best_moves = moves;
    }
  }
  if (best < 0) return false;
  // The direction in direction_ is the last one computed: recompute the best.
  return best == last || ComputeDirection(best, mu);
}

// Mehrotra's predictor-corrector at one regularisation level. For the
// embedding, the direction is d = d2 + dtau d1, with d1 the tau-direction
// (the Newton system with right-hand side (-c, b, W^-1 h)) and d2 each pass's
// solution, dtau from the linearised tau row.
bool InteriorPointSolver::ComputeDirection(int regularization_level, double mu) {
  const ConeProgram& P = *program_;
  Direction& d = direction_;
  d.error = 0.0;
  if (!FactorNewtonSystem(regularization_level)) return false;
  double tau_direction_z_norm2 = 0;
  if (!qp_) {
    if (h_is_zero_)
      scaled_h_.setZero();
    else
      scaling_.ApplyWinv(P.h, &scaled_h_);
    if (!kkt_->Solve(minus_c_, P.b, scaled_h_, &tau_direction_x_, &tau_direction_y_,
                     &tau_direction_z_))
      return false;
    d.error = std::max(d.error, kkt_->last_error());
    tau_direction_z_norm2 = tau_direction_z_.squaredNorm();
  }
  scaling_.ApplyWinv(residuals_.inequality, &scaled_inequality_residual_);
  ConeProduct(scaling_.lambda(), scaling_.lambda(), K_, &lambda_squared_);
  if (!SolveNewtonPass(Pass::kPredictor, mu, tau_direction_z_norm2) ||
      !SolveNewtonPass(Pass::kCorrector, mu, tau_direction_z_norm2))
    return false;
  return std::isfinite(d.dtau) && std::isfinite(d.dkappa);
}

// Predictor: the affine direction, d_s = -lambda o lambda, and from its step
// the centring sigma = (1 - alpha_a)^3. Corrector: d_s =
// -lambda o lambda - (W^-1 ds_a) o (W dz_a) + sigma mu e, the linear residuals
// weighted by 1 - sigma for the embedding, and the step length.
bool InteriorPointSolver::SolveNewtonPass(Pass pass, double mu, double tau_direction_z_norm2) {
  const ConeProgram& P = *program_;
  const ConeSolverOptions& opt = options_;
  const Residuals& r = residuals_;
  Direction& d = direction_;
  const double tau = iterate_.tau, kappa = iterate_.kappa;
  // d_s: right-hand side of the linearised complementarity lambda o (dst + dzt) = d_s.
  complementarity_rhs_ = -lambda_squared_;
  double dtk = -tau * kappa;
  double f = 1.0;  // factor on the linear residuals: 1 - sigma for the embedding's corrector
  if (pass == Pass::kCorrector) {
    ConeProduct(predictor_ds_scaled_, predictor_dz_scaled_, K_, &second_order_term_);
    complementarity_rhs_ -= second_order_term_;
    AddIdentity(d.sigma * mu, &complementarity_rhs_, K_);
    dtk += -d.dtau * d.dkappa + d.sigma * mu;
    if (!qp_) f = 1.0 - d.sigma;
  }
  ConeDivide(scaling_.lambda(), step_to_boundary_.linear_reciprocals(), complementarity_rhs_, K_,
             &lambda_divides_rhs_);
  newton_rhs_x_ = -f * r.dual;
  newton_rhs_y_ = -f * r.equality;
  newton_rhs_z_ = -f * scaled_inequality_residual_ - lambda_divides_rhs_;
  if (!kkt_->Solve(newton_rhs_x_, newton_rhs_y_, newton_rhs_z_, &pass_x_, &pass_y_, &pass_z_))
    return false;
  d.error = std::max(d.error, kkt_->last_error());
  if (!qp_) {
    const double hz2 = h_is_zero_ ? 0.0 : scaled_h_.dot(pass_z_);
    d.dtau = (f * r.tau_row + P.c.dot(pass_x_) + P.b.dot(pass_y_) + hz2 + dtk / tau) /
             (tau_direction_z_norm2 + kappa / tau);
    d.dx = pass_x_ + d.dtau * tau_direction_x_;
    d.dy = pass_y_ + d.dtau * tau_direction_y_;
    d.dz_scaled = pass_z_ + d.dtau * tau_direction_z_;
    d.dkappa = (dtk - kappa * d.dtau) / tau;
  } else {
    d.dx = pass_x_;
    d.dy = pass_y_;
    d.dz_scaled = pass_z_;
  }
  // ds from the linearised primal rows, G dx + ds = dtau h - f rz, in the
  // original coordinates. (ds = lambda \ d_s - W dz, its scaled form, carries
  // the Newton system's error multiplied by W, whose entries grow as
  // 1/sqrt(mu) on the inactive rows, into the primal residual; this way the
  // error lands in the complementarity rows instead, which the centring
  // corrects.)
  operators_.MultiplyG(d.dx, &d.ds);
  d.ds = -f * r.inequality - d.ds;
  if (!qp_ && !h_is_zero_) d.ds += d.dtau * P.h;
  scaling_.ApplyWinv(d.ds, &d.ds_scaled);
  const double amax = MaxStep();
  if (pass == Pass::kPredictor) {
    const double aa = std::min(1.0, amax);
    d.sigma = std::pow(1.0 - aa, 3);
    // The corrector pass overwrites ds and dz.
    predictor_ds_scaled_.swap(d.ds_scaled);
    predictor_dz_scaled_.swap(d.dz_scaled);
  } else {
    d.step = std::min(1.0, opt.step_fraction * amax);
  }
  return true;
}

double InteriorPointSolver::MaxStep() const {
  const Direction& d = direction_;
  double amax = std::min(step_to_boundary_.Max(d.ds_scaled), step_to_boundary_.Max(d.dz_scaled));
  if (!qp_) {
    if (d.dtau < 0) amax = std::min(amax, -iterate_.tau / d.dtau);
    if (d.dkappa < 0) amax = std::min(amax, -iterate_.kappa / d.dkappa);
  }
  return amax;
}

void InteriorPointSolver::TakeStep() {
  Iterate& it = iterate_;
  const Direction& d = direction_;
  const double alpha = d.step;
  it.s += alpha * d.ds;
  scaling_.ApplyWinv(d.dz_scaled, &dz_);
  it.z += alpha * dz_;
  it.x += alpha * d.dx;
  it.y += alpha * d.dy;
  if (!qp_) {
    it.tau += alpha * d.dtau;
    it.kappa += alpha * d.dkappa;
  }
}

void InteriorPointSolver::ReportIterate(ConeSolverSummary* summary) const {
  const Iterate& it = iterate_;
  summary->x = it.x / (qp_ ? 1.0 : it.tau);
  summary->s = it.s / (qp_ ? 1.0 : it.tau);
  summary->y = it.y / (qp_ ? 1.0 : it.tau);
  summary->z = it.z / (qp_ ? 1.0 : it.tau);
}

}  // namespace bigrasp::gfo::internal
