// A downstream program built against the INSTALLED bigrasp (find_package(bigrasp), target
// bigrasp::plugin): it owns a Bullet world and a ball, attaches two hands and the ball through
// the embedding API, lets the controller hold the ball in a 60 Hz loop, and detaches, checking
// that the world is as it was.
//
// Usage: bigrasp_consumer HANDS_DIR   (the directory of right_hand.urdf and left_hand.urdf)

#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include <bigrasp/physics/validator.h>
#include <bigrasp/plugin/grasp_attachment.h>
#include <bigrasp/plugin/grasp_controller.h>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

namespace bp = bigrasp::physics;
namespace bg = bigrasp::plugin;

namespace {

int Fail(const std::string& what) {
  std::fprintf(stderr, "consumer: %s\n", what.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return Fail("usage: bigrasp_consumer HANDS_DIR");
  const std::string hands_dir = argv[1];

  // The user's world and object (the rugby ball of configs/rugby_symmetric.yaml).
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher(&configuration);
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world(&dispatcher, &broadphase, &solver, &configuration);
  world.setGravity(btVector3(0, 0, -9.81));
  world.getSolverInfo().m_numIterations = 100;
  const bp::ObjectModel ball = bp::ObjectModel::Ellipsoid({0.14, 0.09, 0.09}, 0.218);
  std::unique_ptr<btRigidBody> ball_body = ball.MakeRigidBody(Eigen::Isometry3d::Identity(), 0.4);
  world.addRigidBody(ball_body.get());
  const int objects_before = world.getNumCollisionObjects();
  const int multibodies_before = world.getNumMultibodies();
  const int constraints_before = world.getNumMultiBodyConstraints();

  bool held = false;
  {
    bg::GraspAttachment attachment(world);
    if (!attachment.SetObject(*ball_body, ball).ok()) return Fail("SetObject");
    const double kDeg = 3.14159265358979323846 / 180.0;
    const double s = std::sqrt(0.5);
    for (const double side : {-1.0, 1.0}) {  // right hand at -y, left hand (its mirror) at +y
      bg::UrdfHandOptions options;
      options.load.X_WR.translation() = Eigen::Vector3d(0.10, 0.125 * side, 0.0);
      options.load.X_WR.linear() = Eigen::Quaterniond(0.0, 0.0, s, -side * s).toRotationMatrix();
      bp::GraspSetup setup;
      setup.mode = bp::GraspSetupMode::kContactTargets;
      setup.targets["index"] = bp::ContactTarget::Angles(side * 110 * kDeg, -30 * kDeg);
      setup.targets["middle"] = bp::ContactTarget::Angles(side * 115 * kDeg, 0.0);
      setup.targets["ring"] = bp::ContactTarget::Angles(side * 110 * kDeg, 30 * kDeg);
      setup.targets["thumb"] = bp::ContactTarget::Angles(side * 60 * kDeg, -45 * kDeg);
      options.setup = setup;
      const std::string name = side < 0 ? "right" : "left";
      const bg::AttachResult r =
          attachment.AddUrdfHand(name, hands_dir + "/" + name + "_hand.urdf", options);
      if (!r.ok()) return Fail(r.message);
    }

    bg::GraspController controller(attachment);
    const bg::EnableResult enabled = controller.Enable();
    if (!enabled.ok()) return Fail(enabled.message);
    // 1 s of 1/60 s frames with 1 ms internal steps.
    for (int frame = 0; frame < 60; ++frame) world.stepSimulation(1.0 / 60.0, 20, 1e-3);
    const bg::GraspMetrics& m = controller.metrics();
    std::printf("consumer: %lld steps, drift %.3f mm / %.3f deg (max), %d of %d contacts lost\n",
                static_cast<long long>(m.steps), m.max_translation_mm, m.max_rotation_deg,
                m.contacts_lost, m.planned_contacts);
    const bp::HoldThresholds limits;  // the validator's pass criteria
    held = m.state == bg::ControllerState::kRunning && m.steps > 900 &&
           m.max_translation_mm <= limits.max_translation_mm &&
           m.max_rotation_deg <= limits.max_rotation_deg && m.contacts_lost == 0;
    controller.Disable();
    attachment.Detach();
  }
  const bool restored = world.getNumCollisionObjects() == objects_before &&
                        world.getNumMultibodies() == multibodies_before &&
                        world.getNumMultiBodyConstraints() == constraints_before;
  world.removeRigidBody(ball_body.get());
  if (!held) return Fail("the ball was not held");
  if (!restored) return Fail("detach left bigrasp's bodies in the world");
  std::printf("consumer: held, world restored\n");
  return 0;
}
