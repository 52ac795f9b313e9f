#include "bigrasp/gfo/grasp_solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "antipodal_pinch.h"
#include "bigrasp/gfo/random_problem.h"
#include "bigrasp/gfo/solution_metrics.h"

namespace bigrasp::gfo {
namespace {

// examples/antipodal_pinch.json: fingers at x = -+0.05 m pushing along +-x, J = L I
// (L = 0.05 m), tau_max = 0.7 N m, mu = 0.5, weight W = 1.962 N. Equilibrium fixes
// f_z = W/2 per finger and f_y = 0, leaving the squeeze s >= W / (2 mu); both costs
// are minimised at s* = W / (2 mu) = 1.962 N:
//   Phi_0 = L s* / tau_max = 0.14014..., Phi_1 = L sqrt(2 (s*^2 + (W/2)^2)),
//   capacity = tau_max / (L W / (2 mu)) = 7.1355... (the largest joint torque, L s,
//   scales with the load).
constexpr double kL = 0.05, kMu = 0.5, kW = 1.962, kTauMax = 0.7;

GraspProblem AntipodalPinch() {
  const Eigen::Matrix3d J = kL * Eigen::Matrix3d::Identity();
  return testing::AntipodalPinch(kMu, kW, kTauMax, J, J);
}

TEST(SolveOptions, DefaultsAreValidAndEachBadFieldIsNamed) {
  std::string why;
  EXPECT_TRUE(SolveOptions{}.IsValid(&why)) << why;
  auto message = [](const std::function<void(SolveOptions&)>& mutate) {
    SolveOptions o;
    mutate(o);
    std::string w;
    EXPECT_FALSE(o.IsValid(&w));
    return w;
  };
  EXPECT_EQ(message([](SolveOptions& o) { o.max_iterations = 0; }), "max_iterations: must be >= 1");
  EXPECT_EQ(message([](SolveOptions& o) { o.tolerance = 0; }), "tolerance: must be in (0, 1)");
  EXPECT_EQ(message([](SolveOptions& o) { o.tolerance = std::nan(""); }),
            "tolerance: must be in (0, 1)");
  EXPECT_EQ(message([](SolveOptions& o) { o.paper_equality_eps = -1; }),
            "paper_equality_eps: must be finite and > 0");
  EXPECT_EQ(message([](SolveOptions& o) { o.paper_max_evaluations = 0; }),
            "paper_max_evaluations: must be >= 1");
  EXPECT_EQ(message([](SolveOptions& o) { o.paper_xtol_rel = -1; }),
            "paper_xtol_rel: must be finite and >= 0");
  EXPECT_EQ(message([](SolveOptions& o) { o.paper_constraint_tol = -1; }),
            "paper_constraint_tol: must be finite and >= 0");
}

TEST(Solve, ThrowsOnInvalidInputWithTheFieldName) {
  GraspProblem p = AntipodalPinch();
  p.contacts[1].nhat_W.setZero();
  try {
    Solve(p);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "contacts[1].normal: zero length");
  }
  SolveOptions bad;
  bad.max_iterations = -3;
  try {
    Solve(AntipodalPinch(), bad);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "options.max_iterations: must be >= 1");
  }
  GraspSolution one_contact;
  one_contact.contacts.resize(1);
  SolveOptions warm;
  warm.warm_start = &one_contact;
  EXPECT_THROW(Solve(AntipodalPinch(), warm), std::invalid_argument);
}

TEST(Solve, StringConversionsRoundTrip) {
  for (Method m : {Method::kExact, Method::kPaper}) {
    Method back{};
    ASSERT_TRUE(ParseMethod(ToString(m), &back));
    EXPECT_EQ(back, m);
  }
  for (Cost c : {Cost::kLinf, Cost::kL2}) {
    Cost back{};
    ASSERT_TRUE(ParseCost(ToString(c), &back));
    EXPECT_EQ(back, c);
  }
  Cost c{};
  EXPECT_FALSE(ParseCost("L2", &c));
  EXPECT_STREQ(ToString(SolveStatus::kNumericalError), "numerical_error");
  EXPECT_STREQ(ToString(InfeasibleReason::kNoEquilibrium), "no_equilibrium");
}

