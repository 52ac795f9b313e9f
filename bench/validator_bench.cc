// Real-time factor of the validator: a 2 s hold (plus the 0.2 s settle) of a bimanual 32-joint
// scene (two 16-joint hands holding the rugby ball, configs/rugby_symmetric.yaml), exact linf
// torques, impedance mode, 1 ms steps, 100 solver iterations, on one thread.
//
//   build/bin/validator_bench --benchmark_repetitions=3
//
// Counters: real_time_factor = simulated seconds / wall seconds (target >= 20), steps_per_s,
// and the hold's own metrics (translation_mm, rotation_deg) so a fast but broken run shows.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/scenario.h"

namespace {

using namespace bigrasp;

void BM_Hold2s(benchmark::State& state, const std::string& config) {
  const plugin::Scenario scenario =
      plugin::LoadScenario(std::string(BIGRASP_SOURCE_DIR) + "/configs/" + config);
  physics::ValidatorOptions options;
  plugin::ApplyTo(scenario, &options);
  options.mode = physics::ControlMode::kImpedance;
  options.hold_s = 2.0;
  options.directions = 1;
  options.ramp_steps = 0;
  std::unique_ptr<physics::GraspScene> scene = physics::BuildGraspScene(scenario.scene);
  const physics::HoldScene hold = physics::MakeHoldScene(*scene);
  int joints = 0;
  for (const physics::HoldHand& h : hold.hands) joints += static_cast<int>(h.q0.size());

  physics::HoldLoad load;
  load.mass_kg = hold.object->mass_kg();
  load.object_gravity_W = hold.gravity_W;
  const gfo::GraspSolution solution =
      gfo::Solve(physics::ProblemForLoad(hold, load), options.solve);

  physics::HoldReport report;
  for (auto _ : state) {
    report = physics::RunHold(hold, solution, load, options);
    benchmark::ClobberMemory();
  }
  const double simulated_s = report.simulated_s;
  state.counters["joints"] = joints;
  state.counters["simulated_s"] = simulated_s;
  // Simulated seconds per wall second, averaged over the iterations.
  state.counters["real_time_factor"] =
      benchmark::Counter(simulated_s * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["steps_per_s"] = benchmark::Counter(
      static_cast<double>(report.steps) * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["translation_mm"] = report.translation_mm.max;
  state.counters["rotation_deg"] = report.rotation_deg.max;
  state.counters["pass"] = report.verdict == physics::Verdict::kPass ? 1 : 0;
}

BENCHMARK_CAPTURE(BM_Hold2s, rugby_symmetric, std::string("rugby_symmetric.yaml"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
