// bigrasp solve PROBLEM.json [--cost linf|l2] [--method exact|paper] [--repeat N]
// [--warm-start ANSWER.json]: solves a GFO problem (docs/formats.md) and prints the
// answer JSON (docs/formats.md) on stdout.
#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "bigrasp/gfo/grasp_quality.h"
#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/plugin/problem_json.h"
#include "bigrasp/plugin/quality_json.h"
#include "commands.h"

namespace bigrasp::cli {
namespace {

struct SolveArgs {
  std::string problem;
  std::string cost = "linf";
  std::string method = "exact";
  int repeat = 1;
  std::string warm_start;
  int quality_edges = 8;
  bool no_quality = false;
};

int BadInput(const std::string& what) {
  std::cerr << "bigrasp solve: " << what << "\n";
  return kBadInput;
}

int RunSolve(const SolveArgs& args) {
  gfo::SolveOptions options;
  if (!gfo::ParseCost(args.cost, &options.cost))
    return BadInput("--cost: expected linf or l2, got '" + args.cost + "'");
  if (!gfo::ParseMethod(args.method, &options.method))
    return BadInput("--method: expected exact or paper, got '" + args.method + "'");
  if (args.repeat < 1)
    return BadInput("--repeat: must be >= 1, got " + std::to_string(args.repeat));
  if (args.quality_edges < 3)
    return BadInput("--quality-edges: must be >= 3, got " + std::to_string(args.quality_edges));

  gfo::GraspProblem problem;
  gfo::GraspSolution warm;
  try {
    problem = plugin::ReadProblemJsonFile(args.problem);
    if (!args.warm_start.empty()) {
      warm = plugin::ReadAnswerJsonFile(args.warm_start);
      if (static_cast<int>(warm.contacts.size()) != problem.num_contacts()) {
        return BadInput(args.warm_start + ": contacts: has " +
                        std::to_string(warm.contacts.size()) + " entries, " + args.problem +
                        " has " + std::to_string(problem.num_contacts()));
      }
      for (int i = 0; i < problem.num_contacts(); ++i) {
        if (warm.contacts[i].tau.size() != problem.contacts[i].num_joints()) {
          return BadInput(args.warm_start + ": contacts[" + std::to_string(i) + "].torques: has " +
                          std::to_string(warm.contacts[i].tau.size()) +
                          " entries, the problem's contact has " +
                          std::to_string(problem.contacts[i].num_joints()) + " joints");
        }
      }
      options.warm_start = &warm;
    }
  } catch (const std::exception& e) {
    return BadInput(e.what());  // names the file and field
  }

  gfo::GraspSolution solution;
  plugin::AnswerTiming timing;
  try {
    // The answer, with the capacity program (once, outside the timing).
    solution = gfo::Solve(problem, options);
    // Timing covers the force solve alone, repeated N times.
    gfo::SolveOptions timed = options;
    timed.compute_capacity = false;
    std::vector<double> us;
    us.reserve(static_cast<size_t>(args.repeat));
    for (int r = 0; r < args.repeat; ++r) {
      const auto start = std::chrono::steady_clock::now();
      const gfo::GraspSolution timed_solution = gfo::Solve(problem, timed);
      const auto stop = std::chrono::steady_clock::now();
      us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
      if (timed_solution.status != solution.status)
        solution.message +=
            "; a timed repeat returned " + std::string(gfo::ToString(timed_solution.status));
    }
    std::sort(us.begin(), us.end());
    const size_t n = us.size();
    timing.repeats = static_cast<int>(n);
    timing.median_us = n % 2 == 1 ? us[n / 2] : 0.5 * (us[n / 2 - 1] + us[n / 2]);
    timing.min_us = us.front();
  } catch (const std::invalid_argument& e) {
    return BadInput(args.problem + ": " + e.what());
  }
  // The quality metrics, after the timed solves and separate from them.
  gfo::GraspQuality quality;
  if (!args.no_quality) {
    try {
      quality =
          gfo::ComputeGraspQuality(problem, plugin::QualityOptionsFor(problem, args.quality_edges));
    } catch (const std::invalid_argument& e) {
      return BadInput(args.problem + ": " + e.what());
    }
  }
  std::cout << plugin::WriteAnswerJson(problem, solution, &timing,
                                       args.no_quality ? nullptr : &quality);
  std::cout.flush();
  return std::cout ? kOk : kFail;
}

}  // namespace

void RegisterSolve(CLI::App& app, Registry& registry) {
  auto args = std::make_shared<SolveArgs>();
  CLI::App* sub = app.add_subcommand(
      "solve",
      "Solve a grasp force problem (GFO problem JSON) and print the answer JSON on stdout:\n"
      "status (optimal | infeasible | numerical_error), forces and joint torques per contact,\n"
      "objective, hand force sums, FDI, wrench residual and load capacity. Any answer, whatever\n"
      "its status, exits 0; bad input exits 2 with one line on stderr naming file and field.");
  sub->add_option("problem", args->problem, "GFO problem JSON file (docs/formats.md)")->required();
  sub->add_option("--cost", args->cost,
                  "linf: Phi_0 = max |tau| / tau_max, balanced (default); l2: Phi_1 = ||tau||_2, "
                  "minimum effort");
  sub->add_option("--method", args->method,
                  "exact: second-order cone interior-point method (default); paper: the "
                  "published torque-space formulation solved with NLopt MMA, reproduced "
                  "with its flaws");
  sub->add_option("--repeat", args->repeat,
                  "solve N times and report the median and minimum wall time (steady clock) "
                  "of the force solve, without the capacity program (default 1)");
  sub->add_option("--quality-edges", args->quality_edges,
                  "edges of each linearised friction cone for the quality block (default 8)");
  sub->add_flag("--no-quality", args->no_quality,
                "leave out the quality block (Ferrari-Canny epsilons, volume, torque-limited "
                "epsilon; docs/quality.md)");
  sub->add_option("--warm-start", args->warm_start,
                  "an answer JSON of a nearby problem with the same contacts to start from");
  sub->footer(
      "Examples:\n"
      "  bigrasp solve examples/antipodal_pinch.json\n"
      "  bigrasp solve examples/bimanual_8.json --cost l2 --repeat 1000\n"
      "  bigrasp solve examples/bimanual_8.json --method paper > paper.json\n"
      "  bigrasp solve examples/bimanual_8.json --warm-start previous_answer.json");
  registry.Add(sub, [args] { return RunSolve(*args); });
}

}  // namespace bigrasp::cli
