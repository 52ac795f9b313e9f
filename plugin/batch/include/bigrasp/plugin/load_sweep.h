#pragma once
// The load sweep of the paper's experiments (section V, Fig. 5): every scenario is
// solved at weight steps k = 0..steps-1 (mass = scenario mass + k * increment), for
// each cost and method, and each answer is optionally held in the Bullet validator.

#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin {

/// What to sweep and how. Defaults are the paper's protocol: 10 steps of +0.1 kg,
/// both costs, both methods, every answer validated.
struct LoadSweepOptions {
  int steps = 10;             ///< weight steps k = 0..steps-1 (in [1, kMaxSteps])
  double increment_kg = 0.1;  ///< mass added per step (kg, >= 0, finite)
  /// Costs and methods to run, in this order in the output (each non-empty, no duplicates).
  std::vector<gfo::Cost> costs = {gfo::Cost::kLinf, gfo::Cost::kL2};
  std::vector<gfo::Method> methods = {gfo::Method::kPaper, gfo::Method::kExact};
  /// Exact method: start each step from the previous step's answer of the same scenario and
  /// cost (when it is optimal). The paper method always starts from its own published-quantity
  /// start (paper_solver.h), as the paper states no warm start.
  bool warm_start_exact = true;
  /// Hold every answer in Bullet (physics::RunHold). Off for speed: the verdict columns are
  /// then empty.
  bool validate = true;
  /// Overrides the scenario's (or the validator's default) hold duration (s) when set.
  std::optional<double> hold_s;
  /// Solves per row for the timing; solve_us is their median (>= 1). Every repeat uses the
  /// same start, so the answers are identical and the first one is kept.
  int timing_repeats = 1;
  /// Worker threads (>= 1). Each (scenario, method) pair is one unit of work with its own
  /// scene, so the rows do not depend on the thread count (only solve_us does, by load).
  int jobs = 1;
  /// Compute the quality metrics (once per scenario and method) for the last CSV columns.
  bool quality = true;
  int quality_edges = 8;  ///< QualityOptions::friction_edges
  /// Robust planning of the exact rows, over each scenario's (its solve.friction_margin and
  /// solve.min_normal_force_n, else physics::PlanningOptions' nominal values). The paper rows
  /// are always planned as published (PlanningOptions::None()).
  PlanningOverride planning;
  /// Solver settings shared by every row; method, cost, warm_start and compute_capacity are
  /// set per row (the capacity is one more cone program, solved outside the timed solve).
  gfo::SolveOptions solve;
  /// Wall-time limit of the whole sweep (s, > 0). No row starts after it; RunLoadSweep then
  /// throws LoadSweepTimeout. The paper's full sweep (5 scenarios, 10 steps, 4 rows each, 2 s
  /// holds) takes minutes, so 6 h only stops a run that was never going to end.
  double max_wall_s = 6 * 3600.0;

  /// Upper bounds IsValid enforces, so that a typo cannot start a sweep that never ends.
  /// Steps: 1000x the paper's 10. Repeats: a timing median needs tens, not thousands.
  /// Jobs: far above any core count the sweep's scene-per-unit design can use.
  static constexpr int kMaxSteps = 10000;
  static constexpr int kMaxTimingRepeats = 1000;
  static constexpr int kMaxJobs = 256;

  bool IsValid(std::string* why) const;
};

/// Thrown by RunLoadSweep when LoadSweepOptions::max_wall_s runs out before the last row.
class LoadSweepTimeout : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One row: one scenario, weight step, cost and method.
struct LoadSweepRow {
  std::string scenario;  ///< Scenario::name
  std::string file;      ///< Scenario::file
  int step = 0;          ///< k
  double mass_kg = 0.0;  ///< scenario mass + k * increment (kg)
  gfo::Cost cost = gfo::Cost::kLinf;
  gfo::Method method = gfo::Method::kExact;

  // The GFO answer (grasp_solver.h; NaN where the solver gave no point).
  gfo::SolveStatus status = gfo::SolveStatus::kNumericalError;
  gfo::InfeasibleReason reason = gfo::InfeasibleReason::kNone;
  double objective = std::numeric_limits<double>::quiet_NaN();  ///< Phi_0 (linf) or Phi_1 (l2)
  double phi0 = std::numeric_limits<double>::quiet_NaN();       ///< max |tau| / tau_max
  double phi1 = std::numeric_limits<double>::quiet_NaN();       ///< ||tau||_2 (N m)
  double h_left = std::numeric_limits<double>::quiet_NaN();     ///< H of hand "left" (N)
  double h_right = std::numeric_limits<double>::quiet_NaN();    ///< H of hand "right" (N)
  double fdi = std::numeric_limits<double>::quiet_NaN();        ///< eq. 18
  double capacity = std::numeric_limits<double>::quiet_NaN();   ///< largest s holding s w_e
  double wrench_residual = std::numeric_limits<double>::quiet_NaN();  ///< ||G f + w_e||
  int cone_violations = 0;          ///< contacts outside their own friction cone
  int pulling_contacts = 0;         ///< contacts with f.n < 0
  double max_cone_violation = 0.0;  ///< max_i (||f_t|| - mu f_n)+ (N)
  double null_space_torque = 0.0;   ///< ||tau - J' f|| (N m)
  int iterations = 0;  ///< interior-point iterations (exact) or NLopt evaluations (paper)
  bool warm_started = false;
  double solve_us = std::numeric_limits<double>::quiet_NaN();  ///< median wall time (us)

