#include "bigrasp/gfo/paper_solver.h"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <nlopt.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace bigrasp::gfo {
namespace {

// NLopt success codes after which MMA's point is accepted (MAXEVAL_REACHED and
// MAXTIME_REACHED are positive in NLopt but mean "stopped early", not success).
bool IsSuccess(nlopt::result r) {
  return r == nlopt::SUCCESS || r == nlopt::STOPVAL_REACHED || r == nlopt::FTOL_REACHED ||
         r == nlopt::XTOL_REACHED;
}

// NLopt calls through plain function pointers; this carries the formulation and
// the evaluation counter.
struct CallbackData {
  const PaperFormulation* formulation;
  Cost cost;
  double eps;
};

using ConstMap = Eigen::Map<const Eigen::VectorXd>;

double Objective(const std::vector<double>& x, std::vector<double>& grad, void* raw) {
  const auto* d = static_cast<const CallbackData*>(raw);
  const ConstMap T(x.data(), static_cast<Eigen::Index>(x.size()));
  if (!grad.empty()) {
    Eigen::Map<Eigen::VectorXd> g(grad.data(), static_cast<Eigen::Index>(grad.size()));
    g = d->cost == Cost::kLinf ? d->formulation->Phi0PublishedGradient(T)
                               : d->formulation->Phi1SquaredPublishedGradient(T);
  }
  return d->cost == Cost::kLinf ? d->formulation->Phi0(T) : d->formulation->Phi1Squared(T);
}

double ConeConstraint(const std::vector<double>& x, std::vector<double>& grad, void* raw) {
  const auto* d = static_cast<const CallbackData*>(raw);
  const ConstMap T(x.data(), static_cast<Eigen::Index>(x.size()));
  if (!grad.empty()) {
    Eigen::Map<Eigen::VectorXd>(grad.data(), static_cast<Eigen::Index>(grad.size())) =
        d->formulation->ConeFormPublishedGradient(T);
  }
  return d->formulation->ConeForm(T);
}

double EqualityConstraint(const std::vector<double>& x, std::vector<double>& grad, void* raw) {
  const auto* d = static_cast<const CallbackData*>(raw);
  const ConstMap T(x.data(), static_cast<Eigen::Index>(x.size()));
  if (!grad.empty()) {
    Eigen::Map<Eigen::VectorXd>(grad.data(), static_cast<Eigen::Index>(grad.size())) =
        d->formulation->EqualityResidualSquaredPublishedGradient(T);
  }
  return d->formulation->EqualityResidualSquared(T) - d->eps;
}

}  // namespace

Eigen::VectorXd PaperStartingPoint(const PaperFormulation& formulation, const GraspProblem& problem,
                                   PaperStart start) {
  const Vector6d& w_e = problem.w_e;
  const int num_t = formulation.num_variables();
  if (start == PaperStart::kZero) return Eigen::VectorXd::Zero(num_t);
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(formulation.GJpinvT());
  const Eigen::VectorXd T0 = -cod.solve(w_e);  // minimum-norm solution of eq. 7
  if (start == PaperStart::kMinimumNormEquilibrium) return T0;
  const double c0 = formulation.ConeForm(T0);
  if (c0 <= 0) return T0;
  // Internal torques: a basis Z of null(G (J+)'), from the full SVD (6 x N, N >= 6).
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(formulation.GJpinvT(), Eigen::ComputeFullV);
  const int rank = static_cast<int>(svd.rank());
  if (rank >= num_t) return T0;
  const Eigen::MatrixXd Z = svd.matrixV().rightCols(num_t - rank);
  Eigen::VectorXd normal_force_sum(3 * problem.num_contacts());  // F -> sum_i n_i.f_i
  for (int i = 0; i < problem.num_contacts(); ++i)
    normal_force_sum.segment<3>(3 * i) = problem.contacts[i].nhat_W;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Z.transpose() * formulation.B() * Z);
  const double a = eig.eigenvalues()(0);  // ascending: the most negative curvature
  if (!(a < 0)) return T0;
  Eigen::VectorXd v = Z * eig.eigenvectors().col(0);
  // Orient v to squeeze (raise sum_i n_i.f_i): the double cone of eq. 11 accepts the
  // pulling direction -v just as well, and the guess should not start there.
  if (normal_force_sum.dot(formulation.Forces(v)) < 0) v = -v;
  // c1(T0 + alpha v) = a alpha^2 + b alpha + c0 with a < 0 < c0: one root of each
  // sign; take the positive one (along the squeeze).
  const double b = 2.0 * v.dot(formulation.B() * T0);
  const double root = (-b - std::sqrt(b * b - 4 * a * c0)) / (2 * a);
  return T0 + 1.1 * root * v;  // 10% past the boundary: strictly inside c1 < 0
}

