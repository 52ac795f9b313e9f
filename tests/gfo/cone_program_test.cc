#include "bigrasp/gfo/cone_program.h"
#include "bigrasp/gfo/internal/max_step_in_cone.h"

#include <gtest/gtest.h>

#include <Eigen/QR>

#include <cmath>
#include <random>
#include <string>

namespace bigrasp::gfo {
namespace {

// Solver tolerances used throughout: feasibility and gap 1e-9 (defaults). On
// O(1) data with strict complementarity (all programs below) the optimal point
// is then accurate to about the gap, ~1e-9; checks use 1e-7 for points and
// 1e-8 for objective values (the objective error is of the order of the gap).
constexpr double kObjTol = 1e-8;
constexpr double kPointTol = 1e-7;

ConeProgram MakeEmpty(std::vector<int> blocks, int globals, int rows) {
  ConeProgram pr;
  pr.block_sizes = std::move(blocks);
  pr.num_globals = globals;
  pr.c = Eigen::VectorXd::Zero(pr.num_vars());
  pr.A.resize(0, pr.num_vars());
  pr.b.resize(0);
  pr.G_block = decltype(pr.G_block)::Zero(rows, kMaxConeBlockSize);
  pr.G_global = Eigen::MatrixXd::Zero(rows, globals);
  pr.h = Eigen::VectorXd::Zero(rows);
  pr.row_block.assign(rows, 0);
  return pr;
}

// max -x1 - x2 subject to x1 + 2 x2 <= 4, 3 x1 + x2 <= 6, x >= 0: the optimum is
// the vertex (8/5, 6/5) with value -14/5.
TEST(ConeProgram, SmallLpAnalyticOptimum) {
  ConeProgram pr = MakeEmpty({2}, 0, 4);
  pr.c << -1, -1;
  pr.num_linear = 4;
  pr.G_block.row(0).head(2) << 1, 2;
  pr.G_block.row(1).head(2) << 3, 1;
  pr.G_block.row(2).head(2) << -1, 0;
  pr.G_block.row(3).head(2) << 0, -1;
  pr.h << 4, 6, 0, 0;
  for (bool dense : {false, true}) {
    ConeSolverOptions opt;
    opt.use_dense_kkt = dense;
    const ConeSolverSummary sum = SolveConeProgram(pr, opt);
    ASSERT_EQ(sum.status, ConeStatus::kOptimal) << sum.BriefReport();
    EXPECT_NEAR(sum.x[0], 8.0 / 5, kPointTol);
    EXPECT_NEAR(sum.x[1], 6.0 / 5, kPointTol);
    EXPECT_NEAR(sum.primal_objective, -14.0 / 5, kObjTol);
    EXPECT_NEAR(sum.dual_objective, -14.0 / 5, kObjTol);
    // Dual: z = (2/5, 1/5, 0, 0) (from c + G'z = 0 on the active rows).
    EXPECT_NEAR(sum.z[0], 0.4, kPointTol);
    EXPECT_NEAR(sum.z[1], 0.2, kPointTol);
    EXPECT_LT(sum.iterations, 30);
  }
}

// minimise t subject to ||x - a|| <= t and x1 + x2 = 0, a = (1, 1): the distance
// from a to the line, sqrt(2), at x = 0. x is a block, t a global variable.
TEST(ConeProgram, SocpDistanceToLine) {
  ConeProgram pr = MakeEmpty({2}, 1, 3);
  pr.c << 0, 0, 1;
  pr.A.resize(1, 3);
  pr.A << 1, 1, 0;
  pr.b.resize(1);
  pr.b << 0;
  pr.cone_sizes = {3};
  // s = (t, x1 - 1, x2 - 1) = h - G x
  pr.G_global(0, 0) = -1;
  pr.G_block(1, 0) = -1;
  pr.G_block(2, 1) = -1;
  pr.h << 0, -1, -1;
  for (bool dense : {false, true}) {
    ConeSolverOptions opt;
    opt.use_dense_kkt = dense;
    const ConeSolverSummary sum = SolveConeProgram(pr, opt);
    ASSERT_EQ(sum.status, ConeStatus::kOptimal) << sum.BriefReport();
    EXPECT_NEAR(sum.x[2], std::sqrt(2.0), kPointTol);
    EXPECT_NEAR(sum.x[0], 0.0, kPointTol);
    EXPECT_NEAR(sum.x[1], 0.0, kPointTol);
    EXPECT_LE(ConeViolation(sum.s, 0, {3}), 0.0);
    EXPECT_LE(ConeViolation(sum.z, 0, {3}), 0.0);
  }
}

// minimise (1/2)|x|^2 - a'x subject to |x| <= 1 with a = (2, 0): projection of a
// onto the unit disc, x = (1, 0), value 1/2 - 2 = -3/2. The coneqp path (P != 0).
TEST(ConeProgram, QpProjectionOntoDisc) {
  ConeProgram pr = MakeEmpty({2}, 0, 3);
  pr.P_blocks = {Eigen::Matrix2d::Identity()};
  pr.c << -2, 0;
  pr.cone_sizes = {3};
  pr.G_block(1, 0) = -1;
  pr.G_block(2, 1) = -1;
  pr.h << 1, 0, 0;
  for (bool dense : {false, true}) {
    ConeSolverOptions opt;
    opt.use_dense_kkt = dense;
    const ConeSolverSummary sum = SolveConeProgram(pr, opt);
    ASSERT_EQ(sum.status, ConeStatus::kOptimal) << sum.BriefReport();
    EXPECT_NEAR(sum.x[0], 1.0, kPointTol);
    EXPECT_NEAR(sum.x[1], 0.0, kPointTol);
    EXPECT_NEAR(sum.primal_objective, -1.5, kObjTol);
    // Multiplier of |x| <= 1: z0 = 1 (gradient x - a = (-1, 0) = -z0 * x).
    EXPECT_NEAR(sum.z[0], 1.0, kPointTol);
  }
}

// x >= 1 and x <= 0 has no solution: the certificate z = (1, 1) (scaled), A'y +
// G'z = 0 and h'z = -1 after normalisation.
TEST(ConeProgram, PrimalInfeasibleCertificate) {
  ConeProgram pr = MakeEmpty({1}, 0, 2);
  pr.c << 1;
  pr.num_linear = 2;
  pr.G_block(0, 0) = -1;  // -x <= -1
  pr.G_block(1, 0) = 1;   // x <= 0
  pr.h << -1, 0;
  const ConeSolverSummary sum = SolveConeProgram(pr);
  ASSERT_EQ(sum.status, ConeStatus::kPrimalInfeasible) << sum.BriefReport();
  // Verify the certificate here, independently: z >= 0, G'z = 0, h'z < 0.
  EXPECT_GE(sum.z.minCoeff(), 0.0);
  const Eigen::VectorXd gz = pr.DenseG().transpose() * sum.z;
  EXPECT_LE(gz.norm(), 1e-9);  // 10 x feasibility tolerance, as the solver's own check
  EXPECT_NEAR(pr.h.dot(sum.z), -1.0, 1e-12);
}

// minimise -x subject to x >= 0 is unbounded: certificate x > 0 with c'x = -1.
TEST(ConeProgram, DualInfeasibleCertificate) {
  ConeProgram pr = MakeEmpty({1}, 0, 1);
  pr.c << -1;
  pr.num_linear = 1;
  pr.G_block(0, 0) = -1;
  const ConeSolverSummary sum = SolveConeProgram(pr);
  ASSERT_EQ(sum.status, ConeStatus::kDualInfeasible) << sum.BriefReport();
  EXPECT_NEAR(pr.c.dot(sum.x), -1.0, 1e-12);
  EXPECT_GE(sum.s.minCoeff(), 0.0);
  EXPECT_LE((pr.DenseG() * sum.x + sum.s).norm(), 1e-9);
}

// The SOC step rule against a bisection on the cone membership test.
TEST(ConeProgram, MaxStepMatchesBisection) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd u(5), d(5);
    for (int i = 0; i < 5; ++i) {
      u[i] = g(rng);
      d[i] = g(rng);
    }
    // Layout: 2 linear rows, then Q^3 (rows 2..4); u strictly inside.
    const std::vector<int> cones = {3};
    u[0] = std::abs(u[0]) + 1e-3;
    u[1] = std::abs(u[1]) + 1e-3;
    u[2] = u.tail(2).norm() + std::abs(g(rng)) + 1e-3;
    const double a = internal::MaxStepInCone(u, d, 2, cones);
    auto inside = [&](double t) { return ConeViolation(u + t * d, 2, cones) <= 0; };
    if (std::isinf(a)) {
      EXPECT_TRUE(inside(1e6));
      continue;
    }
    // Inside just before a, outside just after (relative 1e-9 margin: rounding of
    // the membership test near the boundary).
    EXPECT_TRUE(inside(a * (1 - 1e-9)));
    EXPECT_FALSE(inside(a * (1 + 1e-6) + 1e-12));
  }
}

