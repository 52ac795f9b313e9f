// ContactMeasurement against statics: a box resting on a multibody "table" link, with and
// without a horizontal push it can hold by friction. The force the table applies to the box is
// then known exactly: minus the box's load.

#include "bigrasp/physics/contact_measurement.h"

#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "bigrasp/physics/simulation_world.h"

namespace bigrasp::physics {
namespace {

constexpr double kMass = 0.2;     // box (kg)
constexpr double kHalf = 0.05;    // box half-extent (m)
constexpr double kMargin = 1e-3;  // both shapes' Bullet margin (m)
constexpr double kMu = 0.5;       // Bullet multiplies the two bodies' 0.5 x 1.0
constexpr double kDt = 1e-3;      // (s)
constexpr double kG = 9.81;       // (m/s^2)

/// A fixed-base, base-only multibody whose base collider is a box, added to the world.
struct Table {
  btMultiBodyDynamicsWorld& world;
  std::unique_ptr<btMultiBody> body;
  std::unique_ptr<btBoxShape> shape;
  std::unique_ptr<btMultiBodyLinkCollider> collider;

  Table(btMultiBodyDynamicsWorld& w, const btVector3& half, const btVector3& centre) : world(w) {
    body = std::make_unique<btMultiBody>(0, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true,
                                         /*canSleep=*/false);
    btTransform X(btQuaternion::getIdentity(), centre);
    body->setBaseWorldTransform(X);
    body->finalizeMultiDof();
    shape = std::make_unique<btBoxShape>(half);
    shape->setMargin(kMargin);
    collider = std::make_unique<btMultiBodyLinkCollider>(body.get(), -1);
    collider->setCollisionShape(shape.get());
    collider->setWorldTransform(X);
    collider->setFriction(1.0);
    body->setBaseCollider(collider.get());
    world.addCollisionObject(collider.get(), btBroadphaseProxy::StaticFilter,
                             btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
    world.addMultiBody(body.get());
  }
  ~Table() {
    world.removeCollisionObject(collider.get());
    world.removeMultiBody(body.get());
  }
};

/// The box resting on the table top (z = 0), and a second "finger" table off to the side that
/// touches the box only when `touch_side` is set.
struct Scene {
  SimulationWorld sim;
  Table table{sim.world(), btVector3(0.5, 0.5, 0.05), btVector3(0, 0, -0.05)};
  Table side;
  std::unique_ptr<btBoxShape> box_shape;
  std::unique_ptr<btRigidBody> box;

  explicit Scene(bool touch_side)
      : side(sim.world(), btVector3(0.05, 0.05, 0.05),
             btVector3(touch_side ? -(2 * kHalf) : -1.0, 0, kHalf)) {
    box_shape = std::make_unique<btBoxShape>(btVector3(kHalf, kHalf, kHalf));
    box_shape->setMargin(kMargin);
    btVector3 inertia;
    box_shape->calculateLocalInertia(kMass, inertia);
    btRigidBody::btRigidBodyConstructionInfo info(kMass, nullptr, box_shape.get(), inertia);
    info.m_startWorldTransform.setOrigin(btVector3(0, 0, kHalf));
    info.m_friction = kMu;
    box = std::make_unique<btRigidBody>(info);
    box->setActivationState(DISABLE_DEACTIVATION);
    sim.world().addRigidBody(box.get());
  }
  ~Scene() { sim.world().removeRigidBody(box.get()); }

