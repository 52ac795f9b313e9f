#include "bigrasp/plugin/scenario.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <set>
#include <sstream>

#include "bigrasp/gfo/internal/math_constants.h"
#include "bigrasp/physics/fingertip_fit.h"
#include "scenario_reader.h"

namespace bigrasp::plugin {
namespace internal {

using bigrasp::internal::kPi;

Eigen::Isometry3d ReadPose(const Reader& r, const YAML::Node& node, const std::string& field) {
  r.CheckMap(node, field, {"xyz", "quat_wxyz", "rpy", "rpy_deg"});
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (node["xyz"]) X.translation() = r.Numbers(node["xyz"], Reader::Join(field, "xyz"), 3);
  const int rotations =
      (node["quat_wxyz"] ? 1 : 0) + (node["rpy"] ? 1 : 0) + (node["rpy_deg"] ? 1 : 0);
  if (rotations > 1) r.Fail(node, field, "give at most one of quat_wxyz, rpy, rpy_deg");
  if (node["quat_wxyz"]) {
    const std::string f = Reader::Join(field, "quat_wxyz");
    const Eigen::VectorXd q = r.Numbers(node["quat_wxyz"], f, 4);
    // Hand-written quaternions carry a few digits; accept |q| within 1e-3 of 1 and
    // normalise, reject anything further off as a typo.
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      r.Fail(node["quat_wxyz"], f,
             "not a unit quaternion (|q| = " + std::to_string(q.norm()) + ")");
    }
    X.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  } else if (node["rpy"] || node["rpy_deg"]) {
    const bool degrees = static_cast<bool>(node["rpy_deg"]);
    const std::string key = degrees ? "rpy_deg" : "rpy";
    Eigen::Vector3d rpy = r.Numbers(node[key], Reader::Join(field, key), 3);
    if (degrees) rpy *= kPi / 180.0;
    // URDF convention: fixed axes x (roll), y (pitch), z (yaw): R = Rz Ry Rx.
    X.linear() = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
  }
  return X;
}

}  // namespace internal

