// The embedding controller (GraspController) holding scenario grasps in a user's own world: the
// rugby ball held as the validator holds it, in single steps and in 60 Hz frames of sub-steps,
// with Bullet's own GJK contacts too; pd_only drops it; a declared load change re-solves; no
// torque is left over between sub-steps; errors inside Bullet's callbacks fault the controller
// instead of throwing. Then robust planning (ControllerOptions::planning): every solve it makes
// plans in the cones of mu (1 - margin) while the world keeps mu, friction use is measured
// against the world's mu, and the scenario keys solve.friction_margin and
// solve.min_normal_force_n reach the controller through ApplyTo. Those scenes are the scenario
// files' grasps in physics::SimulationWorld, the world the validator holds them in (1 ms steps,
// 100 iterations, exact fingertip contacts).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/object_model.h"
#include "bigrasp/physics/simulation_world.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/grasp_attachment.h"
#include "bigrasp/plugin/grasp_controller.h"
#include "bigrasp/plugin/internal/tick_callbacks.h"
#include "bigrasp/plugin/scenario.h"
#include "rugby_in_user_world.h"

namespace bigrasp::plugin {
namespace {

using internal::InternalPreTickCallback;
using test::kSource;
using test::RugbyInUserWorld;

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

/// Friction utilisation |f_t| / (mu f_n) of a planned contact force; +inf when it pulls.
double Utilization(const gfo::ContactSolution& c, const Eigen::Vector3d& nhat_W, double mu) {
  const double f_n = c.f_W.dot(nhat_W);
  if (!(f_n > 0.0)) return std::numeric_limits<double>::infinity();
  return (c.f_W - f_n * nhat_W).norm() / (mu * f_n);
}

/// The largest utilisation of a plan's contacts against `mu`.
double MaxPlannedUtilization(const gfo::GraspSolution& plan, const gfo::GraspProblem& problem,
                             double mu) {
  double u = 0.0;
  for (size_t i = 0; i < plan.contacts.size(); ++i)
    u = std::max(u, Utilization(plan.contacts[i], problem.contacts[i].nhat_W, mu));
  return u;
}

/// A scenario's grasp in a user's world: the world, the object body, both URDF hands attached.
/// The world is the validator's (SimulationWorld with default WorldOptions), so a hold here can
/// be compared with `bigrasp validate` on the same file.
class ScenarioWorld {
 public:
  /// `world_friction_scale` scales the object's Bullet friction, so that the world's mu is that
  /// fraction of the scenario's; the controller is told the scenario's mu (AttachmentOptions::mu)
  /// and plans with it, as a user whose model of the friction is off would.
  explicit ScenarioWorld(const std::string& scenario_file, double world_friction_scale = 1.0)
      : scenario_(LoadScenario(kSource + "/configs/" + scenario_file)),
        model_(MakeModel(scenario_.scene.object)),
        body_(model_.MakeRigidBody(scenario_.scene.object.X_WO,
                                   scenario_.scene.mu * world_friction_scale)) {
    world_.world().addRigidBody(body_.get());
    AttachmentOptions attachment_options;
    if (world_friction_scale != 1.0) attachment_options.mu = scenario_.scene.mu;
    attachment_ = std::make_unique<GraspAttachment>(world_.world(), attachment_options);
    const AttachResult object = attachment_->SetObject(*body_, model_);
    if (!object.ok()) throw std::runtime_error(object.message);
    for (const physics::HandSpec& hand : scenario_.scene.hands) {
      UrdfHandOptions options;
      options.load.X_WR = hand.X_WR;
      options.load.package_paths = hand.package_paths;
      options.setup = hand.setup;
      const AttachResult r = attachment_->AddUrdfHand(hand.name, hand.urdf_path, options);
      if (!r.ok()) throw std::runtime_error(r.message);
    }
  }
  ~ScenarioWorld() {
    attachment_.reset();  // removes the hands it loaded
    world_.world().removeRigidBody(body_.get());
  }
  ScenarioWorld(const ScenarioWorld&) = delete;
  ScenarioWorld& operator=(const ScenarioWorld&) = delete;

