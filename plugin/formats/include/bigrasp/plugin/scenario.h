#pragma once
// Scenario files (configs/*.yaml, documented key by key in configs/README.md):
// the hands, the object, mu, the grasp set-up, the solve options, and the
// `validate:` and `expect:` sections, parsed into plain structs.

#include <Eigen/Core>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/file_line_error.h"

namespace bigrasp::plugin {

/// A scenario file that cannot be used. what() is one line that starts with the
/// file and, when known, the line: "configs/x.yaml:12: hands[0].base_pose.xyz:
/// expected 3 numbers".
class ScenarioError : public FileLineError {
 public:
  using FileLineError::FileLineError;
};

/// The `expect:` block: what the scenario's CTest suite checks.
/// Unset fields are not checked.
struct ScenarioExpect {
  std::optional<std::string> verdict;          ///< "pass" | "fail"
  std::optional<std::string> solver_status;    ///< "optimal" | "infeasible" | "numerical_error"
  std::optional<double> max_translation_mm;    ///< hold: object translation max <= this (mm)
  std::optional<double> max_rotation_deg;      ///< hold: object rotation max <= this (deg)
  std::optional<double> min_capacity;          ///< GFO load capacity >= this (x the weight)
  std::optional<int> max_friction_violations;  ///< hold: friction violation steps <= this
  /// The robustness suite (checking any of these runs it): "pass" when every judged case
  /// passes, and the largest object translation / rotation over its judged cases that pass.
  std::optional<std::string> robustness_verdict;
  std::optional<int> min_robustness_passed;  ///< at least this many judged cases pass
  std::optional<double> max_robustness_translation_mm;
  std::optional<double> max_robustness_rotation_deg;

  bool checks_robustness() const {
    return robustness_verdict || min_robustness_passed || max_robustness_translation_mm ||
           max_robustness_rotation_deg;
  }

  bool empty() const;
};

/// The `validate:` block: overrides of physics::ValidatorOptions (validator.h),
/// key for key. Unset fields keep the validator's defaults.
struct ScenarioValidate {
  std::optional<std::string> mode;            ///< "torque" | "impedance" | "pd_only"
  std::optional<double> kp;                   ///< stiffness of `mode`'s gains (N m/rad)
  std::optional<double> kd;                   ///< damping of `mode`'s gains (N m s/rad)
  std::optional<std::string> impedance_law;   ///< "auto" | "implicit" | "explicit"
  std::optional<double> time_step_s;          ///< Bullet step (s)
  std::optional<int> solver_iterations;       ///< Bullet solver iterations per step
  std::optional<double> settle_s;             ///< settle phase (s)
  std::optional<double> hold_s;               ///< hold phase after settling (s)
  std::optional<int> directions;              ///< 1 (gravity only) or 6 (+-x, +-y, +-z loads)
  std::optional<gfo::Vector6d> extra_wrench;  ///< [N; N m about the CoM], world frame
  std::optional<int> ramp_steps;              ///< load ramp: number of added-mass steps
  std::optional<double> ramp_increment_kg;    ///< load ramp: mass added per step (kg)
  std::optional<bool> check_determinism;      ///< run the gravity hold twice and compare
  std::optional<bool> robustness;             ///< run the robustness suite
  std::optional<bool> friction_anchors;       ///< Bullet's friction anchors on the object
  /// The older spelling of `solve.friction_margin` (the parser copies it to
  /// ScenarioSolve::planning; a file may give one of the two).
  std::optional<double> friction_margin;
  /// Bullet's early exit ((m/s)^2, 0 = off: every step runs solver_iterations)
  std::optional<double> solver_residual_threshold;
  /// The start of every hold in shorter steps: its length (s) and the longest substep (s)
  std::optional<double> start_s;
  std::optional<double> start_max_step_s;
  // Verdict thresholds (physics::HoldThresholds).
  std::optional<double> max_translation_mm;
  std::optional<double> max_rotation_deg;
  std::optional<bool> allow_contact_loss;
  std::optional<bool> allow_friction_violation;

  bool empty() const;
};

/// Robust-planning settings given by a scenario or on the command line; an unset field keeps
/// what the planner had (physics::PlanningOptions' nominal values, or the scenario's).
struct PlanningOverride {
  std::optional<double> friction_margin;     ///< plan in the cone of mu (1 - m), m in [0, 1)
  std::optional<double> min_normal_force_N;  ///< every contact presses with >= this (N)

  /// Copies the set fields onto `planning`.
  void ApplyTo(physics::PlanningOptions* planning) const;
};

/// The `solve:` block.
struct ScenarioSolve {
  gfo::Method method = gfo::Method::kExact;
  gfo::Cost cost = gfo::Cost::kLinf;
  std::optional<double> soft_gamma_m;  ///< soft-finger torsional radius (m); unset: hard finger
  PlanningOverride planning;           ///< `friction_margin`, `min_normal_force_n`
};

/// A parsed scenario file.
struct Scenario {
  std::string file;          ///< the path it was read from, as given
  std::string name;          ///< `name:`, or the file's stem
  std::string description;   ///< `description:`, or empty
  physics::SceneSpec scene;  ///< scene.name == name; paths resolved against file's directory
  ScenarioSolve solve;
  ScenarioValidate validate;
  ScenarioExpect expect;
  bool has_expect = false;  ///< the file has an `expect:` block (it becomes a CTest suite)
};

/// Reads and parses a scenario file. Relative paths in it resolve against the
/// file's directory. Throws ScenarioError naming the file and line for a missing
/// or unreadable file, bad YAML, an unknown key, a wrong type, a missing
/// required key, or an out-of-range value (NaN, negative mass, ...).
Scenario LoadScenario(const std::string& path);

/// Copies the set fields of `validate` onto `options` (the gains of the chosen
/// mode, or of options->mode when no mode is given), and the scenario's method
/// and cost onto options->solve. ApplyTo(const Scenario&, ControllerOptions*)
/// (grasp_controller.h) does the same for an embedding controller.
void ApplyTo(const Scenario& scenario, physics::ValidatorOptions* options);

/// Parses scenario text; `file` names it in messages and `base_dir` resolves
/// relative paths.
Scenario ParseScenario(const std::string& yaml_text, const std::string& file,
                       const std::string& base_dir);

}  // namespace bigrasp::plugin
