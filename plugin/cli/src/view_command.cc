// bigrasp view SCENARIO.yaml --out grasp.html: the plan drawn in 3-D (hands at the grasp pose,
// contacts, planned forces, friction cones) and, unless --no-hold, its gravity hold recorded
// in Bullet, in one self-contained HTML page.
#include <cmath>
#include <exception>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/grasp_view.h"
#include "bigrasp/plugin/scenario.h"
#include "commands.h"
#include "duration_flag.h"
#include "planning_flags.h"

namespace bigrasp::cli {
namespace {

struct ViewArgs {
  std::string scenario;
  std::string out;
  bool no_hold = false;
  double duration_s = 0.0;  // 0: the scenario's (or the default) hold
  double rate_hz = 50.0;
  PlanningFlags planning;
};

int RunView(const ViewArgs& args) {
  plugin::Scenario scenario;
  physics::ValidatorOptions options;
  std::unique_ptr<physics::GraspScene> scene;
  std::unique_ptr<physics::HoldScene> hold;
  try {
    scenario = plugin::LoadScenario(args.scenario);
    plugin::ApplyTo(scenario, &options);
    args.planning.Override().ApplyTo(&options.planning);
    // The page shows the plan and its gravity hold: the other load cases belong to
    // `bigrasp validate --html`.
    options.directions = 1;
    options.ramp_steps = 0;
    options.robustness = false;
    options.check_determinism = false;
    if (!(std::isfinite(args.rate_hz) && args.rate_hz > 0.0 && args.rate_hz <= 1000.0)) {
      std::ostringstream out;
      out << "--rate: must be in (0, 1000] Hz, got " << args.rate_hz;
      throw std::invalid_argument(out.str());
    }
    options.record_rate_hz = args.rate_hz;
    ApplyDurationFlag(args.duration_s, &options);
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(args.scenario + ": validate." + why);
    scene = physics::BuildGraspScene(scenario.scene);
    physics::GraspProblemOptions problem_options;
    problem_options.soft_gamma_m = scenario.solve.soft_gamma_m;
    hold = std::make_unique<physics::HoldScene>(physics::MakeHoldScene(*scene, problem_options));
  } catch (const std::exception& e) {
    std::cerr << "bigrasp view: " << e.what() << "\n";
    return kBadInput;
  }

  plugin::GraspViewOptions view;
  view.title = scenario.name;
  view.source = args.scenario;
  std::string html;
  try {
    if (args.no_hold) {
      physics::HoldLoad gravity;
      gravity.mass_kg = hold->object->mass_kg();
      gravity.object_gravity_W = hold->gravity_W;
      gravity.extra_wrench_W = options.extra_wrench_W;
      const gfo::GraspSolution plan =
          gfo::Solve(physics::ProblemForLoad(*hold, gravity, options.planning), options.solve);
      html = plugin::GraspViewHtml(*hold, plan, nullptr, view);
    } else {
      view.record_rate_hz = options.record_rate_hz;
      const physics::ValidationReport report = physics::Validate(*hold, options);
      std::cout << scenario.name << " (" << args.scenario << ")\n" << physics::Summary(report);
      html = plugin::GraspViewHtml(*hold, report.solver, &report, view);
    }
  } catch (const std::exception& e) {
    std::cerr << "bigrasp view: " << args.scenario << ": " << e.what() << "\n";
    return kBadInput;
  }
  std::ofstream out(args.out, std::ios::binary);
  if (!(out << html)) {
    std::cerr << "bigrasp view: --out: cannot write " << args.out << "\n";
    return kBadInput;
  }
  std::cerr << "bigrasp view: wrote " << args.out << " (" << html.size() << " bytes)\n";
  return kOk;
}

}  // namespace

void RegisterView(CLI::App& app, Registry& registry) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* sub = app.add_subcommand(
      "view",
      "Draw a scenario's grasp in 3-D: one HTML file that opens offline in any browser (the "
      "plan, and its gravity hold recorded in Bullet unless --no-hold).");
  sub->add_option("scenario", args->scenario, "scenario file")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--out,-o", args->out, "the HTML file to write")->required();
  sub->add_flag("--no-hold", args->no_hold, "draw the plan only, without simulating its hold");
  sub->add_option("--duration", args->duration_s, "hold phase after settling (s)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--rate", args->rate_hz, "recording rate of the hold (Hz, default 50)");
  args->planning.Register(sub);
  sub->footer(
      "Examples:\n"
      "  bigrasp view configs/rugby_symmetric.yaml --out grasp.html\n"
      "  bigrasp view configs/detergent_a.yaml --out plan.html --no-hold\n"
      "Exit codes: 0 written, 2 bad input (the hold's verdict is in the page).");
  registry.Add(sub, [args] { return RunView(*args); });
}

}  // namespace bigrasp::cli
