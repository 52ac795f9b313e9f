#pragma once
// The validation report as JSON, written by `bigrasp validate --json`.

#include <string>

#include "bigrasp/physics/validator.h"

namespace bigrasp::plugin {

/// Writes `report` as a JSON object (2-space indent):
///   verdict ("pass" | "fail"), reasons [..], method, cost, mode, gains {kp, kd}, mass_kg,
///   solver (the GFO answer of the gravity load, by WriteAnswerJson),
///   hold {load, w_e, mass_kg, simulated, verdict, reasons, translation_mm {max, final},
///         rotation_deg {max, final}, friction {max_utilization, violation_steps,
///         boundary_steps}, contacts_lost, saturation_steps, impedance {implicit_steps,
///         explicit_stable_step_s}, slip_mm {max},
///         force_error {max_rel, max_mean_rel}, unplanned_contact_steps, steps, simulated_s,
///         wall_time_s, contacts [{hand, finger, max_utilization, violation_steps,
///         boundary_steps, lost, absent_steps, slip_mm, planned_force, measured_force,
///         force_error_max_rel, force_error_mean_rel}]},
///   directions [{load, solver, hold}] (empty unless the six-direction test ran),
///   ramp [{load, mass_kg, solver, hold}], time_step_s, solver_iterations,
///   deterministic (true | false, null when not checked), wall_time_s, quality (the
///   analytic metrics of the planned contacts, quality_json.h, 8 edges),
///   hands [HandInfoJson of each hand (hand_info.h): mass source and density, link masses,
///   effort limits used and their source, fingertips],
///   object (ObjectInfoJson, object_info.h: mass, centre of mass, inertia, friction and Bullet
///   shape as used, and where each came from).
/// `scene` supplies the GFO problem of each load case (its w_e is the case's load), so the
/// answers carry capacity_kg and joint names. NaN and infinity are written as null.
std::string WriteReportJson(const physics::HoldScene& scene,
                            const physics::ValidationReport& report);

}  // namespace bigrasp::plugin