namespace {

using bigrasp::internal::kPi;
using internal::Reader;
using internal::ReadObject;
using internal::ReadPose;

void ReadAutoClose(const Reader& r, const YAML::Node& node, const std::string& field,
                   physics::AutoCloseOptions* o) {
  r.CheckMap(node, field, {"step_rad", "max_travel_rad", "tolerance_m"});
  if (node["step_rad"]) o->step_rad = r.Positive(node["step_rad"], Reader::Join(field, "step_rad"));
  if (node["max_travel_rad"]) {
    o->max_travel_rad = r.Positive(node["max_travel_rad"], Reader::Join(field, "max_travel_rad"));
  }
  if (node["tolerance_m"]) {
    o->tolerance_m = r.Positive(node["tolerance_m"], Reader::Join(field, "tolerance_m"));
  }
  // AutoCloseOptions::IsValid's bound, here so that the message has the line.
  const double coarse_steps = o->max_travel_rad / o->step_rad;
  if (coarse_steps > physics::AutoCloseOptions::kMaxCoarseSteps) {
    std::ostringstream out;
    out << "max_travel_rad / step_rad = " << coarse_steps << " coarse steps, more than "
        << physics::AutoCloseOptions::kMaxCoarseSteps;
    r.Fail(node["step_rad"] ? node["step_rad"] : node, Reader::Join(field, "step_rad"), out.str());
  }
}

void ReadIk(const Reader& r, const YAML::Node& node, const std::string& field,
            physics::InverseKinematicsOptions* o) {
  r.CheckMap(node, field,
             {"damping_m", "max_iterations", "tolerance_m", "max_step_rad", "max_residual_m",
              "num_seeds"});
  if (node["damping_m"])
    o->damping_m = r.NonNegative(node["damping_m"], Reader::Join(field, "damping_m"));
  if (node["max_iterations"]) {
    o->max_iterations = r.Integer(node["max_iterations"], Reader::Join(field, "max_iterations"), 1,
                                  physics::InverseKinematicsOptions::kMaxIterations);
  }
  if (node["tolerance_m"]) {
    o->tolerance_m = r.Positive(node["tolerance_m"], Reader::Join(field, "tolerance_m"));
  }
  if (node["max_step_rad"]) {
    o->max_step_rad = r.Positive(node["max_step_rad"], Reader::Join(field, "max_step_rad"));
  }
  if (node["max_residual_m"]) {
    o->max_residual_m = r.Positive(node["max_residual_m"], Reader::Join(field, "max_residual_m"));
  }
  if (node["num_seeds"])
    o->num_seeds = r.Integer(node["num_seeds"], Reader::Join(field, "num_seeds"), 1,
                             physics::InverseKinematicsOptions::kMaxSeeds);
}

physics::ContactTarget ReadTarget(const Reader& r, const YAML::Node& node,
                                  const std::string& field) {
  r.CheckMap(node, field, {"point", "angles_deg"});
  const bool has_point = static_cast<bool>(node["point"]);
  const bool has_angles = static_cast<bool>(node["angles_deg"]);
  if (has_point == has_angles) r.Fail(node, field, "give exactly one of point and angles_deg");
  if (has_point) {
    return physics::ContactTarget::Point(r.Numbers(node["point"], Reader::Join(field, "point"), 3));
  }
  const Eigen::VectorXd angles =
      r.Numbers(node["angles_deg"], Reader::Join(field, "angles_deg"), 2);
  return physics::ContactTarget::Angles(angles[0] * kPi / 180.0, angles[1] * kPi / 180.0);
}

physics::GraspSetup ReadGrasp(const Reader& r, const YAML::Node& node, const std::string& field) {
  r.CheckMap(node, field,
             {"mode", "joint_positions", "fingers", "targets", "close_directions", "auto_close",
              "ik", "max_penetration_m", "crease_clearance_m", "crease_angle_deg"});
  physics::GraspSetup setup;
  const std::string mode_field = Reader::Join(field, "mode");
  const std::string mode = r.OneOf(r.Required(node, field, "mode"), mode_field,
                                   {"joint_positions", "auto_close", "contact_targets"});
  physics::ParseGraspSetupMode(mode, &setup.mode);
  if (node["joint_positions"]) {
    const std::string f = Reader::Join(field, "joint_positions");
    for (const auto& [joint, value] : r.Entries(node["joint_positions"], f)) {
      setup.joint_positions[joint] = r.Number(value, f + "." + joint);
    }
  }
  if (node["fingers"]) {
    const std::string f = Reader::Join(field, "fingers");
    const YAML::Node list = node["fingers"];
    if (!list.IsSequence() || list.size() == 0) r.Fail(list, f, "expected a list of finger names");
    std::set<std::string> seen;
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string name = r.String(list[i], Reader::Index(f, i));
      if (!seen.insert(name).second) r.Fail(list[i], Reader::Index(f, i), "finger listed twice");
      setup.fingers.push_back(name);
    }
  }
  const bool targets_mode = setup.mode == physics::GraspSetupMode::kContactTargets;
  const bool close_mode = setup.mode == physics::GraspSetupMode::kAutoClose;
  if (node["targets"]) {
    const std::string f = Reader::Join(field, "targets");
    if (!targets_mode) r.Fail(node["targets"], f, "only for mode: contact_targets");
    for (const auto& [finger, value] : r.Entries(node["targets"], f)) {
      setup.targets[finger] = ReadTarget(r, value, f + "." + finger);
    }
  } else if (targets_mode) {
    r.Fail(node, Reader::Join(field, "targets"), "required for mode: contact_targets");
  }
  if (node["close_directions"]) {
    const std::string f = Reader::Join(field, "close_directions");
    if (!close_mode) r.Fail(node["close_directions"], f, "only for mode: auto_close");
    for (const auto& [finger, joints] : r.Entries(node["close_directions"], f)) {
      std::map<std::string, double>& direction = setup.close_directions[finger];
      double norm2 = 0.0;
      for (const auto& [joint, value] : r.Entries(joints, f + "." + finger)) {
        direction[joint] = r.Number(value, f + "." + finger + "." + joint);
        norm2 += direction[joint] * direction[joint];
      }
      if (!(norm2 > 0)) r.Fail(joints, f + "." + finger, "direction is zero");
    }
  }
  if (node["auto_close"]) {
    const std::string f = Reader::Join(field, "auto_close");
    if (!close_mode) r.Fail(node["auto_close"], f, "only for mode: auto_close");
    ReadAutoClose(r, node["auto_close"], f, &setup.auto_close);
  }
  if (node["ik"]) {
    const std::string f = Reader::Join(field, "ik");
    if (!targets_mode) r.Fail(node["ik"], f, "only for mode: contact_targets");
    ReadIk(r, node["ik"], f, &setup.ik);
  }
  if (node["max_penetration_m"]) {
    setup.max_penetration_m =
        r.NonNegative(node["max_penetration_m"], Reader::Join(field, "max_penetration_m"));
  }
  if (node["crease_clearance_m"]) {
    const std::string f = Reader::Join(field, "crease_clearance_m");
    if (!targets_mode) r.Fail(node["crease_clearance_m"], f, "only for mode: contact_targets");
    setup.creases.clearance_m = r.NonNegative(node["crease_clearance_m"], f);
  }
  if (node["crease_angle_deg"]) {
    const std::string f = Reader::Join(field, "crease_angle_deg");
    if (!targets_mode) r.Fail(node["crease_angle_deg"], f, "only for mode: contact_targets");
    const double degrees = r.Number(node["crease_angle_deg"], f);
    if (!(degrees > 0.0 && degrees < 180.0))
      r.Fail(node["crease_angle_deg"], f, "must be in (0, 180)");
    setup.creases.min_angle_rad = degrees * kPi / 180.0;
  }
  return setup;
}

