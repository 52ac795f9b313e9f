#include "bigrasp/plugin/scenario.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/problem_json.h"

namespace bigrasp::plugin {
namespace {

const std::string kSource = BIGRASP_SOURCE_DIR;
const char* const kScenarios[] = {"rugby_symmetric", "rugby_semisymmetric", "rugby_irregular",
                                  "detergent_a",     "detergent_b",         "detergent_c"};

std::string ConfigPath(const std::string& name) { return kSource + "/configs/" + name + ".yaml"; }

// A small valid scenario; each error test breaks one line of it. Line numbers
// in the comments are the 1-based lines the parser must report.
std::string ValidText() {
  return "name: test_scene\n"                                        // 1
         "mu: 0.4\n"                                                 // 2
         "object:\n"                                                 // 3
         "  shape: ellipsoid\n"                                      // 4
         "  semi_axes: [0.14, 0.09, 0.09]\n"                         // 5
         "  weight_n: 2.13858\n"                                     // 6
         "hands:\n"                                                  // 7
         "  - name: right\n"                                         // 8
         "    urdf: assets/hands/right_hand.urdf\n"                  // 9
         "    base_pose: {xyz: [0.1, -0.125, 0], rpy: [0, 0, 0]}\n"  // 10
         "    grasp:\n"                                              // 11
         "      mode: contact_targets\n"                             // 12
         "      targets:\n"                                          // 13
         "        index: {angles_deg: [-110, -30]}\n"                // 14
         "solve: {method: exact, cost: l2}\n"                        // 15
         "validate:\n"                                               // 16
         "  mode: torque\n"                                          // 17
         "  hold_s: 1.5\n"                                           // 18
         "  thresholds: {max_translation_mm: 2}\n"                   // 19
         "expect:\n"                                                 // 20
         "  solver_status: optimal\n"                                // 21
         "  min_capacity: 1.5\n";                                    // 22
}

// Replaces the first occurrence of `from` (which must exist) by `to`.
std::string Edit(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The parse error for `text` (relative paths against the source tree).
std::string ErrorOf(const std::string& text, int* line = nullptr) {
  try {
    ParseScenario(text, "configs/x.yaml", kSource);
  } catch (const ScenarioError& e) {
    if (line != nullptr) *line = e.line();
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return "";
}

TEST(ScenarioTest, ParsesEveryField) {
  const Scenario s = ParseScenario(ValidText(), "configs/x.yaml", kSource);
  EXPECT_EQ(s.name, "test_scene");
  EXPECT_EQ(s.scene.name, "test_scene");
  EXPECT_EQ(s.scene.mu, 0.4);
  EXPECT_EQ(s.scene.object.shape, physics::ObjectShape::kEllipsoid);
  EXPECT_EQ(s.scene.object.semi_axes_m, Eigen::Vector3d(0.14, 0.09, 0.09));
  // weight / g with g = 9.81: one division, so exact to rounding.
  EXPECT_DOUBLE_EQ(s.scene.object.mass_kg, 2.13858 / 9.81);
  EXPECT_NEAR(s.scene.object.mass_kg, 0.218, 1e-12);
  ASSERT_EQ(s.scene.hands.size(), 1u);
  const physics::HandSpec& hand = s.scene.hands[0];
  EXPECT_EQ(hand.name, "right");
  // Relative paths resolve against the base directory, normalised.
  EXPECT_EQ(hand.urdf_path, kSource + "/assets/hands/right_hand.urdf");
  EXPECT_TRUE(std::filesystem::exists(hand.urdf_path));
  EXPECT_EQ(hand.X_WR.translation(), Eigen::Vector3d(0.1, -0.125, 0));
  EXPECT_TRUE(hand.X_WR.linear().isIdentity(0.0));
  EXPECT_EQ(hand.setup.mode, physics::GraspSetupMode::kContactTargets);
  ASSERT_EQ(hand.setup.targets.count("index"), 1u);
  const physics::ContactTarget& t = hand.setup.targets.at("index");
  EXPECT_EQ(t.kind, physics::ContactTarget::Kind::kAngles);
  EXPECT_DOUBLE_EQ(t.azimuth_rad, -110 * M_PI / 180);
  EXPECT_DOUBLE_EQ(t.elevation_rad, -30 * M_PI / 180);
  EXPECT_EQ(s.solve.method, gfo::Method::kExact);
  EXPECT_EQ(s.solve.cost, gfo::Cost::kL2);
  EXPECT_EQ(s.validate.mode, std::optional<std::string>("torque"));
  EXPECT_EQ(s.validate.hold_s, std::optional<double>(1.5));
  EXPECT_EQ(s.validate.max_translation_mm, std::optional<double>(2.0));
  EXPECT_FALSE(s.validate.kp.has_value());
  EXPECT_TRUE(s.has_expect);
  EXPECT_EQ(s.expect.solver_status, std::optional<std::string>("optimal"));
  EXPECT_EQ(s.expect.min_capacity, std::optional<double>(1.5));
  EXPECT_FALSE(s.expect.verdict.has_value());
}

TEST(ScenarioTest, RotationsFollowTheUrdfConvention) {
  // rpy = (0, 0, 90 deg) turns x onto y; the same as quat (cos 45, 0, 0, sin 45).
  const double h = std::sqrt(0.5);
  const Scenario a =
      ParseScenario(Edit(ValidText(), "rpy: [0, 0, 0]", "rpy_deg: [0, 0, 90]"), "a.yaml", kSource);
  const Scenario b =
      ParseScenario(Edit(ValidText(), "rpy: [0, 0, 0]",
                         "quat_wxyz: [" + std::to_string(h) + ", 0, 0, " + std::to_string(h) + "]"),
                    "b.yaml", kSource);
  const Eigen::Vector3d x_in_W = a.scene.hands[0].X_WR.linear() * Eigen::Vector3d::UnitX();
  EXPECT_TRUE(x_in_W.isApprox(Eigen::Vector3d::UnitY(), 1e-15)) << x_in_W.transpose();
  // std::to_string keeps 6 digits, so the quaternion is normalised from |q| = 1 - 1e-7.
  EXPECT_TRUE(a.scene.hands[0].X_WR.linear().isApprox(b.scene.hands[0].X_WR.linear(), 1e-6));
  // Roll then pitch then yaw about fixed axes: R = Rz Ry Rx.
  const Scenario c =
      ParseScenario(Edit(ValidText(), "rpy: [0, 0, 0]", "rpy: [0.1, 0.2, 0.3]"), "c.yaml", kSource);
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  EXPECT_TRUE(c.scene.hands[0].X_WR.linear().isApprox(expected, 1e-15));
}

TEST(ScenarioTest, UnknownKeyNamesFileLineAndField) {
  int line = 0;
  const std::string e = ErrorOf(
      Edit(ValidText(), "  weight_n: 2.13858\n", "  weight_n: 2.13858\n  colour: red\n"), &line);
  EXPECT_EQ(line, 7);
  EXPECT_NE(e.find("configs/x.yaml:7: object.colour: unknown key"), std::string::npos) << e;
}

TEST(ScenarioTest, WrongTypeNamesFileLineAndField) {
  int line = 0;
  std::string e = ErrorOf(Edit(ValidText(), "xyz: [0.1, -0.125, 0]", "xyz: [0.1, -0.125]"), &line);
  EXPECT_EQ(line, 10);
  EXPECT_NE(e.find("configs/x.yaml:10: hands[0].base_pose.xyz: expected 3 numbers"),
            std::string::npos)
      << e;
  e = ErrorOf(Edit(ValidText(), "mu: 0.4", "mu: high"), &line);
  EXPECT_EQ(line, 2);
  EXPECT_NE(e.find("configs/x.yaml:2: mu: expected a number"), std::string::npos) << e;
  e = ErrorOf(Edit(ValidText(), "  hold_s: 1.5", "  hold_s: [1.5]"), &line);
  EXPECT_NE(e.find(":18: validate.hold_s: expected a number"), std::string::npos) << e;
  e = ErrorOf(Edit(ValidText(), "cost: l2", "cost: l3"), &line);
  EXPECT_NE(e.find(":15: solve.cost: expected one of linf | l2"), std::string::npos) << e;
}

TEST(ScenarioTest, NonFiniteAndOutOfRangeValues) {
  int line = 0;
  std::string e = ErrorOf(Edit(ValidText(), "mu: 0.4", "mu: .nan"), &line);
  EXPECT_EQ(line, 2);
  EXPECT_NE(e.find("mu: not finite"), std::string::npos) << e;
  e = ErrorOf(Edit(ValidText(), "semi_axes: [0.14, 0.09, 0.09]", "semi_axes: [0.14, .inf, 0.09]"),
              &line);
  EXPECT_NE(e.find(":5: object.semi_axes[1]: not finite"), std::string::npos) << e;
  e = ErrorOf(Edit(ValidText(), "weight_n: 2.13858", "mass_kg: -0.2"), &line);
  EXPECT_EQ(line, 6);
  EXPECT_NE(e.find("object.mass_kg: must be > 0"), std::string::npos) << e;
  e = ErrorOf(Edit(ValidText(), "weight_n: 2.13858", "weight_n: 2.1\n  mass_kg: 0.2"), &line);
  EXPECT_NE(e.find("give exactly one of mass_kg and weight_n"), std::string::npos) << e;
  e = ErrorOf(Edit(ValidText(), "mu: 0.4", "mu: -0.1"), &line);
  EXPECT_NE(e.find("mu: must be >= 0"), std::string::npos) << e;
  e = ErrorOf(Edit(ValidText(), "rpy: [0, 0, 0]", "quat_wxyz: [1, 0, 0, 0.5]"), &line);
  EXPECT_NE(e.find("hands[0].base_pose.quat_wxyz: not a unit quaternion"), std::string::npos) << e;
}

// Found by tests/fuzz (corpus/scenario_parse/regression_escape_newline.yaml): for a NUL
// byte yaml-cpp's message ("unknown escape character: ...") holds control characters and a
// newline, and a value quoted in "got ..." can hold them too. Every message stays one line.
TEST(ScenarioTest, MessagesAreOneLineWhateverTheInputHolds) {
  int line = 0;
  const std::string nul_text = std::string("name: te\0st\n", 12) + "mu: 0.4\n";
  std::string e = ErrorOf(nul_text, &line);
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_NE(e.find("invalid YAML: unknown escape character: "), std::string::npos) << e;
  for (const char c : e) EXPECT_GE(static_cast<unsigned char>(c), 0x20) << e;
  e = ErrorOf(Edit(ValidText(), "mu: 0.4", "mu: \"0.4\\tx\\ny\""), &line);
  EXPECT_EQ(line, 2);
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_NE(e.find("mu: expected a number"), std::string::npos) << e;
}

// The validate block has the upper bounds of physics::ValidatorOptions, reported with the line.
TEST(ScenarioTest, DurationsAndStepsHaveUpperBounds) {
  int line = 0;
  std::string e = ErrorOf(Edit(ValidText(), "hold_s: 1.5", "hold_s: 1e9"), &line);
  EXPECT_EQ(line, 18);
  EXPECT_NE(e.find("validate.hold_s: must be <= 3600 s (got 1e9)"), std::string::npos) << e;
  e = ErrorOf(Edit(ValidText(), "hold_s: 1.5", "time_step_s: 10"), &line);
  EXPECT_EQ(line, 18);
  EXPECT_NE(e.find("validate.time_step_s: must be <= 0.01 s"), std::string::npos) << e;
  e = ErrorOf(Edit(ValidText(), "hold_s: 1.5", "settle_s: 3601"), &line);
  EXPECT_NE(e.find("validate.settle_s: must be <= 3600 s"), std::string::npos) << e;
  e = ErrorOf(Edit(ValidText(), "hold_s: 1.5", "solver_iterations: 10001"), &line);
  EXPECT_NE(e.find("validate.solver_iterations: must be <= 10000"), std::string::npos) << e;
  e = ErrorOf(Edit(ValidText(), "hold_s: 1.5", "ramp_steps: 1001"), &line);
  EXPECT_NE(e.find("validate.ramp_steps: must be <= 1000"), std::string::npos) << e;
  // A margin of the whole cone would plan frictionless forces against a friction grasp.
  e = ErrorOf(Edit(ValidText(), "hold_s: 1.5", "friction_margin: 1"), &line);
  EXPECT_NE(e.find("validate.friction_margin: must be in [0, 1)"), std::string::npos) << e;
  e = ErrorOf(Edit(ValidText(), "hold_s: 1.5", "solver_residual_threshold: 0.001"), &line);
  EXPECT_NE(e.find("validate.solver_residual_threshold: must be <= 0.0001 (m/s)^2"),
            std::string::npos)
      << e;
  // The bounds themselves are accepted.
  const Scenario s = ParseScenario(
      Edit(ValidText(), "hold_s: 1.5", "hold_s: 3600\n  settle_s: 3600\n  time_step_s: 0.01"),
      "configs/x.yaml", kSource);
  ASSERT_TRUE(s.validate.hold_s.has_value());
  EXPECT_EQ(*s.validate.hold_s, 3600.0);
  EXPECT_EQ(*s.validate.time_step_s, 0.01);
  // IK caps (physics::InverseKinematicsOptions::kMaxIterations, kMaxSeeds).
  e = ErrorOf(Edit(ValidText(), "mode: contact_targets\n",
                   "mode: contact_targets\n      ik: {max_iterations: 1000000}\n"),
              &line);
  EXPECT_NE(e.find("ik.max_iterations: must be <= 10000"), std::string::npos) << e;
}

TEST(ScenarioTest, CreaseKeysReachTheGraspSetup) {
  // Absent: physics::CreaseClearance's defaults (1.5 mm, 2 deg).
  const Scenario d = ParseScenario(ValidText(), "configs/x.yaml", kSource);
  EXPECT_EQ(d.scene.hands[0].setup.creases.clearance_m, physics::CreaseClearance().clearance_m);
  EXPECT_EQ(d.scene.hands[0].setup.creases.min_angle_rad, physics::CreaseClearance().min_angle_rad);
  const Scenario s = ParseScenario(
      Edit(ValidText(), "mode: contact_targets\n",
           "mode: contact_targets\n      crease_clearance_m: 0.002\n      crease_angle_deg: 5\n"),
      "configs/x.yaml", kSource);
  EXPECT_EQ(s.scene.hands[0].setup.creases.clearance_m, 0.002);
  EXPECT_NEAR(s.scene.hands[0].setup.creases.min_angle_rad, 5.0 * M_PI / 180.0, 1e-15);
  // Only where targets are placed.
  const std::string e = ErrorOf(Edit(Edit(ValidText(), "mode: contact_targets", "mode: auto_close"),
                                     "      targets:\n        index: {angles_deg: [-110, -30]}\n",
                                     "      crease_clearance_m: 0.002\n"));
  EXPECT_NE(e.find("hands[0].grasp.crease_clearance_m: only for mode: contact_targets"),
            std::string::npos)
      << e;
}

TEST(ScenarioTest, MissingKeysAndFiles) {
  int line = 0;
  std::string e = ErrorOf(Edit(ValidText(), "mu: 0.4\n", ""), &line);
  EXPECT_NE(e.find("mu: required key is missing"), std::string::npos) << e;
  e = ErrorOf(Edit(ValidText(), "right_hand.urdf", "no_such_hand.urdf"), &line);
  EXPECT_EQ(line, 9);
  EXPECT_NE(e.find("hands[0].urdf: file not found"), std::string::npos) << e;
  e = ErrorOf(Edit(ValidText(), "        index: {angles_deg: [-110, -30]}\n", ""), &line);
  EXPECT_NE(e.find("hands[0].grasp.targets"), std::string::npos) << e;
  // The scenario file itself.
  try {
    LoadScenario(kSource + "/configs/does_not_exist.yaml");
    ADD_FAILURE() << "no error";
  } catch (const ScenarioError& err) {
    EXPECT_EQ(std::string(err.what()), kSource + "/configs/does_not_exist.yaml: file not found");
  }
}

TEST(ScenarioTest, TruncatedYamlNamesTheLine) {
  int line = 0;
  // Cut the file inside a flow mapping: the parser reports where it gave up.
  const std::string text = ValidText().substr(0, ValidText().find("rpy: [0, 0, 0]}") + 6);
  const std::string e = ErrorOf(text, &line);
  EXPECT_GE(line, 10);
  EXPECT_NE(e.find("configs/x.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("invalid YAML"), std::string::npos) << e;
  // An empty file.
  EXPECT_NE(ErrorOf("").find("empty scenario file"), std::string::npos);
}

TEST(ScenarioTest, DuplicateKeysAndModeMismatch) {
  int line = 0;
  std::string e = ErrorOf(Edit(ValidText(), "mu: 0.4\n", "mu: 0.4\nmu: 0.5\n"), &line);
  EXPECT_EQ(line, 3);
  EXPECT_NE(e.find("mu: duplicate key"), std::string::npos) << e;
  e = ErrorOf(Edit(ValidText(), "mode: contact_targets", "mode: auto_close"), &line);
  EXPECT_NE(e.find("hands[0].grasp.targets: only for mode: contact_targets"), std::string::npos)
      << e;
}

TEST(ScenarioTest, PlanningKeysAndTheRobustnessSuite) {
  // solve.friction_margin and solve.min_normal_force_n set the planning; without them the
  // planner's nominal values stay.
  physics::ValidatorOptions defaults;
  ApplyTo(ParseScenario(ValidText(), "x.yaml", kSource), &defaults);
  EXPECT_EQ(defaults.planning.friction_margin, physics::PlanningOptions().friction_margin);
  EXPECT_EQ(defaults.planning.min_normal_force_N, physics::PlanningOptions().min_normal_force_N);
  EXPECT_TRUE(defaults.stiffness_from_plan);
  EXPECT_FALSE(defaults.robustness);

  const Scenario s =
      ParseScenario(Edit(Edit(ValidText(), "cost: l2}",
                              "cost: l2, friction_margin: 0.07, min_normal_force_n: 0.3}"),
                         "  hold_s: 1.5\n", "  hold_s: 1.5\n  robustness: true\n  kp: 3\n"),
                    "x.yaml", kSource);
  EXPECT_EQ(s.solve.planning.friction_margin, 0.07);
  EXPECT_EQ(s.solve.planning.min_normal_force_N, 0.3);
  physics::ValidatorOptions options;
  ApplyTo(s, &options);
  EXPECT_EQ(options.planning.friction_margin, 0.07);
  EXPECT_EQ(options.planning.min_normal_force_N, 0.3);
  EXPECT_TRUE(options.robustness);
  // A stiffness the file fixes is held for every plan (torque mode here: its own gains).
  EXPECT_FALSE(options.stiffness_from_plan);

  int line = 0;
  std::string e =
      ErrorOf(Edit(ValidText(), "cost: l2}", "cost: l2, min_normal_force_n: -1}"), &line);
  EXPECT_NE(e.find("solve.min_normal_force_n"), std::string::npos) << e;
  EXPECT_EQ(line, 15);
  e = ErrorOf(Edit(ValidText(), "cost: l2}", "cost: l2, friction_margin: 1}"), &line);
  EXPECT_NE(e.find("solve.friction_margin: must be in [0, 1)"), std::string::npos) << e;
  // The older spelling validate.friction_margin means the same, but not both at once.
  const Scenario old = ParseScenario(
      Edit(ValidText(), "  hold_s: 1.5\n", "  hold_s: 1.5\n  friction_margin: 0.04\n"), "x.yaml",
      kSource);
  EXPECT_EQ(old.solve.planning.friction_margin, 0.04);
  e = ErrorOf(Edit(Edit(ValidText(), "cost: l2}", "cost: l2, friction_margin: 0.1}"),
                   "  hold_s: 1.5\n", "  hold_s: 1.5\n  friction_margin: 0.04\n"),
              &line);
  EXPECT_NE(e.find("validate.friction_margin: also given as solve.friction_margin"),
            std::string::npos)
      << e;
  e = ErrorOf(Edit(ValidText(), "  min_capacity: 1.5\n", "  robustness_verdict: maybe\n"), &line);
  EXPECT_NE(e.find("expect.robustness_verdict"), std::string::npos) << e;
  const Scenario expects =
      ParseScenario(Edit(ValidText(), "  min_capacity: 1.5\n",
                         "  robustness_verdict: pass\n  max_robustness_translation_mm: 2\n"),
                    "x.yaml", kSource);
  EXPECT_TRUE(expects.expect.checks_robustness());
  EXPECT_EQ(*expects.expect.max_robustness_translation_mm, 2.0);
}

TEST(ScenarioTest, ValidateMapsOntoValidatorOptions) {
  Scenario s = ParseScenario(
      Edit(ValidText(), "  mode: torque\n",
           "  mode: impedance\n  kp: 20\n  kd: 0.01\n  directions: 6\n  ramp_steps: 10\n"
           "  friction_margin: 0.02\n  solver_residual_threshold: 1e-16\n  start_s: 0.02\n"
           "  start_max_step_s: 0.0005\n"),
      "x.yaml", kSource);
  physics::ValidatorOptions options;
  const physics::JointGains torque_before = options.torque_gains;
  ApplyTo(s, &options);
  EXPECT_EQ(options.mode, physics::ControlMode::kImpedance);
  EXPECT_EQ(options.impedance_gains.kp, 20.0);
  EXPECT_EQ(options.impedance_gains.kd, 0.01);
  EXPECT_EQ(options.torque_gains.kp, torque_before.kp);  // other modes untouched
  EXPECT_EQ(options.hold_s, 1.5);
  EXPECT_EQ(options.directions, 6);
  EXPECT_EQ(options.ramp_steps, 10);
  EXPECT_EQ(options.planning.friction_margin, 0.02);
  EXPECT_EQ(options.solver_residual_threshold, 1e-16);
  EXPECT_EQ(options.start_s, 0.02);
  EXPECT_EQ(options.start_max_step_s, 0.0005);
  EXPECT_EQ(options.thresholds.max_translation_mm, 2.0);
  EXPECT_EQ(options.solve.cost, gfo::Cost::kL2);
  std::string why;
  EXPECT_TRUE(options.IsValid(&why)) << why;
}

TEST(ScenarioTest, SixPaperScenariosParse) {
  for (const char* name : kScenarios) {
    SCOPED_TRACE(name);
    const Scenario s = LoadScenario(ConfigPath(name));
    EXPECT_EQ(s.name, name);
    EXPECT_EQ(s.scene.mu, 0.4);
    ASSERT_EQ(s.scene.hands.size(), 2u);
    const bool rugby = std::string(name).rfind("rugby", 0) == 0;
    // The paper's weights at g = 9.81 m/s^2.
    EXPECT_DOUBLE_EQ(s.scene.object.mass_kg, (rugby ? 2.13858 : 2.923) / 9.81);
    for (const physics::HandSpec& hand : s.scene.hands) {
      EXPECT_EQ(hand.setup.mode, physics::GraspSetupMode::kContactTargets);
      EXPECT_EQ(hand.setup.targets.size(), 4u);
    }
    EXPECT_TRUE(s.has_expect);
    EXPECT_EQ(s.expect.solver_status, std::optional<std::string>("optimal"));
    EXPECT_TRUE(s.expect.min_capacity.has_value());
  }
}

// Building the scenes runs IK and FCL on the real hands and objects.
TEST(ScenarioTest, SixPaperScenariosHaveEightContactsAndSolveOptimal) {
  for (const char* name : kScenarios) {
    SCOPED_TRACE(name);
    const Scenario s = LoadScenario(ConfigPath(name));
    const std::unique_ptr<physics::GraspScene> scene = physics::BuildGraspScene(s.scene);
    ASSERT_EQ(scene->contacts().size(), 8u);
    for (int h = 0; h < 2; ++h) {
      int in_hand = 0;
      for (const physics::SceneContact& c : scene->contacts()) in_hand += c.hand_index == h;
      EXPECT_EQ(in_hand, 4);
    }
    const gfo::GraspProblem problem = physics::ToGraspProblem(*scene);
    std::string why;
    ASSERT_TRUE(problem.IsValid(&why)) << why;
    // The wrench is exactly the weight: m g with m = W / 9.81 and g = (0, 0, -9.81).
    EXPECT_NEAR(problem.w_e[2], -(std::string(name).rfind("rugby", 0) == 0 ? 2.13858 : 2.923),
                1e-12);
    // The exported JSON reads back (the reader rejects unknown fields, also in "scene").
    const gfo::GraspProblem read = ParseProblemJson(WriteProblemJson(problem), name);
    EXPECT_EQ(read.num_contacts(), 8);
    EXPECT_EQ(read.contacts[3].J_WC, problem.contacts[3].J_WC);
    gfo::SolveOptions options;
    options.method = s.solve.method;
    options.cost = s.solve.cost;
    const gfo::GraspSolution solution = gfo::Solve(problem, options);
    EXPECT_EQ(solution.status, gfo::SolveStatus::kOptimal) << solution.message;
    EXPECT_GE(solution.capacity, *s.expect.min_capacity);
  }
}

// The hand keys for a URDF that lacks what the simulation needs.
TEST(ScenarioTest, HandKeysForMissingUrdfValues) {
  const std::string hand_keys =
      "    grasp:\n"
      "      mode: contact_targets\n"
      "      targets:\n"
      "        index: {angles_deg: [-110, -30]}\n"
      "    inertia_density_kg_m3: 1100\n"
      "    effort_limits_nm: {right_index_joint_0: 0.5, right_index_joint_1: 0.6}\n"
      "    fingertips:\n"
      "      index: {link: right_index_tip, tip_radius_m: 0.012}\n"
      "      thumb: {link: right_thumb_tip, tip_radius_m: 0.012}\n";
  const std::string text = Edit(ValidText(),
                                "    grasp:\n"
                                "      mode: contact_targets\n"
                                "      targets:\n"
                                "        index: {angles_deg: [-110, -30]}\n",
                                hand_keys);
  const Scenario s = ParseScenario(text, "configs/x.yaml", kSource);
  const physics::HandSpec& hand = s.scene.hands[0];
  EXPECT_EQ(hand.inertia_density_kg_m3, std::optional<double>(1100.0));
  EXPECT_FALSE(hand.mass_kg.has_value());
  EXPECT_FALSE(hand.effort_limit_nm.has_value());
  EXPECT_EQ(hand.effort_limits_nm.size(), 2u);
  EXPECT_EQ(hand.effort_limits_nm.at("right_index_joint_1"), 0.6);
  ASSERT_EQ(hand.fingertips.size(), 2u);
  EXPECT_EQ(hand.fingertips[1].finger, "thumb");
  EXPECT_EQ(hand.fingertips[1].link, "right_thumb_tip");
  EXPECT_EQ(hand.fingertips[1].radius_m, 0.012);

  const std::string one_number =
      Edit(text, "effort_limits_nm: {right_index_joint_0: 0.5, right_index_joint_1: 0.6}",
           "effort_limits_nm: 0.9");
  EXPECT_EQ(ParseScenario(one_number, "configs/x.yaml", kSource).scene.hands[0].effort_limit_nm,
            std::optional<double>(0.9));
  const std::string by_mass = Edit(text, "inertia_density_kg_m3: 1100", "mass_kg: 1.08");
  EXPECT_EQ(ParseScenario(by_mass, "configs/x.yaml", kSource).scene.hands[0].mass_kg,
            std::optional<double>(1.08));

  // Each bad value: one line naming the file, the line and the field.
  int line = 0;
  std::string e =
      ErrorOf(Edit(text, "inertia_density_kg_m3: 1100", "inertia_density_kg_m3: -1"), &line);
  EXPECT_NE(e.find("configs/x.yaml:15: hands[0].inertia_density_kg_m3: must be > 0"),
            std::string::npos)
      << e;
  e = ErrorOf(Edit(text, "    inertia_density_kg_m3: 1100\n",
                   "    inertia_density_kg_m3: 1100\n    mass_kg: 1\n"));
  EXPECT_NE(e.find("hands[0].mass_kg: give inertia_density_kg_m3 or mass_kg, not both"),
            std::string::npos)
      << e;
  e = ErrorOf(Edit(text, "right_index_joint_1: 0.6", "right_index_joint_1: 0"));
  EXPECT_NE(e.find("hands[0].effort_limits_nm.right_index_joint_1: must be > 0"), std::string::npos)
      << e;
  e = ErrorOf(Edit(text, "effort_limits_nm: {right_index_joint_0: 0.5, right_index_joint_1: 0.6}",
                   "effort_limits_nm: [0.5]"));
  EXPECT_NE(e.find("hands[0].effort_limits_nm: expected a number or a mapping"), std::string::npos)
      << e;
  e = ErrorOf(
      Edit(text, "{link: right_thumb_tip, tip_radius_m: 0.012}", "{link: right_thumb_tip}"));
  EXPECT_NE(e.find("hands[0].fingertips.thumb.tip_radius_m: required key is missing"),
            std::string::npos)
      << e;
  e = ErrorOf(Edit(text, "{link: right_thumb_tip, tip_radius_m: 0.012}",
                   "{link: right_thumb_tip, tip_radius_m: 0.012, radius: 1}"));
  EXPECT_NE(e.find("hands[0].fingertips.thumb.radius: unknown key"), std::string::npos) << e;

  // center_m: the sphere's centre in the link frame, 3 numbers; unset when not given.
  EXPECT_FALSE(hand.fingertips[1].p_LS.has_value());
  const std::string centred = Edit(text, "{link: right_thumb_tip, tip_radius_m: 0.012}",
                                   "{link: right_thumb_tip, tip_radius_m: 0.012, "
                                   "center_m: [0.001, -0.002, 0.03]}");
  const Scenario centred_scenario = ParseScenario(centred, "configs/x.yaml", kSource);
  const auto& tip = centred_scenario.scene.hands[0].fingertips[1];
  ASSERT_TRUE(tip.p_LS.has_value());
  EXPECT_EQ(*tip.p_LS, Eigen::Vector3d(0.001, -0.002, 0.03));
  e = ErrorOf(Edit(text, "{link: right_thumb_tip, tip_radius_m: 0.012}",
                   "{link: right_thumb_tip, tip_radius_m: 0.012, center_m: [0, 0.03]}"));
  EXPECT_NE(e.find("hands[0].fingertips.thumb.center_m: expected 3 numbers"), std::string::npos)
      << e;
}

// The keys reach the loaded hands (rugby_symmetric's right hand): renamed fingertips name the
// contacts; an effort limit for a joint whose URDF gives one is refused, naming the joint and key.
TEST(ScenarioTest, HandKeysReachTheLoadedHands) {
  std::ifstream in(ConfigPath("rugby_symmetric"));
  std::stringstream buffer;
  buffer << in.rdbuf();
  // Only the right hand, its index fingertip named "first".
  std::string text = buffer.str();
  text = text.substr(0, text.find("  - name: left")) + "solve: {method: exact, cost: linf}\n";
  text = Edit(text, "    grasp:\n",
              "    fingertips:\n"
              "      first: {link: right_index_tip, tip_radius_m: 0.012}\n"
              "    grasp:\n");
  text = Edit(text, "        index:  {angles_deg: [-110, -30]}",
              "        first:  {angles_deg: [-110, -30]}");
  text = Edit(text, "        middle: {angles_deg: [-115, 0]}\n", "");
  text = Edit(text, "        ring:   {angles_deg: [-110, 30]}\n", "");
  text = Edit(text, "        thumb:  {angles_deg: [-60, -45]}\n", "");
  const std::string dir = kSource + "/configs";
  const Scenario s = ParseScenario(text, "configs/x.yaml", dir);
  const std::unique_ptr<physics::GraspScene> scene = physics::BuildGraspScene(s.scene);
  ASSERT_EQ(scene->fingertips(0).size(), 1u);
  EXPECT_EQ(scene->fingertips(0)[0].finger, "first");
  ASSERT_EQ(scene->contacts().size(), 1u);
  EXPECT_EQ(scene->contacts()[0].finger, "first");

  const std::string refill = Edit(text, "    grasp:\n",
                                  "    effort_limits_nm: {right_index_joint_0: 1.0}\n"
                                  "    grasp:\n");
  try {
    physics::BuildGraspScene(ParseScenario(refill, "configs/x.yaml", dir).scene);
    ADD_FAILURE() << "a positive URDF effort was replaced";
  } catch (const physics::GraspSceneError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("right_hand.urdf: joint 'right_index_joint_0': effort_limits_nm"),
              std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace bigrasp::plugin
