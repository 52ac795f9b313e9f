// Real-time factor of the validator: a 2 s hold (plus the 0.2 s settle) of a bimanual 32-joint
// scene (two 16-joint hands holding the rugby ball, configs/rugby_symmetric.yaml, or a
// detergent bottle mesh, configs/detergent_{a,b,c}.yaml), exact linf torques, impedance mode, on
// one thread, at the validator's defaults (ValidatorOptions: the step, the solver iterations and
// the contact correction rate; docs/speed.md) and, as *_1ms_fixed100, at 1 ms steps with 100
// iterations every step and no early exit.
//
//   taskset -c 1 build/bin/validator_bench --benchmark_repetitions=5
//
// Counters: real_time_factor = simulated seconds / wall seconds (targets: >= 20 for
// rugby_symmetric, >= 10 for each bottle), cpu_real_time_factor = simulated seconds / CPU seconds
// of this thread (what one core achieves when the machine is shared), steps_per_s, and the
// hold's own metrics (translation_mm, rotation_deg, force_error, friction) so a fast but broken
// run shows. Whether the defaults keep every verdict and drift of the six paper grasps is
// bench/validator_accuracy.cc (scripts/speed_study runs both); the profiles before and after,
// and each lever's A/B, are in docs/speed.md.
#include <benchmark/benchmark.h>

#include <ctime>
#include <memory>
#include <string>

#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/scenario.h"

namespace {

using namespace bigrasp;

double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// The solver settings of a benchmark: the defaults, or those before them.
enum class Settings { kDefaults, kOneMsFixed100 };

void BM_Hold2s(benchmark::State& state, const std::string& config, Settings settings) {
  const plugin::Scenario scenario =
      plugin::LoadScenario(std::string(BIGRASP_SOURCE_DIR) + "/configs/" + config);
  physics::ValidatorOptions options;
  plugin::ApplyTo(scenario, &options);
  options.mode = physics::ControlMode::kImpedance;
  options.hold_s = 2.0;
  options.directions = 1;
  options.ramp_steps = 0;
  if (settings == Settings::kOneMsFixed100) {
    options.time_step_s = 1e-3;
    options.solver_iterations = 100;
    options.solver_residual_threshold = 0.0;
  }
  std::unique_ptr<physics::GraspScene> scene = physics::BuildGraspScene(scenario.scene);
  const physics::HoldScene hold = physics::MakeHoldScene(*scene);
  int joints = 0;
  for (const physics::HoldHand& h : hold.hands) joints += static_cast<int>(h.q0.size());

  physics::HoldLoad load;
  load.mass_kg = hold.object->mass_kg();
  load.object_gravity_W = hold.gravity_W;
  const gfo::GraspSolution solution =
      gfo::Solve(physics::ProblemForLoad(hold, load, options.planning), options.solve);

  physics::HoldReport report;
  double cpu_s = 0.0;
  for (auto _ : state) {
    const double cpu_start = ThreadCpuSeconds();
    report = physics::RunHold(hold, solution, load, options);
    benchmark::ClobberMemory();
    cpu_s += ThreadCpuSeconds() - cpu_start;
  }
  const double simulated_s = report.simulated_s;
  state.counters["joints"] = joints;
  state.counters["simulated_s"] = simulated_s;
  // Simulated seconds per wall second, averaged over the iterations.
  state.counters["real_time_factor"] =
      benchmark::Counter(simulated_s * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["cpu_real_time_factor"] = simulated_s * state.iterations() / cpu_s;
  state.counters["steps_per_s"] = benchmark::Counter(
      static_cast<double>(report.steps) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["translation_mm"] = report.translation_mm.max;
  state.counters["rotation_deg"] = report.rotation_deg.max;
  state.counters["force_error_max_rel"] = report.force_error.max_rel;
  state.counters["max_utilization"] = report.friction.max_utilization;
  state.counters["solver_iterations_mean"] = report.solver_iterations_used.mean;
  state.counters["pass"] = report.verdict == physics::Verdict::kPass ? 1 : 0;
}

BENCHMARK_CAPTURE(BM_Hold2s, rugby_symmetric, std::string("rugby_symmetric.yaml"),
                  Settings::kDefaults)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_Hold2s, detergent_a, std::string("detergent_a.yaml"), Settings::kDefaults)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);
BENCHMARK_CAPTURE(BM_Hold2s, detergent_b, std::string("detergent_b.yaml"), Settings::kDefaults)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);
BENCHMARK_CAPTURE(BM_Hold2s, detergent_c, std::string("detergent_c.yaml"), Settings::kDefaults)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);
BENCHMARK_CAPTURE(BM_Hold2s, rugby_symmetric_1ms_fixed100, std::string("rugby_symmetric.yaml"),
                  Settings::kOneMsFixed100)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Hold2s, detergent_a_1ms_fixed100, std::string("detergent_a.yaml"),
                  Settings::kOneMsFixed100)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
