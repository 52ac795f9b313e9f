// scenario_check SCENARIO.yaml: the CTest scenario suite. Validates the scenario
// through the library (the same path as `bigrasp validate`) and checks its `expect:` block,
// one line per expectation. Exit 0 when every expectation holds, 1 when one does not, 2 when
// the scenario cannot be run (bad file, URDF, mesh or option).

#include <algorithm>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>

#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/scenario.h"

namespace {

using bigrasp::plugin::ScenarioExpect;

/// Prints one expectation's line and counts the failures.
class Checker {
 public:
  void Text(const char* what, const std::string& expected, const std::string& actual) {
    Line(what, expected == actual, "expected " + expected + ", got " + actual);
  }
  void AtMost(const char* what, double limit, double actual) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "%.6g <= %.6g", actual, limit);
    Line(what, actual <= limit, buf);  // NaN fails
  }
  void AtLeast(const char* what, double limit, double actual) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "%.6g >= %.6g", actual, limit);
    Line(what, actual >= limit, buf);
  }
  int checked() const { return checked_; }
  int failed() const { return failed_; }

 private:
  void Line(const char* what, bool ok, const std::string& detail) {
    ++checked_;
    if (!ok) ++failed_;
    std::printf("  %-24s %-4s %s\n", what, ok ? "ok" : "FAIL", detail.c_str());
  }
  int checked_ = 0;
  int failed_ = 0;
};

int Run(const std::string& path) {
  namespace physics = bigrasp::physics;
  namespace gfo = bigrasp::gfo;
  const bigrasp::plugin::Scenario scenario = bigrasp::plugin::LoadScenario(path);
  if (!scenario.has_expect) {
    std::fprintf(stderr, "scenario_check: %s: no expect: block (not a scenario suite)\n",
                 path.c_str());
    return 2;
  }
  physics::ValidatorOptions options;
  bigrasp::plugin::ApplyTo(scenario, &options);
  if (scenario.expect.checks_robustness()) options.robustness = true;
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(path + ": validate." + why);
  const std::unique_ptr<physics::GraspScene> scene = physics::BuildGraspScene(scenario.scene);
  physics::GraspProblemOptions problem_options;
  problem_options.soft_gamma_m = scenario.solve.soft_gamma_m;
  const physics::HoldScene hold = physics::MakeHoldScene(*scene, problem_options);
  const physics::ValidationReport report = physics::Validate(hold, options);

  std::printf("scenario %s (%s): verdict %s, solver %s, mode %s, %.3g s wall\n",
              scenario.name.c_str(), path.c_str(), physics::ToString(report.verdict),
              gfo::ToString(report.solver.status), physics::ToString(report.mode),
              report.wall_time_s);
  for (const std::string& reason : report.reasons) std::printf("  reason: %s\n", reason.c_str());

  const ScenarioExpect& e = scenario.expect;
  Checker check;
  if (e.verdict) check.Text("verdict", *e.verdict, physics::ToString(report.verdict));
  if (e.solver_status) {
    check.Text("solver_status", *e.solver_status, gfo::ToString(report.solver.status));
  }
  if (e.max_translation_mm) {
    check.AtMost("max_translation_mm", *e.max_translation_mm, report.hold.translation_mm.max);
  }
  if (e.max_rotation_deg) {
    check.AtMost("max_rotation_deg", *e.max_rotation_deg, report.hold.rotation_deg.max);
  }
  if (e.max_friction_violations) {
    check.AtMost("max_friction_violations", *e.max_friction_violations,
                 report.hold.friction.violation_steps);
  }
  if (e.min_capacity) check.AtLeast("min_capacity", *e.min_capacity, report.solver.capacity);
  if (e.checks_robustness()) {
    double translation_mm = 0.0;
    double rotation_deg = 0.0;
    for (const physics::RobustnessCase& c : report.robustness) {
      if (!c.judged || c.verdict != physics::Verdict::kPass) continue;
      translation_mm = std::max(translation_mm, c.hold.translation_mm.max);
      rotation_deg = std::max(rotation_deg, c.hold.rotation_deg.max);
    }
    std::printf("  robustness: %d of %d judged cases pass\n", report.robustness_passed,
                report.robustness_judged);
    if (e.robustness_verdict) {
      const bool all =
          report.robustness_judged > 0 && report.robustness_passed == report.robustness_judged;
      check.Text("robustness_verdict", *e.robustness_verdict, all ? "pass" : "fail");
    }
    if (e.min_robustness_passed) {
      check.AtLeast("min_robustness_passed", *e.min_robustness_passed, report.robustness_passed);
    }
    if (e.max_robustness_translation_mm) {
      check.AtMost("max_robustness_translation_mm", *e.max_robustness_translation_mm,
                   translation_mm);
    }
    if (e.max_robustness_rotation_deg) {
      check.AtMost("max_robustness_rotation_deg", *e.max_robustness_rotation_deg, rotation_deg);
    }
  }
  std::printf("scenario %s: %d of %d expectations hold\n", scenario.name.c_str(),
              check.checked() - check.failed(), check.checked());
  return check.failed() == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: scenario_check SCENARIO.yaml\n");
    return 2;
  }
  try {
    return Run(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scenario_check: %s\n", e.what());
    return 2;
  }
}
