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
                    const Eigen::Vector3d& compensated_gravity_W, double seconds,
                    ImpedanceLaw law = ImpedanceLaw::kImplicit, double h = 1e-3,
                    double start_offset = 0.0) {
  WorldOptions wo;  // gravity -9.81 z
  wo.time_step_s = h;
  SimulationWorld sim(wo);
  const Eigen::VectorXd q0 = MidRange(hand);
  hand.SetJointPositions(q0 + Eigen::VectorXd::Constant(hand.num_dofs(), start_offset));
  hand.SetJointVelocities(Eigen::VectorXd::Zero(hand.num_dofs()));
  hand.AddToWorld(sim.world());
  double worst = 0.0;
  {
    // The controller's rows leave the world (with the controller) before the hand does.
    JointController controller(hand, q0, hand.EffortLimits(), gains, compensated_gravity_W, law);
    const int steps = static_cast<int>(std::lround(seconds / wo.time_step_s));
    for (int k = 0; k < steps; ++k) {
      controller.ApplyTorques(h);
      sim.Step();
      worst = std::max(worst, (hand.GetJointPositions() - q0).cwiseAbs().maxCoeff());
    }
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
  // The explicit law: the whole command is added before the step (no world needed).
  JointController controller(*hand, q0, tau_max, gains, g, ImpedanceLaw::kExplicit);
  controller.set_feedforward(tau_ff);
  const Eigen::VectorXd expected_raw =
      tau_ff + GravityTorques(*hand, g) + gains.kp * (q0 - q) - gains.kd * qdot;
  const int clamped = controller.ApplyTorques(1e-3);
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
  // The implicit law puts rows into the body's world: a body in none is a logic error.
  JointController implicit(*hand, q0, tau_max, {1.0, 0.01}, g, ImpedanceLaw::kImplicit);
  EXPECT_THROW(implicit.ApplyTorques(1e-3), std::logic_error);
  EXPECT_THROW(implicit.ApplyTorques(0.0), std::invalid_argument);
  JointController ok(*hand, q0, tau_max, {1.0, 0.01}, g, ImpedanceLaw::kExplicit);
  EXPECT_THROW(ok.set_feedforward(Eigen::VectorXd::Zero(n + 1)), std::invalid_argument);
}

TEST(JointControllerTest, ImplicitLawAddsOnlyFeedforwardAndGravityAndStaysWithinLimits) {
  // The implicit law adds tau_ff + tau_gravity (clamped) with addJointTorque, and the solver
  // adds the impedance; the step's whole command stays within +-tau_max (dof 3's 0.01 N m limit
  // is below its gravity load, so it is held at the limit and counted).
  auto hand = TiltedHand();
  const int n = hand->num_dofs();
  WorldOptions wo;
  wo.time_step_s = 2e-3;
  SimulationWorld sim(wo);
  const Eigen::VectorXd q0 = MidRange(*hand);
  Eigen::VectorXd q = q0, tau_ff(n), tau_max(n);
  for (int k = 0; k < n; ++k) {
    q[k] += 0.01 * (k % 3 - 1);
    tau_ff[k] = 0.05 * std::cos(2.0 * k);
    tau_max[k] = k == 3 ? 0.01 : 0.7;
  }
  hand->SetJointPositions(q);
  hand->SetJointVelocities(Eigen::VectorXd::Zero(n));
  hand->AddToWorld(sim.world());
  const Eigen::Vector3d g(0, 0, -9.81);
  auto controller_scope = std::make_unique<JointController>(
      *hand, q0, tau_max, JointGains{3.0, 0.02}, g, ImpedanceLaw::kImplicit);
  JointController& controller = *controller_scope;
  controller.set_feedforward(tau_ff);
  const Eigen::VectorXd explicit_part = tau_ff + GravityTorques(*hand, g);
  controller.ApplyTorques(2e-3);
  for (const JointInfo& j : hand->joints()) {
    if (j.dof_index < 0) continue;
    const int k = j.dof_index;
    EXPECT_DOUBLE_EQ(hand->multibody().getJointTorque(j.link_index),
                     std::clamp(explicit_part[k], -tau_max[k], tau_max[k]))
        << "dof " << k;
  }
  sim.Step();
  const Eigen::VectorXd command = controller.last_command();
  for (int k = 0; k < n; ++k) EXPECT_LE(std::abs(command[k]), tau_max[k] * (1 + 1e-12));
  EXPECT_GE(controller.SaturatedJoints(), 1);
  // The impedance part is the law at the END of the step, Kp (q0 - q') - Kd qdot' (backward
  // Euler), wherever its row is not at a bound. The rows are coupled through the hand's mass
  // matrix and solved by Bullet's 100 Gauss-Seidel iterations: converged far below 1e-9 N m
  // (the commands are ~0.05 N m).
  const Eigen::VectorXd impedance = command - controller.added_torques();
  const Eigen::VectorXd q_end = hand->GetJointPositions();
  const Eigen::VectorXd v_end = hand->GetJointVelocities();
  for (int k = 0; k < n; ++k) {
    if (k == 3) continue;  // held at its limit
    EXPECT_NEAR(impedance[k], 3.0 * (q0[k] - q_end[k]) - 0.02 * v_end[k], 1e-9) << "dof " << k;
  }
  controller_scope.reset();  // the rows leave the world, then the hand, then the world goes
  hand->RemoveFromWorld();
}

TEST(JointControllerTest, ImplicitLawHoldsALightHandAtStepsWhereTheExplicitLawDiverges) {
  // The bundled hand at Kp 10 N m/rad, Kd 1e-3, gravity compensated, every joint started
  // 0.01 rad off q0: the explicit law's stable step on the hand's lightest mode is about 1 ms
  // (LargestStableStep), so at twice that step the explicit law shakes the hand beyond 0.1 rad,
  // while the implicit law (backward Euler: the energy of the error only decays) stays within
  // twice its start.
  auto hand = TiltedHand();
  hand->SetJointPositions(MidRange(*hand));
  const JointGains gains{10.0, 1e-3};
  const double limit = LargestStableStep(hand->multibody(), gains, ImpedanceLaw::kExplicit);
  ASSERT_TRUE(std::isfinite(limit));
  ASSERT_LT(limit, 5e-3);
  const double h = 2.0 * limit;
  const Eigen::Vector3d g(0, 0, -9.81);
  const double explicit_err =
      MaxPoseError(*hand, gains, g, 0.5, ImpedanceLaw::kExplicit, h, /*start_offset=*/0.01);
  const double implicit_err =
      MaxPoseError(*hand, gains, g, 0.5, ImpedanceLaw::kImplicit, h, /*start_offset=*/0.01);
  std::printf("stable step %.3g ms; at %.3g ms: explicit %.3g rad, implicit %.3g rad\n",
              1e3 * limit, 1e3 * h, explicit_err, implicit_err);
  EXPECT_GT(explicit_err, 0.1);
  EXPECT_LT(implicit_err, 0.02);
  // Just below the limit the explicit law is stable too.
  const double below =
      MaxPoseError(*hand, gains, g, 0.5, ImpedanceLaw::kExplicit, 0.9 * limit, 0.01);
  EXPECT_LT(below, 0.02);
}

TEST(JointControllerTest, AutoLawIsExplicitWellInsideTheStableStepAndImplicitBeyond) {
  // The auto law's switch point is kAutoExplicitFraction of the explicit law's stable step on
  // the hand. Below it a hold is the explicit law's bit for bit (the same torques, no rows in
  // the solve); above it the rows act.
  auto hand = TiltedHand();
  hand->SetJointPositions(MidRange(*hand));
  const JointGains gains{1.0, 1e-3};
  const double limit = LargestStableStep(hand->multibody(), gains, ImpedanceLaw::kExplicit);
  const Eigen::Vector3d g(0, 0, -9.81);
  const double below = 0.95 * kAutoExplicitFraction * limit;
  EXPECT_EQ(MaxPoseError(*hand, gains, g, 0.3, ImpedanceLaw::kAuto, below, 0.01),
            MaxPoseError(*hand, gains, g, 0.3, ImpedanceLaw::kExplicit, below, 0.01));
  const double above = 1.05 * kAutoExplicitFraction * limit;
  EXPECT_EQ(MaxPoseError(*hand, gains, g, 0.3, ImpedanceLaw::kAuto, above, 0.01),
            MaxPoseError(*hand, gains, g, 0.3, ImpedanceLaw::kImplicit, above, 0.01));
  EXPECT_NE(MaxPoseError(*hand, gains, g, 0.3, ImpedanceLaw::kExplicit, above, 0.01),
            MaxPoseError(*hand, gains, g, 0.3, ImpedanceLaw::kImplicit, above, 0.01));
  // The bundled hand at the default gains: 2 ms is explicit, 1/240 s implicit.
  EXPECT_LT(2e-3, kAutoExplicitFraction * limit);
  EXPECT_GT(1.0 / 240.0, kAutoExplicitFraction * limit);
  hand->SetJointPositions(MidRange(*hand));  // the holds above moved it
  JointController controller(*hand, MidRange(*hand), hand->EffortLimits(), gains, g);
  EXPECT_EQ(controller.explicit_stable_step_s(), limit);
}

}  // namespace
}  // namespace bigrasp::physics