// A random structured program of the grasp shape: blocks of 3 in Q^3 (a random
// rotation of the cone), linear rows +-g'x_k - t <= 0 with the global t, dense
// equalities A x = A x0 for an interior x0.
ConeProgram RandomGraspShapedProgram(int blocks, int rows_per_block, std::mt19937* rng) {
  std::normal_distribution<double> g;
  const int m = blocks * (2 * rows_per_block + 3);
  ConeProgram pr = MakeEmpty(std::vector<int>(blocks, 3), 1, m);
  pr.c.setZero();
  pr.c[3 * blocks] = 1;
  pr.num_linear = blocks * 2 * rows_per_block;
  Eigen::VectorXd x0(3 * blocks + 1);
  int r = 0;
  for (int k = 0; k < blocks; ++k) {
    for (int j = 0; j < rows_per_block; ++j) {
      Eigen::Vector3d a(g(*rng), g(*rng), g(*rng));
      for (double sgn : {1.0, -1.0}) {
        pr.G_block.row(r).head(3) = sgn * a.transpose();
        pr.G_global(r, 0) = -1;
        pr.row_block[r] = k;
        ++r;
      }
    }
  }
  for (int k = 0; k < blocks; ++k) {
    Eigen::Matrix3d R = Eigen::Matrix3d::Random();
    R = Eigen::HouseholderQR<Eigen::Matrix3d>(R).householderQ();
    Eigen::Vector3d xk =
        R.transpose() * Eigen::Vector3d(1.0 + std::abs(g(*rng)), 0.3 * g(*rng), 0.3 * g(*rng));
    x0.segment<3>(3 * k) = xk;
    pr.cone_sizes.push_back(3);
    for (int i = 0; i < 3; ++i) {
      pr.G_block.row(r + i).head(3) = -R.row(i);
      pr.row_block[r + i] = k;
    }
    r += 3;
  }
  x0[3 * blocks] = 0;
  pr.A = Eigen::MatrixXd::Zero(6, 3 * blocks + 1);
  pr.A.leftCols(3 * blocks).setRandom();
  pr.b = pr.A * x0;
  return pr;
}

