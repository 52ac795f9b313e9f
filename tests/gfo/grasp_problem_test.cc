#include "bigrasp/gfo/grasp_problem.h"

#include <gtest/gtest.h>

#include <cmath>

#include "antipodal_pinch.h"

namespace bigrasp::gfo {
namespace {

// The antipodal pinch of antipodal_pinch.h with identity Jacobians: mu 0.5, 1 N, 1 N m.
GraspProblem TwoFingerProblem() {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  return testing::AntipodalPinch(0.5, 1.0, 1.0, I, I);
}

TEST(GraspProblem, GraspMatrixMapsForcesToWrench) {
  GraspProblem p = TwoFingerProblem();
  p.p_WRef = Eigen::Vector3d(0.01, 0.02, 0.03);
  const Eigen::MatrixXd G = p.GraspMatrix();
  ASSERT_EQ(G.rows(), 6);
  ASSERT_EQ(G.cols(), 6);
  const Eigen::Vector3d f(0.3, -0.2, 0.7);
  Eigen::VectorXd F = Eigen::VectorXd::Zero(6);
  F.segment<3>(3) = f;
  const Eigen::VectorXd w = G * F;
  const Eigen::Vector3d r = p.contacts[1].p_WC - p.p_WRef;
  // Exact arithmetic up to one rounding per product: 1e-15 is far above it.
  EXPECT_LT((w.head<3>() - f).norm(), 1e-15);
  EXPECT_LT((w.tail<3>() - r.cross(f)).norm(), 1e-15);
}

TEST(GraspProblem, SkewIsCrossProduct) {
  const Eigen::Vector3d a(1, 2, 3), b(-4, 5, 0.5);
  EXPECT_LT((Skew(a) * b - a.cross(b)).norm(), 1e-14);
}

TEST(GraspProblem, ValidProblemPasses) {
  std::string why;
  EXPECT_TRUE(TwoFingerProblem().IsValid(&why)) << why;
  EXPECT_EQ(TwoFingerProblem().num_joints(), 6);
  EXPECT_EQ(TwoFingerProblem().HandNames(), (std::vector<std::string>{"left", "right"}));
}

TEST(GraspProblem, FrictionlessIsValid) {
  GraspProblem p = TwoFingerProblem();
  p.mu = 0.0;
  std::string why;
  EXPECT_TRUE(p.IsValid(&why)) << why;
}

struct BadCase {
  const char* name;
  void (*mutate)(GraspProblem&);
  const char* expected;
};

TEST(GraspProblem, EveryBadFieldIsNamed) {
  const BadCase cases[] = {
      {"negative mu", [](GraspProblem& p) { p.mu = -0.1; }, "mu:"},
      {"nan mu", [](GraspProblem& p) { p.mu = std::nan(""); }, "mu:"},
      {"inf wrench", [](GraspProblem& p) { p.w_e(2) = INFINITY; }, "wrench:"},
      {"no contacts", [](GraspProblem& p) { p.contacts.clear(); }, "contacts:"},
      {"zero normal", [](GraspProblem& p) { p.contacts[1].nhat_W.setZero(); },
       "contacts[1].normal: zero length"},
      {"long normal", [](GraspProblem& p) { p.contacts[0].nhat_W *= 2; },
       "contacts[0].normal: not unit"},
      {"nan point", [](GraspProblem& p) { p.contacts[0].p_WC.x() = std::nan(""); },
       "contacts[0].point"},
      {"no columns", [](GraspProblem& p) { p.contacts[0].J_WC.resize(3, 0); },
       "contacts[0].jacobian"},
      {"tau size", [](GraspProblem& p) { p.contacts[1].tau_max.resize(2); }, "contacts[1].tau_max"},
      {"tau zero", [](GraspProblem& p) { p.contacts[1].tau_max(0) = 0; }, "contacts[1].tau_max"},
      {"joint names", [](GraspProblem& p) { p.contacts[0].joints = {"a"}; }, "contacts[0].joints"},
      {"soft gamma",
       [](GraspProblem& p) {
         p.contacts[0].soft = SoftFinger{-1.0, Eigen::Matrix3Xd::Zero(3, 3)};
       },
       "contacts[0].soft.gamma"},
  };
  for (const BadCase& c : cases) {
    GraspProblem p = TwoFingerProblem();
    c.mutate(p);
    std::string why;
    EXPECT_FALSE(p.IsValid(&why)) << c.name;
    EXPECT_NE(why.find(c.expected), std::string::npos) << c.name << ": got '" << why << "'";
  }
}

}  // namespace
}  // namespace bigrasp::gfo
