// bigrasp sweep SCENARIO.yaml... : the paper's load sweep (section V, Fig. 5). Every scenario
// is solved at steps of added mass, for both costs and both methods, and each answer is held
// in Bullet; one CSV row per scenario, step, cost and method.
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "bigrasp/plugin/load_sweep.h"
#include "bigrasp/plugin/scenario.h"
#include "commands.h"
#include "planning_flags.h"

namespace bigrasp::cli {
namespace {

struct SweepArgs {
  std::vector<std::string> scenarios;
  int steps = 10;
  double increment_kg = 0.1;
  std::vector<std::string> costs;
  std::vector<std::string> methods;
  std::string csv_file;
  std::string json_file;
  bool no_validate = false;
  bool no_warm_start = false;
  double hold_s = 0.0;  // 0: the scenario's (or the validator's default) hold
  int repeats = 1;
  int jobs = 1;
  double max_wall_s = 0.0;  // 0: LoadSweepOptions' default
  bool quiet = false;
  PlanningFlags planning;
};

// LoadSweepOptions::IsValid names the field ("increment_kg: ..."); the user typed a flag.
std::string WithFlagName(const std::string& why) {
  static const std::pair<const char*, const char*> kFlags[] = {
      {"steps", "--steps"},   {"increment_kg", "--increment-kg"},
      {"costs", "--cost"},    {"methods", "--method"},
      {"hold_s", "--hold-s"}, {"timing_repeats", "--repeat"},
      {"jobs", "--jobs"},     {"max_wall_s", "--max-wall-s"}};
  const std::string field = why.substr(0, why.find(':'));
  for (const auto& [name, flag] : kFlags) {
    if (field == name) return flag + why.substr(field.size());
  }
  return why;  // solve.*: not a flag of this command
}

bool WriteFile(const std::string& path, const std::string& text, const char* option) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) {
    std::cerr << "bigrasp sweep: " << option << ": cannot write " << path << "\n";
    return false;
  }
  return true;
}

int RunSweep(const SweepArgs& args) {
  plugin::LoadSweepOptions options;
  std::vector<plugin::Scenario> scenarios;
  try {
    options.steps = args.steps;
    options.increment_kg = args.increment_kg;
    if (!args.costs.empty()) {
      options.costs.clear();
      for (const std::string& c : args.costs) {
        gfo::Cost cost;
        if (!gfo::ParseCost(c, &cost))
          throw std::invalid_argument("--cost: expected linf or l2, got '" + c + "'");
        options.costs.push_back(cost);
      }
    }
    if (!args.methods.empty()) {
      options.methods.clear();
      for (const std::string& m : args.methods) {
        gfo::Method method;
        if (!gfo::ParseMethod(m, &method))
          throw std::invalid_argument("--method: expected paper or exact, got '" + m + "'");
        options.methods.push_back(method);
      }
    }
    options.validate = !args.no_validate;
    options.warm_start_exact = !args.no_warm_start;
    if (args.hold_s != 0.0) options.hold_s = args.hold_s;
    options.timing_repeats = args.repeats;
    options.jobs = args.jobs;
    options.planning = args.planning.Override();
    std::string why;
    if (args.max_wall_s != 0.0) options.max_wall_s = args.max_wall_s;
    if (!options.IsValid(&why)) throw std::invalid_argument(WithFlagName(why));
    for (const std::string& path : args.scenarios) scenarios.push_back(plugin::LoadScenario(path));
  } catch (const std::exception& e) {
    std::cerr << "bigrasp sweep: " << e.what() << "\n";
    return kBadInput;
  }

  plugin::LoadSweepResult result;
  try {
    result = plugin::RunLoadSweep(
        scenarios, options, [&args](const plugin::LoadSweepRow& row, int done, int total) {
          if (args.quiet) return;
          std::fprintf(stderr, "[%d/%d] %s step %d (%.3f kg) %s %s: %s", done, total,
                       row.scenario.c_str(), row.step, row.mass_kg, gfo::ToString(row.cost),
                       gfo::ToString(row.method), gfo::ToString(row.status));
          std::fprintf(stderr, " fdi %.3f, %.0f us", row.fdi, row.solve_us);
          if (row.validated) {
            std::fprintf(stderr, ", %s, %.3f mm", physics::ToString(row.verdict),
                         row.translation_mm);
          }
          std::fprintf(stderr, "\n");
        });
  } catch (const std::exception& e) {
    // A scene that cannot be built (URDF, mesh, a finger that cannot reach): names the file.
    std::cerr << "bigrasp sweep: " << e.what() << "\n";
    return kBadInput;
  }

  const std::string csv = plugin::WriteLoadSweepCsv(result.rows);
  if (args.csv_file.empty()) {
    std::cout << csv;
  } else if (!WriteFile(args.csv_file, csv, "--csv")) {
    return kBadInput;
  }
  if (!args.json_file.empty() &&
      !WriteFile(args.json_file, plugin::WriteLoadSweepSummaryJson(result), "--json")) {
    return kBadInput;
  }
  if (!args.quiet) {
    std::fprintf(stderr, "bigrasp sweep: %zu rows in %.1f s\n", result.rows.size(),
                 result.wall_time_s);
  }
  return kOk;
}

}  // namespace

