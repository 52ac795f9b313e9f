#include "bigrasp/gfo/paper_solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "antipodal_pinch.h"
#include "bigrasp/gfo/random_problem.h"
#include "bigrasp/gfo/solution_metrics.h"

namespace bigrasp::gfo {
namespace {

using Function = std::function<double(const Eigen::VectorXd&)>;

// Central differences: for the quadratics c1, c2 and ||T||^2 the truncation error
// is zero, so what remains is round-off, about eps_mach * |f| / h.
Eigen::VectorXd CentralDifference(const Function& f, const Eigen::VectorXd& x, double h) {
  Eigen::VectorXd g(x.size());
  for (Eigen::Index k = 0; k < x.size(); ++k) {
    Eigen::VectorXd plus = x, minus = x;
    plus(k) += h;
    minus(k) -= h;
    g(k) = (f(plus) - f(minus)) / (2 * h);
  }
  return g;
}

// The antipodal pinch (antipodal_pinch.h) with J_i = L * R_i, R_i a rotation, so
// tau_i = L R_i' f_i and pinv(J_i)' = R_i / L exactly; tau_max = 1 N m.
GraspProblem AntipodalPinch(double mu, double weight, double L) {
  auto J = [L](int side) -> Eigen::Matrix3d {
    return L *
           Eigen::AngleAxisd(0.3 * side, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  };
  return testing::AntipodalPinch(mu, weight, 1.0, J(-1), J(1));
}

GraspProblem RandomProblem(std::uint64_t seed) {
  RandomProblemOptions options;
  options.seed = seed;
  return MakeRandomBimanualProblem(options);
}

Eigen::VectorXd RandomTorques(int size, std::uint64_t seed) {
  std::srand(static_cast<unsigned>(seed));
  return 0.3 * Eigen::VectorXd::Random(size);  // Eigen's Random uses std::rand
}

TEST(PaperFormulation, SmoothGradientsMatchFiniteDifferences) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const GraspProblem problem = RandomProblem(seed);
    const PaperFormulation form(problem);
    ASSERT_EQ(form.num_variables(), 32);
    const Eigen::VectorXd T = RandomTorques(form.num_variables(), seed);
    const double h = 1e-6;
    // |f| <= ~1e2 here (N^2): round-off ~ 2.2e-16 * 1e2 / 1e-6 = 2e-8; 1e-6 is 50x that.
    const double tol = 1e-6;

    const Eigen::VectorXd fd_c1 =
        CentralDifference([&](const Eigen::VectorXd& x) { return form.ConeForm(x); }, T, h);
    EXPECT_LT((fd_c1 - form.ConeFormPublishedGradient(T)).lpNorm<Eigen::Infinity>(), tol);

    const Eigen::VectorXd fd_c2 = CentralDifference(
        [&](const Eigen::VectorXd& x) { return form.EqualityResidualSquared(x); }, T, h);
    EXPECT_LT((fd_c2 - form.EqualityResidualSquaredPublishedGradient(T)).lpNorm<Eigen::Infinity>(),
              tol);

    const Eigen::VectorXd fd_phi1 =
        CentralDifference([&](const Eigen::VectorXd& x) { return form.Phi1Squared(x); }, T, h);
    EXPECT_LT((fd_phi1 - form.Phi1SquaredPublishedGradient(T)).lpNorm<Eigen::Infinity>(), tol);

    // Eq. 16 is the gradient of ||T||^2, not of Phi_1 = ||T|| (eq. 14): the true
    // gradient of ||T|| is T / ||T||, a factor 2 ||T|| away.
    const Eigen::VectorXd fd_norm =
        CentralDifference([](const Eigen::VectorXd& x) { return x.norm(); }, T, h);
    EXPECT_LT((fd_norm - T / T.norm()).lpNorm<Eigen::Infinity>(), tol);
    EXPECT_GT((fd_norm - form.Phi1SquaredPublishedGradient(T)).lpNorm<Eigen::Infinity>(), 0.1);
  }
}

TEST(PaperFormulation, Phi0GradientIsPrintedEq15NotTheSubGradient) {
  const GraspProblem problem = RandomProblem(4);
  const PaperFormulation form(problem);
  Eigen::VectorXd T = RandomTorques(form.num_variables(), 4);
  // A unique, negative maximum at k = 5, far from ties (0.3 < 0.5), so Phi_0 is
  // differentiable there and its derivative is -1 / tau_max_5 along e_5.
  const int k = 5;
  T(k) = -0.5 * form.tau_max()(k);
  const double h = 1e-7;  // well below the 0.2 * tau_max gap to the next component
  const Eigen::VectorXd fd =
      CentralDifference([&](const Eigen::VectorXd& x) { return form.Phi0(x); }, T, h);
  const Eigen::VectorXd published = form.Phi0PublishedGradient(T);
  const Eigen::VectorXd sub = form.Phi0SubGradient(T);
  // Phi_0 is piecewise linear: central differences are exact up to round-off
  // (|Phi_0| ~ 0.5, eps_mach * 0.5 / 1e-7 ~ 1e-9).
  EXPECT_LT((fd - sub).lpNorm<Eigen::Infinity>(), 1e-8);
  // Eq. 15 as printed: tau_k / tau_max_k at k, exactly, and 0 elsewhere.
  EXPECT_EQ(published(k), T(k) / form.tau_max()(k));
  EXPECT_EQ(published.cwiseAbs().sum(), std::abs(published(k)));
  // The documented disagreement: the sign term sign(tau_k) is missing and tau_k
  // stands in its place, so the printed value is |tau_k| times the sub-gradient.
  EXPECT_NEAR(published(k), std::abs(T(k)) * sub(k), 1e-15);
  EXPECT_GT(std::abs(published(k) - fd(k)), 0.1);
  EXPECT_LT(published(k) * fd(k), 0.0 + 1e300);  // same sign (product positive): below
  EXPECT_GT(published(k) * fd(k), 0.0);

  // Where |tau_k| = 1 N m the printed formula and the sub-gradient coincide.
  GraspProblem unit_limits = problem;
  for (Contact& c : unit_limits.contacts) c.tau_max.setConstant(2.0);
  const PaperFormulation form2(unit_limits);
  Eigen::VectorXd T2 = 0.1 * RandomTorques(form2.num_variables(), 5);
  T2(k) = 1.0;
  EXPECT_NEAR(form2.Phi0PublishedGradient(T2)(k), form2.Phi0SubGradient(T2)(k), 1e-15);
}

TEST(PaperFormulation, SummedConeAdmitsOneFingerOutsideItsCone) {
  // By construction of eq. 10/11, not a solver result: contact 0 inside its cone
  // with a large margin, contact 1 outside; the sum of the cone forms is <= 0.
  const GraspProblem problem = AntipodalPinch(0.5, 1.0, 0.05);
  const PaperFormulation form(problem);
  const Eigen::Vector3d f0(4.0, 0.0, 0.0);   // pure normal push on contact 0 (n = +x)
  const Eigen::Vector3d f1(-0.1, 0.0, 1.0);  // tangential 1 N, normal 0.1 N: outside
  Eigen::VectorXd F(6);
  F << f0, f1;
  // T such that (J+)' T = F: T_i = J_i' f_i (J_i square and invertible here).
  Eigen::VectorXd T(6);
  T << problem.contacts[0].J_WC.transpose() * f0, problem.contacts[1].J_WC.transpose() * f1;
  // (J+)' J' f = f for invertible J; 1e-13 covers the rounding of pinv.
  EXPECT_LT((form.Forces(T) - F).norm(), 1e-13);
  // f0: 16 - 1.25*16 = -4; f1: 1.01 - 1.25*0.01 = 0.9975; sum -3.0025 < 0.
  EXPECT_NEAR(form.ConeForm(T), -3.0025, 1e-12);
  GraspSolution s;
  s.contacts.resize(2);
  s.contacts[0].f_W = f0;
  s.contacts[0].tau = T.head<3>();
  s.contacts[1].f_W = f1;
  s.contacts[1].tau = T.tail<3>();
  ComputeSolutionMetrics(problem, &s);
  EXPECT_EQ(s.cone_violations, 1);
  // And the double cone: -T gives the same form (pulling forces pass eq. 11).
  EXPECT_DOUBLE_EQ(form.ConeForm(-T), form.ConeForm(T));
}

TEST(PaperFormulation, RejectsSoftFingers) {
  GraspProblem problem = AntipodalPinch(0.5, 1.0, 0.05);
  problem.contacts[1].soft = SoftFinger{0.01, Eigen::Matrix3Xd::Identity(3, 3)};
  EXPECT_THROW(PaperFormulation{problem}, std::invalid_argument);
}

TEST(SolvePaper, AntipodalPinchL2ReachesTheAnalyticOptimum) {
  const double mu = 0.5, weight = 2.0, L = 0.05;
  const GraspProblem problem = AntipodalPinch(mu, weight, L);
  SolveOptions options;
  options.method = Method::kPaper;
  options.cost = Cost::kL2;
  GraspSolution s = SolvePaper(problem, options);
  ComputeSolutionMetrics(problem, &s);
  ASSERT_EQ(s.status, SolveStatus::kOptimal) << s.message;
  ASSERT_TRUE(s.paper.has_value());
  // Analytic: f_i = (+-s*, 0, W/2) with s* = W / (2 mu) = 2 N, ||tau|| = L ||F||.
  const double s_star = weight / (2 * mu);
  const double phi1 = L * std::sqrt(2 * (s_star * s_star + weight * weight / 4));
  // The relaxation lets the wrench miss by r <= sqrt(eps) = 1e-3 N; each finger's
  // f_z may then drop by r/2 and its squeeze, which must be >= f_z / mu, by
  // r / (2 mu). The summed cone equals the per-finger cones here (equilibrium
  // forces both fingers to the same f_z and squeeze). Tolerance: 2 sqrt(eps) / mu
  // on forces (twice the bound, for MMA's xtol stop), and L * sqrt(2) times that
  // on Phi_1 = L ||F||.
  const double force_tol = 2 * std::sqrt(options.paper_equality_eps) / mu;
  EXPECT_NEAR(s.contacts[0].f_W.x(), s_star, force_tol);
  EXPECT_NEAR(s.contacts[1].f_W.x(), -s_star, force_tol);
  EXPECT_NEAR(s.contacts[0].f_W.z(), weight / 2, force_tol);
  EXPECT_NEAR(s.objective, phi1, L * std::sqrt(2.0) * force_tol);
  EXPECT_LE(s.wrench_residual,
            std::sqrt(options.paper_equality_eps + options.paper_constraint_tol));
  EXPECT_LE(s.paper->cone_form, options.paper_constraint_tol);
  // l2 never spends torque in null(J'): J is invertible, so there is none.
  EXPECT_LT(s.null_space_torque, 1e-12);
  EXPECT_EQ(s.pulling_contacts, 0);
}

TEST(SolvePaper, AntipodalPinchLinf) {
  const double mu = 0.5, weight = 2.0, L = 0.05;
  const GraspProblem problem = AntipodalPinch(mu, weight, L);
  SolveOptions options;
  options.method = Method::kPaper;
  options.cost = Cost::kLinf;
  GraspSolution s = SolvePaper(problem, options);
  ComputeSolutionMetrics(problem, &s);
  std::printf("[ finding  ] antipodal linf: %s\n", s.BriefReport().c_str());
  // Whatever MMA returns with the printed eq. 15, the bounds hold (MMA keeps every
  // iterate in the box) and the reported objective is Phi_0 of the returned T.
  for (const ContactSolution& c : s.contacts) EXPECT_LE(c.tau.cwiseAbs().maxCoeff(), 1.0);
  EXPECT_DOUBLE_EQ(s.objective, s.phi0);
}

struct Findings {
  int solved = 0, optimal = 0, any_cone = 0, any_pull = 0, any_null = 0;
  int cone_contacts = 0, pull_contacts = 0, contacts = 0;
};

// Findings on seeded problems (docs/maths.md): the published method's MMA does not always reach
// an optimal answer, and every optimal answer it does reach breaks a per-finger cone, has a
// pulling contact and leaves null-space torque: the single summed cone constraint (eq. 11) and
// the torque-space unknowns allow all three. Asserted as stated, without the counts (printed,
// and reported in docs/results.md), which depend on NLopt's MMA iterates.
void RecordFindings(Cost cost, int num_problems) {
  Findings fi;
  SolveOptions options;
  options.method = Method::kPaper;
  options.cost = cost;
  for (int seed = 1; seed <= num_problems; ++seed) {
    const GraspProblem problem = RandomProblem(static_cast<std::uint64_t>(seed));
    GraspSolution s = SolvePaper(problem, options);
    ComputeSolutionMetrics(problem, &s);
    ++fi.solved;
    ASSERT_TRUE(s.paper.has_value());
    for (int i = 0; i < problem.num_contacts(); ++i) {
      // Bounds hold for every MMA iterate, hence for whatever it returns. The
      // box is closed: equality allowed.
      EXPECT_LE((s.contacts[i].tau.cwiseAbs() - problem.contacts[i].tau_max).maxCoeff(), 0.0);
    }
    if (s.status != SolveStatus::kOptimal) continue;
    ++fi.optimal;
    // By construction of the status: an optimal answer satisfies the relaxed constraints.
    EXPECT_LE(s.paper->cone_form, options.paper_constraint_tol);
    EXPECT_LE(s.wrench_residual,
              std::sqrt(options.paper_equality_eps + options.paper_constraint_tol));
    fi.any_cone += s.cone_violations > 0;
    fi.any_pull += s.pulling_contacts > 0;
    // 1e-6 N m: above the round-off of tau - J'(J+)'tau (~1e-15 N m) by far.
    fi.any_null += s.null_space_torque > 1e-6;
    fi.cone_contacts += s.cone_violations;
    fi.pull_contacts += s.pulling_contacts;
    fi.contacts += problem.num_contacts();
  }
  // Not vacuous: some answers are optimal, and the method does not always converge.
  EXPECT_GT(fi.optimal, 0);
  EXPECT_LT(fi.optimal, fi.solved);
  // Every optimal answer shows all three findings. A cone break and a pull count only beyond
  // kConeCheckRelTol (solution_metrics.h: round-off of a correct answer never counts).
  EXPECT_EQ(fi.any_cone, fi.optimal);
  EXPECT_EQ(fi.any_pull, fi.optimal);
  EXPECT_EQ(fi.any_null, fi.optimal);
  std::printf(
      "[ finding  ] paper %s, %d seeded 8-contact problems: %d optimal; of those, %d break a "
      "per-finger cone (%d of %d contacts), %d have pulling contacts (%d contacts), %d leave "
      "null-space torque > 1e-6 N m\n",
      ToString(cost), fi.solved, fi.optimal, fi.any_cone, fi.cone_contacts, fi.contacts,
      fi.any_pull, fi.pull_contacts, fi.any_null);
}

TEST(SolvePaper, FindingsOnSeededProblemsLinf) { RecordFindings(Cost::kLinf, 30); }
TEST(SolvePaper, FindingsOnSeededProblemsL2) { RecordFindings(Cost::kL2, 12); }

TEST(SolvePaper, IsDeterministic) {
  const GraspProblem problem = RandomProblem(7);
  SolveOptions options;
  options.method = Method::kPaper;
  const GraspSolution a = SolvePaper(problem, options);
  const GraspSolution b = SolvePaper(problem, options);
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (size_t i = 0; i < a.contacts.size(); ++i) EXPECT_EQ(a.contacts[i].tau, b.contacts[i].tau);
  EXPECT_EQ(a.iterations, b.iterations);
}

}  // namespace
}  // namespace bigrasp::gfo
