#include "bigrasp/plugin/grasp_batch.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "bigrasp/gfo/grasp_quality.h"
#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/plugin/internal/csv_text.h"
#include "bigrasp/plugin/internal/parallel_for.h"
#include "bigrasp/plugin/quality_json.h"

namespace bigrasp::plugin {

using internal::CsvField;
using internal::CsvNumber;

bool GraspBatchOptions::IsValid(std::string* why) const {
  if (jobs < 1 || jobs > kMaxJobs) {
    if (why)
      *why = "jobs: must be in [1, " + std::to_string(kMaxJobs) + "], got " + std::to_string(jobs);
    return false;
  }
  if (!(std::isfinite(grasp_timeout_s) && grasp_timeout_s >= 0.0)) {
    if (why) *why = "grasp_timeout_s: must be finite and >= 0 s (0: no limit)";
    return false;
  }
  if (quality_edges < 3) {
    if (why) *why = "quality_edges: must be >= 3, got " + std::to_string(quality_edges);
    return false;
  }
  return true;
}

physics::ValidatorOptions GraspBatchValidatorOptions(const Scenario& scenario_template,
                                                     const GraspBatchOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  physics::ValidatorOptions validator;
  ApplyTo(scenario_template, &validator);
  if (options.robustness) validator.robustness = true;
  if (!validator.IsValid(&why))
    throw std::invalid_argument(scenario_template.file + ": validate." + why);
  return validator;
}

namespace {

void SetQuality(const gfo::GraspQuality& q, GraspBatchRow* row) {
  row->quality_status = gfo::ToString(q.status);
  row->quality_force_closure = q.force_closure;
  row->epsilon_l1 = q.epsilon_l1;
  row->epsilon_linf = q.epsilon_linf;
  row->epsilon_linf_lower = q.epsilon_linf_lower;
  row->volume_l1 = q.volume_l1;
  row->epsilon_torque_limited = q.epsilon_torque_limited;
  row->epsilon_torque_limited_lower = q.epsilon_torque_limited_lower;
  row->characteristic_length_m = q.characteristic_length_m;
}

GraspBatchRow RunOne(const Scenario& scenario_template, const GraspVariant& grasp,
                     const physics::ValidatorOptions& options, const GraspBatchOptions& batch) {
  const auto start = std::chrono::steady_clock::now();
  GraspBatchRow row;
  row.id = grasp.id;
  row.line = grasp.line;
  try {
    const Scenario scenario = ApplyGraspVariant(scenario_template, grasp);
    const std::unique_ptr<physics::GraspScene> scene = physics::BuildGraspScene(scenario.scene);
    physics::GraspProblemOptions problem_options;
    problem_options.soft_gamma_m = scenario.solve.soft_gamma_m;
    const physics::HoldScene hold = physics::MakeHoldScene(*scene, problem_options);
    physics::ValidatorOptions timed = options;
    if (batch.grasp_timeout_s > 0.0) {
      timed.deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                   std::chrono::duration<double>(batch.grasp_timeout_s));
    }
    const physics::ValidationReport report = physics::Validate(hold, timed);
    row.status = report.solver.status;
    row.reason = report.solver.reason;
    row.phi0 = report.solver.phi0;
    row.capacity = report.solver.capacity;
    row.achieved_friction_margin = report.solver.achieved_friction_margin;
    row.verdict = report.verdict;
    row.translation_mm = report.hold.translation_mm.max;
    row.rotation_deg = report.hold.rotation_deg.max;
    row.contacts_lost = report.hold.contacts_lost;
    row.robustness = options.robustness;
    row.robustness_passed = report.robustness_passed;
    row.robustness_judged = report.robustness_judged;
    row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // After wall_s: the metrics are analytic, not part of the validation.
    if (batch.quality) {
      row.quality = true;
      try {
        SetQuality(PlannedGraspQuality(hold, report.planning, batch.quality_edges), &row);
      } catch (const std::invalid_argument&) {
        row.quality_status = "invalid_input";  // e.g. every contact at the reference point
      } catch (const std::exception&) {
        row.quality_status = gfo::ToString(gfo::QualityStatus::kNumericalError);
      }
    }
  } catch (const physics::TimeLimitExceeded& e) {
    char text[64];
    std::snprintf(text, sizeof(text),
                  "timed out after %g s (grasp_timeout_s): ", batch.grasp_timeout_s);
    row.error = text + std::string(e.what());
  } catch (const std::exception& e) {
    row.error = e.what();
    if (row.error.empty()) row.error = "unknown error";
  }
  if (std::isnan(row.wall_s))
    row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return row;
}

}  // namespace