PaperFormulation::PaperFormulation(const GraspProblem& problem) {
  const int n = problem.num_contacts();
  const int num_t = problem.num_joints();
  tau_max_.resize(num_t);
  JpinvT_ = Eigen::MatrixXd::Zero(3 * n, num_t);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(3 * n, 3 * n);  // I - (1 + mu^2) N
  const double mu = problem.planning_mu();
  const double k = 1.0 + mu * mu;
  int col = 0;
  for (int i = 0; i < n; ++i) {
    const Contact& c = problem.contacts[i];
    if (c.soft) {
      throw std::invalid_argument("contacts[" + std::to_string(i) +
                                  "].soft: method paper models hard fingers only (the "
                                  "published formulation has no torsional moment)");
    }
    const int m = c.num_joints();
    const Eigen::MatrixXd Jpinv =
        Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(Eigen::MatrixXd(c.J_WC))
            .pseudoInverse();  // m x 3
    JpinvT_.block(3 * i, col, 3, m) = Jpinv.transpose();
    M.block<3, 3>(3 * i, 3 * i) = Eigen::Matrix3d::Identity() - k * c.nhat_W * c.nhat_W.transpose();
    tau_max_.segment(col, m) = c.tau_max;
    col += m;
  }
  B_ = JpinvT_.transpose() * M * JpinvT_;
  B_ = 0.5 * (B_ + B_.transpose());  // exactly symmetric, so that 2 B T is the gradient
  GJpinvT_ = problem.GraspMatrix() * JpinvT_;
  w_e_ = problem.w_e;
}

Eigen::VectorXd PaperFormulation::Forces(const Eigen::Ref<const Eigen::VectorXd>& T) const {
  return JpinvT_ * T;
}

int PaperFormulation::ArgMaxNormalised(const Eigen::Ref<const Eigen::VectorXd>& T) const {
  Eigen::Index k = 0;
  T.cwiseAbs().cwiseQuotient(tau_max_).maxCoeff(&k);  // first index on ties
  return static_cast<int>(k);
}

double PaperFormulation::Phi0(const Eigen::Ref<const Eigen::VectorXd>& T) const {
  return T.cwiseAbs().cwiseQuotient(tau_max_).maxCoeff();
}

Eigen::VectorXd PaperFormulation::Phi0PublishedGradient(
    const Eigen::Ref<const Eigen::VectorXd>& T) const {
  // Eq. 15 as printed: tau_k / tau_max at the component at the maximum, 0 elsewhere.
  Eigen::VectorXd g = Eigen::VectorXd::Zero(T.size());
  const int k = ArgMaxNormalised(T);
  g(k) = T(k) / tau_max_(k);
  return g;
}

Eigen::VectorXd PaperFormulation::Phi0SubGradient(
    const Eigen::Ref<const Eigen::VectorXd>& T) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(T.size());
  const int k = ArgMaxNormalised(T);
  g(k) = (T(k) > 0 ? 1.0 : (T(k) < 0 ? -1.0 : 0.0)) / tau_max_(k);
  return g;
}

double PaperFormulation::Phi1Squared(const Eigen::Ref<const Eigen::VectorXd>& T) const {
  return T.squaredNorm();
}

Eigen::VectorXd PaperFormulation::Phi1SquaredPublishedGradient(
    const Eigen::Ref<const Eigen::VectorXd>& T) const {
  return 2.0 * T;  // eq. 16
}

double PaperFormulation::ConeForm(const Eigen::Ref<const Eigen::VectorXd>& T) const {
  return T.dot(B_ * T);
}

Eigen::VectorXd PaperFormulation::ConeFormPublishedGradient(
    const Eigen::Ref<const Eigen::VectorXd>& T) const {
  return 2.0 * (B_ * T);  // eq. 17, (2 T' B)' with B symmetric
}

double PaperFormulation::EqualityResidualSquared(const Eigen::Ref<const Eigen::VectorXd>& T) const {
  return (GJpinvT_ * T + w_e_).squaredNorm();
}

Eigen::VectorXd PaperFormulation::EqualityResidualSquaredPublishedGradient(
    const Eigen::Ref<const Eigen::VectorXd>& T) const {
  return 2.0 * GJpinvT_.transpose() * (GJpinvT_ * T + w_e_);  // eq. 17
}