TEST(Solve, AntipodalPinchExactMatchesClosedForm) {
  const GraspProblem p = AntipodalPinch();
  const double s_star = kW / (2 * kMu);
  for (Cost cost : {Cost::kLinf, Cost::kL2}) {
    SolveOptions o;
    o.cost = cost;
    const GraspSolution s = Solve(p, o);
    ASSERT_EQ(s.status, SolveStatus::kOptimal) << s.BriefReport();
    EXPECT_EQ(s.method, Method::kExact);
    EXPECT_FALSE(s.paper.has_value());
    // Target accuracy of the exact solver: 1e-6 relative on the optimum.
    const double tol = 1e-6 * kW;
    EXPECT_NEAR(s.contacts[0].f_W.x(), s_star, tol);
    EXPECT_NEAR(s.contacts[1].f_W.x(), -s_star, tol);
    EXPECT_NEAR(s.contacts[0].f_W.z(), kW / 2, tol);
    EXPECT_NEAR(s.contacts[1].f_W.y(), 0.0, tol);
    EXPECT_NEAR(s.phi0, kL * s_star / kTauMax, 1e-6 * s.phi0);
    EXPECT_NEAR(s.phi1, kL * std::sqrt(2 * (s_star * s_star + kW * kW / 4)), 1e-6 * s.phi1);
    EXPECT_DOUBLE_EQ(s.objective, cost == Cost::kLinf ? s.phi0 : s.phi1);
    EXPECT_NEAR(s.capacity, kTauMax / (kL * s_star), 1e-6 * s.capacity);
    EXPECT_LE(s.wrench_residual, 1e-9 * kW);  // the solver's target
    // Symmetric grasp: both hands carry sqrt(s*^2 + (W/2)^2).
    EXPECT_NEAR(s.hand_force.at("left"), std::hypot(s_star, kW / 2), tol);
    EXPECT_NEAR(s.fdi, 1.0, 1e-6);
    EXPECT_EQ(s.cone_violations, 0);
    EXPECT_EQ(s.pulling_contacts, 0);
    EXPECT_LT(s.null_space_torque, 1e-12);  // tau = J' f by construction
  }
}

TEST(Solve, PaperDispatchAndAgreementOnTheAntipodalPinch) {
  const GraspProblem p = AntipodalPinch();
  SolveOptions o;
  o.method = Method::kPaper;
  o.cost = Cost::kL2;
  const GraspSolution paper = Solve(p, o);
  EXPECT_EQ(paper.method, Method::kPaper);
  ASSERT_TRUE(paper.paper.has_value());
  std::printf("[ finding  ] paper l2 on examples/antipodal_pinch: %s\n",
              paper.BriefReport().c_str());
  o.method = Method::kExact;
  const GraspSolution exact = Solve(p, o);
  // Capacity comes from the exact capacity program for either method.
  EXPECT_DOUBLE_EQ(paper.capacity, exact.capacity);
  // Paper's relaxation: residual up to sqrt(eps) = 1e-3 N moves forces by up to
  // sqrt(eps) / (2 mu) = 1e-3 N; twice that covers MMA's xtol stop.
  const double tol = 2 * std::sqrt(o.paper_equality_eps) / kMu;
  // On this pinch MMA stops at its xtol with the relaxed equilibrium a fraction of a percent
  // above eps, which the solver reports as numerical_error (the finding printed above). Its
  // forces are still the paper's answer, and they must agree with the exact method's.
  ASSERT_EQ(paper.contacts.size(), 2u);
  EXPECT_TRUE(paper.status == SolveStatus::kOptimal || paper.status == SolveStatus::kNumericalError)
      << ToString(paper.status);
  for (int i = 0; i < 2; ++i)
    EXPECT_LT((paper.contacts[i].f_W - exact.contacts[i].f_W).norm(), tol) << "contact " << i;
}

