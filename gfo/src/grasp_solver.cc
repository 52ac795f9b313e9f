#include "bigrasp/gfo/grasp_solver.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "bigrasp/gfo/exact_solver.h"
#include "bigrasp/gfo/internal/fail.h"
#include "bigrasp/gfo/internal/parse_by_name.h"
#include "bigrasp/gfo/paper_solver.h"
#include "bigrasp/gfo/solution_metrics.h"

namespace bigrasp::gfo {

using bigrasp::internal::Fail;

const char* ToString(Method m) {
  switch (m) {
    case Method::kExact:
      return "exact";
    case Method::kPaper:
      return "paper";
  }
  return "unknown";
}

const char* ToString(Cost c) {
  switch (c) {
    case Cost::kLinf:
      return "linf";
    case Cost::kL2:
      return "l2";
  }
  return "unknown";
}

const char* ToString(SolveStatus s) {
  switch (s) {
    case SolveStatus::kOptimal:
      return "optimal";
    case SolveStatus::kInfeasible:
      return "infeasible";
    case SolveStatus::kNumericalError:
      return "numerical_error";
  }
  return "unknown";
}

const char* ToString(InfeasibleReason r) {
  switch (r) {
    case InfeasibleReason::kNone:
      return "";
    case InfeasibleReason::kTorqueLimits:
      return "torque_limits";
    case InfeasibleReason::kNoEquilibrium:
      return "no_equilibrium";
  }
  return "unknown";
}

const char* ToString(LimitingConstraint c) {
  switch (c) {
    case LimitingConstraint::kNone:
      return "";
    case LimitingConstraint::kFrictionMargin:
      return "friction_margin";
    case LimitingConstraint::kMinNormalForce:
      return "min_normal_force";
    case LimitingConstraint::kBoth:
      return "friction_margin+min_normal_force";
  }
  return "unknown";
}

bool ParseMethod(const std::string& s, Method* m) {
  return bigrasp::internal::ParseByName(s, {Method::kExact, Method::kPaper}, m);
}

bool ParseCost(const std::string& s, Cost* c) {
  return bigrasp::internal::ParseByName(s, {Cost::kLinf, Cost::kL2}, c);
}

bool SolveOptions::IsValid(std::string* why) const {
  if (method != Method::kExact && method != Method::kPaper)
    return Fail(why, "method: unknown value");
  if (cost != Cost::kLinf && cost != Cost::kL2) return Fail(why, "cost: unknown value");
  if (max_iterations < 1) return Fail(why, "max_iterations: must be >= 1");
  if (!std::isfinite(tolerance) || tolerance <= 0 || tolerance >= 1)
    return Fail(why, "tolerance: must be in (0, 1)");
  if (!std::isfinite(paper_equality_eps) || paper_equality_eps <= 0)
    return Fail(why, "paper_equality_eps: must be finite and > 0");
  if (!std::isfinite(paper_xtol_rel) || paper_xtol_rel < 0)
    return Fail(why, "paper_xtol_rel: must be finite and >= 0");
  if (paper_max_evaluations < 1) return Fail(why, "paper_max_evaluations: must be >= 1");
  if (!std::isfinite(paper_constraint_tol) || paper_constraint_tol < 0)
    return Fail(why, "paper_constraint_tol: must be finite and >= 0");
  return true;
}

std::string GraspSolution::BriefReport() const {
  std::ostringstream out;
  out << ToString(status);
  if (status == SolveStatus::kInfeasible) out << " (" << ToString(reason) << ")";
  out << " method=" << ToString(method) << " cost=" << ToString(cost) << " objective=" << objective
      << " residual=" << wrench_residual << " iterations=" << iterations;
  if (!message.empty()) out << ": " << message;
  return out.str();
}

namespace {

// Whether the exact program of `problem` has an answer within the torque limits.
bool HeldWithinLimits(const GraspProblem& problem, const SolveOptions& options) {
  SolveOptions quick = options;
  quick.method = Method::kExact;
  quick.cost = Cost::kLinf;
  quick.warm_start = nullptr;
  return SolveExact(problem, quick).status == SolveStatus::kOptimal;
}

// Which robust constraint makes an infeasible problem infeasible, by solving it without each.
LimitingConstraint FindLimitingConstraint(const GraspProblem& problem,
                                          const SolveOptions& options) {
  GraspProblem nominal = problem;
  nominal.friction_margin = 0.0;
  nominal.min_normal_force_N = 0.0;
  if (!HeldWithinLimits(nominal, options)) return LimitingConstraint::kNone;
  const bool margin = problem.friction_margin != 0.0;
  const bool min_force = problem.min_normal_force_N != 0.0;
  if (margin && !min_force) return LimitingConstraint::kFrictionMargin;
  if (min_force && !margin) return LimitingConstraint::kMinNormalForce;
  GraspProblem margin_only = problem;
  margin_only.min_normal_force_N = 0.0;
  GraspProblem min_force_only = problem;
  min_force_only.friction_margin = 0.0;
  const bool held_with_margin = HeldWithinLimits(margin_only, options);
  const bool held_with_min_force = HeldWithinLimits(min_force_only, options);
  if (held_with_min_force && !held_with_margin) return LimitingConstraint::kFrictionMargin;
  if (held_with_margin && !held_with_min_force) return LimitingConstraint::kMinNormalForce;
  return LimitingConstraint::kBoth;
}

}  // namespace

GraspSolution Solve(const GraspProblem& problem, const SolveOptions& options) {
  std::string why;
  if (!problem.IsValid(&why)) throw std::invalid_argument(why);
  if (!options.IsValid(&why)) throw std::invalid_argument("options." + why);
  if (options.warm_start != nullptr &&
      static_cast<int>(options.warm_start->contacts.size()) != problem.num_contacts()) {
    throw std::invalid_argument(
        "warm_start: has " + std::to_string(options.warm_start->contacts.size()) +
        " contacts, the problem has " + std::to_string(problem.num_contacts()));
  }

  GraspSolution solution = options.method == Method::kExact ? SolveExact(problem, options)
                                                            : SolvePaper(problem, options);
  solution.method = options.method;
  solution.cost = options.cost;
  if (options.method == Method::kPaper && problem.min_normal_force_N > 0.0) {
    solution.message += (solution.message.empty() ? "" : "; ") +
                        std::string(
                            "min_normal_force is not part of the published formulation "
                            "and was not imposed");
  }
  if (solution.status == SolveStatus::kInfeasible && problem.has_robust_constraints()) {
    solution.limiting_constraint = FindLimitingConstraint(problem, options);
    if (solution.limiting_constraint != LimitingConstraint::kNone) {
      solution.message += (solution.message.empty() ? "" : "; ") + std::string("held without ") +
                          ToString(solution.limiting_constraint);
    }
  }

  // The solver's own Phi_0 of an infeasible (torque_limits) answer is what the grasp
  // needs; keep it if the metrics cannot be computed from the contacts.
  const double solver_phi0 = solution.phi0;
  ComputeSolutionMetrics(problem, &solution);
  if (!std::isfinite(solution.phi0)) solution.phi0 = solver_phi0;

  if (options.compute_capacity) {
    // Capacity is a property of the grasp, not of the method: always the exact program.
    const CapacityResult capacity = ComputeCapacity(problem, options);
    if (capacity.status == SolveStatus::kOptimal) {
      solution.capacity = capacity.capacity;
    } else {
      solution.capacity = capacity.status == SolveStatus::kInfeasible
                              ? 0.0
                              : std::numeric_limits<double>::quiet_NaN();
      solution.message += (solution.message.empty() ? "" : "; ") + std::string("capacity: ") +
                          ToString(capacity.status) +
                          (capacity.message.empty() ? "" : " (" + capacity.message + ")");
    }
  }
  return solution;
}

}  // namespace bigrasp::gfo