std::vector<GraspBatchRow> RunGraspBatch(const Scenario& scenario_template,
                                         const std::vector<GraspVariant>& grasps,
                                         const GraspBatchOptions& options,
                                         const GraspBatchProgress& progress) {
  const physics::ValidatorOptions validator =
      GraspBatchValidatorOptions(scenario_template, options);
  const int n = static_cast<int>(grasps.size());
  std::vector<GraspBatchRow> rows(grasps.size());
  std::mutex progress_mutex;
  int done = 0;
  internal::ParallelFor(n, options.jobs, [&](int i) {
    rows[i] = RunOne(scenario_template, grasps[i], validator, options);
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(rows[i], ++done, n);
    }
  });
  return rows;
}

const std::vector<std::string>& GraspBatchCsvColumns() {
  static const std::vector<std::string> columns = {"id",
                                                   "status",
                                                   "reason",
                                                   "verdict",
                                                   "phi0",
                                                   "capacity",
                                                   "translation_mm",
                                                   "rotation_deg",
                                                   "contacts_lost",
                                                   "robustness_passed",
                                                   "robustness_judged",
                                                   "achieved_friction_margin",
                                                   "wall_s",
                                                   "error",
                                                   "quality_status",
                                                   "quality_force_closure",
                                                   "epsilon_l1",
                                                   "epsilon_linf",
                                                   "epsilon_linf_lower",
                                                   "volume_l1",
                                                   "epsilon_torque_limited",
                                                   "epsilon_torque_limited_lower",
                                                   "characteristic_length"};
  return columns;
}

std::string WriteGraspBatchCsvRow(const GraspBatchRow& r) {
  // The quality columns: empty on an error row and without GraspBatchOptions::quality.
  constexpr int kQualityColumns = 9;
  std::string line = CsvField(r.id);
  if (!r.error.empty()) {
    line += std::string(11, ',') + "," + CsvNumber(r.wall_s) + "," + CsvField(r.error) +
            std::string(kQualityColumns, ',') + "\n";
    return line;
  }
  const std::vector<std::string> fields = {gfo::ToString(r.status),
                                           gfo::ToString(r.reason),
                                           physics::ToString(r.verdict),
                                           CsvNumber(r.phi0),
                                           CsvNumber(r.capacity),
                                           CsvNumber(r.translation_mm),
                                           CsvNumber(r.rotation_deg),
                                           std::to_string(r.contacts_lost),
                                           r.robustness ? std::to_string(r.robustness_passed) : "",
                                           r.robustness ? std::to_string(r.robustness_judged) : "",
                                           CsvNumber(r.achieved_friction_margin),
                                           CsvNumber(r.wall_s),
                                           ""};
  for (const std::string& f : fields) line += "," + f;
  if (!r.quality) return line + std::string(kQualityColumns, ',') + "\n";
  const std::vector<std::string> quality = {CsvField(r.quality_status),
                                            r.quality_force_closure ? "1" : "0",
                                            CsvNumber(r.epsilon_l1),
                                            CsvNumber(r.epsilon_linf),
                                            CsvNumber(r.epsilon_linf_lower),
                                            CsvNumber(r.volume_l1),
                                            CsvNumber(r.epsilon_torque_limited),
                                            CsvNumber(r.epsilon_torque_limited_lower),
                                            CsvNumber(r.characteristic_length_m)};
  for (const std::string& f : quality) line += "," + f;
  return line + "\n";
}

std::string WriteGraspBatchCsv(const std::vector<GraspBatchRow>& rows) {
  std::string out;
  for (const std::string& c : GraspBatchCsvColumns()) out += (out.empty() ? "" : ",") + c;
  out += "\n";
  for (const GraspBatchRow& r : rows) out += WriteGraspBatchCsvRow(r);
  return out;
}

}  // namespace bigrasp::plugin
