// Time per solve on the same seeded 8-contact, 32-joint bimanual problems
// (MakeRandomBimanualProblem, seeds 1..kNumProblems): exact linf, exact l2 and the
// paper method (NLopt MMA, both costs). Each benchmark iteration solves every problem
// of the set once (so each method is timed on the same problems); capacity is off.
// After the run, prints the time per solve of each (the median over repetitions when
// --benchmark_repetitions is given) and the ratios exact / paper from this same run.
//
//   build/bin/gfo_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/gfo/random_problem.h"

namespace {

using bigrasp::gfo::Cost;
using bigrasp::gfo::GraspProblem;
using bigrasp::gfo::Method;
using bigrasp::gfo::SolveOptions;
using bigrasp::gfo::SolveStatus;

constexpr int kNumProblems = 16;

const std::vector<GraspProblem>& Problems() {
  static const std::vector<GraspProblem> problems = [] {
    std::vector<GraspProblem> v;
    for (int seed = 1; seed <= kNumProblems; ++seed) {
      bigrasp::gfo::RandomProblemOptions o;
      o.seed = static_cast<std::uint64_t>(seed);
      o.num_contacts = 8;
      o.joints_per_finger = 4;
      v.push_back(bigrasp::gfo::MakeRandomBimanualProblem(o));
    }
    return v;
  }();
  return problems;
}

void BM_Solve(benchmark::State& state, Method method, Cost cost) {
  SolveOptions options;
  options.method = method;
  options.cost = cost;
  options.compute_capacity = false;
  const std::vector<GraspProblem>& problems = Problems();
  int64_t optimal = 0, solves = 0, iterations = 0;
  for (auto _ : state) {
    for (const GraspProblem& problem : problems) {
      const bigrasp::gfo::GraspSolution s = bigrasp::gfo::Solve(problem, options);
      benchmark::DoNotOptimize(s.objective);
      optimal += s.status == SolveStatus::kOptimal;
      iterations += s.iterations;
      ++solves;
    }
  }
  state.counters["optimal_frac"] = static_cast<double>(optimal) / static_cast<double>(solves);
  state.counters["iters"] = static_cast<double>(iterations) / static_cast<double>(solves);
  // Seconds per single solve (the iteration solves every problem once).
  state.counters["s_per_solve"] = benchmark::Counter(
      static_cast<double>(problems.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

BENCHMARK_CAPTURE(BM_Solve, exact_linf, Method::kExact, Cost::kLinf)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Solve, exact_l2, Method::kExact, Cost::kL2)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Solve, paper_linf, Method::kPaper, Cost::kLinf)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Solve, paper_l2, Method::kPaper, Cost::kL2)->Unit(benchmark::kMicrosecond);

// Console output as usual, and the real time per iteration of each run kept for the
// ratios (the median aggregate when repetitions are on, else the single run).
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred || run.iterations == 0) continue;
      const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      const bool single = run.run_type == Run::RT_Iteration && run.repetitions <= 1;
      if (!median && !single) continue;
      seconds_[run.benchmark_name()] = run.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  const std::map<std::string, double>& times() const { return seconds_; }

 private:
  std::map<std::string, double> seconds_;  // time per iteration (all problems), in us
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto& t = reporter.times();
  auto time_of = [&t](const std::string& key) {
    for (const auto& [name, us] : t)
      if (name.find(key) != std::string::npos) return us / kNumProblems;
    return -1.0;
  };
  const double el = time_of("exact_linf"), e2 = time_of("exact_l2");
  const double pl = time_of("paper_linf"), p2 = time_of("paper_l2");
  std::printf("\nSame run, %d seeded 8-contact / 32-joint problems, us per solve:\n", kNumProblems);
  std::printf("  exact linf %.1f, exact l2 %.1f, paper linf %.1f, paper l2 %.1f\n", el, e2, pl, p2);
  if (el > 0 && pl > 0)
    std::printf("  ratio exact/paper, linf: %.4g (paper %.1fx slower)\n", el / pl, pl / el);
  if (e2 > 0 && p2 > 0)
    std::printf("  ratio exact/paper, l2:   %.4g (paper %.1fx slower)\n", e2 / p2, p2 / e2);
  benchmark::Shutdown();
  return 0;
}
