#pragma once
// The grasped object as bigrasp uses it, and where each value came from: the `object` section of
// the validation report and a line of its text summary.

#include <string>

#include "bigrasp/physics/object_model.h"

namespace bigrasp::plugin {

/// The object's mass properties, friction and Bullet shape, with their sources, as a JSON object:
///   source (the exact surface's file, or "ellipsoid"),
///   mass_kg, mass_source, center_of_mass [x, y, z] (m, object frame O), center_of_mass_source,
///   inertia {ixx, iyy, izz, ixy, ixz, iyz} (kg m^2 about the centre of mass, axes of O),
///   inertia_source, principal_moments [3] (kg m^2, what Bullet takes),
///   friction {mu, mu_source, lateral_friction, lateral_friction_source}: mu is the coefficient
///   of the plan and of Bullet (the scenario's); lateral_friction is the object description's
///   (a URDF's <contact>), null when it gives none,
///   bullet_shape {kind ("ellipsoid" | "convex_hull" | "convex_decomposition" | "pieces"),
///   pieces (the number of convex pieces, 0 for one shape), source (the pieces' file, or null)}.
/// Sources are physics::ToString(PropertySource): "urdf", "scenario" or "surface".
std::string ObjectInfoJson(const physics::ObjectModel& object, double mu);

/// The same in one line of text (ending in a newline), for `bigrasp validate`'s summary.
std::string ObjectInfoSummary(const physics::ObjectModel& object, double mu);

}  // namespace bigrasp::plugin