// `fingertips`: `auto` (a sphere fitted to the pad of each mesh fingertip, FitFingertipPads,
// the finger named after its link) or finger -> {link, tip_radius_m, center_m}.
std::vector<physics::FingertipOverride> ReadFingertips(
    const Reader& r, const YAML::Node& node, const std::string& f, const std::string& urdf,
    const std::map<std::string, std::string>& package_paths) {
  std::vector<physics::FingertipOverride> tips;
  if (node.IsScalar()) {
    if (node.Scalar() != "auto") {
      r.Fail(node, f, "expected auto or a mapping finger -> {link, tip_radius_m, center_m}");
    }
    try {
      for (const physics::FittedFingertip& fit : physics::FitFingertipPads(urdf, package_paths)) {
        tips.push_back({fit.link, fit.link, fit.pad.radius_m, fit.pad.p_LS});
      }
    } catch (const std::exception& e) {
      r.Fail(node, f, std::string("auto: ") + e.what());
    }
    return tips;
  }
  for (const auto& [finger, value] : r.Entries(node, f)) {
    const std::string g = f + "." + finger;
    r.CheckMap(value, g, {"link", "tip_radius_m", "center_m"});
    physics::FingertipOverride tip;
    tip.finger = finger;
    tip.link = r.String(r.Required(value, g, "link"), Reader::Join(g, "link"));
    if (tip.link.empty()) r.Fail(value["link"], Reader::Join(g, "link"), "empty link name");
    tip.radius_m =
        r.Positive(r.Required(value, g, "tip_radius_m"), Reader::Join(g, "tip_radius_m"));
    if (value["center_m"]) {
      tip.p_LS = Eigen::Vector3d(r.Numbers(value["center_m"], Reader::Join(g, "center_m"), 3));
    }
    tips.push_back(tip);
  }
  if (tips.empty()) r.Fail(node, f, "expected at least one finger");
  return tips;
}

