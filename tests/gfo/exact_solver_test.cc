#include "bigrasp/gfo/exact_solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "bigrasp/gfo/random_problem.h"
#include "exact_solution_checks.h"

namespace bigrasp::gfo {
namespace {

using testing::CheckKkt;
using testing::CheckNoEquilibriumCertificate;
using testing::CheckPhysics;

// SolveOptions::tolerance = 1e-9 is the relative gap and residual target of the
// normalised programs (data O(1)). Consequences used below:
// - optimal values are within ~1e-9 relative of the true optimum; a unique
//   optimal point whose value grows linearly away from it is within ~1e-9 too:
//   kValueTol = 1e-7 (100x margin for the de-normalisation);
// - residuals of the normalised program are <= 1e-9, i.e. equilibrium
//   ||G f + w_e|| <= 1e-9 |w_e| (the solver's target), cone and torque
//   violations <= ~1e-9 relative: kFeasTol = 1e-9, kConeTol = 1e-8 (cone rows
//   carry mu and the tangent basis, a few units of rounding more);
// - the exact solver accepts the dual residual and the gap at 10 x tolerance
//   (exact_solver.cc, ConeOptions): kDualTol = 1e-8, and the primal-dual
//   objective difference is within gap + dual residual x |x| <= kDualTol (1 + |obj|)
//   up to a factor 2.
constexpr double kValueTol = 1e-7;
constexpr double kFeasTol = 1e-9;
constexpr double kConeTol = 1e-8;
constexpr double kDualTol = 1e-8;

Contact MakeContact(const std::string& hand, const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                    const Eigen::Matrix3Xd& J, double tau_max) {
  Contact c;
  c.hand = hand;
  c.finger = "f";
  c.p_WC = p;
  c.nhat_W = n.normalized();
  c.J_WC = J;
  c.tau_max = Eigen::VectorXd::Constant(J.cols(), tau_max);
  return c;
}

void ExpectFeasible(const GraspProblem& pb, const GraspSolution& s) {
  const auto v = CheckPhysics(pb, s);
  EXPECT_LE(v.cone, kConeTol);
  EXPECT_LE(v.wrench, kFeasTol);
  EXPECT_LE(v.torque_map, 1e-12);  // tau is J'f evaluated by the solver: rounding only
  EXPECT_LE(v.torque_limit, kConeTol);
}

// Two opposed fingers at +-a x squeezing, weight W along -z, mu = 0.5. Each finger
// carries W/2 upwards, so friction needs f_n >= W / (2 mu) and nothing else
// constrains f_n from below. With J = [e_x e_y e_z/2 e_z/2]' per finger (J J' =
// diag(1, 1, 1/2)), both costs grow with f_n, so f_n = W/(2 mu) exactly, and
// tau = J'f = (-+f_n, 0, W/4, W/4).
GraspProblem Antipodal(double mu, double W, double tau_max) {
  GraspProblem pb;
  pb.mu = mu;
  pb.w_e << 0, 0, -W, 0, 0, 0;
  Eigen::Matrix<double, 3, 4> J;
  J << 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0.5, 0.5;
  pb.contacts.push_back(MakeContact("left", {0.05, 0, 0}, {-1, 0, 0}, J, tau_max));
  pb.contacts.push_back(MakeContact("right", {-0.05, 0, 0}, {1, 0, 0}, J, tau_max));
  return pb;
}

TEST(ExactSolver, AntipodalTwoFingerClosedForm) {
  const double mu = 0.5, W = 2.0, tau_max = 3.0;
  const GraspProblem pb = Antipodal(mu, W, tau_max);
  const double fn = W / (2 * mu);
  for (Cost cost : {Cost::kLinf, Cost::kL2}) {
    SolveOptions opt;
    opt.cost = cost;
    const GraspSolution s = SolveExact(pb, opt);
    ASSERT_EQ(s.status, SolveStatus::kOptimal) << s.message;
    ExpectFeasible(pb, s);
    EXPECT_NEAR(s.contacts[0].f_W.x(), -fn, kValueTol * fn);
    EXPECT_NEAR(s.contacts[1].f_W.x(), fn, kValueTol * fn);
    EXPECT_NEAR(s.contacts[0].f_W.z(), W / 2, kValueTol * W);
    EXPECT_NEAR(s.contacts[0].f_W.y(), 0.0, kValueTol * W);
    const Eigen::Vector4d tau0(-fn, 0, W / 4, W / 4);
    EXPECT_LE((s.contacts[0].tau - tau0).lpNorm<Eigen::Infinity>(), kValueTol * fn);
    const double phi0 = fn / tau_max;
    const double phi1 = std::sqrt(2 * (fn * fn + 2 * (W / 4) * (W / 4)));
    EXPECT_NEAR(s.phi0, phi0, kValueTol);
    EXPECT_NEAR(s.objective, cost == Cost::kLinf ? phi0 : phi1, kValueTol * phi1);
    EXPECT_LE(s.iterations, 60);
  }
}

// Four fingers at +-a x and +-a y, inward normals, J = I, weight W: each finger
// carries W/4 up and needs f_n >= W/(4 mu). linf: Phi_0 = W / (4 mu tau_max)
// (mu < 1). l2: the unique optimum f_n = W/(4 mu), f_z = W/4 for all fingers,
// Phi_1 = 2 sqrt(f_n^2 + f_z^2).
TEST(ExactSolver, SymmetricFourFingerClosedForm) {
  const double mu = 0.3, W = 4.0, tau_max = 5.0, a = 0.07;
  GraspProblem pb;
  pb.mu = mu;
  pb.w_e << 0, 0, -W, 0, 0, 0;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  pb.contacts.push_back(MakeContact("left", {a, 0, 0}, {-1, 0, 0}, I, tau_max));
  pb.contacts.push_back(MakeContact("left", {0, a, 0}, {0, -1, 0}, I, tau_max));
  pb.contacts.push_back(MakeContact("right", {-a, 0, 0}, {1, 0, 0}, I, tau_max));
  pb.contacts.push_back(MakeContact("right", {0, -a, 0}, {0, 1, 0}, I, tau_max));
  const double fn = W / (4 * mu), fz = W / 4;
  SolveOptions opt;
  const GraspSolution linf = SolveExact(pb, opt);
  ASSERT_EQ(linf.status, SolveStatus::kOptimal) << linf.message;
  ExpectFeasible(pb, linf);
  EXPECT_NEAR(linf.objective, fn / tau_max, kValueTol);
  opt.cost = Cost::kL2;
  const GraspSolution l2 = SolveExact(pb, opt);
  ASSERT_EQ(l2.status, SolveStatus::kOptimal) << l2.message;
  ExpectFeasible(pb, l2);
  EXPECT_NEAR(l2.objective, 2 * std::sqrt(fn * fn + fz * fz), kValueTol * fn);
  for (const ContactSolution& c : l2.contacts) {
    EXPECT_NEAR(c.f_W.norm(), std::sqrt(fn * fn + fz * fz), 1e-6 * fn);  // sqrt(gap): QP point
    EXPECT_NEAR(c.f_W.z(), fz, 1e-6 * fn);
  }
}

// Several hundred seeded bimanual problems: every answer is checked against the
// problem data (physics) and the returned program (KKT, gap).
TEST(ExactSolver, RandomBimanualKktAndGap) {
  int optimal = 0, infeasible = 0;
  struct Size {
    int contacts, joints, count;
  };
  for (const Size& sz :
       {Size{8, 4, 300}, Size{2, 3, 40}, Size{4, 4, 40}, Size{13, 3, 30}, Size{24, 4, 20}}) {
    for (int seed = 1; seed <= sz.count; ++seed) {
      RandomProblemOptions ro;
      ro.seed = 1000 * sz.contacts + seed;
      ro.num_contacts = sz.contacts;
      ro.joints_per_finger = sz.joints;
      const GraspProblem pb = MakeRandomBimanualProblem(ro);
      for (Cost cost : {Cost::kLinf, Cost::kL2}) {
        SolveOptions opt;
        opt.cost = cost;
        ExactSolveDetails det;
        const GraspSolution s = SolveExact(pb, opt, &det);
        EXPECT_NE(s.status, SolveStatus::kNumericalError)
            << "seed " << ro.seed << ": " << s.message;
        if (s.status == SolveStatus::kNumericalError) continue;
        if (s.status == SolveStatus::kInfeasible) {
          ++infeasible;
          if (s.reason == InfeasibleReason::kNoEquilibrium) {
            ASSERT_TRUE(det.has_certificate);
            double yw = 0;
            EXPECT_LE(CheckNoEquilibriumCertificate(pb, det.no_equilibrium_y, &yw), 1e-7);
            EXPECT_GT(yw, 0.0);
          } else {
            EXPECT_GT(s.phi0, 1.0);  // and the linf optimum is certified below
          }
          continue;
        }
        ++optimal;
        ExpectFeasible(pb, s);
        // The program's KKT conditions from its data (tolerance as above).
        const auto k = CheckKkt(det.linf_program, det.linf);
        EXPECT_LE(k.primal, kFeasTol);
        EXPECT_LE(k.dual, kDualTol);
        EXPECT_LE(k.cone, 0.0);  // interior-point iterates are strictly inside K
        EXPECT_LE(k.obj_gap, 2 * kDualTol * (1 + std::abs(det.linf.primal_objective)));
        if (cost == Cost::kL2) {
          ASSERT_TRUE(det.solved_l2);
          const auto q = CheckKkt(det.l2_program, det.l2);
          EXPECT_LE(q.primal, kFeasTol);
          EXPECT_LE(q.dual, kDualTol);
          EXPECT_LE(q.cone, 0.0);
          EXPECT_LE(q.obj_gap, 2 * kDualTol * (1 + std::abs(det.l2.primal_objective)));
        } else {
          // Phi_0 of the forces equals the program's t* (to the gap).
          EXPECT_NEAR(s.objective, det.linf.x[det.linf_program.num_block_vars()], 1e-8);
        }
      }
    }
  }
  EXPECT_GT(optimal, 200);  // the generator's default grasps mostly hold the ball
  RecordProperty("optimal", optimal);
  RecordProperty("infeasible", infeasible);
}

// l2 minimises ||tau||_2 and linf minimises max |tau|/tau_max over the same set:
// Phi_1(l2) <= Phi_1(linf) and Phi_0(linf) <= Phi_0(l2), each up to the gap.
TEST(ExactSolver, LinfAndL2Invariants) {
  int compared = 0;
  for (int seed = 1; seed <= 100; ++seed) {
    RandomProblemOptions ro;
    ro.seed = seed;
    const GraspProblem pb = MakeRandomBimanualProblem(ro);
    SolveOptions a, b;
    b.cost = Cost::kL2;
    const GraspSolution linf = SolveExact(pb, a), l2 = SolveExact(pb, b);
    if (linf.status != SolveStatus::kOptimal) continue;
    ASSERT_EQ(l2.status, SolveStatus::kOptimal) << l2.message;
    const auto vl = CheckPhysics(pb, linf), vq = CheckPhysics(pb, l2);
    EXPECT_LE(vq.phi1, vl.phi1 * (1 + 1e-8));  // gap 1e-9 relative, margin 10x
    EXPECT_LE(vl.phi0, vq.phi0 * (1 + 1e-8));
    ++compared;
  }
  EXPECT_GT(compared, 50);
}

TEST(ExactSolver, TorqueLimitsInfeasibleReportsNeededPhi0) {
  const double mu = 0.5, W = 2.0, tau_max = 1.5;  // needs f_n = 2 > 1.5
  const GraspProblem pb = Antipodal(mu, W, tau_max);
  for (Cost cost : {Cost::kLinf, Cost::kL2}) {
    SolveOptions opt;
    opt.cost = cost;
    ExactSolveDetails det;
    const GraspSolution s = SolveExact(pb, opt, &det);
    ASSERT_EQ(s.status, SolveStatus::kInfeasible);
    EXPECT_EQ(s.reason, InfeasibleReason::kTorqueLimits);
    EXPECT_NEAR(s.phi0, 2.0 / 1.5, kValueTol);
    // The needed Phi_0 is itself a certified optimum.
    const auto k = CheckKkt(det.linf_program, det.linf);
    EXPECT_LE(k.primal, kFeasTol);
    EXPECT_LE(k.dual, kDualTol);
    EXPECT_LE(k.obj_gap, 2 * kDualTol * (1 + std::abs(det.linf.primal_objective)));
  }
}

// A single finger under the object pushing up, while the load pushes up too:
// y = (0, 0, 1, 0, 0, 0)/W certifies it (y'w_e = 1, y'f = f_z >= 0 in the cone).
TEST(ExactSolver, NoEquilibriumHasVerifiedCertificate) {
  GraspProblem pb;
  pb.mu = 0.6;
  pb.w_e << 0.1, 0, 3.0, 0, 0, 0;
  pb.contacts.push_back(
      MakeContact("left", {0, 0, -0.05}, {0, 0, 1}, Eigen::Matrix3d::Identity(), 10.0));
  pb.contacts.push_back(
      MakeContact("right", {0.01, 0, -0.05}, {0, 0.2, 1}, Eigen::Matrix3d::Identity(), 10.0));
  ExactSolveDetails det;
  const GraspSolution s = SolveExact(pb, SolveOptions{}, &det);
  ASSERT_EQ(s.status, SolveStatus::kInfeasible) << s.message;
  EXPECT_EQ(s.reason, InfeasibleReason::kNoEquilibrium);
  ASSERT_TRUE(det.has_certificate);
  double yw = 0;
  EXPECT_LE(CheckNoEquilibriumCertificate(pb, det.no_equilibrium_y, &yw), 1e-7);
  EXPECT_NEAR(yw, 1.0, 1e-12);
}

// mu = 0: frictionless. Antipodal fingers cannot carry a weight (no equilibrium);
// a finger under the centre carries it with f = W n.
TEST(ExactSolver, FrictionlessContacts) {
  GraspProblem pb = Antipodal(0.0, 2.0, 3.0);
  ExactSolveDetails det;
  GraspSolution s = SolveExact(pb, SolveOptions{}, &det);
  ASSERT_EQ(s.status, SolveStatus::kInfeasible);
  EXPECT_EQ(s.reason, InfeasibleReason::kNoEquilibrium);
  double yw = 0;
  EXPECT_LE(CheckNoEquilibriumCertificate(pb, det.no_equilibrium_y, &yw), 1e-7);
  EXPECT_GT(yw, 0);

  pb.contacts.push_back(
      MakeContact("left", {0, 0, -0.05}, {0, 0, 1}, Eigen::Matrix3d::Identity(), 3.0));
  for (Cost cost : {Cost::kLinf, Cost::kL2}) {
    SolveOptions opt;
    opt.cost = cost;
    s = SolveExact(pb, opt);
    ASSERT_EQ(s.status, SolveStatus::kOptimal) << s.message;
    ExpectFeasible(pb, s);
    EXPECT_NEAR(s.contacts[2].f_W.z(), 2.0, kValueTol * 2);
    // Frictionless forces are exactly normal (the ray parametrisation).
    EXPECT_EQ(s.contacts[2].f_W.x(), 0.0);
  }
}

// Nearly singular Newton systems: two identical contacts, and a finger whose
// Jacobian has a zero row (both once ended in numerical_error near gap ~1e-8; the
// solver now retries such iterations with a regularised Schur complement).
TEST(ExactSolver, CoincidentContacts) {
  // Coincident contacts: the right finger doubled. The pair shares the load.
  GraspProblem pb = Antipodal(0.5, 2.0, 3.0);
  pb.contacts.push_back(pb.contacts[1]);
  for (Cost cost : {Cost::kLinf, Cost::kL2}) {
    SolveOptions opt;
    opt.cost = cost;
    const GraspSolution s = SolveExact(pb, opt);
    ASSERT_EQ(s.status, SolveStatus::kOptimal) << s.message;
    ExpectFeasible(pb, s);
  }
  // Rank-deficient Jacobian (a finger at a singularity: no x-force torque).
  GraspProblem sing = Antipodal(0.5, 2.0, 3.0);
  sing.contacts[0].J_WC.row(0).setZero();
  const GraspSolution r = SolveExact(sing, SolveOptions{});
  ASSERT_EQ(r.status, SolveStatus::kOptimal) << r.message;
  ExpectFeasible(sing, r);
  // The other finger's normal force (f_n = 2) then dominates: Phi_0 = 2/3.
  EXPECT_NEAR(r.objective, 2.0 / 3.0, kValueTol);
}

TEST(ExactSolver, DegenerateGeometries) {
  // Coplanar normals: three fingers in the horizontal plane, 120 deg apart.
  GraspProblem tri;
  tri.mu = 0.4;
  tri.w_e << 0, 0, -1.5, 0, 0, 0;
  for (int k = 0; k < 3; ++k) {
    const double a = 2 * M_PI * k / 3;
    const Eigen::Vector3d p(0.05 * std::cos(a), 0.05 * std::sin(a), 0);
    tri.contacts.push_back(MakeContact(k == 0 ? "left" : "right", p, -p.normalized(),
                                       Eigen::Matrix3d::Identity(), 5.0));
  }
  const GraspSolution t = SolveExact(tri, SolveOptions{});
  ASSERT_EQ(t.status, SolveStatus::kOptimal) << t.message;
  ExpectFeasible(tri, t);
  // By symmetry each finger carries 0.5 N up and needs f_n = 0.5/0.4.
  EXPECT_NEAR(t.objective, 0.5 / 0.4 / 5.0, kValueTol);
}

// Soft fingers: a moment about the axis through two antipodal contacts cannot be
// resisted by hard fingers (no equilibrium) but can by torsional friction,
// |m| <= gamma f_n. With J = I and Jr = I, tau_i = f_i + n_i m_i.
TEST(ExactSolver, SoftFingerTorsion) {
  GraspProblem pb = Antipodal(0.5, 0.0, 10.0);
  for (Contact& c : pb.contacts) {
    c.J_WC = Eigen::Matrix3d::Identity();
    c.tau_max = Eigen::Vector3d::Constant(10.0);  // one limit per Jacobian column
  }
  pb.w_e << 0, 0, 0, 0.02, 0, 0;  // moment about x
  ExactSolveDetails det;
  GraspSolution s = SolveExact(pb, SolveOptions{}, &det);
  ASSERT_EQ(s.status, SolveStatus::kInfeasible);
  EXPECT_EQ(s.reason, InfeasibleReason::kNoEquilibrium);
  double yw = 0;
  EXPECT_LE(CheckNoEquilibriumCertificate(pb, det.no_equilibrium_y, &yw), 1e-7);

  for (Contact& c : pb.contacts) c.soft = SoftFinger{0.01, Eigen::Matrix3d::Identity()};
  s = SolveExact(pb, SolveOptions{});
  ASSERT_EQ(s.status, SolveStatus::kOptimal) << s.message;
  ExpectFeasible(pb, s);
  // The fingers' moments n_i m_i cancel w_e: their x-sum is -0.02 N m (to the
  // equilibrium residual, 1e-9 |w_e|); each finger gives half, so f_n >= 0.01/0.01 = 1.
  const double m_total = -s.contacts[0].m_n + s.contacts[1].m_n;  // n_0 = -x, n_1 = +x
  EXPECT_NEAR(m_total, -0.02, 1e-10);
  EXPECT_GE(-s.contacts[0].f_W.x(), 1.0 - kValueTol);
}

TEST(ExactSolver, CapacityClosedForm) {
  // Antipodal with J = I: sigma W / (2 mu) <= tau_max -> sigma* = 2 mu tau_max / W.
  GraspProblem pb = Antipodal(0.5, 2.0, 3.0);
  for (Contact& c : pb.contacts) {
    c.J_WC = Eigen::Matrix3d::Identity();
    c.tau_max = Eigen::Vector3d::Constant(3.0);
  }
  const CapacityResult cap = ComputeCapacity(pb, SolveOptions{});
  ASSERT_EQ(cap.status, SolveStatus::kOptimal) << cap.message;
  EXPECT_NEAR(cap.capacity, 2 * 0.5 * 3.0 / 2.0, kValueTol);
  // w_e = 0: every multiple is held.
  GraspProblem zero = pb;
  zero.w_e.setZero();
  EXPECT_TRUE(std::isinf(ComputeCapacity(zero, SolveOptions{}).capacity));
  // A finger whose joints feel no force (J = 0) holds any load: unbounded, certified.
  GraspProblem free = pb;
  for (Contact& c : free.contacts) c.J_WC.setZero();
  const CapacityResult inf = ComputeCapacity(free, SolveOptions{});
  EXPECT_EQ(inf.status, SolveStatus::kOptimal) << inf.message;
  EXPECT_TRUE(std::isinf(inf.capacity));
  // Infeasible grasp (no equilibrium): the largest holdable multiple is 0.
  GraspProblem none = Antipodal(0.0, 2.0, 3.0);
  const CapacityResult c0 = ComputeCapacity(none, SolveOptions{});
  ASSERT_EQ(c0.status, SolveStatus::kOptimal) << c0.message;
  EXPECT_NEAR(c0.capacity, 0.0, kValueTol);
}

TEST(ExactSolver, WarmStartFromPreviousSolution) {
  RandomProblemOptions ro;
  ro.seed = 3;
  GraspProblem pb = MakeRandomBimanualProblem(ro);
  const GraspSolution first = SolveExact(pb, SolveOptions{});
  ASSERT_EQ(first.status, SolveStatus::kOptimal) << first.message;
  pb.w_e *= 1.01;  // a nearby problem
  SolveOptions warm;
  warm.warm_start = &first;
  const GraspSolution cold = SolveExact(pb, SolveOptions{});
  const GraspSolution hot = SolveExact(pb, warm);
  ASSERT_EQ(hot.status, SolveStatus::kOptimal) << hot.message;
  EXPECT_NEAR(hot.objective, cold.objective, kValueTol);
  ExpectFeasible(pb, hot);
}

// The exact entry points validate their input like Solve: a tau_max shorter than the
// Jacobian's columns would otherwise be read out of range.
TEST(ExactSolver, RejectsAnInvalidProblem) {
  GraspProblem pb = Antipodal(0.5, 2.0, 3.0);
  pb.contacts[0].J_WC = Eigen::Matrix3d::Identity();  // 3 columns, tau_max keeps 4
  EXPECT_THROW(SolveExact(pb, SolveOptions{}), std::invalid_argument);
  EXPECT_THROW(ComputeCapacity(pb, SolveOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace bigrasp::gfo
