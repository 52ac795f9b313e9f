#include "bigrasp/physics/joint_controller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

#include "bigrasp/physics/kinematics.h"
#include "bigrasp/physics/simulation_world.h"
#include "bigrasp/physics/urdf_loader.h"

namespace bigrasp::physics {
namespace {

const std::string kRightHand = std::string(BIGRASP_SOURCE_DIR) + "/assets/hands/right_hand.urdf";

/// A configuration inside every joint's limits: the mid-point of the limits, which bends the
/// fingers and opposes the thumb (so gravity loads every joint).
Eigen::VectorXd MidRange(const ArticulatedBody& hand) {
  Eigen::VectorXd q(hand.num_dofs());
  for (const JointInfo& j : hand.joints()) {
    if (j.dof_index < 0) continue;
    q[j.dof_index] = j.has_position_limits ? 0.5 * (j.lower + j.upper) : 0.0;
  }
  return q;
}

/// Holds the hand (palm tilted so that gravity has components along every joint axis) for
/// `seconds` with the controller and returns the largest |q - q0| seen (rad).
double MaxPoseError(ArticulatedBody& hand, const JointGains& gains,
                    const Eigen::Vector3d& compensated_gravity_W, double seconds) {
  WorldOptions wo;  // 1 ms, gravity -9.81 z
  SimulationWorld sim(wo);
  const Eigen::VectorXd q0 = MidRange(hand);
  hand.SetJointPositions(q0);
  hand.SetJointVelocities(Eigen::VectorXd::Zero(hand.num_dofs()));
  hand.AddToWorld(sim.world());
  JointController controller(hand, q0, hand.EffortLimits(), gains, compensated_gravity_W);
  double worst = 0.0;
  const int steps = static_cast<int>(std::lround(seconds / wo.time_step_s));
  for (int k = 0; k < steps; ++k) {
    controller.ApplyTorques();
    sim.Step();
    worst = std::max(worst, (hand.GetJointPositions() - q0).cwiseAbs().maxCoeff());
  }
  hand.RemoveFromWorld();
  return worst;
}

std::unique_ptr<ArticulatedBody> TiltedHand() {
  UrdfLoadOptions options;
  // Palm tilted 40 deg about x and 30 deg about y: gravity acts on flexion and abduction axes.
  options.X_WR = Eigen::Isometry3d(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()) *
                                   Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()));
  return LoadUrdf(kRightHand, options);
}

TEST(JointControllerTest, GravityCompensatedHandKeepsItsPoseForTwoSeconds) {
  auto hand = TiltedHand();
  ASSERT_EQ(hand->num_dofs(), 16);
  // No stiffness (Kp = 0) so that only the gravity compensation can keep the pose; light
  // damping 1e-4 N m s/rad. Target: within 1e-3 rad for 2 s.
  const double err = MaxPoseError(*hand, {0.0, 1e-4}, Eigen::Vector3d(0, 0, -9.81), 2.0);
  std::printf("gravity-compensated hand, 2 s: max |q - q0| = %.3g rad\n", err);
  EXPECT_LT(err, 1e-3);
}

TEST(JointControllerTest, WithoutGravityCompensationTheHandSags) {
  // The negative control for the test above: the same hand and gains, compensating zero
  // gravity, falls far beyond 1e-3 rad within 0.2 s.
  auto hand = TiltedHand();
  const double err = MaxPoseError(*hand, {0.0, 1e-4}, Eigen::Vector3d::Zero(), 0.2);
  std::printf("uncompensated hand, 0.2 s: max |q - q0| = %.3g rad\n", err);
  EXPECT_GT(err, 1e-2);
}

TEST(JointControllerTest, CommandIsTheControlLawClampedToTheLimits) {
  auto hand = TiltedHand();
  const int n = hand->num_dofs();
  const Eigen::VectorXd q0 = MidRange(*hand);
  Eigen::VectorXd q = q0, qdot(n), tau_ff(n), tau_max(n);
  for (int k = 0; k < n; ++k) {
    q[k] += 0.01 * (k % 3 - 1);
    qdot[k] = 0.1 * std::sin(k + 1.0);
    tau_ff[k] = 0.05 * std::cos(2.0 * k);
    tau_max[k] = k == 3 ? 0.01 : (k == 7 ? std::numeric_limits<double>::infinity() : 0.7);
  }
  hand->SetJointPositions(q);
  hand->SetJointVelocities(qdot);
  const JointGains gains{3.0, 0.02};
  const Eigen::Vector3d g(0, 0, -9.81);
  JointController controller(*hand, q0, tau_max, gains, g);
  controller.set_feedforward(tau_ff);
  const Eigen::VectorXd expected_raw =
      tau_ff + GravityTorques(*hand, g) + gains.kp * (q0 - q) - gains.kd * qdot;
  const int clamped = controller.ApplyTorques();
  // Same arithmetic in a different order: equal to a few ulps of the 0.7 N m scale.
  EXPECT_TRUE(controller.last_unclamped_command().isApprox(expected_raw, 1e-12));
  int expected_clamped = 0;
  for (int k = 0; k < n; ++k) {
    const double limited = std::clamp(expected_raw[k], -tau_max[k], tau_max[k]);
    if (limited != expected_raw[k]) ++expected_clamped;
    EXPECT_NEAR(controller.last_command()[k], limited, 1e-12) << "dof " << k;
  }
  EXPECT_EQ(clamped, expected_clamped);
  EXPECT_GE(clamped, 1);  // dof 3's 0.01 N m limit is below its gravity load
  // The command went into the multibody's joint torque accumulator.
  for (const JointInfo& j : hand->joints()) {
    if (j.dof_index < 0) continue;
    EXPECT_DOUBLE_EQ(hand->multibody().getJointTorque(j.link_index),
                     controller.last_command()[j.dof_index]);
  }
}

TEST(JointControllerTest, RejectsBadArguments) {
  auto hand = TiltedHand();
  const int n = hand->num_dofs();
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd tau_max = Eigen::VectorXd::Constant(n, 0.7);
  const Eigen::Vector3d g(0, 0, -9.81);
  EXPECT_THROW(JointController(*hand, Eigen::VectorXd::Zero(n - 1), tau_max, {}, g),
               std::invalid_argument);
  EXPECT_THROW(JointController(*hand, q0, Eigen::VectorXd::Zero(n), {}, g), std::invalid_argument);
  EXPECT_THROW(JointController(*hand, q0, tau_max, {-1.0, 0.0}, g), std::invalid_argument);
  JointController ok(*hand, q0, tau_max, {1.0, 0.01}, g);
  EXPECT_THROW(ok.set_feedforward(Eigen::VectorXd::Zero(n + 1)), std::invalid_argument);
}

}  // namespace
}  // namespace bigrasp::physics
