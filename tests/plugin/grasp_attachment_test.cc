// The embedding API's attachment on a world the test owns, as a user would: attach/detach leaves
// the world as it was, tick callbacks are chained, a user-built btMultiBody works, and the
// problem from the world equals the scene builder's. The controller's holds are in
// grasp_controller_test.cc.

#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/kinematics.h"
#include "bigrasp/physics/urdf_loader.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/grasp_attachment.h"
#include "bigrasp/plugin/grasp_controller.h"
#include "bigrasp/plugin/hand_description.h"
#include "bigrasp/plugin/internal/tick_callbacks.h"
#include "bigrasp/plugin/scenario.h"
#include "rugby_in_user_world.h"

namespace bigrasp::plugin {
namespace {

using internal::InternalPostTickCallback;
using internal::InternalPreTickCallback;
using test::kSource;
using test::RugbyInUserWorld;
using test::RugbySpec;
using test::UserWorld;

/// What a user's own tick callbacks record. They find it through the world user info, as
/// Bullet users do; a call that sees another user info is counted, not dereferenced.
struct UserData {
  int pre_ticks = 0;
  int post_ticks = 0;
};
UserData* g_user_data = nullptr;
int g_wrong_info = 0;
void UserPreTick(btDynamicsWorld* world, btScalar) {
  if (world->getWorldUserInfo() != g_user_data) {
    ++g_wrong_info;
    return;
  }
  ++static_cast<UserData*>(world->getWorldUserInfo())->pre_ticks;
}
void UserPostTick(btDynamicsWorld* world, btScalar) {
  if (world->getWorldUserInfo() != g_user_data) {
    ++g_wrong_info;
    return;
  }
  ++static_cast<UserData*>(world->getWorldUserInfo())->post_ticks;
}

struct WorldCounts {
  int collision_objects, multibodies, multibody_constraints, constraints, rigid_bodies;
  btInternalTickCallback pre, post;
  void* user_info;
  explicit WorldCounts(const btMultiBodyDynamicsWorld& w)
      : collision_objects(w.getNumCollisionObjects()),
        multibodies(w.getNumMultibodies()),
        multibody_constraints(w.getNumMultiBodyConstraints()),
        constraints(w.getNumConstraints()),
        rigid_bodies(w.getNonStaticRigidBodies().size()),
        pre(InternalPreTickCallback(w)),
        post(InternalPostTickCallback(w)),
        user_info(w.getWorldUserInfo()) {}
};

void ExpectSameWorld(const WorldCounts& a, const WorldCounts& b) {
  EXPECT_EQ(a.collision_objects, b.collision_objects);
  EXPECT_EQ(a.multibodies, b.multibodies);
  EXPECT_EQ(a.multibody_constraints, b.multibody_constraints);
  EXPECT_EQ(a.constraints, b.constraints);
  EXPECT_EQ(a.rigid_bodies, b.rigid_bodies);
  EXPECT_EQ(a.pre, b.pre);
  EXPECT_EQ(a.post, b.post);
  EXPECT_EQ(a.user_info, b.user_info);
}

TEST(GraspAttachmentTest, AttachDetachLeavesTheWorldAsItWasAndChainsCallbacks) {
  RugbyInUserWorld scene;
  UserData data;
  g_user_data = &data;
  g_wrong_info = 0;
  scene.w.world.setInternalTickCallback(&UserPreTick, &data, true);
  scene.w.world.setInternalTickCallback(&UserPostTick, &data, false);
  const WorldCounts before(scene.w.world);
  {
    GraspAttachment attachment(scene.w.world);
    scene.Attach(&attachment);
    ASSERT_EQ(attachment.num_hands(), 2);
    // Two hands: 2 multibodies and their link colliders and limits are in the world now.
    EXPECT_EQ(scene.w.world.getNumMultibodies(), before.multibodies + 2);
    GraspController controller(attachment);
    const EnableResult enabled = controller.Enable();
    ASSERT_TRUE(enabled.ok()) << enabled.message;
    EXPECT_TRUE(enabled.warnings.empty());
    EXPECT_EQ(scene.w.world.getWorldUserInfo(), &data);  // never replaced
    EXPECT_NE(InternalPreTickCallback(scene.w.world), &UserPreTick);
    // Fixed 1 ms internal steps inside 1/60 s frames: every internal step runs both callbacks.
    const int frames = 6;
    int internal_steps = 0;
    for (int f = 0; f < frames; ++f)
      internal_steps += scene.w.world.stepSimulation(1.0 / 60.0, 20, 1e-3);
    EXPECT_GT(internal_steps, 0);
    EXPECT_EQ(data.pre_ticks, internal_steps);
    EXPECT_EQ(data.post_ticks, internal_steps);
    EXPECT_EQ(g_wrong_info, 0);
    EXPECT_EQ(controller.metrics().steps, internal_steps);
    EXPECT_EQ(controller.metrics().state, ControllerState::kRunning);
    // Detaching under an enabled controller is refused: its callbacks would dangle.
    EXPECT_THROW(attachment.Detach(), std::logic_error);
    controller.Disable();
    attachment.Detach();
    ExpectSameWorld(before, WorldCounts(scene.w.world));
  }
  ExpectSameWorld(before, WorldCounts(scene.w.world));
  // The user's callbacks are back and still run, bigrasp's are gone.
  const int pre_ticks = data.pre_ticks;
  scene.w.Step(3);
  EXPECT_EQ(data.pre_ticks, pre_ticks + 3);
  EXPECT_EQ(data.post_ticks, pre_ticks + 3);
  EXPECT_EQ(g_wrong_info, 0);
}

TEST(GraspAttachmentTest, DestructorsRestoreTheWorld) {
  RugbyInUserWorld scene;
  const WorldCounts before(scene.w.world);  // no user callbacks: null pointers must come back
  {
    GraspAttachment attachment(scene.w.world);
    scene.Attach(&attachment);
    GraspController controller(attachment);
    ASSERT_TRUE(controller.Enable().ok());
    scene.w.Step(5);
  }  // controller then attachment destroyed, in that order
  ExpectSameWorld(before, WorldCounts(scene.w.world));
  EXPECT_EQ(before.pre, nullptr);
}

TEST(GraspAttachmentTest, OneControllerPerWorld) {
  RugbyInUserWorld scene;
  GraspAttachment attachment(scene.w.world);
  scene.Attach(&attachment);
  GraspController first(attachment);
  GraspController second(attachment);
  ASSERT_TRUE(first.Enable().ok());
  EXPECT_EQ(first.Enable().status, EnableResult::Status::kAlreadyEnabled);
  EXPECT_EQ(second.Enable().status, EnableResult::Status::kWorldBusy);
  first.Disable();
  second.Disable();
  attachment.Detach();
}

TEST(GraspAttachmentTest, BadInputIsAStatusNamingTheField) {
  UserWorld w;
  GraspAttachment attachment(w.world);
  const AttachResult missing = attachment.AddUrdfHand("right", kSource + "/no/such.urdf");
  EXPECT_EQ(missing.status, AttachStatus::kLoadFailed);
  EXPECT_NE(missing.message.find("no/such.urdf"), std::string::npos) << missing.message;
  UrdfHandOptions with_setup;
  with_setup.setup = physics::GraspSetup();
  const AttachResult no_object =
      attachment.AddUrdfHand("right", kSource + "/assets/hands/right_hand.urdf", with_setup);
  EXPECT_EQ(no_object.status, AttachStatus::kInvalidInput);
  EXPECT_EQ(attachment.CurrentProblem().status, ProblemStatus::kNotReady);
  EXPECT_EQ(w.world.getNumMultibodies(), 0);  // nothing added on failure
}

/// Compares the problem from the world with the scene builder's, contact by contact.
void ExpectSameProblem(const gfo::GraspProblem& a, const gfo::GraspProblem& b, double tol) {
  EXPECT_EQ(a.mu, b.mu);
  EXPECT_LE((a.p_WRef - b.p_WRef).norm(), tol);
  EXPECT_LE((a.w_e - b.w_e).norm(), tol);
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (size_t i = 0; i < a.contacts.size(); ++i) {
    SCOPED_TRACE("contact " + std::to_string(i));
    const gfo::Contact& ca = a.contacts[i];
    const gfo::Contact& cb = b.contacts[i];
    EXPECT_EQ(ca.hand, cb.hand);
    EXPECT_EQ(ca.finger, cb.finger);
    EXPECT_EQ(ca.link, cb.link);
    EXPECT_EQ(ca.joints, cb.joints);
    EXPECT_LE((ca.p_WC - cb.p_WC).norm(), tol);
    EXPECT_LE((ca.nhat_W - cb.nhat_W).norm(), tol);
    ASSERT_EQ(ca.J_WC.cols(), cb.J_WC.cols());
    EXPECT_LE((ca.J_WC - cb.J_WC).norm(), tol);
    EXPECT_EQ(ca.tau_max, cb.tau_max);
  }
}

TEST(GraspAttachmentTest, ProblemFromTheWorldEqualsTheSceneBuilders) {
  const physics::SceneSpec spec = RugbySpec();
  const std::unique_ptr<physics::GraspScene> scene = physics::BuildGraspScene(spec);
  const gfo::GraspProblem expected = physics::ToGraspProblem(*scene);
  ASSERT_EQ(expected.contacts.size(), 8u);

  RugbyInUserWorld user;
  GraspAttachment attachment(user.w.world);
  ASSERT_TRUE(attachment.SetObject(*user.object.body, user.object.model).ok());
  for (int h = 0; h < scene->num_hands(); ++h) {
    UrdfHandOptions options;
    options.load.X_WR = spec.hands[h].X_WR;
    options.joint_positions = scene->hand(h).JointPositionMap();  // the same configuration
    ASSERT_TRUE(attachment.AddUrdfHand(spec.hands[h].name, spec.hands[h].urdf_path, options).ok());
  }
  const WorldProblem from_world = attachment.CurrentProblem();
  ASSERT_TRUE(from_world.ok()) << from_world.message;
  // Same URDFs, same joint values, same FCL query and Jacobian code: the only difference is the
  // object pose's round trip through the Bullet body frame (X_WO X_OB, then back), a few ulps
  // of the 0.1 m lengths; 1e-12 m leaves three orders of magnitude of margin.
  ExpectSameProblem(from_world.problem, expected, 1e-12);
  EXPECT_EQ(from_world.problem.mu, spec.mu);  // 1 (hand links) x mu (object), exactly

  // The same solve: the exact solver is deterministic on equal input up to those ulps, and
  // its answers agree to its tolerance (1e-9 relative gap) on the objective.
  const WorldSolve solved = attachment.Solve();
  ASSERT_TRUE(solved.ok()) << solved.problem.message;
  const gfo::GraspSolution reference = gfo::Solve(expected);
  EXPECT_NEAR(solved.solution->objective, reference.objective, 1e-7 * reference.objective);
  attachment.Detach();
}

TEST(GraspAttachmentTest, UserBuiltMultibodyGivesTheUrdfPathsProblem) {
  // The user owns the hands: loaded here, added to the world by the "user", and handed to the
  // attachment as bare btMultiBody objects with a description. Their Jacobians then come from
  // Bullet's own constraint Jacobian, not from bigrasp's kinematics.
  const physics::SceneSpec spec = RugbySpec();
  const std::unique_ptr<physics::GraspScene> scene = physics::BuildGraspScene(spec);
  const gfo::GraspProblem expected = physics::ToGraspProblem(*scene);

  RugbyInUserWorld user;
  std::vector<std::unique_ptr<physics::ArticulatedBody>> user_hands;
  for (int h = 0; h < scene->num_hands(); ++h) {
    physics::UrdfLoadOptions load;
    load.X_WR = spec.hands[h].X_WR;
    user_hands.push_back(physics::LoadUrdf(spec.hands[h].urdf_path, load));
    user_hands.back()->SetJointPositions(scene->hand(h).JointPositionMap());
    user_hands.back()->AddToWorld(user.w.world);
  }
  const WorldCounts before(user.w.world);
  {
    GraspAttachment attachment(user.w.world);
    ASSERT_TRUE(attachment.SetObject(*user.object.body, user.object.model).ok());
    for (int h = 0; h < scene->num_hands(); ++h) {
      const HandDescription d = DescribeHand(*user_hands[h], spec.hands[h].name);
      const AttachResult r = attachment.AddHand(user_hands[h]->multibody(), d);
      ASSERT_TRUE(r.ok()) << r.message;
      EXPECT_EQ(attachment.urdf_hand(h), nullptr);
    }
    const WorldProblem from_world = attachment.CurrentProblem();
    ASSERT_TRUE(from_world.ok()) << from_world.message;
    // Two independent Jacobian computations (Bullet's spatial recursion vs bigrasp's axis
    // cross products) of 0.1 m arms: they agree to rounding, ~1e-16 x a few link steps; the
    // sphere centre (Bullet's localPosToWorld vs X_WL p_LS) likewise. 1e-12 m is far above.
    ExpectSameProblem(from_world.problem, expected, 1e-12);

    // The controller drives the user's bodies too, and holds by the validator's thresholds, in
    // a game loop of 1/60 s frames (1 ms sub-steps).
    GraspController controller(attachment);
    ASSERT_TRUE(controller.Enable().ok());
    int steps = 0;
    while (steps < 1200) steps += user.w.world.stepSimulation(1.0 / 60.0, 20, 1e-3);
    const GraspMetrics& m = controller.metrics();
    const physics::HoldThresholds limits;
    EXPECT_EQ(m.state, ControllerState::kRunning) << m.message;
    EXPECT_EQ(m.steps, steps);
    EXPECT_LE(m.max_translation_mm, limits.max_translation_mm);
    EXPECT_LE(m.max_rotation_deg, limits.max_rotation_deg);
    EXPECT_EQ(m.contacts_lost, 0);
    EXPECT_EQ(m.friction_violation_steps, 0);
    EXPECT_EQ(m.saturation_steps, 0);
  }
  // The user's bodies are still in the world, untouched in number; nothing of bigrasp's is.
  ExpectSameWorld(before, WorldCounts(user.w.world));
  for (auto& hand : user_hands) hand->RemoveFromWorld();
}

/// A planar two-link finger built with Bullet's API: revolute joints about world z at the base
/// origin and at (l1, 0, 0) along the first link, a sphere of radius r at the end of the second.
struct PlanarFinger {
  static constexpr double l1 = 0.06, l2 = 0.04, r = 0.01;
  std::unique_ptr<btMultiBody> body;
  std::unique_ptr<btSphereShape> tip_shape;
  std::unique_ptr<btMultiBodyLinkCollider> tip_collider;