physics::HandSpec ReadHand(const Reader& r, const YAML::Node& node, const std::string& field) {
  r.CheckMap(node, field,
             {"name", "urdf", "base_pose", "package_paths", "grasp", "inertia_density_kg_m3",
              "mass_kg", "effort_limits_nm", "fingertips"});
  physics::HandSpec hand;
  hand.name = r.String(r.Required(node, field, "name"), Reader::Join(field, "name"));
  if (hand.name.empty()) r.Fail(node["name"], Reader::Join(field, "name"), "empty name");
  hand.urdf_path = r.ExistingPath(r.Required(node, field, "urdf"), Reader::Join(field, "urdf"));
  hand.X_WR = ReadPose(r, r.Required(node, field, "base_pose"), Reader::Join(field, "base_pose"));
  if (node["package_paths"]) {
    const std::string f = Reader::Join(field, "package_paths");
    for (const auto& [package, dir] : r.Entries(node["package_paths"], f)) {
      hand.package_paths[package] = r.Directory(dir, f + "." + package);
    }
  }
  hand.setup = ReadGrasp(r, r.Required(node, field, "grasp"), Reader::Join(field, "grasp"));
  // What the URDF lacks (physics::UrdfLoadOptions of the same meaning).
  if (node["inertia_density_kg_m3"]) {
    const std::string f = Reader::Join(field, "inertia_density_kg_m3");
    hand.inertia_density_kg_m3 = r.Positive(node["inertia_density_kg_m3"], f);
  }
  if (node["mass_kg"]) {
    const std::string f = Reader::Join(field, "mass_kg");
    if (hand.inertia_density_kg_m3) {
      r.Fail(node["mass_kg"], f, "give inertia_density_kg_m3 or mass_kg, not both");
    }
    hand.mass_kg = r.Positive(node["mass_kg"], f);
  }
  if (node["effort_limits_nm"]) {
    const std::string f = Reader::Join(field, "effort_limits_nm");
    const YAML::Node limits = node["effort_limits_nm"];
    if (limits.IsScalar()) {
      hand.effort_limit_nm = r.Positive(limits, f);
    } else if (limits.IsMap()) {
      for (const auto& [joint, value] : r.Entries(limits, f)) {
        hand.effort_limits_nm[joint] = r.Positive(value, f + "." + joint);
      }
    } else {
      r.Fail(limits, f, "expected a number or a mapping joint -> number");
    }
  }
  if (node["fingertips"]) {
    hand.fingertips = ReadFingertips(r, node["fingertips"], Reader::Join(field, "fingertips"),
                                     hand.urdf_path, hand.package_paths);
  }
  return hand;
}

// A friction margin: a number in [0, 1).
double ReadFrictionMargin(const Reader& r, const YAML::Node& node, const std::string& field) {
  const double m = r.NonNegative(node, field);
  if (!(m < 1.0)) r.Fail(node, field, "must be in [0, 1) (got " + node.Scalar() + ")");
  return m;
}

ScenarioSolve ReadSolve(const Reader& r, const YAML::Node& node, const std::string& field) {
  r.CheckMap(node, field,
             {"method", "cost", "soft_gamma_m", "friction_margin", "min_normal_force_n"});
  ScenarioSolve solve;
  if (node["method"]) {
    gfo::ParseMethod(r.OneOf(node["method"], Reader::Join(field, "method"), {"exact", "paper"}),
                     &solve.method);
  }
  if (node["cost"]) {
    gfo::ParseCost(r.OneOf(node["cost"], Reader::Join(field, "cost"), {"linf", "l2"}), &solve.cost);
  }
  if (node["soft_gamma_m"]) {
    solve.soft_gamma_m = r.Positive(node["soft_gamma_m"], Reader::Join(field, "soft_gamma_m"));
  }
  if (node["friction_margin"]) {
    solve.planning.friction_margin =
        ReadFrictionMargin(r, node["friction_margin"], Reader::Join(field, "friction_margin"));
  }
  if (node["min_normal_force_n"]) {
    solve.planning.min_normal_force_N =
        r.NonNegative(node["min_normal_force_n"], Reader::Join(field, "min_normal_force_n"));
  }
  return solve;
}