TEST(ConeProgram, StructuredAndDenseKktAgree) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const ConeProgram pr = RandomGraspShapedProgram(2 + trial % 7, 1 + trial % 4, &rng);
    ConeSolverOptions structured, dense;
    dense.use_dense_kkt = true;
    const ConeSolverSummary a = SolveConeProgram(pr, structured);
    const ConeSolverSummary b = SolveConeProgram(pr, dense);
    ASSERT_EQ(a.status, ConeStatus::kOptimal) << a.BriefReport();
    ASSERT_EQ(b.status, ConeStatus::kOptimal) << b.BriefReport();
    // Both reach gap <= 1e-9 on O(1) data: the optimal values agree to ~2e-9.
    EXPECT_NEAR(a.primal_objective, b.primal_objective, 1e-8 * (1 + std::abs(a.primal_objective)));
    // The two paths solve the same Newton systems up to rounding, so they
    // follow the same iterates (equal iteration counts, within one).
    EXPECT_NEAR(a.iterations, b.iterations, 1);
  }
}

// A random program of the general shape the structured solver accepts beyond the
// grasp programs: blocks of 1 to 6 variables, 0 to 2 globals, rows without a
// block, cones of 2 to 4 rows (one per block, and one on the globals alone),
// 0 to 2 dense equalities, and in half the trials a quadratic term. Every
// variable is boxed (|x_i| <= 10) and x0 is strictly feasible, so an optimum
// exists.
ConeProgram RandomGeneralProgram(int trial, std::mt19937* rng) {
  std::normal_distribution<double> g;
  std::uniform_int_distribution<int> size(1, 6), qsize(2, 4);
  const int nb = 1 + trial % 5, ng = trial % 3, p = (trial / 3) % 3;
  std::vector<int> blocks(nb);
  for (int& b : blocks) b = size(*rng);
  std::vector<int> cone_q(nb);
  for (int& q : cone_q) q = qsize(*rng);
  int lin = 2 * ng, cone_rows = ng > 0 ? 2 : 0;
  for (int k = 0; k < nb; ++k) {
    lin += 2 * blocks[k] + 2;
    cone_rows += cone_q[k];
  }
  ConeProgram pr = MakeEmpty(blocks, ng, lin + cone_rows);
  const int n = pr.num_vars();
  Eigen::VectorXd x0(n);
  for (int i = 0; i < n; ++i) x0[i] = 0.5 * g(*rng);
  pr.num_linear = lin;
  int r = 0;
  auto random_globals = [&](int row) {
    for (int j = 0; j < ng; ++j) pr.G_global(row, j) = 0.5 * g(*rng);
  };
  for (int k = 0; k < nb; ++k) {
    for (int i = 0; i < blocks[k]; ++i)
      for (double sgn : {1.0, -1.0}) {
        pr.G_block(r, i) = sgn;
        pr.h[r] = 10.0;
        pr.row_block[r++] = k;
      }
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < blocks[k]; ++i) pr.G_block(r, i) = g(*rng);
      random_globals(r);
      pr.row_block[r++] = k;
    }
  }
  for (int j = 0; j < ng; ++j)
    for (double sgn : {1.0, -1.0}) {
      pr.G_global(r, j) = sgn;
      pr.h[r] = 10.0;
      pr.row_block[r++] = -1;
    }
  for (int k = 0; k < nb; ++k) {
    pr.cone_sizes.push_back(cone_q[k]);
    for (int i = 0; i < cone_q[k]; ++i) {
      for (int c = 0; c < blocks[k]; ++c) pr.G_block(r + i, c) = g(*rng);
      random_globals(r + i);
      pr.row_block[r + i] = k;
    }
    r += cone_q[k];
  }
  if (ng > 0) {
    pr.cone_sizes.push_back(2);
    for (int i = 0; i < 2; ++i) {
      random_globals(r + i);
      pr.row_block[r + i] = -1;
    }
    r += 2;
  }
  // h = G x0 + s0 with s0 strictly inside K: 1 on the linear rows that are not
  // boxes, (2, 0.3 g, ...) on each cone.
  const Eigen::VectorXd gx = pr.DenseG() * x0;
  for (int i = 0; i < pr.num_rows(); ++i) {
    if (i < lin && pr.h[i] == 10.0) continue;  // boxes: |x0_i| < 10 already
    pr.h[i] = gx[i] + (i < lin ? 1.0 : 0.0);
  }
  for (int j = 0, q0 = lin; j < static_cast<int>(pr.cone_sizes.size()); q0 += pr.cone_sizes[j++]) {
    pr.h[q0] += 2.0;
    for (int i = 1; i < pr.cone_sizes[j]; ++i) pr.h[q0 + i] += 0.3 * g(*rng);
  }
  pr.A = Eigen::MatrixXd::Zero(p, n);
  for (int e = 0; e < p; ++e)
    for (int i = 0; i < n; ++i) pr.A(e, i) = g(*rng);
  pr.b = pr.A * x0;
  for (int i = 0; i < n; ++i) pr.c[i] = g(*rng);
  if (trial % 2 == 1) {
    for (int k = 0; k < nb; ++k) {
      const Eigen::MatrixXd B = Eigen::MatrixXd::Random(blocks[k], blocks[k]);
      pr.P_blocks.push_back(B * B.transpose());
    }
    if (ng > 0) pr.P_globals = 0.5 * Eigen::MatrixXd::Identity(ng, ng);
  }
  return pr;
}