  ContactMeasurement Meter() const { return ContactMeasurement(*box, {{table.body.get(), -1}}); }
};

TEST(ContactMeasurementTest, RestingBoxFeelsItsWeight) {
  Scene scene(false);
  const ContactMeasurement meter = scene.Meter();
  StepContacts step;
  for (int i = 0; i < 500; ++i) {
    scene.sim.Step();
    step = meter.Measure(*scene.sim.world().getDispatcher(), kMu, kDt);
  }
  ASSERT_EQ(step.contacts.size(), 1u);
  const MeasuredContact& c = step.contacts[0];
  EXPECT_TRUE(c.present);
  EXPECT_EQ(c.num_points, 4);  // a face on a face: Bullet keeps the four corners
  EXPECT_FALSE(step.untracked_contact);
  EXPECT_DOUBLE_EQ(c.combined_friction, kMu * 1.0);
  // At rest the table pushes up with the box's weight. 100 solver iterations on the four points
  // of one body converge to rounding (measured: 6e-16 N); 1e-9 N (5e-10 of the 1.96 N weight)
  // leaves six orders of magnitude for another Bullet build's operation order.
  std::printf("resting: force error %.3g N, utilisation %.3g, p_B_mean.z %.12f m\n",
              (c.force_W - Eigen::Vector3d(0, 0, kMass * kG)).norm(), c.utilization,
              c.p_B_mean.z());
  EXPECT_NEAR(c.force_W.x(), 0.0, 1e-9);
  EXPECT_NEAR(c.force_W.y(), 0.0, 1e-9);
  EXPECT_NEAR(c.force_W.z(), kMass * kG, 1e-9);
  EXPECT_NEAR(c.normal_impulse_Ns, kMass * kG * kDt, 1e-9 * kDt);
  // No tangential load: no friction used (measured 9e-16, rounding).
  EXPECT_LT(c.utilization, 1e-9);
  // The mean contact point is the middle of the box's bottom face, in the box's frame. A
  // btBoxShape keeps its outer size under its margin, so the corners lie on the true face up to
  // the resting penetration (measured < 1e-9 m); 1e-6 m bounds both.
  EXPECT_NEAR(c.p_B_mean.x(), 0.0, 1e-6);
  EXPECT_NEAR(c.p_B_mean.y(), 0.0, 1e-6);
  EXPECT_NEAR(c.p_B_mean.z(), -kHalf, 1e-6);
}

TEST(ContactMeasurementTest, FrictionHoldsAPushAndUsesItsShareOfTheCone) {
  Scene scene(false);
  const ContactMeasurement meter = scene.Meter();
  const double push = 0.25 * kMu * kMass * kG;  // a quarter of what friction can hold
  StepContacts step;
  for (int i = 0; i < 500; ++i) {
    scene.box->applyCentralForce(btVector3(push, 0, 0));
    scene.sim.Step();
    step = meter.Measure(*scene.sim.world().getDispatcher(), kMu, kDt);
  }
  const MeasuredContact& c = step.contacts[0];
  // Static: the table's force is minus the load (weight + push), to the solver's convergence
  // (measured 2e-14 N; 1e-9 N as above).
  std::printf("pushed: force error %.3g N, worst corner utilisation %.4f\n",
              (c.force_W - Eigen::Vector3d(-push, 0, kMass * kG)).norm(), c.utilization);
  EXPECT_NEAR(c.force_W.x(), -push, 1e-9);
  EXPECT_NEAR(c.force_W.y(), 0.0, 1e-9);
  EXPECT_NEAR(c.force_W.z(), kMass * kG, 1e-9);
  // The four corners share the load, not necessarily equally (the push tips the normal load
  // towards the leading edge): the total uses exactly a quarter of the cone, the worst corner at
  // least that, and well inside it (the box does not slide).
  // (1e-9: the force tolerance above relative to the 0.49 N push.)
  EXPECT_NEAR(std::hypot(c.force_W.x(), c.force_W.y()) / (kMu * c.force_W.z()), 0.25, 1e-9);
  EXPECT_GE(c.utilization, 0.25 - 1e-9);
  EXPECT_LT(c.utilization, 1.0);
  // Utilisation scales as 1 / mu.
  const StepContacts half_mu = meter.Measure(*scene.sim.world().getDispatcher(), kMu / 2, kDt);
  EXPECT_DOUBLE_EQ(half_mu.contacts[0].utilization, 2.0 * c.utilization);
  const StepContacts no_mu = meter.Measure(*scene.sim.world().getDispatcher(), 0.0, kDt);
  EXPECT_TRUE(std::isinf(no_mu.contacts[0].utilization));
}

TEST(ContactMeasurementTest, AnUntrackedColliderIsReportedAndALiftedBoxIsAbsent) {
  Scene scene(true);  // the side block touches the box's -x face
  const ContactMeasurement meter = scene.Meter();
  StepContacts step;
  bool untracked = false;
  for (int i = 0; i < 50; ++i) {
    scene.box->applyCentralForce(btVector3(-0.5, 0, 0));  // press the box against the side block
    scene.sim.Step();
    step = meter.Measure(*scene.sim.world().getDispatcher(), kMu, kDt);
    untracked = untracked || step.untracked_contact;
  }
  EXPECT_TRUE(untracked);
  EXPECT_TRUE(step.contacts[0].present);
  // Lift the box 5 mm clear of the table and hold it there (no gravity on it, no velocity).
  btTransform X = scene.box->getWorldTransform();
  X.setOrigin(X.getOrigin() + btVector3(0.01, 0, 0.005));
  scene.box->setWorldTransform(X);
  scene.box->setLinearVelocity(btVector3(0, 0, 0));
  scene.box->setGravity(btVector3(0, 0, 0));
  scene.sim.Step();
  step = meter.Measure(*scene.sim.world().getDispatcher(), kMu, kDt);
  // 5 mm > the 1 mm tolerance: a manifold may linger (Bullet's breaking threshold), but no point
  // is within tolerance and none carries force.
  EXPECT_FALSE(step.contacts[0].present);
  EXPECT_EQ(step.contacts[0].force_W, Eigen::Vector3d::Zero());
  EXPECT_EQ(step.contacts[0].utilization, 0.0);
}

TEST(ContactMeasurementTest, BadInputThrowsNamingTheField) {
  Scene scene(false);
  EXPECT_THROW(ContactMeasurement(*scene.box, {{nullptr, 0}}), std::invalid_argument);
  EXPECT_THROW(
      ContactMeasurement(*scene.box, {{scene.table.body.get(), -1}, {scene.table.body.get(), -1}}),
      std::invalid_argument);
  ContactMeasurementOptions bad;
  bad.contact_distance_tolerance_m = -1.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("contact_distance_tolerance_m"), std::string::npos);
  const ContactMeasurement meter = scene.Meter();
  btDispatcher& dispatcher = *scene.sim.world().getDispatcher();
  EXPECT_THROW(meter.Measure(dispatcher, -0.1, kDt), std::invalid_argument);
  EXPECT_THROW(meter.Measure(dispatcher, kMu, 0.0), std::invalid_argument);
  EXPECT_THROW(meter.Measure(dispatcher, std::nan(""), kDt), std::invalid_argument);
}

}  // namespace
}  // namespace bigrasp::physics