ScenarioValidate ReadValidate(const Reader& r, const YAML::Node& node, const std::string& field) {
  r.CheckMap(node, field,
             {"mode",
              "kp",
              "kd",
              "impedance_law",
              "time_step_s",
              "solver_iterations",
              "settle_s",
              "hold_s",
              "directions",
              "extra_wrench",
              "ramp_steps",
              "ramp_increment_kg",
              "check_determinism",
              "friction_margin",
              "solver_residual_threshold",
              "thresholds",
              "robustness",
              "friction_anchors",
              "start_s",
              "start_max_step_s"});
  ScenarioValidate v;
  auto f = [&](const char* key) { return Reader::Join(field, key); };
  if (node["mode"]) v.mode = r.OneOf(node["mode"], f("mode"), {"torque", "impedance", "pd_only"});
  if (node["kp"]) v.kp = r.NonNegative(node["kp"], f("kp"));
  if (node["kd"]) v.kd = r.NonNegative(node["kd"], f("kd"));
  if (node["impedance_law"]) {
    v.impedance_law =
        r.OneOf(node["impedance_law"], f("impedance_law"), {"auto", "implicit", "explicit"});
  }
  // The same upper bounds as physics::ValidatorOptions::IsValid, reported here with the line.
  using Limits = physics::ValidatorOptions;
  if (node["time_step_s"]) {
    v.time_step_s =
        r.Bounded(node["time_step_s"], f("time_step_s"), false, Limits::kMaxTimeStepSeconds, "s");
  }
  if (node["solver_iterations"]) {
    v.solver_iterations = r.Integer(node["solver_iterations"], f("solver_iterations"), 1,
                                    Limits::kMaxSolverIterations);
  }
  if (node["settle_s"]) {
    v.settle_s = r.Bounded(node["settle_s"], f("settle_s"), true, Limits::kMaxPhaseSeconds, "s");
  }
  if (node["hold_s"]) {
    v.hold_s = r.Bounded(node["hold_s"], f("hold_s"), false, Limits::kMaxPhaseSeconds, "s");
  }
  if (node["directions"]) {
    const int d = r.Integer(node["directions"], f("directions"), 1);
    if (d != 1 && d != 6) r.Fail(node["directions"], f("directions"), "expected 1 or 6");
    v.directions = d;
  }
  if (node["extra_wrench"]) {
    v.extra_wrench = gfo::Vector6d(r.Numbers(node["extra_wrench"], f("extra_wrench"), 6));
  }
  if (node["ramp_steps"]) {
    v.ramp_steps = r.Integer(node["ramp_steps"], f("ramp_steps"), 0, Limits::kMaxRampSteps);
  }
  if (node["ramp_increment_kg"]) {
    v.ramp_increment_kg = r.Positive(node["ramp_increment_kg"], f("ramp_increment_kg"));
  }
  if (node["check_determinism"]) {
    v.check_determinism = r.Bool(node["check_determinism"], f("check_determinism"));
  }
  if (node["solver_residual_threshold"]) {
    v.solver_residual_threshold =
        r.Bounded(node["solver_residual_threshold"], f("solver_residual_threshold"), true,
                  Limits::kMaxSolverResidualThreshold, "(m/s)^2");
  }
  if (node["start_s"]) {
    v.start_s = r.Bounded(node["start_s"], f("start_s"), true, Limits::kMaxPhaseSeconds, "s");
  }
  if (node["start_max_step_s"]) {
    v.start_max_step_s = r.Bounded(node["start_max_step_s"], f("start_max_step_s"), false,
                                   Limits::kMaxTimeStepSeconds, "s");
  }
  if (node["robustness"]) v.robustness = r.Bool(node["robustness"], f("robustness"));
  if (node["friction_anchors"]) {
    v.friction_anchors = r.Bool(node["friction_anchors"], f("friction_anchors"));
  }
  if (node["friction_margin"]) {
    v.friction_margin = ReadFrictionMargin(r, node["friction_margin"], f("friction_margin"));
  }
  if (node["thresholds"]) {
    const YAML::Node t = node["thresholds"];
    const std::string tf = f("thresholds");
    r.CheckMap(t, tf,
               {"max_translation_mm", "max_rotation_deg", "allow_contact_loss",
                "allow_friction_violation"});
    auto g = [&](const char* key) { return Reader::Join(tf, key); };
    if (t["max_translation_mm"]) {
      v.max_translation_mm = r.NonNegative(t["max_translation_mm"], g("max_translation_mm"));
    }
    if (t["max_rotation_deg"]) {
      v.max_rotation_deg = r.NonNegative(t["max_rotation_deg"], g("max_rotation_deg"));
    }
    if (t["allow_contact_loss"]) {
      v.allow_contact_loss = r.Bool(t["allow_contact_loss"], g("allow_contact_loss"));
    }
    if (t["allow_friction_violation"]) {
      v.allow_friction_violation =
          r.Bool(t["allow_friction_violation"], g("allow_friction_violation"));
    }
  }
  return v;
}

