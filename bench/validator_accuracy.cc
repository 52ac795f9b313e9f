// Accuracy study of the validator's solver settings: every paper grasp validated the way
// `bigrasp validate configs/X.yaml --robustness --directions 6` does (the gravity hold, the six
// directions and the robustness suite), once at the defaults (the scenario's own keys, the
// validator's defaults otherwise) and once with the reference solver settings: 1 ms steps and
// 200 sequential-impulse iterations every step, no early exit. It passes when
//   - every case has the same verdict (and is judged or not judged alike), and
//   - every case's drift (hold.translation_mm.max) is within max(10 %, 1 um) of the reference's.
// Rotation, friction utilisation, force error and the iterations used are written alongside.
//
//   build/bin/validator_accuracy [--jobs N] [--csv FILE] [--reference-iterations N]
//                                [--time-step S] [--iterations N] [--residual-threshold R]
//                                [--contact-erp-per-s E] [--scenario NAME]
//
// --time-step, --iterations, --residual-threshold and --contact-erp-per-s replace the defaults on
// the side under test (to measure a candidate before it becomes the default). Exit 0 when every
// case passes, 1 when one does not, 2 for bad arguments. scripts/speed_study runs it with
// validator_bench.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/scenario.h"

namespace {

using namespace bigrasp;

constexpr const char* kPaperGrasps[] = {"rugby_symmetric", "rugby_semisymmetric", "rugby_irregular",
                                        "detergent_a",     "detergent_b",         "detergent_c"};

struct Settings {
  double time_step_s = -1.0;  // < 0: the default
  int iterations = -1;        // < 0: the default
  double residual = -1.0;     // < 0: the default
  double erp_per_s = -1.0;    // < 0: the default
  std::string only;           // a scenario name: that one only
  int reference_iterations = 200;
};

// One judged or unjudged case of a validation, as the comparison sees it.
struct Case {
  std::string name;
  bool judged = true;
  physics::Verdict verdict = physics::Verdict::kFail;
  const physics::HoldReport* hold = nullptr;
};

std::vector<Case> CasesOf(const physics::ValidationReport& r) {
  std::vector<Case> cases;
  cases.push_back({"gravity", true, r.hold.verdict, &r.hold});
  for (const physics::LoadCaseReport& d : r.directions)
    cases.push_back({"direction" + d.hold.load, true, d.hold.verdict, &d.hold});
  for (const physics::RobustnessCase& c : r.robustness) {
    // The directions appear again as robustness cases (judged or not): compare them once.
    if (c.name.rfind("direction", 0) == 0) {
      for (Case& d : cases)
        if (d.name == c.name) d.judged = c.judged;
      continue;
    }
    cases.push_back({"robustness " + c.name, c.judged, c.verdict, &c.hold});
  }
  return cases;
}

struct Run {
  std::string scenario;
  physics::ValidationReport reference;
  physics::ValidationReport tested;
  physics::ValidatorOptions tested_options;
};

void RunScenario(const std::string& name, const Settings& s, Run* run) {
  const plugin::Scenario scenario =
      plugin::LoadScenario(std::string(BIGRASP_SOURCE_DIR) + "/configs/" + name + ".yaml");
  physics::ValidatorOptions options;
  plugin::ApplyTo(scenario, &options);
  options.robustness = true;
  options.directions = 6;
  options.ramp_steps = 0;
  options.check_determinism = false;
  physics::ValidatorOptions reference = options;
  reference.time_step_s = 1e-3;
  reference.solver_iterations = s.reference_iterations;
  reference.solver_residual_threshold = 0.0;
  if (s.time_step_s > 0.0) options.time_step_s = s.time_step_s;
  if (s.iterations > 0) options.solver_iterations = s.iterations;
  if (s.residual >= 0.0) options.solver_residual_threshold = s.residual;
  if (s.erp_per_s > 0.0) options.contact_erp_per_s = s.erp_per_s;
  std::unique_ptr<physics::GraspScene> scene = physics::BuildGraspScene(scenario.scene);
  physics::GraspProblemOptions problem_options;
  problem_options.soft_gamma_m = scenario.solve.soft_gamma_m;
  const physics::HoldScene hold = physics::MakeHoldScene(*scene, problem_options);
  run->scenario = name;
  run->tested_options = options;
  run->reference = physics::Validate(hold, reference);
  run->tested = physics::Validate(hold, options);
}

int Usage(const char* why) {
  std::fprintf(stderr,
               "validator_accuracy: %s\nusage: validator_accuracy [--jobs N] [--csv FILE] "
               "[--reference-iterations N] [--time-step S] [--iterations N] "
               "[--residual-threshold R] [--contact-erp-per-s E] [--scenario NAME]\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Settings settings;
  int jobs = 1;
  std::string csv_file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return Usage(("missing value of " + a).c_str());
    const char* v = argv[++i];
    char* end = nullptr;
    if (a == "--jobs") {
      jobs = static_cast<int>(std::strtol(v, &end, 10));
      if (*end != '\0' || jobs < 1 || jobs > 64) return Usage("--jobs: an integer in [1, 64]");
    } else if (a == "--csv") {
      csv_file = v;
    } else if (a == "--reference-iterations") {
      settings.reference_iterations = static_cast<int>(std::strtol(v, &end, 10));
      if (*end != '\0' || settings.reference_iterations < 1)
        return Usage("--reference-iterations: an integer >= 1");
    } else if (a == "--time-step") {
      settings.time_step_s = std::strtod(v, &end);
      if (*end != '\0' || !(settings.time_step_s > 0.0)) return Usage("--time-step: s, > 0");
    } else if (a == "--iterations") {
      settings.iterations = static_cast<int>(std::strtol(v, &end, 10));
      if (*end != '\0' || settings.iterations < 1) return Usage("--iterations: an integer >= 1");
    } else if (a == "--contact-erp-per-s") {
      settings.erp_per_s = std::strtod(v, &end);
      if (*end != '\0' || !(settings.erp_per_s > 0.0)) return Usage("--contact-erp-per-s: > 0");
    } else if (a == "--scenario") {
      settings.only = v;
    } else if (a == "--residual-threshold") {
      settings.residual = std::strtod(v, &end);
      if (*end != '\0' || !(settings.residual >= 0.0))
        return Usage("--residual-threshold: (m/s)^2, >= 0");
    } else {
      return Usage(("unknown argument " + a).c_str());
    }
  }

  const int n = static_cast<int>(std::size(kPaperGrasps));
  std::vector<Run> runs(n);
  std::vector<std::string> errors(n);
  std::atomic<int> next{0};
  auto worker = [&]() {
    for (int k = next++; k < n; k = next++) {
      if (!settings.only.empty() && settings.only != kPaperGrasps[k]) continue;
      try {
        RunScenario(kPaperGrasps[k], settings, &runs[k]);
      } catch (const std::exception& e) {
        errors[k] = std::string(kPaperGrasps[k]) + ": " + e.what();
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < std::min(jobs, n); ++t) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  for (const std::string& e : errors) {
    if (!e.empty()) {
      std::fprintf(stderr, "validator_accuracy: %s\n", e.c_str());
      return 2;
    }
  }

  std::FILE* csv = csv_file.empty() ? nullptr : std::fopen(csv_file.c_str(), "w");
  if (!csv_file.empty() && csv == nullptr) return Usage(("cannot write " + csv_file).c_str());
  const char* header =
      "scenario,case,time_step_s,iterations,residual_threshold,judged,verdict_ref,verdict,"
      "translation_um_ref,translation_um,bound_um,rotation_mdeg_ref,rotation_mdeg,"
      "friction_ref,friction,force_error_ref,force_error,iterations_mean_ref,iterations_mean,"
      "ok\n";
  if (csv != nullptr) std::fputs(header, csv);
  std::printf("%-20s %-22s %-9s %10s %10s %8s %9s %9s %6s %6s  %s\n", "scenario", "case", "verdict",
              "ref um", "um", "bound", "ref mdeg", "mdeg", "ref it", "it", "ok");
  int failed = 0, compared = 0;
  for (const Run& run : runs) {
    if (run.scenario.empty()) continue;
    const std::vector<Case> ref = CasesOf(run.reference);
    const std::vector<Case> got = CasesOf(run.tested);
    if (ref.size() != got.size()) {
      std::printf("%s: %zu cases against %zu in the reference\n", run.scenario.c_str(), got.size(),
                  ref.size());
      ++failed;
      continue;
    }
    for (size_t i = 0; i < ref.size(); ++i) {
      const physics::HoldReport& a = *ref[i].hold;
      const physics::HoldReport& b = *got[i].hold;
      const double ref_um = 1e3 * a.translation_mm.max;
      const double um = 1e3 * b.translation_mm.max;
      const double bound_um = std::max(0.1 * ref_um, 1.0);
      const bool same_verdict = ref[i].name == got[i].name && ref[i].judged == got[i].judged &&
                                ref[i].verdict == got[i].verdict;
      // A drift of a case that drops (not judged or failing alike) is compared too: a verdict
      // kept by a different kind of failure would show here.
      const bool drift_ok = std::abs(um - ref_um) <= bound_um;
      const bool ok = same_verdict && drift_ok;
      ++compared;
      if (!ok) ++failed;
      const std::string verdict = std::string(ref[i].judged ? "" : "(") +
                                  physics::ToString(got[i].verdict) + (ref[i].judged ? "" : ")");
      std::printf("%-20s %-22s %-9s %10.4g %10.4g %8.3g %9.4g %9.4g %6.1f %6.1f  %s\n",
                  run.scenario.c_str(), got[i].name.c_str(), verdict.c_str(), ref_um, um, bound_um,
                  1e3 * a.rotation_deg.max, 1e3 * b.rotation_deg.max, a.solver_iterations_used.mean,
                  b.solver_iterations_used.mean, ok ? "ok" : (same_verdict ? "DRIFT" : "VERDICT"));
      if (csv != nullptr) {
        std::fprintf(csv,
                     "%s,%s,%.6g,%d,%.3g,%d,%s,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.8f,%.8f,%.6g,%.6g,"
                     "%.3f,%.3f,%d\n",
                     run.scenario.c_str(), got[i].name.c_str(), run.tested_options.time_step_s,
                     run.tested_options.solver_iterations,
                     run.tested_options.solver_residual_threshold, ref[i].judged ? 1 : 0,
                     physics::ToString(ref[i].verdict), physics::ToString(got[i].verdict), ref_um,
                     um, bound_um, 1e3 * a.rotation_deg.max, 1e3 * b.rotation_deg.max,
                     a.friction.max_utilization, b.friction.max_utilization, a.force_error.max_rel,
                     b.force_error.max_rel, a.solver_iterations_used.mean,
                     b.solver_iterations_used.mean, ok ? 1 : 0);
      }
    }
  }
  if (csv != nullptr) std::fclose(csv);
  std::printf("%d of %d cases within max(10 %%, 1 um) of the reference with the same verdict\n",
              compared - failed, compared);
  return failed == 0 ? 0 : 1;
}
