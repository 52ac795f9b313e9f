#include "bigrasp/physics/joint_impedance.h"

#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "bigrasp/physics/simulation_world.h"

namespace bigrasp::physics {
namespace {

// One link on a revolute joint about z, fixed base, no gravity: a rotor whose joint inertia is
// I = Izz + m r^2 (the centre of mass r from the axis). The link has a collider, as a hand's
// links do, so that the row has a simulation island.
struct Rotor {
  static constexpr double kMass = 0.05;                       // kg
  static constexpr double kR = 0.03;                          // m, axis to centre of mass
  static constexpr double kIzz = 2e-6;                        // kg m^2 about the centre of mass
  static double Inertia() { return kIzz + kMass * kR * kR; }  // 4.7e-5 kg m^2

  explicit Rotor(btMultiBodyDynamicsWorld& w) : world(w) {
    body = std::make_unique<btMultiBody>(1, 0.0, btVector3(0, 0, 0), true, false);
    body->setupRevolute(0, kMass, btVector3(1e-6, 1e-6, kIzz), -1, btQuaternion::getIdentity(),
                        btVector3(0, 0, 1), btVector3(0, 0, 0), btVector3(kR, 0, 0), true);
    body->setLinearDamping(0.0);
    body->setAngularDamping(0.0);
    body->setMaxCoordinateVelocity(1e6);
    body->setUseGyroTerm(false);
    body->finalizeMultiDof();
    collider = std::make_unique<btMultiBodyLinkCollider>(body.get(), 0);
    collider->setCollisionShape(&shape);
    body->getLink(0).m_collider = collider.get();
    world.addMultiBody(body.get());
    world.addCollisionObject(collider.get(), btBroadphaseProxy::DefaultFilter,
                             btBroadphaseProxy::AllFilter);
    body->forwardKinematics(scratch_q, scratch_m);
    body->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
  }
  ~Rotor() {
    world.removeCollisionObject(collider.get());
    world.removeMultiBody(body.get());
  }

