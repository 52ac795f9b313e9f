// bigrasp batch-generate TEMPLATE.yaml --count N --seed S --out GRASPS.jsonl: seeded variants of
// a scenario (contact targets or joint angles perturbed), a grasp set for `bigrasp batch`.
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "bigrasp/plugin/grasp_set_generator.h"
#include "bigrasp/plugin/scenario.h"
#include "commands.h"

namespace bigrasp::cli {
namespace {

struct BatchGenerateArgs {
  std::string scenario_template;
  std::string out;
  plugin::GraspSetGeneratorOptions options;
};

int RunBatchGenerate(const BatchGenerateArgs& args) {
  std::string text;
  try {
    text = plugin::GenerateGraspSet(plugin::LoadScenario(args.scenario_template), args.options);
  } catch (const std::exception& e) {
    std::cerr << "bigrasp batch-generate: " << e.what() << "\n";
    return kBadInput;
  }
  std::ofstream out(args.out, std::ios::binary);
  out << text;
  out.close();
  if (!out) {
    std::cerr << "bigrasp batch-generate: --out: cannot write " << args.out << "\n";
    return kBadInput;
  }
  return kOk;
}

}  // namespace

void RegisterBatchGenerate(CLI::App& app, Registry& registry) {
  auto args = std::make_shared<BatchGenerateArgs>();
  CLI::App* sub = app.add_subcommand(
      "batch-generate",
      "Write a grasp set of seeded variants of a scenario: every contact target moved by up\n"
      "to --angle-spread degrees (or --point-spread m), every named joint angle by up to\n"
      "--joint-spread rad; with the default spreads some variants of the bundled rugby\n"
      "grasps fail.");
  sub->add_option("template", args->scenario_template, "scenario file (configs/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--out,-o", args->out, "write the grasp set (JSON Lines) here")->required();
  sub->add_option("--count,-n", args->options.count, "number of grasps (default 100)")
      ->check(CLI::Range(1, plugin::GraspSetGeneratorOptions::kMaxCount));
  sub->add_option("--seed", args->options.seed, "random seed (default 1)");
  sub->add_option("--angle-spread", args->options.angle_spread_deg,
                  "angle targets: uniform +- this on azimuth and elevation (deg, default 11)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--point-spread", args->options.point_spread_m,
                  "point targets: uniform +- this on each coordinate (m, default 0.01)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--joint-spread", args->options.joint_spread_rad,
                  "joint_positions hands: uniform +- this on each named joint (rad, default 0.05)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--mass-spread", args->options.mass_spread,
                  "object mass scaled by 1 +- up to this (default 0: unchanged)")
      ->check(CLI::Range(0.0, 0.999));
  registry.Add(sub, [args] { return RunBatchGenerate(*args); });
}

}  // namespace bigrasp::cli
