#pragma once

#include <Eigen/Core>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bigrasp/gfo/grasp_problem.h"

namespace bigrasp::gfo {

/// Which formulation to solve (docs/maths.md).
enum class Method { kExact, kPaper };
/// Which cost: Phi_0 = max |tau_ik| / tau_max_ik ("linf") or Phi_1 = ||tau||_2 ("l2").
enum class Cost { kLinf, kL2 };

enum class SolveStatus { kOptimal, kInfeasible, kNumericalError };
enum class InfeasibleReason {
  kNone,
  kTorqueLimits,   ///< equilibrium exists but needs Phi_0 > 1 (see GraspSolution::phi0)
  kNoEquilibrium,  ///< no friction-respecting forces balance w_e at all
};

const char* ToString(Method m);       ///< "exact" | "paper"
const char* ToString(Cost c);         ///< "linf" | "l2"
const char* ToString(SolveStatus s);  ///< "optimal" | "infeasible" | "numerical_error"
/// Which robust-planning constraint (GraspProblem::friction_margin, min_normal_force_N) made an
/// infeasible problem infeasible: the same problem without it is feasible.
enum class LimitingConstraint {
  kNone,            ///< the grasp is infeasible without the robust constraints too (or none set)
  kFrictionMargin,  ///< feasible without the friction margin
  kMinNormalForce,  ///< feasible without the minimum normal force
  kBoth,            ///< feasible only without both (each alone may or may not be feasible)
};

const char* ToString(InfeasibleReason r);  ///< "" | "torque_limits" | "no_equilibrium"
/// "" | "friction_margin" | "min_normal_force" | "friction_margin+min_normal_force"
const char* ToString(LimitingConstraint c);
bool ParseMethod(const std::string& s, Method* m);
bool ParseCost(const std::string& s, Cost* c);

/// Force and torques of one contact in a solution.
struct ContactSolution {
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();  ///< force the finger applies to the object (N)
  double m_n = 0.0;                               ///< soft finger: moment about nhat_W (N m)
  Eigen::VectorXd tau;                            ///< joint torques of the finger (N m)
  /// ||f_t|| / (mu f_n) with the problem's mu (not the planning mu) of a loaded contact: 1 on
  /// the cone boundary, 1 - friction_margin for a robust plan's. 0 for an unloaded contact
  /// (a force within the cone check's tolerance of zero, solution_metrics.h); NaN for a pulling
  /// or purely tangential force, or mu = 0.
  double friction_utilization = std::numeric_limits<double>::quiet_NaN();
};

struct GraspSolution;

/// Starting point of the paper method's MMA iteration (the paper does not state one).
enum class PaperStart {
  kZero,                    ///< T = 0: the apex of the double cone, where grad c1 = 0
  kMinimumNormEquilibrium,  ///< T0 = -pinv(G (J+)') w_e (eq. 7 exact)
  kFeasibleGuess,  ///< T0 plus the internal torque that most decreases T'BT, until T'BT < 0
};

/// What NLopt reported for method = paper (see paper_solver.h).
struct PaperDiagnostics {
  int nlopt_result = 0;           ///< nlopt::result code (> 0 success, < 0 failure)
  std::string nlopt_result_name;  ///< e.g. "XTOL_REACHED"
  int evaluations = 0;            ///< objective evaluations (NLopt numevals)
  double cone_form = std::numeric_limits<double>::quiet_NaN();  ///< c1 = T'BT at the answer (N^2)
  double equality_residual_squared =
      std::numeric_limits<double>::quiet_NaN();  ///< ||G f + w_e||^2 at the answer (N^2)
  double equality_eps = std::numeric_limits<double>::quiet_NaN();  ///< the relaxation eps (N^2)
};

/// Options for Solve(). Defaults are what `bigrasp solve` uses.
struct SolveOptions {
  Method method = Method::kExact;
  Cost cost = Cost::kLinf;
  bool compute_capacity = true;  ///< solve one more cone program for the load capacity
  int max_iterations = 200;      ///< interior-point (exact) or MMA evaluations / 10 (paper)
  double tolerance = 1e-9;       ///< relative gap / residual tolerance of the exact solver
  /// Exact method: a previous solution of a nearby problem (same contact count) to start from.
  const GraspSolution* warm_start = nullptr;
  // Paper method (NLopt MMA):
  /// Relaxation ||G f + w_e||^2 <= eps (N^2) of the published equality; 1e-6 allows a
  /// 1e-3 N wrench residual, the accuracy of the paper's Table I. With 1e-8 the
  /// feasible shell is so thin that MMA stops within ~10 evaluations of its start.
  double paper_equality_eps = 1e-6;
  double paper_xtol_rel = 1e-8;
  int paper_max_evaluations = 20000;
  /// Feasibility tolerance (N^2) given to NLopt for c1 = T'BT <= 0 and
  /// c2 = ||G f + w_e||^2 - eps <= 0, and used to accept MMA's answer.
  double paper_constraint_tol = 1e-10;
  PaperStart paper_start = PaperStart::kFeasibleGuess;  ///< clamped to the bounds

