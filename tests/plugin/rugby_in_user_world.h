#pragma once
// Test support for the embedding API (grasp_attachment_test.cc, grasp_controller_test.cc): a
// Bullet world built the way a user builds one, and the rugby_symmetric ball resting in it.

#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/object_model.h"
#include "bigrasp/physics/standard_gravity.h"
#include "bigrasp/plugin/grasp_attachment.h"
#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin::test {

inline const std::string kSource = BIGRASP_SOURCE_DIR;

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
    world.setGravity(btVector3(0, 0, -physics::kStandardGravity));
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

/// The rugby_symmetric scenario's spec (hands, poses, set-up), parsed by the scenario loader.
inline physics::SceneSpec RugbySpec() {
  return LoadScenario(kSource + "/configs/rugby_symmetric.yaml").scene;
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
inline void AttachRugbyHands(const physics::SceneSpec& spec, GraspAttachment* attachment) {
  for (const physics::HandSpec& hand : spec.hands) {
    UrdfHandOptions options;
    options.load.X_WR = hand.X_WR;
    options.load.package_paths = hand.package_paths;
    options.setup = hand.setup;
    const AttachResult r = attachment->AddUrdfHand(hand.name, hand.urdf_path, options);
    ASSERT_TRUE(r.ok()) << r.message;
  }
}

/// The rugby_symmetric ball in a user world: added to the world on construction and removed on
/// destruction (before the world goes), whatever the test did in between.
struct RugbyInUserWorld {
  UserWorld w;
  physics::SceneSpec spec = RugbySpec();
  UserObject object{spec.object, spec.mu};

  explicit RugbyInUserWorld(bool exact_tips = true) : w(exact_tips) {
    w.world.addRigidBody(object.body.get());
  }
  ~RugbyInUserWorld() { w.world.removeRigidBody(object.body.get()); }
  RugbyInUserWorld(const RugbyInUserWorld&) = delete;
  RugbyInUserWorld& operator=(const RugbyInUserWorld&) = delete;

  /// Gives `attachment` (on this world) the ball and both hands, as a user would.
  void Attach(GraspAttachment* attachment) {
    ASSERT_TRUE(attachment->SetObject(*object.body, object.model).ok());
    AttachRugbyHands(spec, attachment);
  }
};

}  // namespace bigrasp::plugin::test
