#include "bigrasp/plugin/grasp_set.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "bigrasp/gfo/internal/math_constants.h"
#include "bigrasp/plugin/internal/json_error.h"

namespace bigrasp::plugin {
namespace {

using bigrasp::internal::kPi;
using Json = nlohmann::json;

std::string Join(const std::string& field, const std::string& key) {
  return field.empty() ? key : field + "." + key;
}

// Reads the fields of one line, with messages naming the file, the line and the field.
class LineReader {
 public:
  LineReader(const std::string& file, int line) : file_(file), line_(line) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& message) const {
    throw GraspSetError(file_, line_, field, message);
  }

  void CheckObject(const Json& j, const std::string& field,
                   std::initializer_list<const char*> allowed) const {
    if (!j.is_object()) Fail(field, "expected an object");
    for (const auto& [key, value] : j.items()) {
      bool known = false;
      for (const char* a : allowed) known = known || key == a;
      if (!known) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        Fail(Join(field, key), "unknown field (allowed: " + list + ")");
      }
    }
  }

  double Number(const Json& j, const std::string& field) const {
    if (!j.is_number()) Fail(field, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) Fail(field, "not finite");
    return v;
  }

  Eigen::VectorXd Numbers(const Json& j, const std::string& field, int n) const {
    if (!j.is_array() || static_cast<int>(j.size()) != n)
      Fail(field, "expected " + std::to_string(n) + " numbers");
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = Number(j[i], field + "[" + std::to_string(i) + "]");
    return v;
  }

 private:
  const std::string& file_;
  int line_;
};

physics::ContactTarget ReadTarget(const LineReader& r, const Json& j, const std::string& field) {
  r.CheckObject(j, field, {"point", "angles_deg"});
  const bool has_point = j.contains("point");
  if (has_point == j.contains("angles_deg"))
    r.Fail(field, "give exactly one of point and angles_deg");
  if (has_point)
    return physics::ContactTarget::Point(r.Numbers(j["point"], Join(field, "point"), 3));
  const Eigen::VectorXd angles = r.Numbers(j["angles_deg"], Join(field, "angles_deg"), 2);
  // The scenario reader's conversion, so that a line repeating the template's targets gives
  // the template's scene bit for bit.
  return physics::ContactTarget::Angles(angles[0] * kPi / 180.0, angles[1] * kPi / 180.0);
}

