// The cone algebra and the Nesterov-Todd scaling of the cone solver (internal
// headers) against their defining identities.

#include "../../gfo/src/nesterov_todd_scaling.h"

#include <gtest/gtest.h>

#include <random>

namespace bigrasp::gfo::internal {
namespace {

// K = R+^2 x Q^3 x Q^4.
const std::vector<int> kCones = {3, 4};
constexpr int kLinear = 2;

// A random point of int K with smallest eigenvalue at least 0.1.
Eigen::VectorXd RandomInterior(const ConeLayout& K, std::mt19937* rng) {
  std::normal_distribution<double> g;
  Eigen::VectorXd u(K.m);
  for (int i = 0; i < K.m; ++i) u[i] = g(*rng);
  for (int i = 0; i < K.l; ++i) u[i] = std::abs(u[i]) + 0.1;
  for (size_t j = 0; j < K.size.size(); ++j) {
    const int o = K.offset[j];
    u[o] = u.segment(o + 1, K.size[j] - 1).norm() + std::abs(u[o]) + 0.1;
  }
  return u;
}

// All checks below are identities of a few dozen operations on O(1) data with
// eigenvalues >= 0.1: rounding leaves ~1e-14; 1e-10 is far below any error in
// a formula.
constexpr double kTol = 1e-10;

TEST(NesterovToddScaling, MapsSAndZToTheSameLambda) {
  const ConeLayout K = MakeLayout(kLinear, kCones);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd s = RandomInterior(K, &rng), z = RandomInterior(K, &rng);
    NesterovToddScaling W;
    W.Resize(K);
    ASSERT_TRUE(W.Compute(s, z));
    // lambda = W^-1 s, and lambda = W z, i.e. W^-1 lambda = z.
    Eigen::VectorXd w_inv_s(K.m), w_inv_lambda(K.m);
    W.ApplyWinv(s, &w_inv_s);
    W.ApplyWinv(W.lambda(), &w_inv_lambda);
    EXPECT_LE((w_inv_s - W.lambda()).norm(), kTol * s.norm()) << "trial " << trial;
    EXPECT_LE((w_inv_lambda - z).norm(), kTol * z.norm()) << "trial " << trial;
    // lambda is in int K: s'z = lambda'lambda (W is symmetric).
    EXPECT_GT(MinEigen(W.lambda(), K), 0.0);
    EXPECT_NEAR(s.dot(z), W.lambda().squaredNorm(), kTol * s.dot(z));
  }
}

TEST(NesterovToddScaling, RejectsAPointOutsideTheCone) {
  const ConeLayout K = MakeLayout(kLinear, kCones);
  std::mt19937 rng(5);
  Eigen::VectorXd s = RandomInterior(K, &rng);
  const Eigen::VectorXd z = RandomInterior(K, &rng);
  NesterovToddScaling W;
  W.Resize(K);
  s[K.offset[1]] = 0.5 * s.segment(K.offset[1] + 1, 3).norm();  // u0 < |u1| in Q^4
  EXPECT_FALSE(W.Compute(s, z));
}

TEST(ConeAlgebra, DivisionInvertsTheJordanProduct) {
  const ConeLayout K = MakeLayout(kLinear, kCones);
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd lambda = RandomInterior(K, &rng);
    Eigen::VectorXd v(K.m), product(K.m), back(K.m);
    for (int i = 0; i < K.m; ++i) v[i] = g(rng);
    ConeProduct(lambda, v, K, &product);
    StepToBoundary step;
    ASSERT_TRUE(step.Reset(lambda, K));
    ConeDivide(lambda, step.linear_reciprocals(), product, K, &back);
    EXPECT_LE((back - v).norm(), kTol * (1 + v.norm())) << "trial " << trial;
  }
}

TEST(ConeAlgebra, IdentityIsTheUnitOfTheProduct) {
  const ConeLayout K = MakeLayout(kLinear, kCones);
  std::mt19937 rng(13);
  const Eigen::VectorXd u = RandomInterior(K, &rng);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(K.m), product(K.m);
  AddIdentity(1.0, &e, K);
  ConeProduct(e, u, K, &product);
  EXPECT_EQ(product, u);  // exact: products with 1 and sums with 0
  EXPECT_EQ(MinEigen(e, K), 1.0);
}

}  // namespace
}  // namespace bigrasp::gfo::internal