TEST(SolutionMetrics, HandComputedThreeHandsUnequalFingers) {
  // Hands a (2 fingers), b (1 finger), c (1 finger, soft).
  GraspProblem p;
  p.mu = 0.5;
  p.p_WRef = Eigen::Vector3d(0.0, 0.0, 0.1);
  p.w_e << 0.1, 0.2, -3.0, 0.01, 0.02, 0.03;
  auto add = [&p](const char* hand, const Eigen::Vector3d& point, const Eigen::Vector3d& n,
                  int joints) {
    Contact c;
    c.hand = hand;
    c.finger = "f" + std::to_string(p.num_contacts());
    c.p_WC = point;
    c.nhat_W = n.normalized();
    c.J_WC = Eigen::Matrix3Xd::Zero(3, joints);
    for (int k = 0; k < joints; ++k) c.J_WC(k % 3, k) = 0.1 * (k + 1);
    c.tau_max = Eigen::VectorXd::Constant(joints, 0.5);
    p.contacts.push_back(c);
  };
  add("a", {-0.1, 0, 0}, {1, 0, 0}, 3);
  add("a", {-0.1, 0.05, 0}, {1, 0, 0}, 4);
  add("b", {0.1, 0, 0}, {-1, 0, 0}, 2);
  add("c", {0, 0, -0.1}, {0, 0, 1}, 3);
  p.contacts[3].soft = SoftFinger{0.02, Eigen::Matrix3Xd::Identity(3, 3)};
  std::string why;
  ASSERT_TRUE(p.IsValid(&why)) << why;

  GraspSolution s;
  s.contacts.resize(4);
  // 0: inside its cone (|f_t| = 1 < 0.5 * 3).
  s.contacts[0].f_W = Eigen::Vector3d(3, 0, 1);
  // 1: outside (|f_t| = 2 > 0.5 * 1) and 0.4 N m of null-space torque on joint 3
  //    (column 3 of J is 0.4 e_x: J' f adds 0.4 * 1 there, we put 0.4 + 0.4).
  s.contacts[1].f_W = Eigen::Vector3d(1, 0, 2);
  // 2: pulling (f.n = -(0.5) < 0), hence outside too.
  s.contacts[2].f_W = Eigen::Vector3d(0.5, 0, 0);
  // 3: soft, inside the force cone, |m_n| = 0.05 > gamma f_n = 0.02 * 2: outside.
  s.contacts[3].f_W = Eigen::Vector3d(0, 0.5, 2);
  s.contacts[3].m_n = 0.05;
  for (int i = 0; i < 4; ++i) {
    const Contact& c = p.contacts[i];
    s.contacts[i].tau = c.J_WC.transpose() * s.contacts[i].f_W;
    if (c.soft) s.contacts[i].tau += c.soft->Jr_W.transpose() * (c.nhat_W * s.contacts[i].m_n);
  }
  s.contacts[1].tau(3) += 0.4;
  ComputeSolutionMetrics(p, &s);

  const double h_a = std::sqrt(10.0) + std::sqrt(5.0);
  const double h_b = 0.5;
  const double h_c = std::sqrt(4.25);
  EXPECT_DOUBLE_EQ(s.hand_force.at("a"), h_a);
  EXPECT_DOUBLE_EQ(s.hand_force.at("b"), h_b);
  EXPECT_DOUBLE_EQ(s.hand_force.at("c"), h_c);
  // FDI = min / max over hands, not normalised by finger count.
  EXPECT_DOUBLE_EQ(s.fdi, h_b / h_a);
  EXPECT_EQ(s.cone_violations, 3);
  EXPECT_EQ(s.pulling_contacts, 1);
  // 1e-15: one rounding in tau - J'f on values of order 1.
  EXPECT_NEAR(s.null_space_torque, 0.4, 1e-15);
  // Largest excess ||f_t|| - mu f_n: contact 2, 0 - 0.5 * (-0.5) = 0.25; contact 1: 2 - 0.5.
  EXPECT_DOUBLE_EQ(s.max_cone_violation, 1.5);

  // Wrench residual by hand: sum f + w_e, sum (p - c) x f + n m_n + moment.
  Eigen::Vector3d force = p.w_e.head<3>(), moment = p.w_e.tail<3>();
  for (int i = 0; i < 4; ++i) {
    force += s.contacts[i].f_W;
    moment += (p.contacts[i].p_WC - p.p_WRef).cross(s.contacts[i].f_W);
  }
  moment += p.contacts[3].nhat_W * 0.05;
  EXPECT_NEAR(s.wrench_residual, std::sqrt(force.squaredNorm() + moment.squaredNorm()), 1e-14);

  double phi0 = 0, tau2 = 0;
  for (int i = 0; i < 4; ++i) {
    phi0 = std::max(phi0, s.contacts[i].tau.cwiseAbs().maxCoeff() / 0.5);
    tau2 += s.contacts[i].tau.squaredNorm();
  }
  EXPECT_DOUBLE_EQ(s.phi0, phi0);
  EXPECT_DOUBLE_EQ(s.phi1, std::sqrt(tau2));
}

TEST(SolutionMetrics, FdiIsNaNForOneHandAndMetricsNeedAllContacts) {
  GraspProblem p = AntipodalPinch();
  for (Contact& c : p.contacts) c.hand = "only";
  GraspSolution s;
  s.contacts.resize(2);
  for (ContactSolution& c : s.contacts) c.tau = Eigen::Vector3d::Zero();
  ComputeSolutionMetrics(p, &s);
  EXPECT_TRUE(std::isnan(s.fdi));
  EXPECT_EQ(s.hand_force.size(), 1u);

  GraspSolution partial;
  partial.contacts.resize(1);
  ComputeSolutionMetrics(AntipodalPinch(), &partial);
  EXPECT_TRUE(std::isnan(partial.phi0));  // left untouched
}

TEST(Solve, ExactAnswersHaveNoneOfThePaperFindings) {
  int optimal = 0;
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    RandomProblemOptions ro;
    ro.seed = seed;
    const GraspProblem p = MakeRandomBimanualProblem(ro);
    SolveOptions o;
    o.compute_capacity = false;
    const GraspSolution s = Solve(p, o);
    if (s.status != SolveStatus::kOptimal) continue;
    ++optimal;
    EXPECT_EQ(s.cone_violations, 0) << seed;
    EXPECT_EQ(s.pulling_contacts, 0) << seed;
    // tau = J' f exactly up to rounding: 1e-12 N m on torques below 1 N m.
    EXPECT_LT(s.null_space_torque, 1e-12) << seed;
    EXPECT_LE(s.wrench_residual, 1e-9 * p.w_e.norm()) << seed;
  }
  std::printf("[ finding  ] exact linf: %d of 50 seeded 8-contact problems optimal\n", optimal);
  EXPECT_GT(optimal, 0);
}

}  // namespace
}  // namespace bigrasp::gfo
