#include "bigrasp/gfo/solution_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bigrasp::gfo {
namespace {

// ||f_t|| / (mu f_n) of a loaded contact (f_n > tol); 0 for a force within tol of zero, whose
// direction is round-off; NaN otherwise (a pulling or purely tangential force, or mu = 0).
double FrictionUtilization(double f_norm, double f_n, double f_t, double mu, double tol) {
  if (f_n > tol && mu > 0.0) return f_t / (mu * f_n);
  return f_norm <= tol ? 0.0 : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

void ComputeSolutionMetrics(const GraspProblem& problem, GraspSolution* solution) {
  const int n = problem.num_contacts();
  if (static_cast<int>(solution->contacts.size()) != n) return;
  for (int i = 0; i < n; ++i) {
    if (solution->contacts[i].tau.size() != problem.contacts[i].num_joints()) return;
  }

  double phi0 = 0.0;
  double tau_sq = 0.0;
  double null_sq = 0.0;
  Vector6d wrench = problem.w_e;
  int cone_violations = 0;
  int pulling = 0;
  double max_cone_violation = 0.0;
  double max_loaded_utilization = 0.0;
  bool any_loaded = false;
  const double load = problem.w_e.norm();
  std::map<std::string, double> hand_force;
  for (const std::string& h : problem.HandNames()) hand_force[h] = 0.0;

  for (int i = 0; i < n; ++i) {
    const Contact& c = problem.contacts[i];
    const ContactSolution& s = solution->contacts[i];
    const Eigen::Vector3d& f = s.f_W;
    phi0 = std::max(phi0, s.tau.cwiseAbs().cwiseQuotient(c.tau_max).maxCoeff());
    tau_sq += s.tau.squaredNorm();

    Eigen::VectorXd modelled = c.J_WC.transpose() * f;
    const double m_n = c.soft ? s.m_n : 0.0;
    if (c.soft) modelled += c.soft->Jr_W.transpose() * (c.nhat_W * m_n);
    null_sq += (s.tau - modelled).squaredNorm();

    wrench.head<3>() += f;
    wrench.tail<3>() += (c.p_WC - problem.p_WRef).cross(f) + c.nhat_W * m_n;

    const double f_norm = f.norm();
    const double f_n = f.dot(c.nhat_W);
    const double f_t = (f - f_n * c.nhat_W).norm();
    const double excess = f_t - problem.mu * f_n;
    max_cone_violation = std::max(max_cone_violation, excess);
    // Floor at the load: the exact solver's error is relative to |w_e|, so a force
    // that is nearly zero carries an error that is large relative to itself.
    const double tol = kConeCheckRelTol * (f_norm + load);
    bool outside = excess > tol;
    if (c.soft) {
      const double gamma = c.soft->gamma_m;
      outside = outside || std::abs(m_n) - gamma * f_n > gamma * tol;
    }
    if (outside) ++cone_violations;
    if (f_n < -tol) ++pulling;
    solution->contacts[i].friction_utilization =
        FrictionUtilization(f_norm, f_n, f_t, problem.mu, tol);
    if (f_n > tol && problem.mu > 0.0) {
      max_loaded_utilization = std::max(max_loaded_utilization, f_t / (problem.mu * f_n));
      any_loaded = true;
    }
    hand_force[c.hand] += f_norm;
  }

  solution->phi0 = phi0;
  solution->phi1 = std::sqrt(tau_sq);
  solution->null_space_torque = std::sqrt(null_sq);
  solution->wrench_residual = wrench.norm();
  solution->cone_violations = cone_violations;
  solution->pulling_contacts = pulling;
  solution->max_cone_violation = max_cone_violation;
  solution->hand_force = hand_force;
  solution->achieved_friction_margin =
      any_loaded ? 1.0 - max_loaded_utilization : std::numeric_limits<double>::quiet_NaN();

  double h_min = std::numeric_limits<double>::infinity();
  double h_max = 0.0;
  for (const auto& [name, h] : hand_force) {
    h_min = std::min(h_min, h);
    h_max = std::max(h_max, h);
  }
  solution->fdi = (hand_force.size() < 2 || h_max <= 0.0) ? std::numeric_limits<double>::quiet_NaN()
                                                          : h_min / h_max;
}

}  // namespace bigrasp::gfo