  const Scenario& scenario() const { return scenario_; }
  GraspAttachment& attachment() { return *attachment_; }
  btRigidBody& body() { return *body_; }
  /// One internal step of the world (1 ms); `push_W` (N, world frame) acts on the object's
  /// centre of mass during it (Bullet clears applied forces after every step).
  void Step(const Eigen::Vector3d& push_W = Eigen::Vector3d::Zero()) {
    if (!push_W.isZero()) body_->applyCentralForce(btVector3(push_W.x(), push_W.y(), push_W.z()));
    world_.Step();
  }

 private:
  static physics::ObjectModel MakeModel(const physics::ObjectSpec& spec) {
    return spec.shape == physics::ObjectShape::kEllipsoid
               ? physics::ObjectModel::Ellipsoid(spec.semi_axes_m, spec.mass_kg)
               : physics::ObjectModel::FromMeshFile(spec.mesh_file, spec.mass_kg);
  }

  Scenario scenario_;
  physics::SimulationWorld world_;
  physics::ObjectModel model_;
  std::unique_ptr<btRigidBody> body_;
  std::unique_ptr<GraspAttachment> attachment_;
};

// The solver's own tolerances (SolveOptions: 1e-9 relative) put a binding cone at utilisation 1
// to ~1e-8; 1e-6 is that with a factor of 100 to spare, and 5e4 times smaller than the margins
// tested (0.02, 0.05), so a plan that ignored the margin cannot pass.
// The solver's own tolerances (SolveOptions: 1e-9 relative) put a binding cone at utilisation 1
// to ~1e-8; 1e-6 is that with a factor of 100 to spare, and 5e4 times smaller than the margins
// tested (0.02, 0.05), so a plan that ignored the margin cannot pass.
constexpr double kPlanTolerance = 1e-6;

/// Bullet's measured friction use against the plan's: Bullet delivers the planned forces to
/// force_error.max_rel 0.0022 on rugby_symmetric (`bigrasp validate`), and u = |f_t| / (mu f_n)
/// moves by at most about (1 + u) times the relative force error (one part from f_t, one from
/// f_n), 0.0045. 0.01 is twice that, and a fifth of the 0.05 margin: a controller that planned
/// with the world's mu (or measured against the reduced one) shows ~1.0 and fails.
constexpr double kMeasuredTolerance = 0.01;

TEST(GraspControllerFrictionMarginTest, EverySolvePlansWithTheReducedMu) {
  constexpr double kMargin = 0.05;
  ScenarioWorld w("rugby_symmetric.yaml");
  const WorldProblem before = w.attachment().CurrentProblem();
  ASSERT_TRUE(before.ok()) << before.message;
  const double mu = before.problem.mu;
  ASSERT_EQ(mu, 0.4);

  ControllerOptions options;
  options.planning = physics::PlanningOptions{kMargin, 0.0};
  GraspController controller(w.attachment(), options);
  const EnableResult enabled = controller.Enable();
  ASSERT_TRUE(enabled.ok()) << enabled.message;
  const GraspMetrics& m = controller.metrics();
  ASSERT_TRUE(m.plan.has_value());
  ASSERT_TRUE(m.planned_problem.has_value());
  ASSERT_EQ(m.plan->status, gfo::SolveStatus::kOptimal);
  EXPECT_EQ(m.planning_mu, mu * (1.0 - kMargin));
  EXPECT_EQ(m.planned_problem->mu, mu);
  EXPECT_EQ(m.planned_problem->friction_margin, kMargin);

  // Cross-check: the first plan is gfo::Solve of the world's problem with the margin, the same
  // arithmetic on the same input, so the torques agree bit for bit.
  gfo::GraspProblem reduced = before.problem;
  reduced.friction_margin = kMargin;
  const gfo::GraspSolution expected = gfo::Solve(reduced, options.solve);
  ASSERT_EQ(expected.status, gfo::SolveStatus::kOptimal);
  ASSERT_EQ(expected.contacts.size(), m.plan->contacts.size());
  for (size_t i = 0; i < expected.contacts.size(); ++i) {
    EXPECT_EQ(expected.contacts[i].tau, m.plan->contacts[i].tau) << i;
  }
  // The linf optimum lowers the squeeze until friction binds at the mu it plans with: against
  // the world's mu its loaded contacts use exactly 1 - margin of their cones, not 1.
  EXPECT_NEAR(MaxPlannedUtilization(*m.plan, before.problem, mu), 1.0 - kMargin, kPlanTolerance);
  // Without the margin the same grasp's plan is on the boundary (why the margin exists).
  const gfo::GraspSolution at_mu = gfo::Solve(before.problem, options.solve);
  ASSERT_EQ(at_mu.status, gfo::SolveStatus::kOptimal);
  EXPECT_NEAR(MaxPlannedUtilization(at_mu, before.problem, mu), 1.0, kPlanTolerance);

  // A re-solve keeps the margin: from 0.5 s, 0.5 N along +x (a quarter of the weight), applied
  // to the body and declared to bigrasp, for 0.7 s.
  for (int k = 0; k < 500; ++k) w.Step();
  const Eigen::Vector3d push_W(0.5, 0.0, 0.0);
  gfo::Vector6d push = gfo::Vector6d::Zero();
  push.head<3>() = push_W;
  w.attachment().SetExternalWrench(push);
  for (int k = 0; k < 700; ++k) w.Step(push_W);
  EXPECT_EQ(m.state, ControllerState::kRunning) << m.message;
  EXPECT_GE(m.solves, 2);
  EXPECT_EQ(m.failed_solves, 0);
  EXPECT_EQ(m.last_solve_reason, "load");
  EXPECT_EQ(m.planned_problem->friction_margin, kMargin);
  EXPECT_EQ(m.planned_problem->w_e, before.problem.w_e + push);
  EXPECT_NEAR(MaxPlannedUtilization(*m.plan, *m.planned_problem, mu), 1.0 - kMargin,
              kPlanTolerance);
  // Measured in Bullet against the world's mu (metrics after the 0.2 s settle): the contacts
  // stay inside 1 - margin, to the measurement's tolerance, and nothing is lost.
  EXPECT_GT(m.max_friction_utilization, 0.5);  // friction does carry the load
  EXPECT_LE(m.max_friction_utilization, 1.0 - kMargin + kMeasuredTolerance);
  EXPECT_EQ(m.contacts_lost, 0);
  EXPECT_EQ(m.friction_violation_steps, 0);
  std::printf("margin %.2f: planned max utilisation %.6f, measured %.6f, %d solves\n", kMargin,
              MaxPlannedUtilization(*m.plan, *m.planned_problem, mu), m.max_friction_utilization,
              m.solves);
}

TEST(GraspControllerFrictionMarginTest, InvalidMarginIsAStatusNamingTheField) {
  for (const double bad : {-0.01, 1.0, 2.0, std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity()}) {
    ControllerOptions options;
    options.planning.friction_margin = bad;
    std::string why;
    EXPECT_FALSE(options.IsValid(&why)) << bad;
    EXPECT_NE(why.find("planning.friction_margin"), std::string::npos) << why;
  }
  for (const double good : {0.0, 0.02, 0.999}) {
    ControllerOptions options;
    options.planning.friction_margin = good;
    std::string why;
    EXPECT_TRUE(options.IsValid(&why)) << good << ": " << why;
  }
  ScenarioWorld w("rugby_symmetric.yaml");
  ControllerOptions options;
  options.planning.friction_margin = 1.0;
  GraspController controller(w.attachment(), options);
  const EnableResult r = controller.Enable();
  EXPECT_EQ(r.status, EnableResult::Status::kInvalidOptions);
  EXPECT_NE(r.message.find("ControllerOptions.planning.friction_margin"), std::string::npos)
      << r.message;
  ControllerOptions negative_force;
  negative_force.planning.min_normal_force_N = -1.0;
  std::string why;
  EXPECT_FALSE(negative_force.IsValid(&why));
  EXPECT_NE(why.find("planning.min_normal_force_n"), std::string::npos) << why;
  EXPECT_FALSE(controller.enabled());
}

TEST(GraspControllerFrictionMarginTest, ScenarioKeysReachTheController) {
  // The paper grasps set no planning keys and no gains: the defaults plan them.
  ControllerOptions bottle;
  ApplyTo(LoadScenario(kSource + "/configs/detergent_a.yaml"), &bottle);
  const physics::PlanningOptions nominal;
  EXPECT_EQ(bottle.planning.friction_margin, nominal.friction_margin);
  EXPECT_EQ(bottle.planning.min_normal_force_N, nominal.min_normal_force_N);
  EXPECT_EQ(bottle.mode, physics::ControlMode::kImpedance);
  EXPECT_FALSE(bottle.gains.has_value());

  ControllerOptions ball;
  ball.planning = physics::PlanningOptions{0.03, 0.4};  // a file without the keys keeps these
  ApplyTo(LoadScenario(kSource + "/configs/rugby_symmetric.yaml"), &ball);
  EXPECT_EQ(ball.planning.friction_margin, 0.03);
  EXPECT_EQ(ball.planning.min_normal_force_N, 0.4);

  ControllerOptions negative;
  ApplyTo(LoadScenario(kSource + "/configs/rugby_pd_only.yaml"), &negative);
  EXPECT_EQ(negative.mode, physics::ControlMode::kPdOnly);

  // Gains, settle time, method and cost, read as the validator reads them.
  const std::string text =
      "mu: 0.4\n"
      "object: {shape: ellipsoid, semi_axes: [0.14, 0.09, 0.09], mass_kg: 0.218}\n"
      "hands:\n"
      "  - name: right\n"
      "    urdf: assets/hands/right_hand.urdf\n"
      "    base_pose: {xyz: [0.10, -0.125, 0.0]}\n"
      "    grasp: {mode: joint_positions}\n"
      "solve: {method: paper, cost: l2, friction_margin: 0.1, min_normal_force_n: 0.25}\n"
      "validate: {mode: torque, kd: 0.002, settle_s: 0.3}\n";
  const Scenario s = ParseScenario(text, "inline.yaml", kSource);
  ControllerOptions options;
  ApplyTo(s, &options);
  EXPECT_EQ(options.mode, physics::ControlMode::kTorque);
  ASSERT_TRUE(options.gains.has_value());
  EXPECT_EQ(options.gains->kp, 0.0);  // torque mode's own kp, kd from the file
  EXPECT_EQ(options.gains->kd, 0.002);
  EXPECT_EQ(options.settle_s, 0.3);
  EXPECT_EQ(options.planning.friction_margin, 0.1);
  EXPECT_EQ(options.planning.min_normal_force_N, 0.25);
  EXPECT_EQ(options.solve.method, gfo::Method::kPaper);
  EXPECT_EQ(options.solve.cost, gfo::Cost::kL2);
  std::string why;
  EXPECT_TRUE(options.IsValid(&why)) << why;
}

/// Holds a scenario's grasp for the validator's 0.2 s settle + 2 s hold with the controller
/// configured from the file (ApplyTo), the planning replaced by `planning` when given.
GraspMetrics HoldScenario(const std::string& file,
                          std::optional<physics::PlanningOptions> planning = std::nullopt,
                          double world_friction_scale = 1.0) {
  ScenarioWorld w(file, world_friction_scale);
  ControllerOptions options;
  ApplyTo(w.scenario(), &options);
  if (planning) options.planning = *planning;
  GraspController controller(w.attachment(), options);
  const EnableResult enabled = controller.Enable();
  EXPECT_TRUE(enabled.ok()) << enabled.message;
  for (int k = 0; enabled.ok() && k < 2200; ++k) w.Step();
  return controller.metrics();
}

TEST(GraspControllerFrictionMarginTest, TheBottleHoldsWithTheDefaultPlanningAndNotWithout) {
  // detergent_a in a world whose friction is 5 % below the mu the controller is told (the
  // robustness suite's friction case): with the default robust planning the embedded
  // controller holds it within the hold targets (<= 2 mm, <= 1 deg, no contact lost, no
  // friction violation), as `bigrasp validate --robustness` does. Planned on the cone boundary
  // of the mu it was told (PlanningOptions::None()) the plan asks for more friction than the
  // world has: the validator drops the bottle, and in the controller, whose re-solves follow
  // the moving contacts, the bottle slides beyond the hold targets or loses contacts.
  constexpr double kWorldFriction = 0.95;
  const GraspMetrics with = HoldScenario("detergent_a.yaml", std::nullopt, kWorldFriction);
  EXPECT_EQ(with.state, ControllerState::kRunning) << with.message;
  EXPECT_EQ(with.planning_mu, 0.4 * (1.0 - physics::PlanningOptions().friction_margin));
  EXPECT_LE(with.max_translation_mm, 2.0);
  EXPECT_LE(with.max_rotation_deg, 1.0);
  EXPECT_EQ(with.contacts_lost, 0);
  EXPECT_EQ(with.friction_violation_steps, 0);
  const GraspMetrics without =
      HoldScenario("detergent_a.yaml", physics::PlanningOptions::None(), kWorldFriction);
  EXPECT_EQ(without.planning_mu, 0.4);
  const physics::HoldThresholds limits;
  const bool held = without.max_translation_mm <= limits.max_translation_mm &&
                    without.max_rotation_deg <= limits.max_rotation_deg &&
                    without.contacts_lost == 0;
  EXPECT_FALSE(held) << without.max_translation_mm << " mm, " << without.max_rotation_deg
                     << " deg, " << without.contacts_lost << " lost";
  std::printf(
      "detergent_a in the controller, world mu 5 %% low: default planning: %.6f mm / %.6f deg, "
      "lost %d, %d solves; margin 0: %.3f mm / %.3f deg, lost %d, %d solves\n",
      with.max_translation_mm, with.max_rotation_deg, with.contacts_lost, with.solves,
      without.max_translation_mm, without.max_rotation_deg, without.contacts_lost, without.solves);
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
  RugbyInUserWorld scene(exact_tips);
  btMultiBodyDynamicsWorld& world = scene.w.world;
  HoldOutcome out;
  {
    GraspAttachment attachment(world);
    scene.Attach(&attachment);
    GraspController controller(attachment, options);
    out.enable = controller.Enable();
    int done = 0;
    while (out.enable.ok() && done < steps) {
      if (done >= 1000 && !extra_after_1s.isZero()) {
        // The user pushes the ball and tells bigrasp so.
        attachment.SetExternalWrench(extra_after_1s);
        scene.object.body->applyCentralForce(
            btVector3(extra_after_1s[0], extra_after_1s[1], extra_after_1s[2]));
      }
      done += stepping == Stepping::kSingle ? world.stepSimulation(1e-3, 0, 1e-3)
                                            : world.stepSimulation(1.0 / 60.0, 20, 1e-3);
    }
    out.metrics = controller.metrics();
  }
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
  // puts the contacts up to 0.25 mm / 1.3 deg off (docs/measurements.md), the plan is a little off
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
  RugbyInUserWorld scene;
  {
    GraspAttachment attachment(scene.w.world);
    scene.Attach(&attachment);
    g_watched = &attachment;
    g_max_leftover_torque = 0.0;
    g_watched_ticks = 0;
    scene.w.world.setInternalTickCallback(&WatchTorquesPreTick, nullptr, true);
    GraspController controller(attachment);
    ASSERT_TRUE(controller.Enable().ok());
    int steps = 0;
    for (int f = 0; f < 6; ++f) steps += scene.w.world.stepSimulation(1.0 / 60.0, 20, 1e-3);
    EXPECT_GT(steps, 6);  // several sub-steps per call
    EXPECT_EQ(g_watched_ticks, steps);
    EXPECT_EQ(controller.metrics().steps, steps);
    // t + (-t) == 0 exactly in IEEE arithmetic: no tolerance.
    EXPECT_EQ(g_max_leftover_torque, 0.0);
    // ... while the commands themselves are not zero (the finger joints do squeeze).
    EXPECT_GT(controller.metrics().plan->objective, 0.0);
  }
  scene.w.world.setInternalTickCallback(nullptr, nullptr, true);
  g_watched = nullptr;
}

/// A user pre-tick callback that throws on its third call.
int g_throwing_calls = 0;
void ThrowingUserPreTick(btDynamicsWorld*, btScalar) {
  if (++g_throwing_calls == 3) throw std::runtime_error("user callback failed");
}

TEST(GraspControllerTest, AChainedUserCallbackThatThrowsFaultsInsteadOfThrowing) {
  // Bullet's callbacks are C function pointers called from stepSimulation(): an exception may
  // not pass through them. The chained user callback runs inside the controller's try.
  RugbyInUserWorld scene;
  g_throwing_calls = 0;
  scene.w.world.setInternalTickCallback(&ThrowingUserPreTick, nullptr, true);
  {
    GraspAttachment attachment(scene.w.world);
    scene.Attach(&attachment);
    GraspController controller(attachment);
    ASSERT_TRUE(controller.Enable().ok());
    EXPECT_NO_THROW(scene.w.Step(5));
    EXPECT_EQ(controller.metrics().state, ControllerState::kFaulted);
    EXPECT_NE(controller.metrics().message.find("user pre-tick callback: user callback failed"),
              std::string::npos)
        << controller.metrics().message;
    EXPECT_EQ(controller.metrics().steps, 2);  // measured before the fault, not after
  }
  EXPECT_EQ(InternalPreTickCallback(scene.w.world), &ThrowingUserPreTick);  // the user's is back
  scene.w.world.setInternalTickCallback(nullptr, nullptr, true);
}

TEST(GraspControllerTest, AnErrorInsideTheCallbackFaultsInsteadOfThrowing) {
  RugbyInUserWorld scene;
  GraspAttachment attachment(scene.w.world);
  scene.Attach(&attachment);
  ControllerOptions options;
  options.min_steps_between_solves = 1;  // query the contacts every step
  GraspController controller(attachment, options);
  ASSERT_TRUE(controller.Enable().ok());
  scene.w.Step(10);
  // A NaN object pose makes the contact query throw std::invalid_argument inside the callback.
  // The installed callback is called directly (as Bullet would), so that Bullet itself never
  // integrates the NaN; the pose is restored before the next real step.
  const btTransform X_good = scene.object.body->getWorldTransform();
  btTransform X_bad = X_good;
  X_bad.setOrigin(btVector3(std::numeric_limits<double>::quiet_NaN(), 0, 0));
  scene.object.body->setWorldTransform(X_bad);
  btInternalTickCallback pre_tick = InternalPreTickCallback(scene.w.world);
  ASSERT_NE(pre_tick, nullptr);
  EXPECT_NO_THROW(pre_tick(&scene.w.world, 1e-3));
  scene.object.body->setWorldTransform(X_good);
  EXPECT_EQ(controller.metrics().state, ControllerState::kFaulted);
  EXPECT_NE(controller.metrics().message.find("controller stopped"), std::string::npos)
      << controller.metrics().message;
  // From then on nothing of the controller runs: no torques, no measurement.
  const std::int64_t steps = controller.metrics().steps;
  scene.w.Step(5);
  EXPECT_EQ(controller.metrics().steps, steps);  // measurement stopped too
  controller.Disable();
  attachment.Detach();
}

/// Holds the rugby ball in the test's user world for `seconds`, the world stepping at `step_s`
/// in calls of `frame_s` (frame_s == step_s: one internal step per call, no substeps).
HoldOutcome HoldRugbyAtStep(const ControllerOptions& options, double seconds, double step_s,
                            double frame_s) {
  RugbyInUserWorld scene;
  HoldOutcome out;
  {
    GraspAttachment attachment(scene.w.world);
    scene.Attach(&attachment);
    GraspController controller(attachment, options);
    out.enable = controller.Enable();
    const int max_substeps = static_cast<int>(std::ceil(frame_s / step_s - 1e-9)) + 1;
    const int frames = static_cast<int>(std::lround(seconds / frame_s));
    for (int f = 0; out.enable.ok() && f < frames; ++f)
      scene.w.world.stepSimulation(frame_s, max_substeps, step_s);
    out.metrics = controller.metrics();
  }
  return out;
}

constexpr double kPybulletStep = 1.0 / 240.0;

TEST(GraspControllerStepTest, HoldsAtPybulletsStepWithAndWithoutSubsteps) {
  // The default (auto) law is implicit at 1/240 s, stable at any step: one internal step per call
  // and also 1/60 s frames of four 1/240 s substeps, the ball stays within 2 mm (the issue's
  // bound, well inside the validator's 5 mm) with every contact kept, and no warning is given.
  for (const double frame : {kPybulletStep, 1.0 / 60.0}) {
    ControllerOptions options;
    options.time_step_s = kPybulletStep;
    const HoldOutcome r = HoldRugbyAtStep(options, 2.2, kPybulletStep, frame);
    ASSERT_TRUE(r.enable.ok()) << r.enable.message;
    EXPECT_TRUE(r.enable.warnings.empty()) << r.enable.warnings.front();
    ExpectHeld(r.metrics);
    EXPECT_LT(r.metrics.max_translation_mm, 2.0);
    EXPECT_TRUE(r.metrics.step_warning.empty()) << r.metrics.step_warning;
    EXPECT_TRUE(std::isinf(r.metrics.largest_stable_step_s));
    std::printf("1/240 s steps in %.4g s frames: %.6f mm / %.6f deg max\n", frame,
                r.metrics.max_translation_mm, r.metrics.max_rotation_deg);
  }
}

TEST(GraspControllerStepTest, TheExplicitLawWarnsPastItsStableStepAndTheGraspDrops) {
  // The explicit law's limit on the bundled hands at the default gains (2.46 ms) lies between
  // the validator's 2 ms and 1/240 s, where the grasp drops. Enable() names the limit, the first
  // tick at 1/240 s records it, and the grasp is reported dropped.
  ControllerOptions options;
  options.impedance_law = physics::ImpedanceLaw::kExplicit;
  options.time_step_s = kPybulletStep;
  const HoldOutcome r = HoldRugbyAtStep(options, 1.0, kPybulletStep, kPybulletStep);
  ASSERT_TRUE(r.enable.ok()) << r.enable.message;
  const double limit = r.metrics.largest_stable_step_s;
  EXPECT_GT(limit, 2e-3);
  EXPECT_LT(limit, kPybulletStep);
  ASSERT_EQ(r.enable.warnings.size(), 1u);
  EXPECT_NE(r.enable.warnings[0].find("largest step"), std::string::npos) << r.enable.warnings[0];
  char limit_text[32];
  std::snprintf(limit_text, sizeof(limit_text), "%.4g s", limit);
  EXPECT_NE(r.enable.warnings[0].find(limit_text), std::string::npos) << r.enable.warnings[0];
  EXPECT_EQ(r.metrics.step_warning, r.enable.warnings[0]);
  EXPECT_EQ(r.metrics.state, ControllerState::kDropped);
  // Below the limit the same law says nothing.
  ControllerOptions fine = options;
  fine.time_step_s = 0.9 * limit;
  const HoldOutcome held = HoldRugbyAtStep(fine, 0.3, 0.9 * limit, 0.9 * limit);
  EXPECT_TRUE(held.enable.warnings.empty());
  EXPECT_TRUE(held.metrics.step_warning.empty());
  EXPECT_EQ(held.metrics.state, ControllerState::kRunning) << held.metrics.drop_reason;
}

// What the drop callback saw.
struct DropLog {
  int calls = 0;
  ControllerState state = ControllerState::kDisabled;
  double at_s = -1.0;
  double time_s = -1.0;
  std::string reason;
};

TEST(GraspControllerDropTest, ZeroTorquesDropTheBallAndTheStateAndCallbackSaySo) {
  // pd_only with zero gains applies no torque but the hands' gravity compensation: the ball
  // falls out of the hands. It is reported dropped once, in the step where its drift first
  // passes 5 mm: free fall reaches 5 mm after sqrt(2 x 5 mm / g) = 32 ms, the fingers' friction
  // can only delay it, and within the first 0.5 s it must happen.
  ControllerOptions options;
  options.mode = physics::ControlMode::kPdOnly;
  options.gains = physics::JointGains{0.0, 0.0};
  DropLog log;
  options.on_drop = [&log](const GraspMetrics& m) {
    ++log.calls;
    log.state = m.state;
    log.at_s = m.dropped_at_s;
    log.time_s = m.time_s;
    log.reason = m.drop_reason;
  };
  const HoldOutcome r = HoldRugbyAtStep(options, 1.0, 1e-3, 1e-3);
  ASSERT_TRUE(r.enable.ok()) << r.enable.message;
  EXPECT_EQ(log.calls, 1);
  EXPECT_EQ(log.state, ControllerState::kDropped);
  EXPECT_GT(log.at_s, 0.032 - 1e-9);
  EXPECT_LT(log.at_s, 0.5);
  EXPECT_DOUBLE_EQ(log.at_s, log.time_s);  // the time of the step it happened in
  EXPECT_NE(log.reason.find("translation"), std::string::npos) << log.reason;
  EXPECT_EQ(r.metrics.state, ControllerState::kDropped);
  EXPECT_EQ(r.metrics.dropped_at_s, log.at_s);  // the first drop is kept
  EXPECT_GT(r.metrics.max_translation_mm, 5.0);
}

TEST(GraspControllerDropTest, AHeldGraspIsNotReportedDroppedAndResetReturnsToRunning) {
  // The negative control of the test above: the default controller holds, no callback.
  ControllerOptions options;
  int calls = 0;
  options.on_drop = [&calls](const GraspMetrics&) { ++calls; };
  RugbyInUserWorld scene;
  GraspAttachment attachment(scene.w.world);
  scene.Attach(&attachment);
  GraspController controller(attachment, options);
  ASSERT_TRUE(controller.Enable().ok());
  scene.w.Step(500);
  EXPECT_EQ(calls, 0);
  EXPECT_EQ(controller.metrics().state, ControllerState::kRunning);
  // A tighter threshold than the grasp's drift makes it drop; ResetMetrics starts over.
  controller.Disable();
  options.drop_thresholds.max_translation_mm = 1e-9;
  GraspController strict(attachment, options);
  ASSERT_TRUE(strict.Enable().ok());
  scene.w.Step(50);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(strict.metrics().state, ControllerState::kDropped);
  strict.ResetMetrics();
  EXPECT_EQ(strict.metrics().state, ControllerState::kRunning);
  EXPECT_TRUE(strict.metrics().drop_reason.empty());
  strict.Disable();
  attachment.Detach();
}

}  // namespace
}  // namespace bigrasp::plugin
