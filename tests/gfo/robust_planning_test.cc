// Robust planning (GraspProblem::friction_margin, min_normal_force_N) against the antipodal
// pinch's closed form, and the answer's friction utilisation and achieved margin.
#include <gtest/gtest.h>

#include <cmath>

#include "antipodal_pinch.h"
#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/gfo/random_problem.h"

namespace bigrasp::gfo {
namespace {

using testing::AntipodalPinch;

// The pinch with J = I: tau = f, so Phi_0 = max(|f_x|, |f_z|) / tau_max. Equilibrium fixes
// f_z = W/2 per finger; the cone of mu (1 - m) needs the squeeze s = |f_x| >= W / (2 mu (1 - m))
// and the minimum normal force s >= f_min. With mu (1 - m) < 1 the squeeze exceeds W/2, so
// Phi_0 is s / tau_max and the optimum is s* = max(W / (2 mu (1 - m)), f_min).
constexpr double kMu = 0.5;
constexpr double kWeight = 2.0;  // N
// Solver tolerance 1e-9 relative (normalised by the force scale W): a unique optimum whose
// value grows linearly away from it is within ~1e-9 W; 1e-7 N leaves 50x for de-normalising.
constexpr double kForceTol = 1e-7;

GraspProblem Pinch(double tau_max, double margin, double min_force) {
  GraspProblem p = AntipodalPinch(kMu, kWeight, tau_max, Eigen::Matrix3d::Identity(),
                                  Eigen::Matrix3d::Identity());
  p.friction_margin = margin;
  p.min_normal_force_N = min_force;
  return p;
}

TEST(RobustPlanning, FrictionMarginSqueezesToTheClosedForm) {
  for (double m : {0.0, 0.05, 0.2, 0.5}) {
    const GraspSolution s = Solve(Pinch(10.0, m, 0.0));
    ASSERT_EQ(s.status, SolveStatus::kOptimal) << s.BriefReport();
    const double squeeze = kWeight / (2 * kMu * (1 - m));
    for (const ContactSolution& c : s.contacts) {
      EXPECT_NEAR(std::abs(c.f_W.x()), squeeze, kForceTol) << "margin " << m;
      EXPECT_NEAR(c.f_W.z(), kWeight / 2, kForceTol);
      // ||f_t|| / (mu f_n) = (W/2) / (mu s) = 1 - m.
      EXPECT_NEAR(c.friction_utilization, 1 - m, 1e-7);
    }
    EXPECT_NEAR(s.achieved_friction_margin, m, 1e-7);
    EXPECT_NEAR(s.objective, squeeze / 10.0, kForceTol / 10.0);
    EXPECT_EQ(s.cone_violations, 0);
  }
}

TEST(RobustPlanning, MinimumNormalForceSetsTheSqueeze) {
  // f_min = 4 N > W / (2 mu) = 2 N: the squeeze is f_min, the cone is used to 2 / 4 = 0.5.
  const GraspSolution s = Solve(Pinch(10.0, 0.0, 4.0));
  ASSERT_EQ(s.status, SolveStatus::kOptimal) << s.BriefReport();
  for (const ContactSolution& c : s.contacts) {
    EXPECT_NEAR(std::abs(c.f_W.x()), 4.0, kForceTol);
    EXPECT_NEAR(c.friction_utilization, 0.5, 1e-7);
  }
  EXPECT_NEAR(s.achieved_friction_margin, 0.5, 1e-7);
  // f_min below the friction squeeze changes nothing: s* = W / (2 mu (1 - 0.2)) = 2.5 N.
  const GraspSolution both = Solve(Pinch(10.0, 0.2, 1.0));
  ASSERT_EQ(both.status, SolveStatus::kOptimal);
  EXPECT_NEAR(std::abs(both.contacts[0].f_W.x()), 2.5, kForceTol);
}

TEST(RobustPlanning, CapacityHonoursTheConstraints) {
  // Load c W: squeeze c W / (2 mu (1 - m)) <= tau_max, so c* = 2 mu (1 - m) tau_max / W, as
  // long as f_min <= tau_max; the capacity program's tolerance is that of the solve.
  const double tau_max = 3.0;
  for (double m : {0.0, 0.25}) {
    const GraspSolution s = Solve(Pinch(tau_max, m, 0.5));
    ASSERT_EQ(s.status, SolveStatus::kOptimal);
    EXPECT_NEAR(s.capacity, 2 * kMu * (1 - m) * tau_max / kWeight, 1e-7) << "margin " << m;
  }
  // f_min above the torque limit: no load at all can be held, not even zero.
  GraspProblem heavy = Pinch(tau_max, 0.0, 3.5);
  const GraspSolution s = Solve(heavy);
  EXPECT_EQ(s.status, SolveStatus::kInfeasible);
  EXPECT_EQ(s.capacity, 0.0);
}

TEST(RobustPlanning, InfeasibleAnswerNamesTheConstraint) {
  // tau_max = 2.2 N m holds the paper's squeeze (2 N) but not 2.5 N (m = 0.2) or 3 N (f_min).
  struct Case {
    double margin, min_force;
    LimitingConstraint expected;
  };
  for (const Case& c : {Case{0.2, 0.0, LimitingConstraint::kFrictionMargin},
                        Case{0.0, 3.0, LimitingConstraint::kMinNormalForce},
                        Case{0.2, 3.0, LimitingConstraint::kBoth},
                        Case{0.2, 1.0, LimitingConstraint::kFrictionMargin},
                        Case{0.01, 3.0, LimitingConstraint::kMinNormalForce}}) {
    const GraspSolution s = Solve(Pinch(2.2, c.margin, c.min_force));
    EXPECT_EQ(s.status, SolveStatus::kInfeasible);
    EXPECT_EQ(s.reason, InfeasibleReason::kTorqueLimits);
    EXPECT_EQ(s.limiting_constraint, c.expected)
        << "margin " << c.margin << ", f_min " << c.min_force << ": " << s.message;
    EXPECT_NE(s.message.find(std::string("held without ") + ToString(c.expected)),
              std::string::npos)
        << s.message;
  }
  // Infeasible without the constraints too: they are not the cause.
  const GraspSolution weak = Solve(Pinch(1.5, 0.2, 0.0));
  EXPECT_EQ(weak.status, SolveStatus::kInfeasible);
  EXPECT_EQ(weak.limiting_constraint, LimitingConstraint::kNone);
  // The paper's problem reports no limiting constraint either.
  EXPECT_EQ(Solve(Pinch(1.5, 0.0, 0.0)).limiting_constraint, LimitingConstraint::kNone);
}

TEST(RobustPlanning, MarginIsExactlyASmallerPlanningMu) {
  // The margin enters the program as the cone coefficient mu (1 - m) and nowhere else, so a
  // problem planned with margin m has the answer, bit for bit, of the paper's problem with that
  // smaller mu (the utilisation, measured against each problem's own mu, differs).
  RandomProblemOptions options;
  for (int seed = 0; seed < 20; ++seed) {
    options.seed = 9100 + seed;
    GraspProblem with_margin = MakeRandomBimanualProblem(options);
    const double m = 0.07;
    with_margin.friction_margin = m;
    GraspProblem smaller_mu = with_margin;
    smaller_mu.friction_margin = 0.0;
    smaller_mu.mu = with_margin.mu * (1.0 - m);
    for (Cost cost : {Cost::kLinf, Cost::kL2}) {
      SolveOptions so;
      so.cost = cost;
      const GraspSolution a = Solve(with_margin, so);
      const GraspSolution b = Solve(smaller_mu, so);
      ASSERT_EQ(a.status, b.status) << "seed " << options.seed;
      EXPECT_EQ(a.iterations, b.iterations);
      EXPECT_EQ(a.objective, b.objective);
      ASSERT_EQ(a.contacts.size(), b.contacts.size());
      for (size_t i = 0; i < a.contacts.size(); ++i) {
        EXPECT_EQ(a.contacts[i].f_W, b.contacts[i].f_W);
        EXPECT_EQ(a.contacts[i].tau, b.contacts[i].tau);
      }
      if (a.status == SolveStatus::kOptimal) {
        // Against its own mu, a robust plan leaves at least m of every loaded cone unused.
        EXPECT_GE(a.achieved_friction_margin, m - 1e-7) << "seed " << options.seed;
      }
    }
  }
}

TEST(RobustPlanning, InvalidSettingsAreRejected) {
  GraspProblem p = Pinch(10.0, 0.0, 0.0);
  std::string why;
  p.friction_margin = 1.0;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_EQ(why, "friction_margin: must be in [0, 1)");
  p.friction_margin = -0.1;
  EXPECT_FALSE(p.IsValid(&why));
  p.friction_margin = 0.0;
  p.min_normal_force_N = -1.0;
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_EQ(why, "min_normal_force: must be finite and >= 0 (N)");
  p.min_normal_force_N = std::nan("");
  EXPECT_FALSE(p.IsValid(&why));
  EXPECT_THROW(Solve(p), std::invalid_argument);
}

}  // namespace
}  // namespace bigrasp::gfo
