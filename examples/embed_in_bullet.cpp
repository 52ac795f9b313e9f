// Embedding bigrasp in your own Bullet simulation: two hands hold a rugby ball (the set-up of
// configs/rugby_symmetric.yaml). The world, the ball's body and the stepping loop are the
// user's; bigrasp attaches the hands, solves the grasp forces and drives the fingers from the
// world's internal tick callback.
//
// Usage: embed_in_bullet [ASSETS_HANDS_DIR] [--step S] [--frame S] [--plain-world]
//   ASSETS_HANDS_DIR  default assets/hands
//   --step S          the world's fixed internal step (s; default 0.001; pybullet's is 1/240)
//   --frame S         the period of the user's stepSimulation calls (s; default 1/60: several
//                     internal steps per call; equal to --step: one per call)
//   --plain-world     Bullet's defaults: its own GJK fingertip contacts and 10 solver iterations
//   --max-translation-mm X   the drift that counts as held (default 5, the validator's)
// Exit 0 if the ball is held (5 mm, 3 deg, no contact lost, no step outside the cone).

#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include <bigrasp/plugin/grasp_attachment.h>
#include <bigrasp/plugin/grasp_controller.h>

namespace bp = bigrasp::physics;
namespace bg = bigrasp::plugin;

int main(int argc, char** argv) {
  std::string hands_dir = "assets/hands";
  double step_s = 1e-3;
  double frame_s = 1.0 / 60.0;
  bool plain_world = false;
  bp::HoldThresholds limits;  // the validator's: 5 mm, 3 deg, no contact lost
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (std::strcmp(argv[i], "--step") == 0 && has_value) {
      step_s = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--frame") == 0 && has_value) {
      frame_s = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--max-translation-mm") == 0 && has_value) {
      limits.max_translation_mm = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--plain-world") == 0) {
      plain_world = true;
    } else if (argv[i][0] != '-') {
      hands_dir = argv[i];
    } else {
      std::fprintf(stderr, "embed_in_bullet: unknown argument '%s'\n", argv[i]);
      return 2;
    }
  }
  if (!(step_s > 0.0 && step_s <= 0.1 && frame_s >= step_s && frame_s <= 1.0)) {
    std::fprintf(stderr, "embed_in_bullet: --step must be in (0, 0.1] s, --frame in [step, 1] s\n");
    return 2;
  }

  // 1. The user's world. Two friction directions with the implicit cone: the friction cone the
  //    optimiser plans with (the controller warns otherwise).
  btDefaultCollisionConfiguration configuration;
  //    Optional: fingertip spheres meet the ellipsoid at its exact closest point instead of
  //    Bullet's GJK estimate (the contact model of bigrasp's validator, object_model.h).
  bp::SphereEllipsoidCreateFunc exact_tips(configuration.getCollisionAlgorithmCreateFunc(
      SPHERE_SHAPE_PROXYTYPE, CUSTOM_CONVEX_SHAPE_TYPE));
  btCollisionDispatcher dispatcher(&configuration);
  if (!plain_world) {
    dispatcher.registerCollisionCreateFunc(SPHERE_SHAPE_PROXYTYPE, CUSTOM_CONVEX_SHAPE_TYPE,
                                           &exact_tips);
    dispatcher.registerCollisionCreateFunc(CUSTOM_CONVEX_SHAPE_TYPE, SPHERE_SHAPE_PROXYTYPE,
                                           &exact_tips);
  }
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world(&dispatcher, &broadphase, &solver, &configuration);
  world.setGravity(btVector3(0, 0, -9.81));
  if (!plain_world) world.getSolverInfo().m_numIterations = 100;
  world.getSolverInfo().m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;

  // 2. The user's object: a 218 g rugby ball (semi-axes 140, 90, 90 mm) at the origin. Its
  //    friction 0.4 times the hand links' 1.0 is the fingertip friction mu = 0.4.
  const bp::ObjectModel ball = bp::ObjectModel::Ellipsoid({0.14, 0.09, 0.09}, 0.218);
  std::unique_ptr<btRigidBody> ball_body = ball.MakeRigidBody(Eigen::Isometry3d::Identity(), 0.4);
  world.addRigidBody(ball_body.get());

  // 3. Attach the ball and two hands, palms facing the ball from -y and +y, fingertips put on
  //    target points of the ball's surface by inverse kinematics.
  bg::GraspAttachment attachment(world);
  if (!attachment.SetObject(*ball_body, ball).ok()) return 1;
  const double kDeg = 3.14159265358979323846 / 180.0;
  const double s = std::sqrt(0.5);
  struct Side {
    const char* name;
    double y, qz_sign, sign;  // the left hand mirrors the right through the x-z plane
  };
  for (const Side& side : {Side{"right", -0.125, 1.0, -1.0}, Side{"left", 0.125, -1.0, 1.0}}) {
    bg::UrdfHandOptions options;
    options.load.X_WR.translation() = Eigen::Vector3d(0.10, side.y, 0.0);
    // Palm x (towards the fingers) = world -x, palm normal z = world +y (right) / -y (left).
    options.load.X_WR.linear() =
        Eigen::Quaterniond(0.0, 0.0, s, side.qz_sign * s).toRotationMatrix();
    bp::GraspSetup setup;
    setup.mode = bp::GraspSetupMode::kContactTargets;
    const double az = side.sign;  // azimuth sign: the left hand's targets mirror the right's
    setup.targets["index"] = bp::ContactTarget::Angles(az * 110 * kDeg, -30 * kDeg);
    setup.targets["middle"] = bp::ContactTarget::Angles(az * 115 * kDeg, 0.0);
    setup.targets["ring"] = bp::ContactTarget::Angles(az * 110 * kDeg, 30 * kDeg);
    setup.targets["thumb"] = bp::ContactTarget::Angles(az * 60 * kDeg, -45 * kDeg);
    options.setup = setup;
    const std::string urdf = hands_dir + "/" + side.name + "_hand.urdf";
    const bg::AttachResult r = attachment.AddUrdfHand(side.name, urdf, options);
    if (!r.ok()) {
      std::fprintf(stderr, "embed_in_bullet: %s\n", r.message.c_str());
      return 1;
    }
  }

  // 4. Solve from the world's current state, then let the controller hold the grasp: exact
  //    method, balanced (max |tau| / tau_max) cost, impedance mode.
  bg::ControllerOptions control;
  control.solve.method = bigrasp::gfo::Method::kExact;
  control.solve.cost = bigrasp::gfo::Cost::kLinf;
  bg::GraspController controller(attachment, control);
  const bg::EnableResult enabled = controller.Enable();
  for (const std::string& w : enabled.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (!enabled.ok()) {
    std::fprintf(stderr, "embed_in_bullet: %s\n", enabled.message.c_str());
    return 1;
  }
  const bigrasp::gfo::GraspSolution& plan = *controller.metrics().plan;
  std::printf("plan: %d contacts, Phi_0 = %.3f, capacity %.2f x weight, FDI %.3f\n",
              controller.metrics().planned_contacts, plan.objective, plan.capacity, plan.fdi);

  // 5. The user's loop: 2.2 s (the validator's settle and hold) in frames of fixed internal
  //    steps. The controller says when the grasp drops, from inside the step.
  const int max_substeps = static_cast<int>(std::ceil(frame_s / step_s - 1e-9)) + 1;
  const int frames = static_cast<int>(std::lround(2.2 / frame_s));
  for (int frame = 0; frame < frames; ++frame) world.stepSimulation(frame_s, max_substeps, step_s);

  const bg::GraspMetrics& m = controller.metrics();
  std::printf("after %.3f s (%lld steps of %.4g s): controller %s\n", m.time_s,
              static_cast<long long>(m.steps), step_s, bg::ToString(m.state));
  if (m.state == bg::ControllerState::kDropped)
    std::printf("  dropped at %.3f s: %s\n", m.dropped_at_s, m.drop_reason.c_str());
  if (!m.step_warning.empty()) std::printf("  warning: %s\n", m.step_warning.c_str());
  std::printf("  drift: %.3f mm (max %.3f), %.3f deg (max %.3f)\n", m.translation_mm,
              m.max_translation_mm, m.rotation_deg, m.max_rotation_deg);
  std::printf("  friction use: max %.3f, %d violation steps; contacts lost %d of %d\n",
              m.max_friction_utilization, m.friction_violation_steps, m.contacts_lost,
              m.planned_contacts);
  std::printf("  solves %d (failed %d), torque saturation steps %d\n", m.solves, m.failed_solves,
              m.saturation_steps);
  for (const bg::ContactMetrics& c : m.contacts) {
    std::printf("  %-5s %-6s use %.3f  planned %6.3f N  measured %6.3f N\n", c.hand.c_str(),
                c.finger.c_str(), c.utilization, c.planned_force_W.norm(),
                c.measured_force_W.norm());
  }
  // Held: the validator's verdict thresholds (physics::HoldThresholds: 5 mm, 3 degrees, no
  //  contact lost, no step outside the friction cone), the translation as given.
  const bool held = m.state == bg::ControllerState::kRunning &&
                    m.max_translation_mm <= limits.max_translation_mm &&
                    m.max_rotation_deg <= limits.max_rotation_deg && m.contacts_lost == 0 &&
                    m.friction_violation_steps == 0;
  std::printf("%s\n", held ? "held" : "NOT held");

  // 6. Leave the world as it was: bigrasp's callbacks and hands out, the user's ball stays.
  controller.Disable();
  attachment.Detach();
  world.removeRigidBody(ball_body.get());
  return held ? 0 : 1;
}
