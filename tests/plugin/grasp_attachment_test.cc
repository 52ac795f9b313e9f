// The embedding API on a world the test owns, as a user would: attach/detach leaves the world as
// it was, tick callbacks are chained, a user-built btMultiBody works, the problem from the world
// equals the scene builder's, and the controller holds the rugby ball (and pd_only drops it).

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

namespace bigrasp::plugin {
namespace {

using internal::InternalPostTickCallback;
using internal::InternalPreTickCallback;

const std::string kSource = BIGRASP_SOURCE_DIR;

/// A world built the way a Bullet user builds one, with the settings bigrasp's validator uses
/// for friction (two directions, implicit cone) and 100 iterations. With `exact_tips` (the
/// default) fingertip-ellipsoid pairs use bigrasp's exact contact algorithm, as the validator's
/// SimulationWorld does (physics::SphereEllipsoidCreateFunc); without, Bullet's GJK.
struct UserWorld {
  btDefaultCollisionConfiguration configuration;
  physics::SphereEllipsoidCreateFunc exact_tips{configuration.getCollisionAlgorithmCreateFunc(
      SPHERE_SHAPE_PROXYTYPE, CUSTOM_CONVEX_SHAPE_TYPE)};
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &configuration};

  explicit UserWorld(bool use_exact_tips = true) {
    if (use_exact_tips) {
      dispatcher.registerCollisionCreateFunc(SPHERE_SHAPE_PROXYTYPE, CUSTOM_CONVEX_SHAPE_TYPE,
                                             &exact_tips);
      dispatcher.registerCollisionCreateFunc(CUSTOM_CONVEX_SHAPE_TYPE, SPHERE_SHAPE_PROXYTYPE,
                                             &exact_tips);
    }
    world.setGravity(btVector3(0, 0, -9.81));
    btContactSolverInfo& info = world.getSolverInfo();
    info.m_numIterations = 100;
    info.m_solverMode = SOLVER_USE_WARMSTARTING | SOLVER_SIMD | SOLVER_USE_2_FRICTION_DIRECTIONS |
                        SOLVER_DISABLE_VELOCITY_DEPENDENT_FRICTION_DIRECTION;
  }
  /// One internal step of 1 ms.
  void Step(int n = 1) {
    for (int i = 0; i < n; ++i) world.stepSimulation(1e-3, 0, 1e-3);
  }
};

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

/// The rugby_symmetric scenario's spec (hands, poses, set-up), parsed by the scenario loader.
physics::SceneSpec RugbySpec() {
  return LoadScenario(kSource + "/configs/rugby_symmetric.yaml").scene;
}

/// The validator's own hold of rugby_symmetric (physics::Validate, default options): the
/// reference the embedding controller is compared with.
const physics::ValidationReport& ValidatorReport() {
  static const physics::ValidationReport report = [] {
    const Scenario scenario = LoadScenario(kSource + "/configs/rugby_symmetric.yaml");
    const std::unique_ptr<physics::GraspScene> scene = physics::BuildGraspScene(scenario.scene);
    const physics::HoldScene hold = physics::MakeHoldScene(*scene);
    return physics::Validate(hold, physics::ValidatorOptions());
  }();
  return report;
}

/// The rugby ball as a user's body, with friction mu (the hands carry 1, Bullet multiplies).
struct UserObject {
  physics::ObjectModel model;
  std::unique_ptr<btRigidBody> body;
  UserObject(const physics::ObjectSpec& spec, double mu)
      : model(physics::ObjectModel::Ellipsoid(spec.semi_axes_m, spec.mass_kg)),
        body(model.MakeRigidBody(spec.X_WO, mu)) {}
};

/// Attaches both hands of `spec` through AddUrdfHand, set up by the scenario's grasp set-up.
void AttachRugbyHands(const physics::SceneSpec& spec, GraspAttachment* attachment) {
  for (const physics::HandSpec& hand : spec.hands) {
    UrdfHandOptions options;
    options.load.X_WR = hand.X_WR;
    options.load.package_paths = hand.package_paths;
    options.setup = hand.setup;
    const AttachResult r = attachment->AddUrdfHand(hand.name, hand.urdf_path, options);
    ASSERT_TRUE(r.ok()) << r.message;
  }
}

TEST(GraspAttachmentTest, AttachDetachLeavesTheWorldAsItWasAndChainsCallbacks) {
  UserWorld w;
  const physics::SceneSpec spec = RugbySpec();
  UserObject object(spec.object, spec.mu);
  w.world.addRigidBody(object.body.get());
  UserData data;
  g_user_data = &data;
  g_wrong_info = 0;
  w.world.setInternalTickCallback(&UserPreTick, &data, true);
  w.world.setInternalTickCallback(&UserPostTick, &data, false);
  const WorldCounts before(w.world);
  {
    GraspAttachment attachment(w.world);
    ASSERT_TRUE(attachment.SetObject(*object.body, object.model).ok());
    AttachRugbyHands(spec, &attachment);
    ASSERT_EQ(attachment.num_hands(), 2);
    // Two hands: 2 multibodies and their link colliders and limits are in the world now.
    EXPECT_EQ(w.world.getNumMultibodies(), before.multibodies + 2);
    GraspController controller(attachment);
    const EnableResult enabled = controller.Enable();
    ASSERT_TRUE(enabled.ok()) << enabled.message;
    EXPECT_TRUE(enabled.warnings.empty());
    EXPECT_EQ(w.world.getWorldUserInfo(), &data);  // never replaced
    EXPECT_NE(InternalPreTickCallback(w.world), &UserPreTick);
    // Fixed 1 ms internal steps inside 1/60 s frames: every internal step runs both callbacks.
    const int frames = 6;
    int internal_steps = 0;
    for (int f = 0; f < frames; ++f) internal_steps += w.world.stepSimulation(1.0 / 60.0, 20, 1e-3);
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
    ExpectSameWorld(before, WorldCounts(w.world));
  }
  ExpectSameWorld(before, WorldCounts(w.world));
  // The user's callbacks are back and still run, bigrasp's are gone.
  const int pre_ticks = data.pre_ticks;
  w.Step(3);
  EXPECT_EQ(data.pre_ticks, pre_ticks + 3);
  EXPECT_EQ(data.post_ticks, pre_ticks + 3);
  EXPECT_EQ(g_wrong_info, 0);
  w.world.removeRigidBody(object.body.get());
}

TEST(GraspAttachmentTest, DestructorsRestoreTheWorld) {
  UserWorld w;
  const physics::SceneSpec spec = RugbySpec();
  UserObject object(spec.object, spec.mu);
  w.world.addRigidBody(object.body.get());
  const WorldCounts before(w.world);  // no user callbacks: null pointers must come back
  {
    GraspAttachment attachment(w.world);
    ASSERT_TRUE(attachment.SetObject(*object.body, object.model).ok());
    AttachRugbyHands(spec, &attachment);
    GraspController controller(attachment);
    ASSERT_TRUE(controller.Enable().ok());
    w.Step(5);
  }  // controller then attachment destroyed, in that order
  ExpectSameWorld(before, WorldCounts(w.world));
  EXPECT_EQ(before.pre, nullptr);
  w.world.removeRigidBody(object.body.get());
}

TEST(GraspAttachmentTest, OneControllerPerWorld) {
  UserWorld w;
  const physics::SceneSpec spec = RugbySpec();
  UserObject object(spec.object, spec.mu);
  w.world.addRigidBody(object.body.get());
  GraspAttachment attachment(w.world);
  ASSERT_TRUE(attachment.SetObject(*object.body, object.model).ok());
  AttachRugbyHands(spec, &attachment);
  GraspController first(attachment);
  GraspController second(attachment);
  ASSERT_TRUE(first.Enable().ok());
  EXPECT_EQ(first.Enable().status, EnableResult::Status::kAlreadyEnabled);
  EXPECT_EQ(second.Enable().status, EnableResult::Status::kWorldBusy);
  first.Disable();
  second.Disable();
  attachment.Detach();
  w.world.removeRigidBody(object.body.get());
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

  UserWorld w;
  UserObject object(spec.object, spec.mu);
  w.world.addRigidBody(object.body.get());
  GraspAttachment attachment(w.world);
  ASSERT_TRUE(attachment.SetObject(*object.body, object.model).ok());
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
  w.world.removeRigidBody(object.body.get());
}

TEST(GraspAttachmentTest, UserBuiltMultibodyGivesTheUrdfPathsProblem) {
  // The user owns the hands: loaded here, added to the world by the "user", and handed to the
  // attachment as bare btMultiBody objects with a description. Their Jacobians then come from
  // Bullet's own constraint Jacobian, not from bigrasp's kinematics.
  const physics::SceneSpec spec = RugbySpec();
  const std::unique_ptr<physics::GraspScene> scene = physics::BuildGraspScene(spec);
  const gfo::GraspProblem expected = physics::ToGraspProblem(*scene);

  UserWorld w;
  UserObject object(spec.object, spec.mu);
  w.world.addRigidBody(object.body.get());
  std::vector<std::unique_ptr<physics::ArticulatedBody>> user_hands;
  for (int h = 0; h < scene->num_hands(); ++h) {
    physics::UrdfLoadOptions load;
    load.X_WR = spec.hands[h].X_WR;
    user_hands.push_back(physics::LoadUrdf(spec.hands[h].urdf_path, load));
    user_hands.back()->SetJointPositions(scene->hand(h).JointPositionMap());
    user_hands.back()->AddToWorld(w.world);
  }
  const WorldCounts before(w.world);
  {
    GraspAttachment attachment(w.world);
    ASSERT_TRUE(attachment.SetObject(*object.body, object.model).ok());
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
    while (steps < 1200) steps += w.world.stepSimulation(1.0 / 60.0, 20, 1e-3);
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
  ExpectSameWorld(before, WorldCounts(w.world));
  for (auto& hand : user_hands) hand->RemoveFromWorld();
  w.world.removeRigidBody(object.body.get());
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

struct HoldOutcome {
  GraspMetrics metrics;
  EnableResult enable;
};

/// How the user's loop steps the world; every internal step is 1 ms either way.
enum class Stepping {
  kSingle,  ///< stepSimulation(1e-3, 0, 1e-3): one internal step per call
  kFrames,  ///< stepSimulation(1/60, 20, 1e-3): 16-17 internal sub-steps per call (a game loop)
};

/// Holds the rugby ball in a user world with the given controller options for `steps` internal
/// steps (kFrames: the frames until at least that many have run). From internal step 1000 on
/// (a frame boundary with kFrames), `extra_after_1s` pushes the ball and is declared to bigrasp.
HoldOutcome HoldRugby(const ControllerOptions& options, int steps,
                      const gfo::Vector6d& extra_after_1s = gfo::Vector6d::Zero(),
                      Stepping stepping = Stepping::kSingle, bool exact_tips = true) {
  UserWorld w(exact_tips);
  const physics::SceneSpec spec = RugbySpec();
  UserObject object(spec.object, spec.mu);
  w.world.addRigidBody(object.body.get());
  HoldOutcome out;
  {
    GraspAttachment attachment(w.world);
    EXPECT_TRUE(attachment.SetObject(*object.body, object.model).ok());
    AttachRugbyHands(spec, &attachment);
    GraspController controller(attachment, options);
    out.enable = controller.Enable();
    int done = 0;
    while (out.enable.ok() && done < steps) {
      if (done >= 1000 && !extra_after_1s.isZero()) {
        // The user pushes the ball and tells bigrasp so.
        attachment.SetExternalWrench(extra_after_1s);
        object.body->applyCentralForce(
            btVector3(extra_after_1s[0], extra_after_1s[1], extra_after_1s[2]));
      }
      done += stepping == Stepping::kSingle ? w.world.stepSimulation(1e-3, 0, 1e-3)
                                            : w.world.stepSimulation(1.0 / 60.0, 20, 1e-3);
    }
    out.metrics = controller.metrics();
  }
  w.world.removeRigidBody(object.body.get());
  return out;
}

/// The validator's pass criteria (physics::HoldThresholds, the defaults `bigrasp validate`
/// judges with) applied to the controller's running metrics.
void ExpectHeld(const GraspMetrics& m) {
  const physics::HoldThresholds limits;
  EXPECT_EQ(m.state, ControllerState::kRunning) << m.message;
  EXPECT_LE(m.max_translation_mm, limits.max_translation_mm);
  EXPECT_LE(m.max_rotation_deg, limits.max_rotation_deg);
  EXPECT_EQ(m.contacts_lost, 0);
  EXPECT_EQ(m.friction_violation_steps, 0);
}

class ImpedanceHoldTest : public ::testing::TestWithParam<Stepping> {};

TEST_P(ImpedanceHoldTest, HoldsTheRugbyBallAsTheValidatorDoes) {
  const physics::ValidationReport& reference = ValidatorReport();
  ASSERT_EQ(reference.verdict, physics::Verdict::kPass) << physics::Summary(reference);
  // 2.2 s: the validator's 0.2 s settle + 2 s hold.
  const HoldOutcome r = HoldRugby(ControllerOptions(), 2200, gfo::Vector6d::Zero(), GetParam());
  ASSERT_TRUE(r.enable.ok()) << r.enable.message;
  const GraspMetrics& m = r.metrics;
  ExpectHeld(m);
  EXPECT_GE(m.steps, 2200);
  // The validator's own hold of this grasp has no saturated step; neither may the controller's.
  EXPECT_EQ(reference.hold.saturation_steps, 0);
  EXPECT_EQ(m.saturation_steps, 0);
  EXPECT_EQ(m.planned_contacts, 8);
  EXPECT_GT(m.max_friction_utilization, 0.0);  // the fingers do carry friction
  EXPECT_LE(m.max_friction_utilization, 1.0 + ControllerOptions().friction_violation_tolerance);
  ASSERT_TRUE(m.plan.has_value());
  EXPECT_EQ(m.plan->status, gfo::SolveStatus::kOptimal);
  EXPECT_EQ(m.failed_solves, 0);
  int present = 0;
  for (const ContactMetrics& c : m.contacts) present += c.present ? 1 : 0;
  EXPECT_EQ(present, 8);
  double worst_force_error = 0.0;
  double largest_planned = 0.0;
  for (const ContactMetrics& c : m.contacts) {
    worst_force_error =
        std::max(worst_force_error, (c.measured_force_W - c.planned_force_W).norm());
    largest_planned = std::max(largest_planned, c.planned_force_W.norm());
  }
  // The same grasp in the same contact model and solver settings as the validator's RunHold
  // (only the bodies' insertion order and the world's unused defaults differ): measured, the
  // two drifts agree to 6 digits (0.001305 mm, 0.001286 deg). 1 % of the validator's value
  // leaves room for a different solver order, and is 1e-3 of the thresholds above.
  EXPECT_NEAR(m.max_translation_mm, reference.hold.translation_mm.max,
              1e-2 * reference.hold.translation_mm.max);
  EXPECT_NEAR(m.max_rotation_deg, reference.hold.rotation_deg.max,
              1e-2 * reference.hold.rotation_deg.max);
  // Bullet delivers the planned forces: measured 2e-4 N at the last step against a 0.69 N
  // largest force (0.03 %); 1 % of the largest planned force is the check.
  EXPECT_LE(worst_force_error, 1e-2 * largest_planned);
  std::printf(
      "controller: %.6f mm / %.6f deg max, %d saturated steps, worst |f_meas - f_plan| %.3g N; "
      "validator: %.6f mm / %.6f deg, force error max_rel %.3g\n",
      m.max_translation_mm, m.max_rotation_deg, m.saturation_steps, worst_force_error,
      reference.hold.translation_mm.max, reference.hold.rotation_deg.max,
      reference.hold.force_error.max_rel);
}

TEST(GraspControllerTest, HoldsWithBulletsOwnGjkContactsToo) {
  // A plain user world, without bigrasp's exact fingertip-ellipsoid algorithm: Bullet's GJK
  // puts the contacts up to 0.25 mm / 1.3 deg off (object_model.h), the plan is a little off
  // for Bullet, and the grasp must still hold by the validator's thresholds.
  const HoldOutcome r = HoldRugby(ControllerOptions(), 2200, gfo::Vector6d::Zero(),
                                  Stepping::kFrames, /*exact_tips=*/false);
  ASSERT_TRUE(r.enable.ok()) << r.enable.message;
  ExpectHeld(r.metrics);
  EXPECT_EQ(r.metrics.saturation_steps, 0);
  std::printf("GJK contacts: %.6f mm / %.6f deg max\n", r.metrics.max_translation_mm,
              r.metrics.max_rotation_deg);
}

INSTANTIATE_TEST_SUITE_P(Stepping, ImpedanceHoldTest,
                         ::testing::Values(Stepping::kSingle, Stepping::kFrames),
                         [](const ::testing::TestParamInfo<Stepping>& info) {
                           return info.param == Stepping::kSingle ? "OneStepPerCall"
                                                                  : "SixtyHertzFrames";
                         });

TEST(GraspControllerTest, FramesOfSubStepsGiveTheSameHoldAsSingleSteps) {
  // Bullet 3.24 clears multibody joint torques once per stepSimulation() call. The controller
  // takes its torques back out after every internal step, so 1 ms sub-steps inside 1/60 s
  // frames see exactly the forces of 1 ms single steps: gravity and the user's forces persist
  // over a call's sub-steps either way, and 0 + tau - tau is exactly 0. Same arithmetic, same
  // order: the two trajectories agree bit for bit.
  const HoldOutcome frames =
      HoldRugby(ControllerOptions(), 500, gfo::Vector6d::Zero(), Stepping::kFrames);
  ASSERT_TRUE(frames.enable.ok()) << frames.enable.message;
  const HoldOutcome single = HoldRugby(ControllerOptions(), static_cast<int>(frames.metrics.steps));
  ASSERT_EQ(single.metrics.steps, frames.metrics.steps);
  EXPECT_EQ(single.metrics.translation_mm, frames.metrics.translation_mm);
  EXPECT_EQ(single.metrics.rotation_deg, frames.metrics.rotation_deg);
  EXPECT_EQ(single.metrics.max_friction_utilization, frames.metrics.max_friction_utilization);
  EXPECT_EQ(single.metrics.saturation_steps, frames.metrics.saturation_steps);
  EXPECT_EQ(single.metrics.solves, frames.metrics.solves);
  for (size_t i = 0; i < frames.metrics.contacts.size(); ++i) {
    EXPECT_EQ(single.metrics.contacts[i].measured_force_W,
              frames.metrics.contacts[i].measured_force_W)
        << i;
  }
}

TEST(GraspControllerTest, PdOnlyDropsTheRugbyBall) {
  // The negative control: without the computed squeeze the ball must fall, so the hold test
  // above can fail.
  ControllerOptions options;
  options.mode = physics::ControlMode::kPdOnly;
  const HoldOutcome r = HoldRugby(options, 1000);
  ASSERT_TRUE(r.enable.ok()) << r.enable.message;
  EXPECT_GT(r.metrics.max_translation_mm, physics::HoldThresholds().max_translation_mm);
}

TEST(GraspControllerTest, ReSolvesWhenTheLoadChanges) {
  // 0.5 N sideways (about a quarter of the weight) from t = 1 s, declared to bigrasp.
  gfo::Vector6d push = gfo::Vector6d::Zero();
  push[0] = 0.5;
  const HoldOutcome r = HoldRugby(ControllerOptions(), 1500, push);
  ASSERT_TRUE(r.enable.ok()) << r.enable.message;
  const GraspMetrics& m = r.metrics;
  ExpectHeld(m);
  EXPECT_GE(m.solves, 2);
  EXPECT_EQ(m.failed_solves, 0);
  ASSERT_TRUE(m.plan.has_value());
  // The plan now balances the weight plus the push: sum f_i = -(w_e force) to the solver's
  // equality residual (SolveOptions tolerances ~1e-9 N on a ~2 N load; 1e-6 N is loose by 1e3).
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (const gfo::ContactSolution& c : m.plan->contacts) total += c.f_W;
  EXPECT_NEAR(total.x(), -0.5, 1e-6);
}

/// What a user pre-tick callback sees of the hands' joint torques at the start of each internal
/// step: Bullet's accumulator before the controller adds this step's command.
const GraspAttachment* g_watched = nullptr;
double g_max_leftover_torque = 0.0;
int g_watched_ticks = 0;
void WatchTorquesPreTick(btDynamicsWorld*, btScalar) {
  ++g_watched_ticks;
  for (int h = 0; h < g_watched->num_hands(); ++h) {
    const btMultiBody& body = g_watched->hand_body(h);
    for (int link = 0; link < body.getNumLinks(); ++link) {
      if (body.getLink(link).m_dofCount != 1) continue;
      g_max_leftover_torque = std::max(g_max_leftover_torque, std::abs(body.getJointTorque(link)));
    }
  }
}

TEST(GraspControllerTest, NoTorqueIsLeftForTheNextSubStep) {
  // Bullet 3.24 clears joint torques once per stepSimulation() call, after all sub-steps. In
  // 1/60 s frames the sub-steps after the first would start with the previous command still
  // added unless the controller takes it out: they must start with exactly nothing.
  UserWorld w;
  const physics::SceneSpec spec = RugbySpec();
  UserObject object(spec.object, spec.mu);
  w.world.addRigidBody(object.body.get());
  {
    GraspAttachment attachment(w.world);
    ASSERT_TRUE(attachment.SetObject(*object.body, object.model).ok());
    AttachRugbyHands(spec, &attachment);
    g_watched = &attachment;
    g_max_leftover_torque = 0.0;
    g_watched_ticks = 0;
    w.world.setInternalTickCallback(&WatchTorquesPreTick, nullptr, true);
    GraspController controller(attachment);
    ASSERT_TRUE(controller.Enable().ok());
    int steps = 0;
    for (int f = 0; f < 6; ++f) steps += w.world.stepSimulation(1.0 / 60.0, 20, 1e-3);
    EXPECT_GT(steps, 6);  // several sub-steps per call
    EXPECT_EQ(g_watched_ticks, steps);
    EXPECT_EQ(controller.metrics().steps, steps);
    // t + (-t) == 0 exactly in IEEE arithmetic: no tolerance.
    EXPECT_EQ(g_max_leftover_torque, 0.0);
    // ... while the commands themselves are not zero (the finger joints do squeeze).
    EXPECT_GT(controller.metrics().plan->objective, 0.0);
  }
  w.world.setInternalTickCallback(nullptr, nullptr, true);
  g_watched = nullptr;
  w.world.removeRigidBody(object.body.get());
}

/// A user pre-tick callback that throws on its third call.
int g_throwing_calls = 0;
void ThrowingUserPreTick(btDynamicsWorld*, btScalar) {
  if (++g_throwing_calls == 3) throw std::runtime_error("user callback failed");
}

TEST(GraspControllerTest, AChainedUserCallbackThatThrowsFaultsInsteadOfThrowing) {
  // Bullet's callbacks are C function pointers called from stepSimulation(): an exception may
  // not pass through them. The chained user callback runs inside the controller's try.
  UserWorld w;
  const physics::SceneSpec spec = RugbySpec();
  UserObject object(spec.object, spec.mu);
  w.world.addRigidBody(object.body.get());
  g_throwing_calls = 0;
  w.world.setInternalTickCallback(&ThrowingUserPreTick, nullptr, true);
  {
    GraspAttachment attachment(w.world);
    ASSERT_TRUE(attachment.SetObject(*object.body, object.model).ok());
    AttachRugbyHands(spec, &attachment);
    GraspController controller(attachment);
    ASSERT_TRUE(controller.Enable().ok());
    EXPECT_NO_THROW(w.Step(5));
    EXPECT_EQ(controller.metrics().state, ControllerState::kFaulted);
    EXPECT_NE(controller.metrics().message.find("user pre-tick callback: user callback failed"),
              std::string::npos)
        << controller.metrics().message;
    EXPECT_EQ(controller.metrics().steps, 2);  // measured before the fault, not after
  }
  EXPECT_EQ(InternalPreTickCallback(w.world), &ThrowingUserPreTick);  // the user's is back
  w.world.setInternalTickCallback(nullptr, nullptr, true);
  w.world.removeRigidBody(object.body.get());
}

TEST(GraspControllerTest, AnErrorInsideTheCallbackFaultsInsteadOfThrowing) {
  UserWorld w;
  const physics::SceneSpec spec = RugbySpec();
  UserObject object(spec.object, spec.mu);
  w.world.addRigidBody(object.body.get());
  GraspAttachment attachment(w.world);
  ASSERT_TRUE(attachment.SetObject(*object.body, object.model).ok());
  AttachRugbyHands(spec, &attachment);
  ControllerOptions options;
  options.min_steps_between_solves = 1;  // query the contacts every step
  GraspController controller(attachment, options);
  ASSERT_TRUE(controller.Enable().ok());
  w.Step(10);
  // A NaN object pose makes the contact query throw std::invalid_argument inside the callback.
  // The installed callback is called directly (as Bullet would), so that Bullet itself never
  // integrates the NaN; the pose is restored before the next real step.
  const btTransform X_good = object.body->getWorldTransform();
  btTransform X_bad = X_good;
  X_bad.setOrigin(btVector3(std::numeric_limits<double>::quiet_NaN(), 0, 0));
  object.body->setWorldTransform(X_bad);
  btInternalTickCallback pre_tick = InternalPreTickCallback(w.world);
  ASSERT_NE(pre_tick, nullptr);
  EXPECT_NO_THROW(pre_tick(&w.world, 1e-3));
  object.body->setWorldTransform(X_good);
  EXPECT_EQ(controller.metrics().state, ControllerState::kFaulted);
  EXPECT_NE(controller.metrics().message.find("controller stopped"), std::string::npos)
      << controller.metrics().message;
  // From then on nothing of the controller runs: no torques, no measurement.
  const std::int64_t steps = controller.metrics().steps;
  w.Step(5);
  EXPECT_EQ(controller.metrics().steps, steps);  // measurement stopped too
  controller.Disable();
  attachment.Detach();
  w.world.removeRigidBody(object.body.get());
}

}  // namespace
}  // namespace bigrasp::plugin