  PlanarFinger(double q1, double q2) {
    body = std::make_unique<btMultiBody>(2, 0.0, btVector3(0, 0, 0), /*fixedBase=*/true,
                                         /*canSleep=*/false);
    body->setBaseWorldTransform(btTransform::getIdentity());
    const btVector3 inertia(1e-5, 1e-5, 1e-5);
    // Link frames are CoM frames; each link's CoM sits at its middle. The tip link's CoM is at
    // the sphere centre so that the sphere is the link frame's origin.
    body->setupRevolute(0, 0.05, inertia, -1, btQuaternion::getIdentity(), btVector3(0, 0, 1),
                        btVector3(0, 0, 0), btVector3(l1 / 2, 0, 0), true);
    body->setupRevolute(1, 0.03, inertia, 0, btQuaternion::getIdentity(), btVector3(0, 0, 1),
                        btVector3(l1 / 2, 0, 0), btVector3(l2, 0, 0), true);
    body->finalizeMultiDof();
    body->setJointPos(0, q1);
    body->setJointPos(1, q2);
    btAlignedObjectArray<btQuaternion> scratch_q;
    btAlignedObjectArray<btVector3> scratch_v;
    body->forwardKinematics(scratch_q, scratch_v);
    tip_shape = std::make_unique<btSphereShape>(r);
    tip_collider = std::make_unique<btMultiBodyLinkCollider>(body.get(), 1);
    tip_collider->setCollisionShape(tip_shape.get());
    tip_collider->setFriction(1.0);  // Bullet's default is 0.5
    body->getLink(1).m_collider = tip_collider.get();
    body->updateCollisionObjectWorldTransforms(scratch_q, scratch_v);
  }
};

TEST(GraspAttachmentTest, HandBuiltWithBulletsApiHasTheAnalyticJacobian) {
  const double q1 = 0.3, q2 = 0.5;
  PlanarFinger finger(q1, q2);
  const double l1 = PlanarFinger::l1, l2 = PlanarFinger::l2, r = PlanarFinger::r;
  const Eigen::Vector3d o2(l1 * std::cos(q1), l1 * std::sin(q1), 0);
  const Eigen::Vector3d c_W = o2 + l2 * Eigen::Vector3d(std::cos(q1 + q2), std::sin(q1 + q2), 0);
  // A ball of radius R touching the tip sphere along the direction u (in the plane).
  const double R = 0.05;
  const Eigen::Vector3d u = Eigen::Vector3d(1, 2, 0).normalized();
  physics::ObjectModel ball = physics::ObjectModel::Ellipsoid(Eigen::Vector3d::Constant(R), 0.1);
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.translation() = c_W + (r + R) * u;
  std::unique_ptr<btRigidBody> body = ball.MakeRigidBody(X_WO, 0.5);

  UserWorld w;
  GraspAttachment attachment(w.world);
  HandDescription d;
  d.name = "planar";
  FingertipDescription tip;
  tip.finger = "tip";
  tip.link = 1;
  tip.radius_m = r;
  tip.dofs = {0, 1};
  d.fingertips.push_back(tip);
  d.tau_max = Eigen::Vector2d(1.0, 0.5);
  ASSERT_TRUE(attachment.AddHand(*finger.body, d).ok());
  ASSERT_TRUE(attachment.SetObject(*body, ball).ok());
  const WorldProblem p = attachment.CurrentProblem();
  ASSERT_TRUE(p.ok()) << p.message;
  ASSERT_EQ(p.problem.contacts.size(), 1u);
  const gfo::Contact& c = p.problem.contacts[0];
  // The contact point is the ball's point nearest the tip centre: c + r u; the inward normal is
  // u; the columns are z x (p - o_j). Exact up to rounding of 0.1 m quantities (1e-12 m).
  const Eigen::Vector3d p_WC = c_W + r * u;
  EXPECT_LE((c.p_WC - p_WC).norm(), 1e-12);
  EXPECT_LE((c.nhat_W - u).norm(), 1e-12);
  Eigen::Matrix<double, 3, 2> J;
  J.col(0) = Eigen::Vector3d::UnitZ().cross(p_WC);
  J.col(1) = Eigen::Vector3d::UnitZ().cross(p_WC - o2);
  EXPECT_LE((c.J_WC - J).norm(), 1e-12) << c.J_WC;
  EXPECT_EQ(c.tau_max, Eigen::Vector2d(1.0, 0.5));
  EXPECT_EQ(p.problem.mu, 0.5);  // the link's friction 1 x the ball's 0.5
  // Invalid descriptions name the field.
  HandDescription bad = d;
  bad.name = "bad";
  bad.fingertips[0].dofs = {0, 2};
  const AttachResult r_bad = attachment.AddHand(*finger.body, bad);
  EXPECT_EQ(r_bad.status, AttachStatus::kInvalidInput);
  EXPECT_NE(r_bad.message.find("fingertips[0].dofs[1]"), std::string::npos) << r_bad.message;
  attachment.Detach();
}

}  // namespace
}  // namespace bigrasp::plugin