// The structured solve (block QR, lockstep groups, column-major row storage) on
// general shapes against the dense reference KKT path.
TEST(ConeProgram, StructuredAndDenseKktAgreeOnGeneralShapes) {
  std::mt19937 rng(23);
  for (int trial = 0; trial < 60; ++trial) {
    const ConeProgram pr = RandomGeneralProgram(trial, &rng);
    std::string why;
    ASSERT_TRUE(pr.IsValid(&why)) << why;
    ConeSolverOptions structured, dense;
    dense.use_dense_kkt = true;
    const ConeSolverSummary a = SolveConeProgram(pr, structured);
    const ConeSolverSummary b = SolveConeProgram(pr, dense);
    ASSERT_EQ(a.status, ConeStatus::kOptimal) << "trial " << trial << ": " << a.BriefReport();
    ASSERT_EQ(b.status, ConeStatus::kOptimal) << "trial " << trial << ": " << b.BriefReport();
    // Both end with residuals <= 1e-9 relative to the data (|h| <= ~30, |x| <= 10
    // boxed) and gap <= 1e-9 (absolute or relative): each objective is within
    // ~1e-8 (1 + |f*|) of the optimum, so they agree to 1e-7 (1 + |f|).
    EXPECT_NEAR(a.primal_objective, b.primal_objective, 1e-7 * (1 + std::abs(b.primal_objective)))
        << "trial " << trial;
  }
}