  bool IsValid(std::string* why) const;
};

/// The answer (its JSON form: docs/formats.md). A grasp that cannot be held is a status, never an exception.
struct GraspSolution {
  SolveStatus status = SolveStatus::kNumericalError;
  InfeasibleReason reason = InfeasibleReason::kNone;
  std::string message;  ///< human-readable detail of the status
  Method method = Method::kExact;
  Cost cost = Cost::kLinf;

  std::vector<ContactSolution> contacts;  ///< one per problem contact, in order
  double objective = std::numeric_limits<double>::quiet_NaN();  ///< Phi_0 (linf) or Phi_1 (l2)
  double phi0 = std::numeric_limits<double>::quiet_NaN();  ///< max |tau| / tau_max of the answer
  double phi1 = std::numeric_limits<double>::quiet_NaN();  ///< ||tau||_2 of the answer (N m)
  double wrench_residual = std::numeric_limits<double>::quiet_NaN();  ///< ||G f + w_e||_2
  std::map<std::string, double> hand_force;  ///< H_j = sum of ||f_i|| over hand j's contacts (N)
  double fdi =
      std::numeric_limits<double>::quiet_NaN();  ///< min_j H_j / max_j H_j; NaN for < 2 hands
  double capacity = std::numeric_limits<double>::quiet_NaN();  ///< largest s with s*w_e holdable
  /// 1 - max friction_utilization over the loaded contacts (f.n above the cone check's
  /// tolerance, solution_metrics.h): the fraction of the friction cone the plan leaves unused
  /// at its tightest contact. NaN without a loaded contact.
  double achieved_friction_margin = std::numeric_limits<double>::quiet_NaN();
  /// For an infeasible answer of a problem with robust constraints: which of them made it so.
  LimitingConstraint limiting_constraint = LimitingConstraint::kNone;

  int iterations = 0;
  double duality_gap = std::numeric_limits<double>::quiet_NaN();  ///< exact: final |gap|
  double primal_residual = std::numeric_limits<double>::quiet_NaN();
  double dual_residual = std::numeric_limits<double>::quiet_NaN();

  /// Paper-method findings (computed for every method; they are 0 for a correct exact answer).
  int cone_violations = 0;          ///< contacts whose force lies outside its own friction cone
  int pulling_contacts = 0;         ///< contacts with f.n < 0 (the finger pulls)
  double null_space_torque = 0.0;   ///< ||tau - J^T f||_2: torque that produces no modelled force
  double max_cone_violation = 0.0;  ///< max_i (||f_t|| - mu f_n)+ over contacts (N)
  std::optional<PaperDiagnostics> paper;  ///< set by method = paper

  std::string BriefReport() const;  ///< one line: status, objective, residual, iterations
};

/// Solves the grasp force problem. Validates the input first: an invalid problem
/// or options throws std::invalid_argument naming the field.
GraspSolution Solve(const GraspProblem& problem, const SolveOptions& options = {});

}  // namespace bigrasp::gfo
