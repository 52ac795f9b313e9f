// bigrasp validate SCENARIO.yaml|DIR... [--jobs N]: builds each scenario's scene, solves its GFO
// problem, holds it in Bullet and prints the verdict.
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/grasp_view.h"
#include "bigrasp/plugin/internal/hold_scene_pool.h"
#include "bigrasp/plugin/internal/parallel_for.h"
#include "bigrasp/plugin/object_info.h"
#include "bigrasp/plugin/report_json.h"
#include "bigrasp/plugin/scenario.h"
#include "commands.h"
#include "duration_flag.h"
#include "planning_flags.h"

namespace bigrasp::cli {
namespace {

struct ValidateArgs {
  std::vector<std::string> scenarios;
  std::string method;
  std::string cost;
  std::string mode;
  int directions = 0;     // 0: the scenario's (or the default) setting
  double duration_s = 0;  // 0: the scenario's (or the default) hold
  std::string json_file;
  std::string html_file;  // the 3-D view of the plan and every hold (one scenario)
  int jobs = 1;
  // Set only when given on the command line (then they override the scenario's keys).
  CLI::Option* ramp_steps_option = nullptr;
  int ramp_steps = 0;
  PlanningFlags planning;
  bool robustness = false;
  bool friction_anchors = false;
  CLI::Option* ramp_increment_option = nullptr;
  double ramp_increment_kg = 0.0;
  CLI::Option* kp_option = nullptr;
  double kp = 0.0;
  CLI::Option* deflection_option = nullptr;
  double deflection_mm = 0.0;
  CLI::Option* time_step_option = nullptr;
  double time_step_s = 0.0;
  std::string impedance_law;
};

constexpr int kMaxJobs = 256;
// --html records every hold at this rate: smooth to the eye, 111 samples for a 2.2 s hold.
constexpr double kViewRecordRateHz = 50.0;

/// Progress on stderr for runs that take longer than the validator's progress period (1 s).
class ProgressLine {
 public:
  explicit ProgressLine(std::string scenario) : scenario_(std::move(scenario)) {}
  ~ProgressLine() { Finish(); }
  void Update(const std::string& load, double fraction) {
    std::fprintf(stderr, "\r%s: %s %3.0f%%   ", scenario_.c_str(), load.c_str(), 100.0 * fraction);
    std::fflush(stderr);
    shown_ = true;
  }
  void Finish() {
    if (shown_) std::fprintf(stderr, "\n");
    shown_ = false;
  }