  // The hold in Bullet (validator.h), when validated.
  bool validated = false;
  physics::Verdict verdict = physics::Verdict::kFail;  ///< fails too when the answer is not optimal
  double translation_mm = std::numeric_limits<double>::quiet_NaN();  ///< max object translation
  double rotation_deg = std::numeric_limits<double>::quiet_NaN();    ///< max object rotation
  int friction_violations = 0;      ///< HoldReport::friction.violation_steps
  int friction_boundary_steps = 0;  ///< HoldReport::friction.boundary_steps
  int contacts_lost = 0;
  int saturation_steps = 0;
  double max_slip_mm = std::numeric_limits<double>::quiet_NaN();
  double force_error_max_rel = std::numeric_limits<double>::quiet_NaN();
  double hold_wall_s = std::numeric_limits<double>::quiet_NaN();  ///< validation wall time (s)
  double friction_margin = 0.0;     ///< planning friction margin of this row's problem
  double min_normal_force_n = 0.0;  ///< planning minimum normal force of this row's problem (N)
  /// GraspSolution::achieved_friction_margin of the answer (against the scenario's mu).
  double achieved_friction_margin = std::numeric_limits<double>::quiet_NaN();
  double kp = std::numeric_limits<double>::quiet_NaN();  ///< joint stiffness of the hold (N m/rad)
  std::vector<std::string> reasons;                      ///< why the hold failed, one line each

  // Analytic quality of the row's contacts (grasp_quality.h; NaN without
  // LoadSweepOptions::quality). They do not depend on the load.
  bool quality_force_closure = false;
  double epsilon_l1 = std::numeric_limits<double>::quiet_NaN();
  double epsilon_linf = std::numeric_limits<double>::quiet_NaN();
  double volume_l1 = std::numeric_limits<double>::quiet_NaN();
  double epsilon_torque_limited = std::numeric_limits<double>::quiet_NaN();  ///< (N)
};

/// The whole sweep.
struct LoadSweepResult {
  LoadSweepOptions options;
  /// Ordered by scenario (input order), step, cost (options order), method (options order).
  std::vector<LoadSweepRow> rows;
  double wall_time_s = 0.0;
};

/// Called after each row is finished (from worker threads, serialised by the sweep):
/// the row, and how many rows are done out of the total.
using LoadSweepProgress = std::function<void(const LoadSweepRow& row, int done, int total)>;

/// Runs the sweep. Scenes are built from each scenario (BuildGraspScene) with the problem
/// options of its `solve:` block, and held with its `validate:` settings (ApplyTo), the
/// method and cost of each row, and options.hold_s. Deterministic: the same arguments give
/// the same rows (solve_us and hold_wall_s aside) for any options.jobs. Throws
/// std::invalid_argument for invalid options, and rethrows the first (in scenario order)
/// error of building a scene (physics::GraspSceneError naming scenario, hand and finger).
LoadSweepResult RunLoadSweep(const std::vector<Scenario>& scenarios,
                             const LoadSweepOptions& options,
                             const LoadSweepProgress& progress = {});

/// The CSV columns, in order: scenario, step, mass_kg, cost, method, status, reason,
/// objective, phi0, phi1, h_left, h_right, fdi, capacity, wrench_residual, cone_violations,
/// pulling_contacts, max_cone_violation, null_space_torque, iterations, warm_started,
/// solve_us, verdict, translation_mm, rotation_deg, friction_violations,
/// friction_boundary_steps, contacts_lost, saturation_steps, max_slip_mm,
/// force_error_max_rel, friction_margin, min_normal_force_n, achieved_friction_margin, kp,
/// quality_force_closure (1 / 0, empty without quality), epsilon_l1, epsilon_linf, volume_l1,
/// epsilon_torque_limited (docs/quality.md).
const std::vector<std::string>& LoadSweepCsvColumns();

/// The rows as CSV: a header line of LoadSweepCsvColumns(), then one line per row. Numbers
/// in shortest round-trip form ("nan" for NaN, "inf" for infinity); without validation the
/// verdict is "skipped" and the hold columns are empty. Scenario names are quoted when
/// they contain a comma or quote.
std::string WriteLoadSweepCsv(const std::vector<LoadSweepRow>& rows);

/// A JSON summary: the options, the wall time, and per scenario, cost and method the status
/// counts, min / mean / max of FDI, H_left, H_right and the objective, median and max
/// solve_us, the validation pass count, max translation, total friction violation steps,
/// and the totals of cone violations, pulling contacts and the max null-space torque.
std::string WriteLoadSweepSummaryJson(const LoadSweepResult& result);

}  // namespace bigrasp::plugin
