// The embedding controller's robust planning (ControllerOptions::planning): every solve it makes
// plans in the cones of mu (1 - margin) while the world keeps mu, friction use is measured
// against the world's mu, and the scenario keys solve.friction_margin and
// solve.min_normal_force_n reach the controller through ApplyTo. The scenes are the scenario files'
// grasps in physics::SimulationWorld, the world the validator holds them in (1 ms steps, 100
// iterations, exact fingertip contacts).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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
#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin {
namespace {

const std::string kSource = BIGRASP_SOURCE_DIR;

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
  explicit ScenarioWorld(const std::string& scenario_file)
      : scenario_(LoadScenario(kSource + "/configs/" + scenario_file)),
        model_(MakeModel(scenario_.scene.object)),
        body_(model_.MakeRigidBody(scenario_.scene.object.X_WO, scenario_.scene.mu)) {
    world_.world().addRigidBody(body_.get());
    attachment_ = std::make_unique<GraspAttachment>(world_.world());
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
                          std::optional<physics::PlanningOptions> planning = std::nullopt) {
  ScenarioWorld w(file);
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
  // detergent_a, a bottle grasp that drops when planned at mu itself: with the default robust
  // planning the embedded controller holds it within the hold targets (<= 2 mm, <= 1 deg, no
  // contact lost, no friction violation), as `bigrasp validate` does. Planned on the cone
  // boundary (PlanningOptions::None()) the validator drops it; the controller's re-solves on
  // moving contacts keep the bottle in the hand, but contacts creep off and are lost, which
  // fails the validator's verdict (physics::HoldThresholds::allow_contact_loss is false).
  const GraspMetrics with = HoldScenario("detergent_a.yaml");
  EXPECT_EQ(with.state, ControllerState::kRunning) << with.message;
  EXPECT_EQ(with.planning_mu, 0.4 * (1.0 - physics::PlanningOptions().friction_margin));
  EXPECT_LE(with.max_translation_mm, 2.0);
  EXPECT_LE(with.max_rotation_deg, 1.0);
  EXPECT_EQ(with.contacts_lost, 0);
  EXPECT_EQ(with.friction_violation_steps, 0);
  const GraspMetrics without = HoldScenario("detergent_a.yaml", physics::PlanningOptions::None());
  EXPECT_EQ(without.planning_mu, 0.4);
  const physics::HoldThresholds limits;
  const bool held = without.max_translation_mm <= limits.max_translation_mm &&
                    without.max_rotation_deg <= limits.max_rotation_deg &&
                    without.contacts_lost == 0;
  EXPECT_FALSE(held) << without.max_translation_mm << " mm, " << without.max_rotation_deg
                     << " deg, " << without.contacts_lost << " lost";
  std::printf(
      "detergent_a in the controller: default planning: %.6f mm / %.6f deg, lost %d, %d "
      "solves; margin 0: %.3f mm / %.3f deg, lost %d, %d solves\n",
      with.max_translation_mm, with.max_rotation_deg, with.contacts_lost, with.solves,
      without.max_translation_mm, without.max_rotation_deg, without.contacts_lost, without.solves);
}

}  // namespace
}  // namespace bigrasp::plugin