void RegisterSweep(CLI::App& app, Registry& registry) {
  auto args = std::make_shared<SweepArgs>();
  CLI::App* sub = app.add_subcommand(
      "sweep",
      "The paper's load sweep (section V, Fig. 5): solve every scenario at weight steps\n"
      "k = 0..steps-1 (mass = scenario mass + k * increment), for each cost (linf, l2) and\n"
      "method (paper, exact), and hold each answer in Bullet. The exact solver starts each\n"
      "step from the previous step's answer. One CSV row per scenario, step, cost and method.");
  sub->add_option("scenarios", args->scenarios, "Scenario files (configs/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--steps", args->steps, "Number of weight steps (default 10)");
  sub->add_option("--increment-kg", args->increment_kg, "Mass added per step, kg (default 0.1)");
  sub->add_option("--cost", args->costs, "Costs to run: linf, l2 (default both; repeatable)");
  sub->add_option("--method", args->methods,
                  "Methods to run: paper, exact (default both; repeatable)");
  sub->add_option("--csv", args->csv_file, "Write the CSV here (default: stdout)");
  sub->add_option("--json", args->json_file, "Write a JSON summary here");
  args->planning.Register(sub);
  sub->add_flag("--no-validate", args->no_validate,
                "Do not hold the answers in Bullet (fast; verdict columns empty)");
  sub->add_flag("--no-warm-start", args->no_warm_start,
                "Start every exact solve cold instead of from the previous step");
  sub->add_option("--hold-s", args->hold_s,
                  "Hold duration in Bullet, s (default: the scenario's, else 2 s)");
  sub->add_option("--repeat", args->repeats,
                  "Solves per row for the timing; solve_us is the median (default 1)");
  sub->add_option("--jobs,-j", args->jobs,
                  "Worker threads; rows do not depend on it, solve times do (default 1)");
  sub->add_option("--max-wall-s", args->max_wall_s,
                  "Stop with exit 2 if the sweep is still running after this many seconds "
                  "(default 21600)");
  sub->add_flag("--quiet,-q", args->quiet, "No progress on stderr");
  sub->footer(
      "Examples:\n"
      "  bigrasp sweep configs/rugby_*.yaml configs/detergent_*.yaml --csv sweep.csv \\\n"
      "      --json sweep.json --jobs 2\n"
      "  bigrasp sweep configs/rugby_symmetric.yaml --steps 3 --method exact --no-validate\n"
      "  bigrasp sweep configs/detergent_a.yaml --cost l2 --repeat 5 --csv l2.csv\n"
      "CSV columns: scenario, step, mass_kg, cost, method, status, reason, objective, phi0,\n"
      "  phi1, h_left, h_right, fdi, capacity, wrench_residual, cone_violations,\n"
      "  pulling_contacts, max_cone_violation, null_space_torque, iterations, warm_started,\n"
      "  solve_us, verdict, translation_mm, rotation_deg, friction_violations,\n"
      "  friction_boundary_steps, contacts_lost, saturation_steps, max_slip_mm,\n"
      "  force_error_max_rel, friction_margin, min_normal_force_n, achieved_friction_margin,\n"
      "  kp, and the quality columns (docs/formats.md). Units: kg, N, N m, us, mm, deg.\n"
      "The exact rows are planned with the robust defaults (--friction-margin,\n"
      "--min-normal-force); the paper rows as published.\n"
      "Exit codes: 0 done (whatever the verdicts), 2 bad input (one line on stderr naming\n"
      "the file and field).");
  registry.Add(sub, [args] { return RunSweep(*args); });
}

}  // namespace bigrasp::cli
