// bigrasp validate SCENARIO.yaml... : builds each scenario's scene, solves its GFO problem,
// holds it in Bullet and prints the verdict (issue 5 item 6).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/report_json.h"
#include "bigrasp/plugin/scenario.h"
#include "cli/commands.h"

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
};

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

int RunValidate(const ValidateArgs& args) {
  nlohmann::json reports = nlohmann::json::array();
  bool all_pass = true;
  for (const std::string& path : args.scenarios) {
    try {
      const plugin::Scenario scenario = plugin::LoadScenario(path);
      physics::ValidatorOptions options;
      plugin::ApplyTo(scenario, &options);
      if (!args.method.empty() && !gfo::ParseMethod(args.method, &options.solve.method))
        throw std::invalid_argument("--method: expected exact or paper, got '" + args.method + "'");
      if (!args.cost.empty() && !gfo::ParseCost(args.cost, &options.solve.cost))
        throw std::invalid_argument("--cost: expected linf or l2, got '" + args.cost + "'");
      if (!args.mode.empty() && !physics::ParseControlMode(args.mode, &options.mode)) {
        throw std::invalid_argument("--mode: expected torque, impedance or pd_only, got '" +
                                    args.mode + "'");
      }
      if (args.directions != 0) options.directions = args.directions;
      if (args.duration_s != 0) {
        // Checked here, before ValidatorOptions::IsValid, so that the message names the flag.
        constexpr double kMax = physics::ValidatorOptions::kMaxPhaseSeconds;
        if (!(std::isfinite(args.duration_s) && args.duration_s > 0 && args.duration_s <= kMax)) {
          std::ostringstream out;
          out << "--duration: must be in (0, " << kMax << "] s, got " << args.duration_s;
          throw std::invalid_argument(out.str());
        }
        options.hold_s = args.duration_s;
      }
      std::string why;
      if (!options.IsValid(&why)) throw std::invalid_argument(path + ": validate." + why);

      std::unique_ptr<physics::GraspScene> scene = physics::BuildGraspScene(scenario.scene);
      physics::GraspProblemOptions problem_options;
      problem_options.soft_gamma_m = scenario.solve.soft_gamma_m;
      const physics::HoldScene hold = physics::MakeHoldScene(*scene, problem_options);

      ProgressLine progress(scenario.name);
      const physics::ValidationReport report =
          physics::Validate(hold, options, [&progress](const std::string& load, double fraction) {
            progress.Update(load, fraction);
          });
      progress.Finish();

      std::cout << scenario.name << " (" << path << ")\n" << physics::Summary(report);
      all_pass = all_pass && report.verdict == physics::Verdict::kPass;
      nlohmann::json j = nlohmann::json::parse(plugin::WriteReportJson(hold, report));
      j["scenario"] = scenario.name;
      j["file"] = path;
      reports.push_back(std::move(j));
    } catch (const std::exception& e) {
      // Bad scenario, URDF, mesh or option: one line naming the file and field.
      std::cerr << "bigrasp validate: " << e.what() << "\n";
      return kBadInput;
    }
  }
  if (!args.json_file.empty()) {
    std::ofstream out(args.json_file);
    if (!out) {
      std::cerr << "bigrasp validate: --json: cannot write " << args.json_file << "\n";
      return kBadInput;
    }
    out << (reports.size() == 1 ? reports[0] : reports).dump(2) << "\n";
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
  sub->add_option("scenarios", args->scenarios, "scenario files (configs/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--method", args->method, "GFO method: exact (default) or paper");
  sub->add_option("--cost", args->cost, "GFO cost: linf (default) or l2");
  sub->add_option("--mode", args->mode, "controller: impedance (default), torque or pd_only");
  sub->add_option("--directions", args->directions,
                  "1: gravity only; 6: also the six-direction load test")
      ->check(CLI::IsMember({1, 6}));
  sub->add_option("--duration", args->duration_s, "hold phase after settling (s)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--json", args->json_file, "write the report(s) as JSON to this file");
  registry.Add(sub, [args] { return RunValidate(*args); });
}

}  // namespace bigrasp::cli
