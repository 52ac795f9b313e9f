// Real-time factor of the validator: a 2 s hold (plus the 0.2 s settle) of a bimanual 32-joint
// scene (two 16-joint hands holding the rugby ball, configs/rugby_symmetric.yaml, or the
// detergent bottle mesh, configs/detergent_a.yaml), exact linf torques, impedance mode, 1 ms
// steps, the validator's default solver settings (100 iterations per step), on one thread.
//
//   taskset -c 1 build/bin/validator_bench --benchmark_repetitions=5
//
// Counters: real_time_factor = simulated seconds / wall seconds (target >= 20),
// cpu_real_time_factor = simulated seconds / CPU seconds of this thread (what one core
// achieves when the machine is shared), steps_per_s, and the hold's own metrics
// (translation_mm, rotation_deg, force_error, friction) so a fast but broken run shows.
//
// Where the time went (perf record, Release, without the early exit and the cached gravity
// compensation):
//   rugby_symmetric: sequential-impulse iterations 37 % (cone friction rows 22 %), solver setup
//     13 %, collision 18 %, gravity compensation (kinematics GravityTorques) 14 %.
//   detergent_a: GJK of hand-link boxes/cylinders against the 1567-point bottle hull 62 %
//     (btConvexHullShape's support scans every point), the exact fingertip mesh query 10 %
//     (half of it FCL recomputing the mesh AABB per query), solver 10 %.
// Fixes: ValidatorOptions::solver_residual_threshold (Bullet's early exit), the provable
// separation skip of ConvexMeshHullCreateFunc / SphereMeshCreateFunc (object_model.h), one FCL
// collision object per mesh (contact_query.cc); the last two leave reports bit-identical.
//
// Accuracy study of solver_residual_threshold ((m/s)^2), `bigrasp validate`'s gravity hold
// (Validate(), 2.2 s, impedance, exact linf) of the six paper scenarios against 100 fixed
// iterations; iters = mean iterations per step, force_err = hold.force_error.max_rel, friction
// = hold.friction.max_utilization, slip = hold.max_slip_mm. No contact lost, no violation.
//   scenario             threshold  iters  transl_um  rot_mdeg  force_err  friction  slip_um
//   rugby_symmetric      fixed 100  100.0     1.305     1.286    0.00223  0.999978    0.048
//   rugby_symmetric      1e-10       12.0     1.738     1.701    0.00330  1.000000    1.010
//   rugby_symmetric      1e-12       14.0     1.319     1.290    0.00228  1.000000    0.315
//   rugby_symmetric      1e-14       16.8     1.304     1.287    0.00224  0.999981    0.050
//   rugby_symmetric      1e-16       19.9     1.304     1.286    0.00223  0.999978    0.048
//   rugby_semisymmetric  fixed 100  100.0     0.686     0.553    0.00015  0.999965    0.033
//   rugby_semisymmetric  1e-10       12.0     5.066     6.844    0.00304  1.000000   11.520
//   rugby_semisymmetric  1e-12       16.0     0.982     1.014    0.00033  1.000000    0.963
//   rugby_semisymmetric  1e-14       20.0     0.688     0.554    0.00015  0.999971    0.085
//   rugby_semisymmetric  1e-16       23.0     0.686     0.553    0.00015  0.999966    0.033
//   rugby_irregular      fixed 100  100.0     1.389     1.214    0.00110  1.000000    0.099
//   rugby_irregular      1e-10       15.0     1.855     1.846    0.00128  1.000000    1.381
//   rugby_irregular      1e-12       21.9     1.389     1.216    0.00065  0.999710    0.133
//   rugby_irregular      1e-14       27.9     1.389     1.214    0.00064  0.999702    0.099
//   rugby_irregular      1e-16       33.8     1.389     1.213    0.00064  0.999703    0.099
//   detergent_a          fixed 100  100.0     0.351     0.199    0.00245  1.000000    0.120
//   detergent_a          1e-10        8.9     0.774     0.672    0.00236  1.000000    1.698
//   detergent_a          1e-12       11.2     0.350     0.197    0.00188  1.000000    0.210
//   detergent_a          1e-14       15.6     0.350     0.199    0.00152  1.000000    0.119
//   detergent_a          1e-16       17.7     0.350     0.199    0.00235  1.000000    0.120
//   detergent_b          fixed 100  100.0     0.237     0.143    0.00079  1.000000    0.036
//   detergent_b          1e-10        8.5     0.391     0.720    0.00140  1.000000    3.049
//   detergent_b          1e-12       11.0     0.235     0.140    0.00099  1.000000    0.318
//   detergent_b          1e-14       13.3     0.237     0.143    0.00086  1.000000    0.047
//   detergent_b          1e-16       16.0     0.237     0.143    0.00079  1.000000    0.035
//   detergent_c          fixed 100  100.0     0.155     0.177    0.00042  1.000000    0.166
//   detergent_c          1e-10        9.0     0.531     1.828    0.00071  1.000000    4.772
//   detergent_c          1e-12       11.1     0.153     0.311    0.00045  1.000000    0.696
//   detergent_c          1e-14       14.0     0.155     0.177    0.00043  1.000000    0.168
//   detergent_c          1e-16       17.0     0.155     0.177    0.00042  1.000000    0.166
// 1e-16 matches the fixed count in every column to 3-4 digits, but the cone-boundary pinch of
// validator_test drops with it (validator.h), so the default stays 0 (all 100 iterations);
// the *_early_exit benchmarks show what the option buys.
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

void BM_Hold2s(benchmark::State& state, const std::string& config,
               double residual_threshold = 0.0) {
  const plugin::Scenario scenario =
      plugin::LoadScenario(std::string(BIGRASP_SOURCE_DIR) + "/configs/" + config);
  physics::ValidatorOptions options;
  plugin::ApplyTo(scenario, &options);
  options.mode = physics::ControlMode::kImpedance;
  options.hold_s = 2.0;
  options.directions = 1;
  options.ramp_steps = 0;
  options.solver_residual_threshold = residual_threshold;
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

BENCHMARK_CAPTURE(BM_Hold2s, rugby_symmetric, std::string("rugby_symmetric.yaml"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_Hold2s, detergent_a, std::string("detergent_a.yaml"))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Hold2s, rugby_symmetric_early_exit, std::string("rugby_symmetric.yaml"), 1e-16)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK_CAPTURE(BM_Hold2s, detergent_a_early_exit, std::string("detergent_a.yaml"), 1e-16)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
