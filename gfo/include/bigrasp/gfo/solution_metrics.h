#pragma once

#include "bigrasp/gfo/grasp_problem.h"
#include "bigrasp/gfo/grasp_solver.h"

namespace bigrasp::gfo {

/// Relative tolerance of the cone and pulling checks, with tol = kConeCheckRelTol *
/// (||f|| + ||w_e||): a contact counts as outside its cone when ||f_t|| - mu f_n > tol
/// (soft finger: also when |m_n| - gamma f_n > gamma tol), and as pulling when
/// f.n < -tol. The ||w_e|| floor is there because a solver's error is relative to the
/// load: a force that is nearly zero (1e-8 N) is not relatively accurate to 1e-6. 1e-6 is three
/// orders above the exact solver's default tolerance (1e-9), so round-off in a correct answer never
/// counts, and far below any violation that matters physically (a 1 N force 1 uN outside its cone).
inline constexpr double kConeCheckRelTol = 1e-6;

/// Fills the metrics every method reports, from problem and solution->contacts:
/// phi0, phi1, wrench_residual, hand_force, fdi, cone_violations, max_cone_violation,
/// pulling_contacts, null_space_torque, friction utilisations and the achieved margin.
/// `solution->contacts` must have one entry per problem contact with tau sized to the contact's
/// joints; otherwise (e.g. a solver that returned no point) the metrics are left as they are.
///
/// - phi0 = max_ik |tau_ik| / tau_max_ik (eq. 13), phi1 = ||tau||_2 (eq. 14).
/// - wrench_residual = ||G f + w_e + [0; sum_i n_i m_n,i]||_2 (N-and-N m mixed, as the
///   paper's eq. 1; the soft-finger moments enter the moment rows).
/// - hand_force[h] = H_h = sum over hand h's contacts of ||f_i|| (N).
/// - fdi, eq. 18 generalised to any number of hands: min_h H_h / max_h H_h, in [0, 1],
///   1 for perfectly balanced hands. NaN with fewer than 2 hands (the index compares
///   hands) or when every H_h is 0. It does NOT normalise by finger count: the index
///   measures how the load is shared between the hands as physical bodies (the force
///   each arm and hand must carry), which is what a user balancing two arms needs; a
///   per-finger average would call a 1-finger hand carrying as much as a 4-finger hand
///   "unbalanced" in the wrong direction. With equal finger counts (the paper's
///   assumption) both readings coincide up to that constant.
/// - contacts[i].friction_utilization = ||f_t|| / (mu f_n) with the problem's mu, and
///   achieved_friction_margin = 1 - its maximum over the contacts with f.n > tol (loaded).
/// - null_space_torque = ||tau - J' f - Jr' n m_n||_2 over all joints (N m): the part
///   of the torques that produces no modelled contact force or moment.
void ComputeSolutionMetrics(const GraspProblem& problem, GraspSolution* solution);

}  // namespace bigrasp::gfo
