#pragma once

#include <optional>
#include <string>

#include "bigrasp/gfo/grasp_problem.h"
#include "bigrasp/gfo/grasp_quality.h"
#include "bigrasp/physics/validator.h"

namespace bigrasp::plugin {

/// The object's largest radius from the problem's reference point, when the problem's `scene`
/// block names an ellipsoid centred on it (within 1e-9 m): its largest semi-axis. Otherwise
/// (a mesh, an off-centre reference point, no scene) nullopt, and the quality metrics fall
/// back to the largest contact distance.
std::optional<double> SceneObjectRadius(const gfo::GraspProblem& problem);

/// QualityOptions for `problem` with `friction_edges` edges and the scene's object radius.
gfo::QualityOptions QualityOptionsFor(const gfo::GraspProblem& problem, int friction_edges);

/// The quality of a hold scene's planned contacts, as the report JSON's `quality` block has it:
/// scene.problem with the scene's mu, the object's centre of mass as reference point and the
/// robust-planning constraints of `planning`, `friction_edges` edges, the scene's object
/// radius. Throws std::invalid_argument as gfo::ComputeGraspQuality does.
gfo::GraspQuality PlannedGraspQuality(const physics::HoldScene& scene,
                                      const physics::PlanningOptions& planning, int friction_edges);

/// The `quality` block of the answer and report JSON, as compact JSON text:
///   {status, message, force_closure, epsilon_l1, epsilon_linf, epsilon_linf_lower, volume_l1,
///    torque_limited_force_closure, epsilon_torque_limited, epsilon_torque_limited_lower,
///    characteristic_length, length_source, friction_edges, soft_contacts, support_cells}.
/// NaN is written as null.
std::string WriteQualityJson(const gfo::GraspQuality& quality);

}  // namespace bigrasp::plugin
