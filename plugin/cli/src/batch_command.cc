// bigrasp batch TEMPLATE.yaml GRASPS.jsonl --csv OUT.csv [--jobs N] [--robustness]: validates
// every grasp of a grasp set (docs/formats.md) against a scenario template, one CSV row each.
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "bigrasp/plugin/grasp_batch.h"
#include "bigrasp/plugin/grasp_set.h"
#include "bigrasp/plugin/scenario.h"
#include "commands.h"

namespace bigrasp::cli {
namespace {

struct BatchArgs {
  std::string scenario_template;
  std::string grasps;
  std::string csv;
  int jobs = 1;
  bool robustness = false;
};

int RunBatch(const BatchArgs& args) {
  plugin::Scenario scenario_template;
  std::vector<plugin::GraspVariant> grasps;
  plugin::GraspBatchOptions options;
  options.jobs = args.jobs;
  options.robustness = args.robustness;
  try {
    scenario_template = plugin::LoadScenario(args.scenario_template);
    grasps = plugin::ReadGraspSetFile(args.grasps, scenario_template);
    plugin::GraspBatchValidatorOptions(scenario_template, options);  // checks them
  } catch (const std::exception& e) {
    std::cerr << "bigrasp batch: " << e.what() << "\n";
    return kBadInput;
  }
  std::ofstream out(args.csv, std::ios::binary);
  if (!out) {
    std::cerr << "bigrasp batch: --csv: cannot write " << args.csv << "\n";
    return kBadInput;
  }
  const std::vector<plugin::GraspBatchRow> rows = plugin::RunGraspBatch(
      scenario_template, grasps, options,
      [](const plugin::GraspBatchRow& row, int done, int total) {
        std::cerr << "[" << done << "/" << total << "] " << row.id << ": "
                  << (row.error.empty() ? physics::ToString(row.verdict) : "error") << "\n";
      });
  out << plugin::WriteGraspBatchCsv(rows);
  out.close();
  if (!out) {
    std::cerr << "bigrasp batch: --csv: cannot write " << args.csv << "\n";
    return kBadInput;
  }
  int pass = 0;
  int errors = 0;
  for (const plugin::GraspBatchRow& row : rows) {
    errors += row.error.empty() ? 0 : 1;
    pass += row.error.empty() && row.verdict == physics::Verdict::kPass ? 1 : 0;
  }
  std::cerr << "bigrasp batch: " << rows.size() << " grasps: " << pass << " pass, "
            << rows.size() - pass - errors << " fail, " << errors << " not built; " << args.csv
            << "\n";
  return kOk;
}

}  // namespace

void RegisterBatch(CLI::App& app, Registry& registry) {
  auto args = std::make_shared<BatchArgs>();
  CLI::App* sub = app.add_subcommand(
      "batch",
      "Validate every grasp of a grasp set (JSON Lines, each a variant of the template:\n"
      "joint positions or contact targets per hand, object pose, mass) and write one CSV row\n"
      "per grasp; exit 0 once every row is written (a grasp that fails is a row), 2 for bad\n"
      "input.");
  sub->add_option("template", args->scenario_template, "scenario file (configs/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("grasps", args->grasps, "grasp set, JSON Lines (docs/formats.md)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--csv", args->csv, "write the rows to this CSV file")->required();
  sub->add_option("--jobs,-j", args->jobs,
                  "grasps run in parallel on this many threads; rows do not depend on it "
                  "(default 1)")
      ->check(CLI::Range(1, plugin::GraspBatchOptions::kMaxJobs));
  sub->add_flag("--robustness", args->robustness,
                "also run the robustness suite on every grasp (validate.robustness)");
  sub->footer(
      "Examples:\n"
      "  bigrasp batch-generate configs/rugby_symmetric.yaml --count 200 --seed 1 --out g.jsonl\n"
      "  bigrasp batch configs/rugby_symmetric.yaml g.jsonl --csv g.csv --jobs 2\n"
      "Columns: id, status, reason, verdict, phi0, capacity, translation_mm, rotation_deg,\n"
      "contacts_lost, robustness_passed, robustness_judged, achieved_friction_margin, wall_s,\n"
      "error. Progress on stderr.");
  registry.Add(sub, [args] { return RunBatch(*args); });
}

}  // namespace bigrasp::cli