GraspSolution SolvePaper(const GraspProblem& problem, const SolveOptions& options) {
  const PaperFormulation formulation(problem);
  const int num_t = formulation.num_variables();

  GraspSolution solution;
  solution.method = Method::kPaper;
  solution.cost = options.cost;

  std::vector<double> lower(num_t), upper(num_t), x(num_t, 0.0);
  for (int k = 0; k < num_t; ++k) {
    lower[k] = -formulation.tau_max()(k);
    upper[k] = formulation.tau_max()(k);
  }
  if (options.paper_start != PaperStart::kZero) {
    const Eigen::VectorXd T0 = PaperStartingPoint(formulation, problem, options.paper_start);
    for (int k = 0; k < num_t; ++k) x[k] = std::clamp(T0(k), lower[k], upper[k]);
  }
  const GraspSolution* warm = options.warm_start;
  if (warm != nullptr && static_cast<int>(warm->contacts.size()) == problem.num_contacts()) {
    bool sizes_match = true;
    for (int i = 0; i < problem.num_contacts(); ++i)
      sizes_match = sizes_match && warm->contacts[i].tau.size() == problem.contacts[i].num_joints();
    if (sizes_match) {
      int k = 0;
      for (const ContactSolution& c : warm->contacts)
        for (Eigen::Index j = 0; j < c.tau.size(); ++j, ++k)
          x[k] = std::clamp(c.tau(j), lower[k], upper[k]);
    }
  }

  CallbackData data{&formulation, options.cost, options.paper_equality_eps};
  nlopt::opt opt(nlopt::LD_MMA, static_cast<unsigned>(num_t));
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  opt.set_min_objective(Objective, &data);
  opt.add_inequality_constraint(ConeConstraint, &data, options.paper_constraint_tol);
  opt.add_inequality_constraint(EqualityConstraint, &data, options.paper_constraint_tol);
  opt.set_xtol_rel(options.paper_xtol_rel);
  opt.set_maxeval(options.paper_max_evaluations);

  double value = 0.0;
  std::string failure;
  try {
    opt.optimize(x, value);
  } catch (const std::exception& e) {
    // NLopt throws for its negative codes; x holds its last point all the same.
    failure = e.what();
  }
  const nlopt::result result = opt.last_optimize_result();

  const Eigen::VectorXd T = Eigen::Map<const Eigen::VectorXd>(x.data(), num_t);
  const Eigen::VectorXd F = formulation.Forces(T);
  int col = 0;
  for (int i = 0; i < problem.num_contacts(); ++i) {
    const int m = problem.contacts[i].num_joints();
    ContactSolution c;
    c.f_W = F.segment<3>(3 * i);
    c.tau = T.segment(col, m);
    solution.contacts.push_back(c);
    col += m;
  }
  solution.objective = options.cost == Cost::kLinf ? formulation.Phi0(T) : T.norm();
  solution.iterations = opt.get_numevals();

  PaperDiagnostics diag;
  diag.nlopt_result = static_cast<int>(result);
  diag.nlopt_result_name = nlopt_result_to_string(static_cast<nlopt_result>(result));
  diag.evaluations = opt.get_numevals();
  diag.cone_form = formulation.ConeForm(T);
  diag.equality_residual_squared = formulation.EqualityResidualSquared(T);
  diag.equality_eps = options.paper_equality_eps;
  solution.paper = diag;

  const bool cone_ok = diag.cone_form <= options.paper_constraint_tol;
  const bool equality_ok =
      diag.equality_residual_squared - options.paper_equality_eps <= options.paper_constraint_tol;
  std::ostringstream msg;
  msg << "NLopt MMA returned " << diag.nlopt_result_name << " (" << diag.nlopt_result << ")";
  if (!failure.empty()) msg << ": " << failure;
  msg << " after " << diag.evaluations << " evaluations; T'BT = " << diag.cone_form
      << " N^2, ||G f + w_e||^2 = " << diag.equality_residual_squared << " N^2 (eps "
      << options.paper_equality_eps << ")";
  if (IsSuccess(result) && cone_ok && equality_ok) {
    solution.status = SolveStatus::kOptimal;
  } else {
    solution.status = SolveStatus::kNumericalError;
    if (!cone_ok) msg << "; the summed cone constraint is violated";
    if (!equality_ok) msg << "; the relaxed equilibrium constraint is violated";
  }
  solution.message = msg.str();
  return solution;
}

}  // namespace bigrasp::gfo
