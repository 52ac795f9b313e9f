#include "bigrasp/plugin/quality_json.h"

#include <cmath>
#include <nlohmann/json.hpp>

#include "bigrasp/physics/object_model.h"
#include "json_number.h"

namespace bigrasp::plugin {
namespace {

using ordered_json = nlohmann::ordered_json;

ordered_json Num(double v) { return internal::JsonNumber(v); }

}  // namespace

std::optional<double> SceneObjectRadius(const gfo::GraspProblem& problem) {
  if (problem.scene_json.empty()) return std::nullopt;
  const ordered_json scene = ordered_json::parse(problem.scene_json, nullptr, false);
  if (!scene.is_object() || !scene.contains("object")) return std::nullopt;
  const ordered_json& object = scene["object"];
  if (!object.is_object() || object.value("shape", "") != "ellipsoid") return std::nullopt;
  if (!object.contains("semi_axes") || !object["semi_axes"].is_array()) return std::nullopt;
  double largest = 0.0;
  for (const ordered_json& a : object["semi_axes"]) {
    if (!a.is_number()) return std::nullopt;
    largest = std::max(largest, a.get<double>());
  }
  // A uniform ellipsoid's centre of mass is its centre, the pose's origin.
  if (!object.contains("pose") || !object["pose"].contains("xyz")) return std::nullopt;
  const ordered_json& xyz = object["pose"]["xyz"];
  if (!xyz.is_array() || xyz.size() != 3) return std::nullopt;
  Eigen::Vector3d centre;
  for (int k = 0; k < 3; ++k) {
    if (!xyz[k].is_number()) return std::nullopt;
    centre(k) = xyz[k].get<double>();
  }
  if ((centre - problem.p_WRef).norm() > 1e-9 || !(largest > 0)) return std::nullopt;
  return largest;
}

gfo::QualityOptions QualityOptionsFor(const gfo::GraspProblem& problem, int friction_edges) {
  gfo::QualityOptions options;
  options.friction_edges = friction_edges;
  options.object_radius_m = SceneObjectRadius(problem);
  return options;
}

gfo::GraspQuality PlannedGraspQuality(const physics::HoldScene& scene,
                                      const physics::PlanningOptions& planning,
                                      int friction_edges) {
  gfo::GraspProblem problem = scene.problem;
  problem.mu = scene.mu;
  problem.p_WRef = scene.X_WO * scene.object->p_OCom();
  planning.ApplyTo(&problem);
  return gfo::ComputeGraspQuality(problem, QualityOptionsFor(problem, friction_edges));
}

std::string WriteQualityJson(const gfo::GraspQuality& q) {
  ordered_json doc;
  doc["status"] = gfo::ToString(q.status);
  doc["message"] = q.message;
  doc["force_closure"] = q.force_closure;
  doc["epsilon_l1"] = Num(q.epsilon_l1);
  doc["epsilon_linf"] = Num(q.epsilon_linf);
  doc["epsilon_linf_lower"] = Num(q.epsilon_linf_lower);
  doc["volume_l1"] = Num(q.volume_l1);
  doc["torque_limited_force_closure"] = q.torque_limited_force_closure;
  doc["epsilon_torque_limited"] = Num(q.epsilon_torque_limited);
  doc["epsilon_torque_limited_lower"] = Num(q.epsilon_torque_limited_lower);
  doc["characteristic_length"] = Num(q.characteristic_length_m);
  doc["length_source"] = gfo::ToString(q.length_source);
  doc["friction_edges"] = q.friction_edges;
  doc["soft_contacts"] = q.soft_contacts;
  doc["support_cells"] = q.support_cells;
  return doc.dump();
}

}  // namespace bigrasp::plugin
