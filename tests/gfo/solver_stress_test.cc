// Solver stress: 10,000 seeded random problems, 2-40 contacts,
// feasible and infeasible, with near-degenerate variants. Every answer is checked
// against the problem data; statuses and worst residuals are printed.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "bigrasp/gfo/exact_solver.h"
#include "bigrasp/gfo/random_problem.h"
#include "exact_solution_checks.h"

namespace bigrasp::gfo {
namespace {

using testing::CheckKkt;
using testing::CheckNoEquilibriumCertificate;
using testing::CheckPhysics;

enum Variant {
  kPlain,
  kCollinear,
  kLowFriction,
  kBarelyEnough,
  kParallelNormals,
  kBadJacobian,
  kWeakJoints,
  kNumVariants
};
const char* kVariantNames[] = {"plain",         "collinear",        "low_mu",
                               "barely_enough", "parallel_normals", "bad_jacobian",
                               "weak_joints"};

GraspProblem MakeStressProblem(int index, std::mt19937_64* rng, Variant* variant) {
  std::uniform_int_distribution<int> contacts(2, 40), joints(1, 4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RandomProblemOptions ro;
  ro.seed = 100000 + index;
  ro.num_contacts = contacts(*rng);
  ro.joints_per_finger = joints(*rng);
  ro.num_hands = 1 + index % 3;
  ro.mu = 0.1 + 0.8 * u(*rng);
  ro.weight_N = 0.5 + 5 * u(*rng);
  *variant = static_cast<Variant>(index % kNumVariants);
  if (*variant == kLowFriction) ro.mu = index % 2 ? 0.0 : 1e-4 * u(*rng);
  GraspProblem pb = MakeRandomBimanualProblem(ro);
  switch (*variant) {
    case kCollinear:  // all points on the x axis through the centre
      for (Contact& c : pb.contacts) c.p_WC.tail<2>().setZero();
      break;
    case kParallelNormals: {  // all normals within ~1e-4 rad of one direction
      const Eigen::Vector3d n0 = pb.contacts[0].nhat_W;
      for (Contact& c : pb.contacts)
        c.nhat_W = (n0 + 1e-4 * Eigen::Vector3d::Random()).normalized();
      break;
    }
    case kBadJacobian:  // columns scaled over 6 decades, some nearly dependent
      for (Contact& c : pb.contacts) {
        for (int k = 0; k < c.num_joints(); ++k) c.J_WC.col(k) *= std::pow(10.0, -6 * u(*rng));
        if (c.num_joints() > 1) c.J_WC.col(1) = c.J_WC.col(0) * (1 + 1e-9 * u(*rng));
      }
      break;
    case kWeakJoints:  // mostly infeasible for torque limits
      for (Contact& c : pb.contacts) c.tau_max *= 0.02;
      break;
    default:
      break;
  }
  return pb;
}

// Runs in ~16 s (Release, loaded 2-core machine).
TEST(SolverStress, TenThousandSeededProblems) {
  constexpr int kProblems = 10000;
  std::mt19937_64 rng(20261213);
  std::map<std::string, int> counts;
  double worst_wrench = 0, worst_cone = 0, worst_torque = 0, worst_cert = -1e300, worst_kkt = 0;
  int max_iterations = 0;
  for (int i = 0; i < kProblems; ++i) {
    Variant variant;
    GraspProblem pb = MakeStressProblem(i, &rng, &variant);
    SolveOptions opt;
    opt.cost = i % 2 ? Cost::kL2 : Cost::kLinf;
    if (variant == kBarelyEnough) {
      // Scale the limits to what the grasp needs, times (1 +- 1e-7).
      const GraspSolution probe = SolveExact(pb, SolveOptions{});
      if (probe.status == SolveStatus::kOptimal ||
          probe.reason == InfeasibleReason::kTorqueLimits) {
        const double need = probe.status == SolveStatus::kOptimal ? probe.objective : probe.phi0;
        const double f = need * (1 + (i % 4 == 3 ? -1e-7 : 1e-7));
        // Only rescale limits within two decades: a grasp that needs 1e-7 of its limits
        // becomes a badly scaled program (rows ~1e7), a different test (see report).
        if (need > 1e-2 && need < 1e2)
          for (Contact& c : pb.contacts) c.tau_max *= f;
      }
    }
    ExactSolveDetails det;
    const GraspSolution s = SolveExact(pb, opt, &det);
    const std::string key =
        std::string(ToString(s.status)) + (s.status == SolveStatus::kInfeasible
                                               ? std::string("/") + ToString(s.reason)
                                               : std::string());
    ++counts[key];
    if (s.status == SolveStatus::kNumericalError && counts[key] <= 5)
      std::printf("  numerical_error example: problem %d (%s, %s, %d contacts): %s\n", i,
                  kVariantNames[variant], ToString(opt.cost), pb.num_contacts(), s.message.c_str());
    ++counts[std::string("  ") + kVariantNames[variant] + " " + key];
    max_iterations = std::max({max_iterations, det.linf.iterations, det.l2.iterations});
    ASSERT_LE(det.linf.iterations, 200);
    ASSERT_LE(det.l2.iterations, 200);
    if (s.status == SolveStatus::kOptimal) {
      const auto v = CheckPhysics(pb, s);
      worst_wrench = std::max(worst_wrench, v.wrench);
      worst_cone = std::max(worst_cone, v.cone);
      worst_torque = std::max(worst_torque, v.torque_limit);
      // Same tolerances as exact_solver_test.cc (derived from tolerance = 1e-9):
      // equilibrium 1e-9 |w_e|, cone and torque limits 1e-8 relative.
      EXPECT_LE(v.wrench, 1e-9) << "problem " << i << " " << kVariantNames[variant];
      EXPECT_LE(v.cone, 1e-8) << "problem " << i << " " << kVariantNames[variant];
      EXPECT_LE(v.torque_limit, 1e-8) << "problem " << i << " " << kVariantNames[variant];
    } else if (s.status == SolveStatus::kInfeasible &&
               s.reason == InfeasibleReason::kNoEquilibrium) {
      ASSERT_TRUE(det.has_certificate) << "problem " << i;
      double yw = 0;
      const double c = CheckNoEquilibriumCertificate(pb, det.no_equilibrium_y, &yw);
      worst_cert = std::max(worst_cert, c);
      EXPECT_LE(c, 1e-7) << "problem " << i << " " << kVariantNames[variant];
      EXPECT_GT(yw, 0.0) << "problem " << i;
    } else if (s.status == SolveStatus::kInfeasible) {
      // torque_limits: the needed Phi_0 > 1 is a certified linf optimum.
      EXPECT_GT(s.phi0, 1.0);
      const auto k = CheckKkt(det.linf_program, det.linf);
      worst_kkt = std::max({worst_kkt, k.primal, k.dual / 10});
      EXPECT_LE(k.primal, 1e-9) << "problem " << i;
      EXPECT_LE(k.dual, 1e-8) << "problem " << i;
      EXPECT_LE(k.cone, 0.0) << "problem " << i;
    }
  }
  std::printf("solver stress: %d problems, max iterations per program %d\n", kProblems,
              max_iterations);
  for (const auto& [k, v] : counts) std::printf("  %-50s %6d\n", k.c_str(), v);
  std::printf("  worst optimal: wrench %.2e |w_e|, cone %.2e, torque limit %.2e\n", worst_wrench,
              worst_cone, worst_torque);
  std::printf("  worst no_equilibrium certificate violation %.2e; worst torque_limits KKT %.2e\n",
              worst_cert, worst_kkt);
  // numerical_error is an honest answer, never a false claim; it must stay rare.
  // Measured: 8 of 10,000 (6 barely_enough: l2 with the limits at 1 +- 1e-7 of the
  // need, a feasible set with almost no interior; 2 low_mu: mu ~1e-5 cones, mostly
  // infeasible grasps whose certificate needs f_n ~ |w_e| / mu); it was 16 before the
  // slack step came from the linearised primal rows. 20 bounds a regression.
  EXPECT_LE(counts["numerical_error"], 20);
}

}  // namespace
}  // namespace bigrasp::gfo