 private:
  std::string scenario_;
  bool shown_ = false;
};

// Scenario files in the order given; a directory stands for its *.yaml / *.yml files, sorted.
std::vector<std::string> ExpandScenarioPaths(const std::vector<std::string>& paths) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (const std::string& path : paths) {
    std::error_code ec;
    if (!fs::is_directory(path, ec)) {
      files.push_back(path);
      continue;
    }
    std::vector<std::string> found;
    for (const fs::directory_entry& e : fs::directory_iterator(path, ec)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file(ec) && (ext == ".yaml" || ext == ".yml"))
        found.push_back(e.path().string());
    }
    if (ec) throw std::invalid_argument(path + ": cannot list the directory: " + ec.message());
    if (found.empty()) throw std::invalid_argument(path + ": no .yaml scenario files in it");
    std::sort(found.begin(), found.end());
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

// One scenario, ready to run: everything that can reject bad input is done before any run.
struct PreparedRun {
  std::string path;
  plugin::Scenario scenario;
  physics::ValidatorOptions options;
  std::unique_ptr<physics::GraspScene> scene;
  std::unique_ptr<physics::HoldScene> hold;
  physics::GraspProblemOptions problem_options;
  physics::ValidationPlan plan;
  std::vector<physics::HoldReport> holds;  // of plan.holds, filled by the threads
  std::unique_ptr<plugin::internal::HoldScenePool> copies;
  std::atomic<int> holds_left{0};
  physics::ValidationReport report;
};

std::unique_ptr<PreparedRun> Prepare(const std::string& path, const ValidateArgs& args) {
  auto run = std::make_unique<PreparedRun>();
  run->path = path;
  run->scenario = plugin::LoadScenario(path);
  physics::ValidatorOptions& options = run->options;
  plugin::ApplyTo(run->scenario, &options);
  if (!args.method.empty() && !gfo::ParseMethod(args.method, &options.solve.method))
    throw std::invalid_argument("--method: expected exact or paper, got '" + args.method + "'");
  if (!args.cost.empty() && !gfo::ParseCost(args.cost, &options.solve.cost))
    throw std::invalid_argument("--cost: expected linf or l2, got '" + args.cost + "'");
  if (!args.mode.empty() && !physics::ParseControlMode(args.mode, &options.mode)) {
    throw std::invalid_argument("--mode: expected torque, impedance or pd_only, got '" + args.mode +
                                "'");
  }
  if (args.directions != 0) options.directions = args.directions;
  ApplyDurationFlag(args.duration_s, &options);
  if (!args.impedance_law.empty() &&
      !physics::ParseImpedanceLaw(args.impedance_law, &options.impedance_law)) {
    throw std::invalid_argument("--impedance-law: expected auto, implicit or explicit, got '" +
                                args.impedance_law + "'");
  }
  if (args.time_step_option != nullptr && args.time_step_option->count() > 0) {
    constexpr double kMax = physics::ValidatorOptions::kMaxTimeStepSeconds;
    if (!(std::isfinite(args.time_step_s) && args.time_step_s > 0.0 && args.time_step_s <= kMax)) {
      std::ostringstream out;
      out << "--time-step-s: must be in (0, " << kMax << "] s, got " << args.time_step_s;
      throw std::invalid_argument(out.str());
    }
    options.time_step_s = args.time_step_s;
  }
  // Checked here, before ValidatorOptions::IsValid, so that the message names the flag.
  if (args.ramp_steps_option != nullptr && args.ramp_steps_option->count() > 0) {
    constexpr int kMax = physics::ValidatorOptions::kMaxRampSteps;
    if (args.ramp_steps < 0 || args.ramp_steps > kMax) {
      throw std::invalid_argument("--ramp-steps: must be an integer in [0, " +
                                  std::to_string(kMax) + "], got " +
                                  std::to_string(args.ramp_steps));
    }
    options.ramp_steps = args.ramp_steps;
  }
  args.planning.Override().ApplyTo(&options.planning);
  if (args.robustness) options.robustness = true;
  if (!args.html_file.empty()) options.record_rate_hz = kViewRecordRateHz;
  if (args.friction_anchors) options.friction_anchors = true;
  if (args.ramp_increment_option != nullptr && args.ramp_increment_option->count() > 0) {
    if (!(std::isfinite(args.ramp_increment_kg) && args.ramp_increment_kg > 0.0)) {
      std::ostringstream out;
      out << "--ramp-increment-kg: must be finite and > 0 kg, got " << args.ramp_increment_kg;
      throw std::invalid_argument(out.str());
    }
    options.ramp_increment_kg = args.ramp_increment_kg;
  }
  if (args.kp_option != nullptr && args.kp_option->count() > 0) {
    // The stiffness of the mode in use (after --mode), as the scenario key validate.kp.
    if (!(std::isfinite(args.kp) && args.kp >= 0.0)) {
      std::ostringstream out;
      out << "--kp: must be finite and >= 0 N m/rad, got " << args.kp;
      throw std::invalid_argument(out.str());
    }
    if (options.mode == physics::ControlMode::kTorque && args.kp != 0.0)
      throw std::invalid_argument("--kp: torque mode has no stiffness (kp must be 0)");
    options.GainsOf(options.mode).kp = args.kp;
    options.stiffness_from_plan = false;  // the stiffness the user fixed
  }
  if (args.deflection_option != nullptr && args.deflection_option->count() > 0) {
    if (!(std::isfinite(args.deflection_mm) && args.deflection_mm > 0.0)) {
      std::ostringstream out;
      out << "--stiffness-deflection-mm: must be finite and > 0 mm, got " << args.deflection_mm;
      throw std::invalid_argument(out.str());
    }
    options.stiffness_rule.max_unplanned_deflection_m = 1e-3 * args.deflection_mm;
  }
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(path + ": validate." + why);
  try {
    run->scene = physics::BuildGraspScene(run->scenario.scene);
  } catch (const physics::GraspSceneError& e) {
    // As export-problem says it: the scenario file first, then what in it is wrong.
    throw physics::GraspSceneError(path + ": " + e.what());
  }
  run->problem_options.soft_gamma_m = run->scenario.solve.soft_gamma_m;
  run->hold = std::make_unique<physics::HoldScene>(
      physics::MakeHoldScene(*run->scene, run->problem_options));
  run->copies = std::make_unique<plugin::internal::HoldScenePool>(
      run->scenario.scene, run->problem_options, run->hold.get());
  return run;
}

void PrintSummaryTable(const std::vector<std::unique_ptr<PreparedRun>>& runs) {
  std::printf("\n%-28s %-7s %14s %14s %9s %5s %8s\n", "scenario", "verdict", "transl. max mm",
              "rot. max deg", "fric.viol", "lost", "wall s");
  for (const auto& run : runs) {
    const physics::ValidationReport& r = run->report;
    std::printf("%-28s %-7s %14.4g %14.4g %9d %5d %8.2f\n", run->scenario.name.c_str(),
                physics::ToString(r.verdict), r.hold.translation_mm.max, r.hold.rotation_deg.max,
                r.hold.friction.violation_steps, r.hold.contacts_lost, r.wall_time_s);
  }
}

int RunValidate(const ValidateArgs& args) {
  std::vector<std::unique_ptr<PreparedRun>> runs;
  try {
    // Each scenario's scene (mesh, hull, grasp set-up) is built on the threads too, not on one
    // thread before the holds start.
    const std::vector<std::string> paths = ExpandScenarioPaths(args.scenarios);
    runs.resize(paths.size());
    plugin::internal::ParallelFor(static_cast<int>(paths.size()), args.jobs,
                                  [&](int k) { runs[k] = Prepare(paths[k], args); });
    if (!args.html_file.empty() && runs.size() != 1)
      throw std::invalid_argument("--html: draws one scenario, got " + std::to_string(runs.size()));
  } catch (const std::exception& e) {
    // Bad scenario, URDF, mesh or option: one line naming the file and field.
    std::cerr << "bigrasp validate: " << e.what() << "\n";
    return kBadInput;
  }

  // Each scenario's GFO answers first (one job per scenario), then every hold of every scenario
  // as one job: a thread holds it in a copy of its scenario's scene that no other thread uses
  // meanwhile (HoldScenePool: at most one copy per thread), so the threads stay busy to the end
  // and the reports do not depend on the number of threads.
  const int n = static_cast<int>(runs.size());
  std::vector<std::string> failures(n);
  plugin::internal::ParallelFor(n, args.jobs, [&](int k) {
    PreparedRun& run = *runs[k];
    try {
      run.plan = physics::PlanValidation(*run.hold, run.options);
      run.holds.resize(run.plan.holds.size());
      run.holds_left = run.plan.num_holds();
    } catch (const std::exception& e) {
      failures[k] = run.path + ": " + e.what();
    }
  });
  std::vector<std::pair<int, int>> holds;  // (run, hold)
  for (int k = 0; k < n; ++k)
    for (int i = 0; failures[k].empty() && i < runs[k]->plan.num_holds(); ++i)
      holds.emplace_back(k, i);
  const int threads = std::max(1, std::min(args.jobs, static_cast<int>(holds.size())));
  std::atomic<int> done{0};
  int copies_built = 0;  // scene copies, the scenarios' own included (under output_mutex)
  std::mutex output_mutex;
  std::unique_ptr<ProgressLine> progress;  // one thread: the progress of the scenario it holds
  plugin::internal::ParallelFor(static_cast<int>(holds.size()), threads, [&](int j) {
    const auto [k, i] = holds[j];
    PreparedRun& run = *runs[k];
    try {
      const std::unique_ptr<plugin::internal::HoldScenePool::Lease> lease = run.copies->Acquire();
      if (threads == 1) {
        if (i == 0) progress = std::make_unique<ProgressLine>(run.scenario.name);
        run.holds[i] = physics::RunPlannedHold(
            lease->scene(), run.plan, i,
            [&progress](const std::string& load, double f) { progress->Update(load, f); });
      } else {
        run.holds[i] = physics::RunPlannedHold(lease->scene(), run.plan, i);
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(output_mutex);
      if (failures[k].empty()) failures[k] = run.path + ": " + e.what();
    }
    if (--run.holds_left > 0) return;
    // The last hold of the scenario: its report.
    std::lock_guard<std::mutex> lock(output_mutex);
    if (!failures[k].empty()) return;
    try {
      run.report = physics::FinishValidation(*run.hold, run.plan, std::move(run.holds));
    } catch (const std::exception& e) {
      failures[k] = run.path + ": " + e.what();
      return;
    }
    // Every hold of the scenario is done, so no thread holds a copy: free them.
    copies_built += run.copies->num_copies();
    run.copies.reset();
    if (threads == 1) {
      progress.reset();
    } else {
      std::fprintf(stderr, "[%d/%d] %s: %s\n", ++done, n, run.scenario.name.c_str(),
                   physics::ToString(run.report.verdict));
    }
  });
  progress.reset();
  {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    std::fprintf(stderr,
                 "bigrasp validate: %d scenario(s), %zu holds on %d thread(s), %d scene "
                 "copies; peak memory %.1f MB (maxrss)\n",
                 n, holds.size(), threads, copies_built, usage.ru_maxrss / 1024.0);
  }
  for (const std::string& failure : failures) {
    if (!failure.empty()) {
      std::cerr << "bigrasp validate: " << failure << "\n";
      return kBadInput;
    }
  }

  nlohmann::json reports = nlohmann::json::array();
  bool all_pass = true;
  for (const auto& run : runs) {
    std::cout << run->scenario.name << " (" << run->path << ")\n"
              << physics::Summary(run->report)
              << plugin::ObjectInfoSummary(*run->hold->object, run->hold->mu);
    all_pass = all_pass && run->report.verdict == physics::Verdict::kPass;
    nlohmann::json j = nlohmann::json::parse(plugin::WriteReportJson(*run->hold, run->report));
    j["scenario"] = run->scenario.name;
    j["file"] = run->path;
    reports.push_back(std::move(j));
  }
  if (n > 1) PrintSummaryTable(runs);
  if (!args.json_file.empty()) {
    std::ofstream out(args.json_file);
    if (!out) {
      std::cerr << "bigrasp validate: --json: cannot write " << args.json_file << "\n";
      return kBadInput;
    }
    out << (reports.size() == 1 ? reports[0] : reports).dump(2) << "\n";
  }
  if (!args.html_file.empty()) {
    const PreparedRun& run = *runs[0];
    plugin::GraspViewOptions view;
    view.title = run.scenario.name;
    view.source = run.path;
    view.record_rate_hz = run.options.record_rate_hz;
    std::ofstream out(args.html_file, std::ios::binary);
    if (!(out << plugin::GraspViewHtml(*run.hold, run.report.solver, &run.report, view))) {
      std::cerr << "bigrasp validate: --html: cannot write " << args.html_file << "\n";
      return kBadInput;
    }
  }
  return all_pass ? kOk : kFail;
}

}  // namespace

void RegisterValidate(CLI::App& app, Registry& registry) {
  auto args = std::make_shared<ValidateArgs>();
  CLI::App* sub = app.add_subcommand(
      "validate",
      "Solve each scenario's grasp and hold it in Bullet; exit 0 if every one holds, 1 if one "
      "fails, 2 for bad input.");
  sub->add_option("scenarios", args->scenarios,
                  "scenario files, or directories of them (their *.yaml files, sorted)")
      ->required()
      ->check(CLI::ExistingPath);
  sub->add_option("--method", args->method, "GFO method: exact (default) or paper");
  sub->add_option("--cost", args->cost, "GFO cost: linf (default) or l2");
  sub->add_option("--mode", args->mode, "controller: impedance (default), torque or pd_only");
  sub->add_option("--directions", args->directions,
                  "1: gravity only; 6: also the six-direction load test")
      ->check(CLI::IsMember({1, 6}));
  sub->add_option("--duration", args->duration_s, "hold phase after settling (s)")
      ->check(CLI::PositiveNumber);
  args->ramp_steps_option = sub->add_option(
      "--ramp-steps", args->ramp_steps,
      "load ramp: after the gravity hold, re-solve and hold with the mass raised this many "
      "times by the scenario's validate.ramp_increment_kg (default 0.1 kg); overrides "
      "validate.ramp_steps (0: no ramp)");
  args->planning.Register(sub);
  sub->add_flag("--friction-anchors", args->friction_anchors,
                "Bullet's friction anchors on the object (static friction while a contact's "
                "force is strictly inside its cone; validate.friction_anchors)");
  sub->add_flag("--robustness", args->robustness,
                "also run the robustness suite: the gravity plan, not re-planned, held with "
                "Bullet's mu 5 % low, the mass 5 % high, the object 0.5 mm / 0.5 deg off its "
                "pose (worst of 4 seeded directions), a push of 5 % of the weight along each "
                "axis, and the six-direction load test (sets validate.robustness)");
  args->ramp_increment_option = sub->add_option(
      "--ramp-increment-kg", args->ramp_increment_kg,
      "load ramp: mass added per step (kg, > 0); overrides validate.ramp_increment_kg");
  args->kp_option = sub->add_option(
      "--kp", args->kp,
      "joint stiffness of the controller mode in use (N m/rad, >= 0; 0 in torque mode), "
      "fixed for every hold; overrides validate.kp (without either, impedance mode takes "
      "max(1, 2 x the plan's buckling stiffness))");
  args->deflection_option = sub->add_option(
      "--stiffness-deflection-mm", args->deflection_mm,
      "impedance mode, Kp from the plan: also stiff enough that 5 % of the planned load along "
      "any axis moves the object at most this far in the linearised grasp model (mm, > 0; "
      "default: not used; docs/robust_planning.md)");
  args->time_step_option = sub->add_option(
      "--time-step-s", args->time_step_s,
      "Bullet's fixed step (s, at most 0.01); overrides validate.time_step_s (default 0.002; "
      "pybullet's is 1/240 = 0.0041667)");
  sub->add_option("--impedance-law", args->impedance_law,
                  "how the joint impedance enters each step: auto (default: explicit up to 0.9 "
                  "of the explicit law's stable step, implicit beyond), implicit (a soft "
                  "constraint in Bullet's solver, stable at any step) or explicit (a torque from "
                  "the state at the step's start); overrides validate.impedance_law");
  sub->add_option("--json", args->json_file, "write the report(s) as JSON to this file");
  sub->add_option("--html", args->html_file,
                  "write the 3-D view of the plan and of every hold (recorded at 50 Hz) as one "
                  "self-contained HTML file (one scenario)");
  sub->add_option("--jobs,-j", args->jobs,
                  "holds (of every scenario) run in parallel on this many threads, each in its "
                  "own copy of its scene; reports do not depend on it (default 1)")
      ->check(CLI::Range(1, kMaxJobs));
  sub->footer(
      "Examples:\n"
      "  bigrasp validate configs/rugby_symmetric.yaml\n"
      "  bigrasp validate configs/detergent_a.yaml --mode pd_only --duration 1\n"
      "  bigrasp validate configs/rugby_irregular.yaml --directions 6 --json report.json\n"
      "  bigrasp validate configs/rugby_symmetric.yaml --ramp-steps 10   # +100 g x 10\n"
      "  bigrasp validate configs/rugby_symmetric.yaml --directions 6 --friction-margin 0\n"
      "  bigrasp validate configs/detergent_c.yaml --min-normal-force 0.2 --json report.json\n"
      "  bigrasp validate configs/detergent_a.yaml --robustness    # friction, mass, pose, pushes\n"
      "  bigrasp validate configs/rugby_symmetric.yaml --robustness --html report.html\n"
      "  bigrasp validate configs/ --jobs 2      # every scenario, one summary table at the end\n"
      "  bigrasp validate configs/rugby_symmetric.yaml --time-step-s 0.0041667  # pybullet's step\n"
      "Units: mm, deg, s. Exit codes: 0 every scenario holds, 1 one fails, 2 bad input (one\n"
      "line on stderr naming the file and field).");
  registry.Add(sub, [args] { return RunValidate(*args); });
}

}  // namespace bigrasp::cli