GraspVariant ReadLine(const LineReader& r, const Json& j, const Scenario& scenario_template) {
  r.CheckObject(j, "", {"id", "hands", "object_pose", "mass_kg"});
  GraspVariant grasp;
  if (!j.contains("id")) r.Fail("id", "required field is missing");
  if (j["id"].is_string()) {
    grasp.id = j["id"].get<std::string>();
  } else if (j["id"].is_number_integer()) {
    grasp.id = j["id"].dump();
  } else {
    r.Fail("id", "expected a string or an integer");
  }
  if (grasp.id.empty()) r.Fail("id", "empty id");
  if (j.contains("hands")) {
    const Json& hands = j["hands"];
    if (!hands.is_object()) r.Fail("hands", "expected an object (hand name -> changes)");
    for (const auto& [name, value] : hands.items()) {
      const std::string field = "hands." + name;
      const physics::HandSpec* hand = nullptr;
      for (const physics::HandSpec& h : scenario_template.scene.hands) {
        if (h.name == name) hand = &h;
      }
      if (hand == nullptr) r.Fail(field, "no such hand in " + scenario_template.file);
      r.CheckObject(value, field, {"joint_positions", "targets"});
      HandVariant& variant = grasp.hands[name];
      if (value.contains("joint_positions")) {
        const std::string f = Join(field, "joint_positions");
        if (!value["joint_positions"].is_object()) r.Fail(f, "expected an object (joint -> rad)");
        for (const auto& [joint, q] : value["joint_positions"].items())
          variant.joint_positions[joint] = r.Number(q, Join(f, joint));
      }
      if (value.contains("targets")) {
        const std::string f = Join(field, "targets");
        if (hand->setup.mode != physics::GraspSetupMode::kContactTargets)
          r.Fail(f, "only for a hand in mode contact_targets in the template");
        if (!value["targets"].is_object()) r.Fail(f, "expected an object (finger -> target)");
        for (const auto& [finger, target] : value["targets"].items())
          variant.targets[finger] = ReadTarget(r, target, Join(f, finger));
      }
    }
  }
  if (j.contains("object_pose")) {
    const Json& pose = j["object_pose"];
    r.CheckObject(pose, "object_pose", {"xyz", "quat_wxyz"});
    Eigen::Isometry3d X_WO = scenario_template.scene.object.X_WO;
    if (pose.contains("xyz")) X_WO.translation() = r.Numbers(pose["xyz"], "object_pose.xyz", 3);
    if (pose.contains("quat_wxyz")) {
      const Eigen::VectorXd q = r.Numbers(pose["quat_wxyz"], "object_pose.quat_wxyz", 4);
      // The scenario reader's tolerance: a few printed digits pass, a typo does not.
      if (std::abs(q.norm() - 1.0) > 1e-3)
        r.Fail("object_pose.quat_wxyz",
               "not a unit quaternion (|q| = " + std::to_string(q.norm()) + ")");
      X_WO.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    }
    grasp.X_WO = X_WO;
  }
  if (j.contains("mass_kg")) {
    const double m = r.Number(j["mass_kg"], "mass_kg");
    if (!(m > 0.0)) r.Fail("mass_kg", "must be > 0 kg");
    grasp.mass_kg = m;
  }
  return grasp;
}

}  // namespace

std::vector<GraspVariant> ParseGraspSet(const std::string& text, const std::string& file,
                                        const Scenario& scenario_template, int first_line) {
  std::vector<GraspVariant> grasps;
  std::set<std::string> ids;
  std::istringstream in(text);
  std::string line_text;
  for (int line = first_line; std::getline(in, line_text); ++line) {
    if (line_text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const LineReader r(file, line);
    Json j;
    try {
      j = Json::parse(line_text);
    } catch (const Json::exception& e) {
      // A syntax error, or a number beyond the double range ("1e309"): say which field.
      const internal::JsonErrorSite site = internal::LocateJsonError(line_text, e.what());
      r.Fail(site.field,
             "invalid JSON at column " + std::to_string(site.column) + " (" + site.reason + ")");
    }
    GraspVariant grasp = ReadLine(r, j, scenario_template);
    grasp.line = line;
    if (!ids.insert(grasp.id).second) r.Fail("id", "duplicate id '" + grasp.id + "'");
    grasps.push_back(std::move(grasp));
  }
  return grasps;
}

std::vector<GraspVariant> ReadGraspSetFile(const std::string& path,
                                           const Scenario& scenario_template) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw GraspSetError(path, 0, "", "cannot read the file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseGraspSet(text.str(), path, scenario_template);
}

Scenario ApplyGraspVariant(const Scenario& scenario_template, const GraspVariant& grasp) {
  Scenario scenario = scenario_template;
  scenario.scene.name = scenario_template.name + "/" + grasp.id;
  for (physics::HandSpec& hand : scenario.scene.hands) {
    const auto it = grasp.hands.find(hand.name);
    if (it == grasp.hands.end()) continue;
    for (const auto& [joint, q] : it->second.joint_positions) hand.setup.joint_positions[joint] = q;
    for (const auto& [finger, target] : it->second.targets) hand.setup.targets[finger] = target;
  }
  if (grasp.X_WO) scenario.scene.object.X_WO = *grasp.X_WO;
  if (grasp.mass_kg) {
    scenario.scene.object.mass_kg = *grasp.mass_kg;
    scenario.scene.object.mass_from_urdf = false;  // the grasp's mass, not the URDF's
  }
  return scenario;
}

}  // namespace bigrasp::plugin
