#include "bigrasp/plugin/report_json.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "bigrasp/gfo/grasp_quality.h"
#include "bigrasp/plugin/hand_info.h"
#include "bigrasp/plugin/object_info.h"
#include "bigrasp/plugin/problem_json.h"
#include "bigrasp/plugin/quality_json.h"

namespace bigrasp::plugin {
namespace {

/// Friction-cone edges of the report's quality block (the CLI default).
constexpr int kReportQualityEdges = 8;

using nlohmann::json;

json Vec(const Eigen::Ref<const Eigen::VectorXd>& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

json HoldJson(const physics::HoldReport& h) {
  json contacts = json::array();
  for (const physics::ContactHoldMetrics& c : h.contacts) {
    contacts.push_back({{"hand", c.hand},
                        {"finger", c.finger},
                        {"max_utilization", c.max_utilization},
                        {"violation_steps", c.violation_steps},
                        {"boundary_steps", c.boundary_steps},
                        {"lost", c.lost},
                        {"absent_steps", c.absent_steps},
                        {"slip_mm", c.slip_mm},
                        {"planned_force", Vec(c.planned_force_W)},
                        {"measured_force", Vec(c.mean_measured_force_W)},
                        {"force_error_max_rel", c.force_error_max_rel},
                        {"force_error_mean_rel", c.force_error_mean_rel}});
  }
  return {
      {"load", h.load},
      {"w_e", Vec(h.w_e)},
      {"mass_kg", h.mass_kg},
      {"simulated", h.simulated},
      {"gains", {{"kp", h.gains.kp}, {"kd", h.gains.kd}}},
      {"critical_kp", std::isfinite(h.critical_kp) ? json(h.critical_kp) : json(nullptr)},
      {"unplanned_deflection_mm",
       std::isfinite(h.unplanned_deflection_mm) ? json(h.unplanned_deflection_mm) : json(nullptr)},
      {"verdict", physics::ToString(h.verdict)},
      {"reasons", h.reasons},
      {"translation_mm", {{"max", h.translation_mm.max}, {"final", h.translation_mm.final}}},
      {"rotation_deg", {{"max", h.rotation_deg.max}, {"final", h.rotation_deg.final}}},
      {"friction",
       {{"max_utilization", h.friction.max_utilization},
        {"violation_steps", h.friction.violation_steps},
        {"boundary_steps", h.friction.boundary_steps}}},
      {"contacts_lost", h.contacts_lost},
      {"saturation_steps", h.saturation_steps},
      {"impedance",
       {{"implicit_steps", h.implicit_impedance_steps},
        {"explicit_stable_step_s", std::isfinite(h.explicit_stable_step_s)
                                       ? json(h.explicit_stable_step_s)
                                       : json(nullptr)}}},
      {"slip_mm", {{"max", h.max_slip_mm}}},
      {"force_error",
       {{"max_rel", h.force_error.max_rel}, {"max_mean_rel", h.force_error.max_mean_rel}}},
      {"unplanned_contact_steps", h.unplanned_contact_steps},
      {"steps", h.steps},
      {"solver_iterations_used",
       {{"mean", h.solver_iterations_used.mean}, {"max", h.solver_iterations_used.max}}},
      {"simulated_s", h.simulated_s},
      {"wall_time_s", h.wall_time_s},
      {"contacts", contacts}};
}

/// The answer JSON of one case, for the problem under that case's load.
json AnswerJson(const physics::HoldScene& scene, const physics::PlanningOptions& planning,
                const physics::HoldReport& hold, const gfo::GraspSolution& solution) {
  gfo::GraspProblem problem = scene.problem;
  problem.mu = scene.mu;
  problem.p_WRef = scene.X_WO * scene.object->p_OCom();
  problem.w_e = hold.w_e;
  planning.ApplyTo(&problem);
  return json::parse(WriteAnswerJson(problem, solution));
}

}  // namespace

std::string WriteReportJson(const physics::HoldScene& scene,
                            const physics::ValidationReport& report) {
  json directions = json::array();
  for (const physics::LoadCaseReport& c : report.directions) {
    directions.push_back({{"load", c.hold.load},
                          {"solver", AnswerJson(scene, report.planning, c.hold, c.solution)},
                          {"hold", HoldJson(c.hold)}});
  }
  json ramp = json::array();
  for (const physics::LoadCaseReport& c : report.ramp) {
    ramp.push_back({{"load", c.hold.load},
                    {"mass_kg", c.hold.mass_kg},
                    {"solver", AnswerJson(scene, report.planning, c.hold, c.solution)},
                    {"hold", HoldJson(c.hold)}});
  }
  // Per hand, every value the simulation used where a URDF may have none: mass properties and
  // their source, effort limits, fingertips.
  json hands = json::array();
  for (const physics::HoldHand& hand : scene.hands) {
    if (hand.body != nullptr) {
      hands.push_back(json::parse(HandInfoJson(DescribeLoadedHand(*hand.body, hand.name))));
    }
  }
  json robustness = json::array();
  for (const physics::RobustnessCase& c : report.robustness) {
    robustness.push_back({{"case", c.name},
                          {"verdict", c.judged ? physics::ToString(c.verdict) : "not_judged"},
                          {"judged", c.judged},
                          {"note", c.note},
                          {"hold", HoldJson(c.hold)}});
  }
  // The analytic quality of the planned contacts (one block: it does not depend on the load).
  json quality;
  try {
    quality = json::parse(
        WriteQualityJson(PlannedGraspQuality(scene, report.planning, kReportQualityEdges)));
  } catch (const std::invalid_argument& e) {
    quality = {{"status", "invalid_input"}, {"message", e.what()}};
  }
  json out = {
      {"verdict", physics::ToString(report.verdict)},
      {"reasons", report.reasons},
      {"method", gfo::ToString(report.method)},
      {"cost", gfo::ToString(report.cost)},
      {"mode", physics::ToString(report.mode)},
      {"gains", {{"kp", report.gains.kp}, {"kd", report.gains.kd}}},
      {"mass_kg", report.mass_kg},
      {"planning_mu", report.planning_mu},
      {"friction_margin", report.planning.friction_margin},
      {"min_normal_force_n", report.planning.min_normal_force_N},
      {"solver", AnswerJson(scene, report.planning, report.hold, report.solver)},
      {"hold", HoldJson(report.hold)},
      {"directions", directions},
      {"ramp", ramp},
      {"robustness", robustness},
      {"robustness_passed", report.robustness_passed},
      {"robustness_judged", report.robustness_judged},
      {"time_step_s", report.time_step_s},
      {"solver_iterations", report.solver_iterations},
      {"solver_residual_threshold", report.solver_residual_threshold},
      {"start_s", report.start_s},
      {"start_max_step_s", report.start_max_step_s},
      {"deterministic", report.determinism_checked ? json(report.deterministic) : json(nullptr)},
      {"wall_time_s", report.wall_time_s},
      {"hands", hands}};
  // The object's mass, centre of mass, inertia and friction as used, and where each came from.
  if (scene.object != nullptr) out["object"] = json::parse(ObjectInfoJson(*scene.object, scene.mu));
  out["quality"] = std::move(quality);
  return out.dump(2);
}

}  // namespace bigrasp::plugin