// Warm starting from the optimum of the same program converges, to the same value.
TEST(ConeProgram, WarmStart) {
  std::mt19937 rng(5);
  const ConeProgram pr = RandomGraspShapedProgram(6, 4, &rng);
  const ConeSolverSummary cold = SolveConeProgram(pr);
  ASSERT_EQ(cold.status, ConeStatus::kOptimal);
  ConeWarmStart ws;
  ws.x = cold.x;
  const ConeSolverSummary warm = SolveConeProgram(pr, {}, ws);
  ASSERT_EQ(warm.status, ConeStatus::kOptimal) << warm.BriefReport();
  EXPECT_NEAR(warm.primal_objective, cold.primal_objective, kObjTol);
}

TEST(ConeProgram, RejectsInvalidProgramsAndOptions) {
  ConeProgram pr = MakeEmpty({2}, 0, 1);
  pr.num_linear = 1;
  pr.G_block(0, 3) = 1.0;  // beyond the 2-variable block
  std::string why;
  EXPECT_FALSE(pr.IsValid(&why));
  EXPECT_NE(why.find("beyond"), std::string::npos);
  EXPECT_THROW(SolveConeProgram(pr), std::invalid_argument);
  ConeSolverOptions opt;
  opt.step_fraction = 1.5;
  EXPECT_FALSE(opt.IsValid(&why));
  EXPECT_NE(why.find("step_fraction"), std::string::npos);
}

}  // namespace
}  // namespace bigrasp::gfo