  btMultiBodyDynamicsWorld& world;
  btSphereShape shape{0.005};
  std::unique_ptr<btMultiBody> body;
  std::unique_ptr<btMultiBodyLinkCollider> collider;
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
};

WorldOptions NoGravity(double h) {
  WorldOptions o;
  o.time_step_s = h;
  o.gravity_W = Eigen::Vector3d::Zero();
  return o;
}

TEST(JointImpedanceTest, StepIsTheBackwardEulerSpringDamper) {
  // With one row and nothing else in the solve, Bullet's iterations converge to the row's exact
  // solution, so the trajectory must follow the recurrence of the law:
  //   (I + h^2 Kp + h Kd) qdot' = I qdot + h tau + h Kp (q0 - q),   q' = q + h qdot'.
  // Both are the same double arithmetic up to rounding: 1e-12 rad over 400 steps.
  const double h = 1.0 / 240.0;
  SimulationWorld sim(NoGravity(h));
  Rotor rotor(sim.world());
  ImplicitJointImpedance impedance(sim.world(), *rotor.body);
  const JointGains gains{0.5, 2e-3};
  const double q0 = 0.1;
  const double tau = 0.01;  // N m, a constant external torque
  impedance.SetTarget(Eigen::VectorXd::Constant(1, q0), gains);
  const double I = Rotor::Inertia();
  double q = 0.0, qdot = 0.0;
  for (int step = 0; step < 400; ++step) {
    rotor.body->addJointTorque(0, tau);
    sim.Step();
    qdot = (I * qdot + h * tau + h * gains.kp * (q0 - q)) / (I + h * h * gains.kp + h * gains.kd);
    q += h * qdot;
    ASSERT_NEAR(rotor.body->getJointPos(0), q, 1e-12) << "step " << step;
    // The row's torque is the law at the end of the step.
    ASSERT_NEAR(impedance.LastTorques()[0], gains.kp * (q0 - q) - gains.kd * qdot, 1e-10);
  }
  // And the rest point is where the spring balances the torque: q0 + tau / Kp = 0.12 rad.
  EXPECT_NEAR(q, q0 + tau / gains.kp, 1e-3);
}

TEST(JointImpedanceTest, StableWhereTheExplicitLawDiverges) {
  // Kp 10 N m/rad on I = 4.7e-5 kg m^2: omega = 461 rad/s, and the explicit law's limit
  // 4 I / (Kd + sqrt(Kd^2 + 4 Kp I)) is 4.34 ms at Kd 0 (2 / omega). At 1.2 times that step the
  // explicit law grows without bound; the implicit one settles on q0.
  const JointGains gains{10.0, 0.0};
  const double limit = ExplicitStableStep(Rotor::Inertia(), gains);
  EXPECT_NEAR(limit, 2.0 / std::sqrt(gains.kp / Rotor::Inertia()), 1e-15);
  const double h = 1.2 * limit;
  double explicit_worst = 0.0;
  {
    SimulationWorld sim(NoGravity(h));
    Rotor rotor(sim.world());
    rotor.body->setJointPos(0, 0.01);
    for (int step = 0; step < 100; ++step) {
      const double q = rotor.body->getJointPos(0);
      rotor.body->addJointTorque(0, -gains.kp * q - gains.kd * rotor.body->getJointVel(0));
      sim.Step();
      explicit_worst = std::max(explicit_worst, std::abs(rotor.body->getJointPos(0)));
    }
  }
  double implicit_final = 0.0;
  {
    SimulationWorld sim(NoGravity(h));
    Rotor rotor(sim.world());
    rotor.body->setJointPos(0, 0.01);
    ImplicitJointImpedance impedance(sim.world(), *rotor.body);
    impedance.SetTarget(Eigen::VectorXd::Zero(1), gains);
    for (int step = 0; step < 100; ++step) sim.Step();
    implicit_final = std::abs(rotor.body->getJointPos(0));
  }
  EXPECT_GT(explicit_worst, 1.0);   // from 0.01 rad to beyond a radian
  EXPECT_LT(implicit_final, 0.01);  // backward Euler only loses energy
  // Just below the limit the explicit law stays bounded by its start.
  {
    SimulationWorld sim(NoGravity(0.95 * limit));
    Rotor rotor(sim.world());
    rotor.body->setJointPos(0, 0.01);
    double worst = 0.0;
    for (int step = 0; step < 100; ++step) {
      rotor.body->addJointTorque(0, -gains.kp * rotor.body->getJointPos(0));
      sim.Step();
      worst = std::max(worst, std::abs(rotor.body->getJointPos(0)));
    }
    EXPECT_LT(worst, 0.1);
  }
}

TEST(JointImpedanceTest, TorqueBoundsHoldTheRow) {
  // A spring 0.5 rad from its rest point at Kp 1 would push 0.5 N m; bounded to [-0.05, 0.02]
  // N m, the row pushes exactly its bound and says so.
  const double h = 2e-3;
  SimulationWorld sim(NoGravity(h));
  Rotor rotor(sim.world());
  ImplicitJointImpedance impedance(sim.world(), *rotor.body);
  impedance.SetTarget(Eigen::VectorXd::Constant(1, 0.5), {1.0, 0.0});
  impedance.SetTorqueBounds(Eigen::VectorXd::Constant(1, -0.05),
                            Eigen::VectorXd::Constant(1, 0.02));
  sim.Step();
  EXPECT_NEAR(impedance.LastTorques()[0], 0.02, 1e-15);
  EXPECT_TRUE(impedance.RowSaturated(0));
  // Free of its bounds, the same row is not saturated.
  const double inf = std::numeric_limits<double>::infinity();
  impedance.SetTorqueBounds(Eigen::VectorXd::Constant(1, -inf), Eigen::VectorXd::Constant(1, inf));
  sim.Step();
  EXPECT_GT(impedance.LastTorques()[0], 0.02);
  EXPECT_FALSE(impedance.RowSaturated(0));
}

TEST(JointImpedanceTest, MassMatrixOfTheRotor) {
  // One revolute joint: M = Izz + m r^2, the parallel-axis theorem.
  SimulationWorld sim(NoGravity(1e-3));
  Rotor rotor(sim.world());
  const Eigen::MatrixXd M = JointSpaceMassMatrix(*rotor.body);
  ASSERT_EQ(M.rows(), 1);
  EXPECT_NEAR(M(0, 0), Rotor::Inertia(), 1e-18);
  const JointGains gains{1.0, 1e-3};
  EXPECT_DOUBLE_EQ(LargestStableStep(*rotor.body, gains, ImpedanceLaw::kExplicit),
                   ExplicitStableStep(Rotor::Inertia(), gains));
  EXPECT_TRUE(std::isinf(LargestStableStep(*rotor.body, gains, ImpedanceLaw::kImplicit)));
}

TEST(JointImpedanceTest, ExplicitStableStepLimits) {
  // Without damping 2 / omega; without stiffness 2 I / Kd; without gains no limit.
  EXPECT_DOUBLE_EQ(ExplicitStableStep(1e-4, {1.0, 0.0}), 2.0 * std::sqrt(1e-4));
  EXPECT_DOUBLE_EQ(ExplicitStableStep(1e-4, {0.0, 1e-3}), 2.0 * 1e-4 / 1e-3);
  EXPECT_TRUE(std::isinf(ExplicitStableStep(1e-4, {0.0, 0.0})));
  ImpedanceLaw law = ImpedanceLaw::kExplicit;
  EXPECT_TRUE(ParseImpedanceLaw("implicit", &law));
  EXPECT_EQ(law, ImpedanceLaw::kImplicit);
  EXPECT_FALSE(ParseImpedanceLaw("Implicit", &law));
  EXPECT_STREQ(ToString(ImpedanceLaw::kExplicit), "explicit");
}

}  // namespace
}  // namespace bigrasp::physics
