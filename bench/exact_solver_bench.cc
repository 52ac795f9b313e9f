// Exact solver timing: 8-contact / 32-joint seeded bimanual problems (linf and
// l2), and a 2..40 contact scaling sweep. Problems come from
// MakeRandomBimanualProblem, the generator the tests check.

#include <benchmark/benchmark.h>

#include <vector>

#include "bigrasp/gfo/exact_solver.h"
#include "bigrasp/gfo/random_problem.h"

namespace {

using namespace bigrasp::gfo;

// The first `count` seeds whose linf program is optimal (feasible grasps).
std::vector<GraspProblem> FeasibleProblems(int contacts, int count) {
  std::vector<GraspProblem> out;
  for (std::uint64_t seed = 1; static_cast<int>(out.size()) < count && seed < 10000; ++seed) {
    RandomProblemOptions ro;
    ro.seed = seed;
    ro.num_contacts = contacts;
    ro.joints_per_finger = 4;
    if (contacts == 2) {
      // Two point contacts hold the weight only when they are antipodal through the
      // centre (any offset leaves a moment about the line through them): put both on
      // the equator, opposite; the seeds still vary the finger Jacobians.
      ro.azimuth_spread_rad = 0.0;
      ro.elevation_spread_rad = 0.0;
    }
    GraspProblem pb = MakeRandomBimanualProblem(ro);
    if (SolveExact(pb, SolveOptions{}).status == SolveStatus::kOptimal) out.push_back(pb);
  }
  return out;
}

void Run(benchmark::State& state, int contacts, Cost cost) {
  const std::vector<GraspProblem> problems = FeasibleProblems(contacts, 16);
  if (problems.empty()) {
    state.SkipWithError("no feasible seeded problem of this size");
    return;
  }
  SolveOptions opt;
  opt.cost = cost;
  size_t i = 0;
  int iterations = 0, solves = 0;
  for (auto _ : state) {
    const GraspSolution s = SolveExact(problems[i], opt);
    benchmark::DoNotOptimize(s.objective);
    iterations += s.iterations;
    ++solves;
    i = (i + 1) % problems.size();
  }
  state.counters["ipm_iterations"] = static_cast<double>(iterations) / std::max(1, solves);
}

void BM_ExactLinf8x32(benchmark::State& state) { Run(state, 8, Cost::kLinf); }
void BM_ExactL2_8x32(benchmark::State& state) { Run(state, 8, Cost::kL2); }
void BM_ExactLinfScaling(benchmark::State& state) {
  Run(state, static_cast<int>(state.range(0)), Cost::kLinf);
}

// Repetitions come from the command line (--benchmark_repetitions=10).
BENCHMARK(BM_ExactLinf8x32)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ExactL2_8x32)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ExactLinfScaling)
    ->Arg(2)
    ->Arg(4)
    ->Arg(8)
    ->Arg(16)
    ->Arg(24)
    ->Arg(32)
    ->Arg(40)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
