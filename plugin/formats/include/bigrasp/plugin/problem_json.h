#pragma once

#include <stdexcept>
#include <string>

#include "bigrasp/gfo/grasp_problem.h"
#include "bigrasp/gfo/grasp_quality.h"
#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/physics/standard_gravity.h"

namespace bigrasp::plugin {

/// The g that turns a capacity into a mass (m/s^2): physics::kStandardGravity.
inline constexpr double kGravityForCapacity = physics::kStandardGravity;

/// Bad content in a GFO problem or answer file. what() is one line:
/// "<file>: <field path>: <what is wrong>", e.g.
/// "problem.json: contacts[2].jacobian: expected 3 rows, got 2". The field path is
/// empty for errors about the whole document (unreadable file, invalid JSON).
class JsonInputError : public std::runtime_error {
 public:
  JsonInputError(const std::string& file, const std::string& field, const std::string& problem);
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  std::string field_;
};

/// Parses the GFO problem JSON (docs/formats.md) and validates it
/// (GraspProblem::IsValid). Unknown fields are errors (a misspelt optional field
/// must not pass silently). `tau_max` is a number (every joint) or an array with one
/// entry per joint, in contact order. The optional `scene` object is kept verbatim
/// (compact JSON text) in GraspProblem::scene_json. Throws JsonInputError naming
/// `file_name` and the field.
gfo::GraspProblem ParseProblemJson(const std::string& text, const std::string& file_name);
/// Reads `path` and parses it (file name in messages: `path`).
gfo::GraspProblem ReadProblemJsonFile(const std::string& path);

/// Writes `problem` as problem JSON (docs/formats.md) (2-space indent, number arrays on one line, numbers in
/// shortest round-trip form, so ParseProblemJson(WriteProblemJson(p)) == p exactly). tau_max is
/// written as a number when every joint has the same limit.
std::string WriteProblemJson(const gfo::GraspProblem& problem);

/// Wall-clock timing of repeated solves (`bigrasp solve --repeat N`).
struct AnswerTiming {
  int repeats = 0;
  double median_us = 0.0;  ///< median over the repeats (microseconds)
  double min_us = 0.0;     ///< fastest repeat (microseconds)
};

/// The load capacity as a mass (kg): capacity * |f_e| / kGravityForCapacity when w_e is
/// a pure weight (force along -z, no x/y force and no moment about the reference
/// point, each within 1e-9 |w_e|); NaN otherwise or when capacity is not finite.
double CapacityMassKg(const gfo::GraspProblem& problem, double capacity);

/// Writes the answer JSON (docs/formats.md): status, reason (null unless infeasible),
/// method, cost, objective, contacts [{hand, finger, force, torques, joints (when the
/// problem named them), moment_n (soft fingers)}], wrench_residual, hand_force, fdi,
/// capacity, iterations, duality_gap, timing {repeats, median_us, min_us} (null
/// without `timing`). Extra fields: capacity_kg (CapacityMassKg), capacity_unbounded,
/// phi0, phi1, primal_residual, dual_residual, message, diagnostics
/// {cone_violations, pulling_contacts, max_cone_violation, null_space_torque} and,
/// for method paper, paper_diagnostics {nlopt_result, nlopt_result_name,
/// evaluations, cone_form, equality_residual_squared, equality_eps}. Every NaN or
/// infinity is written as null (JSON has neither).
/// With `quality`, the answer also has a `quality` block (WriteQualityJson, quality_json.h).
std::string WriteAnswerJson(const gfo::GraspProblem& problem, const gfo::GraspSolution& solution,
                            const AnswerTiming* timing = nullptr,
                            const gfo::GraspQuality* quality = nullptr);

/// Parses an answer written by WriteAnswerJson (e.g. for --warm-start): status,
/// reason, method, cost, objective, capacity, iterations and per contact force,
/// torques and moment_n; null numbers read as NaN; other fields are ignored.
/// Throws JsonInputError naming `file_name` and the field.
gfo::GraspSolution ParseAnswerJson(const std::string& text, const std::string& file_name);
gfo::GraspSolution ReadAnswerJsonFile(const std::string& path);

}  // namespace bigrasp::plugin
