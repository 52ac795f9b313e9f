// bigrasp batch TEMPLATE.yaml GRASPS.jsonl --csv OUT.csv [--jobs N] [--robustness]
// [--hold-s S] [--settle-s S] [--no-quality] [--quality-edges K]: validates every grasp of a grasp
// set (docs/formats.md) against a scenario template, one CSV row each.
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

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
  double hold_s = 0.0;    // 0: the template's (or the validator's default) hold
  double settle_s = 0.0;  // 0: the template's (or the validator's default) settle phase
  bool no_quality = false;
  int quality_edges = 8;
  double grasp_timeout_s = 0.0;  // 0: no limit
};

int RunBatch(const BatchArgs& args) {
  plugin::Scenario scenario_template;
  std::vector<plugin::GraspVariant> grasps;
  plugin::GraspBatchOptions options;
  options.jobs = args.jobs;
  options.robustness = args.robustness;
  options.quality = !args.no_quality;
  options.quality_edges = args.quality_edges;
  options.grasp_timeout_s = args.grasp_timeout_s;
  try {
    // Checked here, before ValidatorOptions::IsValid, so that the messages name the flags.
    constexpr double kMaxHold = physics::ValidatorOptions::kMaxPhaseSeconds;
    for (const auto& [flag, value] :
         {std::pair<const char*, double>{"--hold-s", args.hold_s},
          std::pair<const char*, double>{"--settle-s", args.settle_s}}) {
      if (value != 0.0 && !(std::isfinite(value) && value > 0 && value <= kMaxHold)) {
        std::ostringstream out;
        out << flag << ": must be in (0, " << kMaxHold << "] s, got " << value;
        throw std::invalid_argument(out.str());
      }
    }
    if (!(std::isfinite(args.grasp_timeout_s) && args.grasp_timeout_s >= 0.0)) {
      std::ostringstream out;
      out << "--grasp-timeout-s: must be finite and >= 0 s (0: no limit), got "
          << args.grasp_timeout_s;
      throw std::invalid_argument(out.str());
    }
    if (args.quality_edges < 3)
      throw std::invalid_argument("--quality-edges: must be >= 3, got " +
                                  std::to_string(args.quality_edges));
    scenario_template = plugin::LoadScenario(args.scenario_template);
    if (args.hold_s != 0.0) scenario_template.validate.hold_s = args.hold_s;
    if (args.settle_s != 0.0) scenario_template.validate.settle_s = args.settle_s;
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
  sub->add_option("--hold-s", args->hold_s,
                  "hold phase after settling (s) of every hold, over the template's "
                  "validate.hold_s");
  sub->add_option("--settle-s", args->settle_s,
                  "settle phase (s) of every hold, over the template's validate.settle_s");
  sub->add_flag("--no-quality", args->no_quality,
                "leave the quality columns empty (no analytic metrics: faster)");
  sub->add_option("--quality-edges", args->quality_edges,
                  "edges of each linearised friction cone for the quality columns (default 8)");
  sub->add_option("--grasp-timeout-s", args->grasp_timeout_s,
                  "wall-time limit of one grasp's holds (s; default 0: none): a grasp past it "
                  "becomes a row with error 'timed out', and the batch goes on");
  sub->footer(
      "Examples:\n"
      "  bigrasp batch-generate configs/rugby_symmetric.yaml --count 200 --seed 1 --out g.jsonl\n"
      "  bigrasp batch configs/rugby_symmetric.yaml g.jsonl --csv g.csv --jobs 2\n"
      "  bigrasp batch configs/rugby_symmetric.yaml g.jsonl --csv g.csv --grasp-timeout-s 30\n"
      "Columns: id, status, reason, verdict, phi0, capacity, translation_mm, rotation_deg,\n"
      "contacts_lost, robustness_passed, robustness_judged, achieved_friction_margin, wall_s,\n"
      "error, quality_status, quality_force_closure, epsilon_l1, epsilon_linf,\n"
      "epsilon_linf_lower, volume_l1, epsilon_torque_limited, epsilon_torque_limited_lower,\n"
      "characteristic_length (docs/quality.md). Progress on stderr.");
  registry.Add(sub, [args] { return RunBatch(*args); });
}

}  // namespace bigrasp::cli