ScenarioExpect ReadExpect(const Reader& r, const YAML::Node& node, const std::string& field) {
  ScenarioExpect e;
  if (node.IsNull()) return e;  // `expect:` with nothing under it: a suite with no checks yet
  r.CheckMap(node, field,
             {"verdict", "solver_status", "max_translation_mm", "max_rotation_deg", "min_capacity",
              "max_friction_violations", "robustness_verdict", "min_robustness_passed",
              "max_robustness_translation_mm", "max_robustness_rotation_deg"});
  auto f = [&](const char* key) { return Reader::Join(field, key); };
  if (node["verdict"]) e.verdict = r.OneOf(node["verdict"], f("verdict"), {"pass", "fail"});
  if (node["solver_status"]) {
    e.solver_status = r.OneOf(node["solver_status"], f("solver_status"),
                              {"optimal", "infeasible", "numerical_error"});
  }
  if (node["max_translation_mm"]) {
    e.max_translation_mm = r.NonNegative(node["max_translation_mm"], f("max_translation_mm"));
  }
  if (node["max_rotation_deg"]) {
    e.max_rotation_deg = r.NonNegative(node["max_rotation_deg"], f("max_rotation_deg"));
  }
  if (node["min_capacity"]) e.min_capacity = r.NonNegative(node["min_capacity"], f("min_capacity"));
  if (node["max_friction_violations"]) {
    e.max_friction_violations =
        r.Integer(node["max_friction_violations"], f("max_friction_violations"), 0);
  }
  if (node["robustness_verdict"]) {
    e.robustness_verdict =
        r.OneOf(node["robustness_verdict"], f("robustness_verdict"), {"pass", "fail"});
  }
  if (node["min_robustness_passed"]) {
    e.min_robustness_passed =
        r.Integer(node["min_robustness_passed"], f("min_robustness_passed"), 0);
  }
  if (node["max_robustness_translation_mm"]) {
    e.max_robustness_translation_mm =
        r.NonNegative(node["max_robustness_translation_mm"], f("max_robustness_translation_mm"));
  }
  if (node["max_robustness_rotation_deg"]) {
    e.max_robustness_rotation_deg =
        r.NonNegative(node["max_robustness_rotation_deg"], f("max_robustness_rotation_deg"));
  }
  return e;
}

// Reads the top level. `root` is const so that lookups never insert keys.
Scenario ReadScenario(const Reader& r, const YAML::Node& root, const std::string& file) {
  r.CheckMap(
      root, "",
      {"name", "description", "object", "hands", "mu", "gravity", "solve", "validate", "expect"});

  Scenario s;
  s.file = file;
  s.name =
      root["name"] ? r.String(root["name"], "name") : std::filesystem::path(file).stem().string();
  if (s.name.empty()) r.Fail(root["name"], "name", "empty name");
  if (root["description"]) s.description = r.String(root["description"], "description");

  physics::SceneSpec& scene = s.scene;
  scene.name = s.name;
  scene.object = ReadObject(r, r.Required(root, "", "object"), "object");
  scene.mu = r.NonNegative(r.Required(root, "", "mu"), "mu");
  if (root["gravity"]) scene.gravity_W = r.Numbers(root["gravity"], "gravity", 3);

  const YAML::Node hands = r.Required(root, "", "hands");
  if (!hands.IsSequence() || hands.size() == 0) r.Fail(hands, "hands", "expected a list of hands");
  std::set<std::string> names;
  for (size_t i = 0; i < hands.size(); ++i) {
    const std::string field = Reader::Index("hands", i);
    scene.hands.push_back(ReadHand(r, hands[i], field));
    if (!names.insert(scene.hands.back().name).second) {
      r.Fail(hands[i]["name"], field + ".name",
             "duplicate hand name '" + scene.hands.back().name + "'");
    }
  }

  if (root["solve"]) s.solve = ReadSolve(r, root["solve"], "solve");
  if (root["validate"]) s.validate = ReadValidate(r, root["validate"], "validate");
  // validate.friction_margin is the older spelling of solve.friction_margin: one of them.
  if (s.validate.friction_margin) {
    if (s.solve.planning.friction_margin) {
      r.Fail(root["validate"]["friction_margin"], "validate.friction_margin",
             "also given as solve.friction_margin; keep only solve.friction_margin");
    }
    s.solve.planning.friction_margin = s.validate.friction_margin;
  }
  if (root["expect"]) {
    s.has_expect = true;
    s.expect = ReadExpect(r, root["expect"], "expect");
  }

  // Backstop: the physics-side checks (they cannot name a line).
  std::string why;
  if (!scene.IsValid(&why)) throw ScenarioError(file, 0, "", why);
  return s;
}

}  // namespace

