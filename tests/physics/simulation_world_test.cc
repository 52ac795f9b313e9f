#include "bigrasp/physics/simulation_world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "bigrasp/physics/urdf_loader.h"
#include "multibody_test_urdfs.h"

namespace bigrasp::physics {
namespace {

using testing::TestTree;
using testing::ToUrdf;
using testing::WriteTempFile;

TEST(SimulationWorld, OptionsValidation) {
  std::string why;
  EXPECT_TRUE(WorldOptions().IsValid(&why)) << why;
  WorldOptions o;
  o.time_step_s = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("time_step_s"), std::string::npos);
  EXPECT_THROW(SimulationWorld{o}, std::invalid_argument);
  o = WorldOptions();
  o.solver_iterations = 0;
  EXPECT_FALSE(o.IsValid(&why));
  o = WorldOptions();
  o.contact_erp = 1.5;
  EXPECT_FALSE(o.IsValid(&why));
  o = WorldOptions();
  o.gravity_W.x() = NAN;
  EXPECT_FALSE(o.IsValid(&why));
}

TEST(SimulationWorld, SolverIsConfiguredExplicitly) {
  WorldOptions o;
  o.solver_iterations = 37;
  o.contact_erp = 0.3;
  o.constraint_erp = 0.4;
  SimulationWorld world(o);
  const btContactSolverInfo& info = world.world().getSolverInfo();
  EXPECT_EQ(info.m_numIterations, 37);
  EXPECT_DOUBLE_EQ(info.m_erp2, 0.3);
  EXPECT_DOUBLE_EQ(info.m_erp, 0.4);
  EXPECT_EQ(info.m_splitImpulse, 0);
  EXPECT_TRUE(info.m_solverMode & SOLVER_USE_2_FRICTION_DIRECTIONS);
  EXPECT_FALSE(info.m_solverMode & SOLVER_DISABLE_IMPLICIT_CONE_FRICTION);
  EXPECT_FALSE(info.m_solverMode & SOLVER_RANDMIZE_ORDER);
  const btVector3 g = world.world().getGravity();
  EXPECT_EQ(g.z(), -9.81);
  o.friction_model = FrictionModel::kPyramid;
  SimulationWorld pyramid(o);
  EXPECT_TRUE(pyramid.world().getSolverInfo().m_solverMode & SOLVER_DISABLE_IMPLICIT_CONE_FRICTION);
}

// Step() is exactly one internal step of time_step_s: a free-floating body in gravity follows
// Bullet's semi-implicit Euler exactly, v_n = n g dt and z_n = z_0 + g dt^2 n (n + 1) / 2.
// Any sub-stepping or interpolation would change both (relative tolerance: rounding, 1e-12).
TEST(SimulationWorld, StepIsOneFixedStepWithExactTimeAccounting) {
  WorldOptions o;
  o.time_step_s = 2e-3;
  SimulationWorld world(o);
  UrdfLoadOptions load;
  load.fixed_base = false;
  testing::TestRobot robot;
  testing::TestLink ball;
  ball.name = "ball";
  ball.mass = 0.3;
  robot.links = {ball};
  auto body = LoadUrdf(WriteTempFile("ball.urdf", ToUrdf(robot)), load);
  body->AddToWorld(world.world());
  const int n = 250;
  world.Step(n);
  EXPECT_EQ(world.num_steps(), n);
  EXPECT_DOUBLE_EQ(world.time_s(), n * 2e-3);
  const double g = -9.81, dt = 2e-3;
  const btMultiBody& mb = body->multibody();
  EXPECT_NEAR(mb.getBaseVel().z(), n * g * dt, 1e-12 * std::abs(n * g * dt));
  const double z = g * dt * dt * n * (n + 1) / 2.0;
  EXPECT_NEAR(body->X_WR().translation().z(), z, 1e-12 * std::abs(z));
  EXPECT_EQ(mb.getBaseVel().x(), 0.0);
}

// StepSubdivided(n) is n Bullet steps of time_step_s / n with every error reduction divided by
// n and the forces applied before each: a 2 ms world stepped in two substeps is, bit for bit, a
// 1 ms world with half the per-step error reductions stepped twice as often. The scene has what
// the scaling acts on: a ball started 1 mm into a static floor (contact correction), pushed
// sideways by a force re-applied in every substep (friction). A plain Step() of the 2 ms world
// ends elsewhere, so the comparison can fail.
TEST(SimulationWorld, StepSubdividedIsShorterStepsAtTheSameCorrectionRate) {
  struct Run {
    Eigen::Vector3d p, v;
    std::int64_t steps;
    double time_s, erp2, erp, friction_erp;
  };
  auto run = [](double dt, double erp, int substeps, int steps) {
    WorldOptions o;
    o.time_step_s = dt;
    o.contact_erp = erp;
    o.constraint_erp = erp;
    SimulationWorld world(o);
    world.world().getSolverInfo().m_frictionERP = erp;
    btBoxShape floor_shape(btVector3(0.5, 0.5, 0.5));
    btRigidBody floor(0.0, nullptr, &floor_shape);
    floor.setWorldTransform(btTransform(btQuaternion::getIdentity(), btVector3(0, 0, -0.5)));
    world.world().addRigidBody(&floor);
    testing::TestRobot robot;
    testing::TestLink ball;
    ball.name = "ball";
    ball.mass = 0.3;
    ball.sphere_radius = 0.02;
    robot.links = {ball};
    UrdfLoadOptions load;
    load.fixed_base = false;
    auto body = LoadUrdf(WriteTempFile("ball_on_floor.urdf", ToUrdf(robot)), load);
    Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();
    X_WR.translation().z() = 0.02 - 1e-3;
    body->SetRootPose(X_WR);
    body->AddToWorld(world.world());
    auto push = [&] { body->multibody().addBaseForce(btVector3(0.5, 0.0, 0.0)); };
    for (int i = 0; i < steps; ++i) {
      if (substeps > 0) {
        world.StepSubdivided(substeps, push);
      } else {
        push();
        world.Step();
      }
    }
    const btContactSolverInfo& info = world.world().getSolverInfo();
    Run r{body->X_WR().translation(),
          Eigen::Vector3d(body->multibody().getBaseVel().x(), body->multibody().getBaseVel().y(),
                          body->multibody().getBaseVel().z()),
          world.num_steps(),
          world.time_s(),
          info.m_erp2,
          info.m_erp,
          info.m_frictionERP};
    body->RemoveFromWorld();
    world.world().removeRigidBody(&floor);
    return r;
  };
  const Run fine = run(1e-3, 0.2, 0, 200);        // 1 ms, Step()
  const Run subdivided = run(2e-3, 0.4, 2, 100);  // 2 ms, two substeps
  const Run coarse = run(2e-3, 0.4, 0, 100);      // 2 ms, Step()
  EXPECT_EQ(subdivided.p, fine.p);
  EXPECT_EQ(subdivided.v, fine.v);
  EXPECT_NE(coarse.p, fine.p);
  // The penetration was corrected and the push moved the ball: the contact and friction acted.
  EXPECT_NEAR(fine.p.z(), 0.02, 1e-6);
  EXPECT_GT(fine.p.x(), 1e-4);
  // One step each, the time as configured, the error reductions restored.
  EXPECT_EQ(subdivided.steps, 100);
  EXPECT_DOUBLE_EQ(subdivided.time_s, 0.2);
  EXPECT_EQ(subdivided.erp2, 0.4);
  EXPECT_EQ(subdivided.erp, 0.4);
  EXPECT_EQ(subdivided.friction_erp, 0.4);
  SimulationWorld world;
  EXPECT_THROW(world.StepSubdivided(0, {}), std::invalid_argument);
}

// Ownership, world outlives the body: the body's destructor removes everything it added.
TEST(SimulationWorld, BodyDestroyedBeforeWorldRemovesItself) {
  SimulationWorld world;
  {
    auto body = LoadUrdf(WriteTempFile("own1.urdf", ToUrdf(TestTree())));
    body->AddToWorld(world.world());
    body->AddToWorld(world.world());  // idempotent
    EXPECT_EQ(world.NumMultiBodies(), 1);
    // base, l4, b_tip have geometry; l1, l2, l3, l5 carry placeholder colliders (see Collider()).
    EXPECT_EQ(world.NumCollisionObjects(), 7);
    EXPECT_EQ(world.NumMultiBodyConstraints(), 4);
    world.Step(10);
  }
  EXPECT_EQ(world.NumMultiBodies(), 0);
  EXPECT_EQ(world.NumCollisionObjects(), 0);
  EXPECT_EQ(world.NumMultiBodyConstraints(), 0);
  world.Step(10);  // nothing dangles
}

// Ownership, body outlives the world: it is removed first, the world is destroyed, then the
// body is destroyed without touching the dead world; it can join a new world meanwhile.
TEST(SimulationWorld, BodyRemovedThenWorldDestroyedThenBody) {
  auto body = LoadUrdf(WriteTempFile("own2.urdf", ToUrdf(TestTree())));
  {
    SimulationWorld world;
    body->AddToWorld(world.world());
    world.Step(5);
    SimulationWorld other;
    EXPECT_THROW(body->AddToWorld(other.world()), std::logic_error);
    body->RemoveFromWorld();
    body->RemoveFromWorld();  // idempotent
    EXPECT_FALSE(body->in_world());
    EXPECT_EQ(world.NumCollisionObjects(), 0);
  }
  SimulationWorld second;
  body->AddToWorld(second.world());
  second.Step(5);
  body->RemoveFromWorld();
  body.reset();
  EXPECT_EQ(second.NumMultiBodies(), 0);
}

// Two runs with the same input give bit-identical states (no randomised solver order).
TEST(SimulationWorld, Deterministic) {
  auto run = [] {
    SimulationWorld world;
    auto body = LoadUrdf(WriteTempFile("det.urdf", ToUrdf(TestTree())));
    body->AddToWorld(world.world());
    body->SetJointPositions(Eigen::VectorXd::Constant(body->num_dofs(), 0.2));
    world.Step(500);
    Eigen::VectorXd out(2 * body->num_dofs());
    out << body->GetJointPositions(), body->GetJointVelocities();
    body->RemoveFromWorld();
    return out;
  };
  const Eigen::VectorXd a = run(), b = run();
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace bigrasp::physics
