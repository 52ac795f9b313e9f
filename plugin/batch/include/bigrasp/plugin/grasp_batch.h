#pragma once
// A batch of grasps (a grasp set, grasp_set.h) validated against one scenario template: every
// grasp's scene is built, its GFO problem solved and held in Bullet (physics::Validate), one
// row per grasp.

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/grasp_set.h"
#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin {

/// How to run a batch.
struct GraspBatchOptions {
  /// Worker threads (in [1, kMaxJobs]). Each grasp owns its scene and Bullet world, so the
  /// rows do not depend on it (only wall_s does, by load).
  int jobs = 1;
  /// Also run the robustness suite on every grasp (sets ValidatorOptions::robustness; the
  /// template's validate.robustness turns it on too).
  bool robustness = false;
  /// Compute the analytic quality metrics of every grasp's planned contacts
  /// (gfo::ComputeGraspQuality, as the report JSON's `quality` block) for the quality columns.
  bool quality = true;
  int quality_edges = 8;  ///< gfo::QualityOptions::friction_edges (>= 3)
  /// Wall-time limit of one grasp (s; 0: none): a grasp whose holds pass it ends as a row with
  /// `error` ("timed out ..."), and the batch goes on. The limit is checked inside the holds
  /// (physics::ValidatorOptions::deadline), not while the scene is built. Which grasps time out
  /// depends on the machine's speed: rows are reproducible only without it.
  double grasp_timeout_s = 0.0;

  static constexpr int kMaxJobs = 256;

  bool IsValid(std::string* why) const;
};

/// One grasp's outcome. A grasp whose scene cannot be built (a finger that cannot reach its
/// target, say) has `error` set and no solve or hold.
struct GraspBatchRow {
  std::string id;
  int line = 0;       ///< its line in the grasp set
  std::string error;  ///< why the scene could not be built or held; empty otherwise
  // The GFO answer of the gravity load (ValidationReport::solver).
  gfo::SolveStatus status = gfo::SolveStatus::kNumericalError;
  gfo::InfeasibleReason reason = gfo::InfeasibleReason::kNone;
  double phi0 = std::numeric_limits<double>::quiet_NaN();      ///< max |tau| / tau_max
  double capacity = std::numeric_limits<double>::quiet_NaN();  ///< x the weight
  /// GraspSolution::achieved_friction_margin of the answer.
  double achieved_friction_margin = std::numeric_limits<double>::quiet_NaN();
  // The validation (ValidationReport).
  physics::Verdict verdict = physics::Verdict::kFail;
  double translation_mm = std::numeric_limits<double>::quiet_NaN();  ///< gravity hold, max
  double rotation_deg = std::numeric_limits<double>::quiet_NaN();    ///< gravity hold, max
  int contacts_lost = 0;                                             ///< gravity hold
  bool robustness = false;                                           ///< the robustness suite ran
  int robustness_passed = 0;                                         ///< judged cases that pass
  int robustness_judged = 0;                                         ///< cases judged
  double wall_s = std::numeric_limits<double>::quiet_NaN();  ///< build + validate wall time (s)
  // The analytic quality of the planned contacts (grasp_quality.h), with the mu and reference
  // point of the report JSON's `quality` block; NaN without GraspBatchOptions::quality.
  bool quality = false;                ///< the metrics were asked for
  std::string quality_status;          ///< "ok", "numerical_error" or "invalid_input"
  bool quality_force_closure = false;  ///< GraspQuality::force_closure
  double epsilon_l1 = std::numeric_limits<double>::quiet_NaN();
  double epsilon_linf = std::numeric_limits<double>::quiet_NaN();  ///< upper end of its bracket
  double epsilon_linf_lower = std::numeric_limits<double>::quiet_NaN();
  double volume_l1 = std::numeric_limits<double>::quiet_NaN();
  double epsilon_torque_limited = std::numeric_limits<double>::quiet_NaN();  ///< (N), upper end
  double epsilon_torque_limited_lower = std::numeric_limits<double>::quiet_NaN();  ///< (N)
  double characteristic_length_m = std::numeric_limits<double>::quiet_NaN();       ///< L (m)
};

/// Called after each grasp (from worker threads, serialised by the batch): the row, and how
/// many grasps are done out of the total.
using GraspBatchProgress = std::function<void(const GraspBatchRow& row, int done, int total)>;

/// The validator options of a batch: the template's validate: and solve: blocks
/// (ApplyTo) and options.robustness. Throws std::invalid_argument naming the template file
/// and the field when they are invalid.
physics::ValidatorOptions GraspBatchValidatorOptions(const Scenario& scenario_template,
                                                     const GraspBatchOptions& options);

/// Validates every grasp (ApplyGraspVariant, BuildGraspScene, MakeHoldScene, Validate). Rows
/// are in `grasps` order and, wall_s aside, the same bit for bit for any options.jobs. Throws
/// std::invalid_argument for invalid options (GraspBatchValidatorOptions); a grasp that cannot
/// be built or held is a row, never an exception.
std::vector<GraspBatchRow> RunGraspBatch(const Scenario& scenario_template,
                                         const std::vector<GraspVariant>& grasps,
                                         const GraspBatchOptions& options,
                                         const GraspBatchProgress& progress = {});

/// The CSV columns, in order: id, status, reason, verdict, phi0, capacity, translation_mm,
/// rotation_deg, contacts_lost, robustness_passed, robustness_judged, achieved_friction_margin,
/// wall_s, error, quality_status, quality_force_closure, epsilon_l1, epsilon_linf,
/// epsilon_linf_lower, volume_l1, epsilon_torque_limited, epsilon_torque_limited_lower,
/// characteristic_length (docs/formats.md, "Grasp batch CSV").
const std::vector<std::string>& GraspBatchCsvColumns();

/// One row as a CSV line (with its newline): numbers in shortest round-trip form ("nan" for
/// NaN); an error row has only id, wall_s and error; the robustness columns are empty when the
/// suite did not run, the quality columns when the metrics were not computed.
std::string WriteGraspBatchCsvRow(const GraspBatchRow& row);

/// The header line of GraspBatchCsvColumns(), then one line per row.
std::string WriteGraspBatchCsv(const std::vector<GraspBatchRow>& rows);

}  // namespace bigrasp::plugin
