// bigrasp export-problem SCENARIO.yaml [--out FILE]: builds the scenario's scene
// (hands from URDF, grasp set-up, FCL contacts, Jacobians) and writes its GFO
// problem JSON (docs/formats.md), with the object's weight as the wrench.
#include <fstream>
#include <iostream>
#include <string>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/plugin/problem_json.h"
#include "bigrasp/plugin/scenario.h"
#include "commands.h"
#include "planning_flags.h"

namespace bigrasp::cli {
namespace {

struct ExportProblemArgs {
  std::string scenario;
  std::string out;
  PlanningFlags planning;
};

int RunExportProblem(const ExportProblemArgs& args) {
  std::string json;
  try {
    const plugin::Scenario scenario = plugin::LoadScenario(args.scenario);
    // The GFO problem needs no Bullet body: a convex decomposition is not computed.
    physics::GraspSceneOptions scene_options;
    scene_options.build_object_body = false;
    const std::unique_ptr<physics::GraspScene> scene =
        physics::BuildGraspScene(scenario.scene, scene_options);
    physics::GraspProblemOptions options;
    options.soft_gamma_m = scenario.solve.soft_gamma_m;
    // The robust-planning constraints `bigrasp validate` plans this scenario with.
    physics::PlanningOptions planning;
    scenario.solve.planning.ApplyTo(&planning);
    args.planning.Override().ApplyTo(&planning);
    gfo::GraspProblem problem = physics::ToGraspProblem(*scene, options);
    planning.ApplyTo(&problem);
    json = plugin::WriteProblemJson(problem);
  } catch (const plugin::ScenarioError& e) {
    // Already "<file>:<line>: <field>: <what>".
    std::cerr << "bigrasp export-problem: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::exception& e) {
    // Scene errors name the scenario, hand and finger (or the URDF / mesh file);
    // prefix the scenario file so the line is complete on its own.
    std::cerr << "bigrasp export-problem: " << args.scenario << ": " << e.what() << "\n";
    return kBadInput;
  }
  if (args.out.empty()) {
    std::cout << json;
    if (!json.empty() && json.back() != '\n') std::cout << "\n";
    std::cout.flush();
    return std::cout ? kOk : kBadInput;
  }
  std::ofstream out(args.out, std::ios::binary);
  out << json;
  if (!json.empty() && json.back() != '\n') out << "\n";
  out.close();
  if (!out) {
    std::cerr << "bigrasp export-problem: --out: cannot write " << args.out << "\n";
    return kBadInput;
  }
  return kOk;
}

}  // namespace

void RegisterExportProblem(CLI::App& app, Registry& registry) {
  auto args = std::make_shared<ExportProblemArgs>();
  CLI::App* sub = app.add_subcommand(
      "export-problem",
      "Build a scenario's grasp (hands, set-up, FCL contacts, Jacobians) and write its GFO\n"
      "problem JSON: contacts with points, inward normals and Jacobians, tau_max from the\n"
      "URDF effort limits, the object's weight about its centre of mass as the wrench, and\n"
      "the 'scene' block (hand base poses and joint positions, object shape, pose, mass),\n"
      "and the robust-planning keys friction_margin and min_normal_force that `bigrasp\n"
      "validate` plans with, so that `bigrasp solve` of the file is the validator's plan.");
  sub->add_option("scenario", args->scenario, "Scenario file (configs/*.yaml)")->required();
  sub->add_option("--out,-o", args->out, "Write the JSON to this file instead of stdout");
  args->planning.Register(sub);
  sub->footer(
      "Examples:\n"
      "  bigrasp export-problem configs/rugby_symmetric.yaml\n"
      "  bigrasp export-problem configs/detergent_a.yaml --out detergent_a.json\n"
      "  bigrasp export-problem configs/rugby_irregular.yaml | bigrasp solve /dev/stdin\n"
      "  bigrasp export-problem configs/rugby_symmetric.yaml --friction-margin 0 \\\n"
      "      --min-normal-force 0      # the paper's problem: its optimum is on the cone boundary\n"
      "Exit codes: 0 written, 2 bad input (scenario, URDF, mesh, or a finger that cannot be\n"
      "put in contact; one line on stderr naming the file and field).");
  registry.Add(sub, [args] { return RunExportProblem(*args); });
}

}  // namespace bigrasp::cli