bool ScenarioExpect::empty() const {
  return !verdict && !solver_status && !max_translation_mm && !max_rotation_deg && !min_capacity &&
         !max_friction_violations && !checks_robustness();
}

bool ScenarioValidate::empty() const {
  return !mode && !kp && !kd && !time_step_s && !solver_iterations && !settle_s && !hold_s &&
         !directions && !extra_wrench && !ramp_steps && !ramp_increment_kg && !check_determinism &&
         !friction_margin && !solver_residual_threshold && !robustness && !friction_anchors &&
         !start_s && !start_max_step_s && !impedance_law && !max_translation_mm &&
         !max_rotation_deg && !allow_contact_loss && !allow_friction_violation;
}

void PlanningOverride::ApplyTo(physics::PlanningOptions* planning) const {
  if (friction_margin) planning->friction_margin = *friction_margin;
  if (min_normal_force_N) planning->min_normal_force_N = *min_normal_force_N;
}

void ApplyTo(const Scenario& scenario, physics::ValidatorOptions* options) {
  const ScenarioValidate& v = scenario.validate;
  // Modes were checked by the parser, so ParseControlMode cannot fail here.
  if (v.mode) physics::ParseControlMode(*v.mode, &options->mode);
  physics::JointGains* gains = &options->GainsOf(options->mode);
  if (v.kp) {
    gains->kp = *v.kp;
    options->stiffness_from_plan = false;  // a stiffness the file fixes
  }
  if (v.kd) gains->kd = *v.kd;
  if (v.impedance_law) physics::ParseImpedanceLaw(*v.impedance_law, &options->impedance_law);
  if (v.time_step_s) options->time_step_s = *v.time_step_s;
  if (v.solver_iterations) options->solver_iterations = *v.solver_iterations;
  if (v.settle_s) options->settle_s = *v.settle_s;
  if (v.hold_s) options->hold_s = *v.hold_s;
  if (v.directions) options->directions = *v.directions;
  if (v.extra_wrench) options->extra_wrench_W = *v.extra_wrench;
  if (v.ramp_steps) options->ramp_steps = *v.ramp_steps;
  if (v.ramp_increment_kg) options->ramp_increment_kg = *v.ramp_increment_kg;
  if (v.check_determinism) options->check_determinism = *v.check_determinism;
  if (v.robustness) options->robustness = *v.robustness;
  if (v.friction_anchors) options->friction_anchors = *v.friction_anchors;
  if (v.start_s) options->start_s = *v.start_s;
  if (v.start_max_step_s) options->start_max_step_s = *v.start_max_step_s;
  scenario.solve.planning.ApplyTo(&options->planning);
  if (v.solver_residual_threshold) {
    options->solver_residual_threshold = *v.solver_residual_threshold;
  }
  if (v.max_translation_mm) options->thresholds.max_translation_mm = *v.max_translation_mm;
  if (v.max_rotation_deg) options->thresholds.max_rotation_deg = *v.max_rotation_deg;
  if (v.allow_contact_loss) options->thresholds.allow_contact_loss = *v.allow_contact_loss;
  if (v.allow_friction_violation) {
    options->thresholds.allow_friction_violation = *v.allow_friction_violation;
  }
  options->solve.method = scenario.solve.method;
  options->solve.cost = scenario.solve.cost;
}

Scenario ParseScenario(const std::string& yaml_text, const std::string& file,
                       const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    // e.msg is the parser's reason without yaml-cpp's own position prefix.
    throw ScenarioError(file, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", "invalid YAML: " + e.msg);
  }
  const Reader r(file, base_dir);
  if (!root.IsDefined() || root.IsNull()) r.Fail(root, "", "empty scenario file");
  return ReadScenario(r, root, file);
}
Scenario LoadScenario(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw ScenarioError(path, 0, "", "file not found");
  if (std::filesystem::is_directory(path, ec)) {
    throw ScenarioError(path, 0, "", "is a directory, not a scenario file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path, 0, "", "cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path, 0, "", "read error");
  std::string base_dir = std::filesystem::path(path).parent_path().string();
  if (base_dir.empty()) base_dir = ".";
  return ParseScenario(text.str(), path, base_dir);
}

}  // namespace bigrasp::plugin
