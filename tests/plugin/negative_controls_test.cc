// The validator's negative controls on every paper scenario: `pd_only` (the
// controller without the optimiser's squeeze) fails on every scenario, and a load beyond the
// grasp's capacity fails validation. Each scenario is read from configs/ with its own
// `validate:` keys (friction margin included), as `bigrasp validate` reads it.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin {
namespace {

const std::string kSource = BIGRASP_SOURCE_DIR;

/// A scenario's scene, set up as `bigrasp validate` sets it up.
struct ScenarioHold {
  Scenario scenario;
  std::unique_ptr<physics::GraspScene> scene;
  physics::HoldScene hold;
  physics::ValidatorOptions options;

  explicit ScenarioHold(const std::string& name)
      : scenario(LoadScenario(kSource + "/configs/" + name + ".yaml")),
        scene(physics::BuildGraspScene(scenario.scene)),
        hold(physics::MakeHoldScene(*scene, ProblemOptions(scenario))) {
    ApplyTo(scenario, &options);
    // A 0.5 s hold after the 0.2 s settle: an object that is not held falls the 5 mm threshold
    // in sqrt(2 * 0.005 / 9.81) = 32 ms, so 0.7 s decides the verdict as well as 2.2 s would,
    // at a third of the cost.
    options.hold_s = 0.5;
  }
  static physics::GraspProblemOptions ProblemOptions(const Scenario& s) {
    physics::GraspProblemOptions o;
    o.soft_gamma_m = s.solve.soft_gamma_m;
    return o;
  }
};

class NegativeControlTest : public ::testing::TestWithParam<std::string> {};

TEST_P(NegativeControlTest, PdOnlyDropsTheObject) {
  ScenarioHold s(GetParam());
  s.options.mode = physics::ControlMode::kPdOnly;
  const physics::ValidationReport r = physics::Validate(s.hold, s.options);
  // The squeeze exists (the optimiser finds it) but pd_only does not apply it.
  EXPECT_EQ(r.solver.status, gfo::SolveStatus::kOptimal) << r.solver.message;
  EXPECT_EQ(r.verdict, physics::Verdict::kFail) << physics::Summary(r);
  EXPECT_GT(r.hold.translation_mm.max, physics::HoldThresholds().max_translation_mm)
      << physics::Summary(r);
  std::printf("%s pd_only: %.4g mm, %.4g deg, %d contacts lost\n", GetParam().c_str(),
              r.hold.translation_mm.max, r.hold.rotation_deg.max, r.hold.contacts_lost);
}

TEST_P(NegativeControlTest, LoadBeyondTheCapacityFails) {
  ScenarioHold s(GetParam());
  // The capacity (x the weight) of the problem as the validator solves it (its robust planning),
  // and of the paper's problem (no margin, no minimum force): the load below is beyond both.
  physics::HoldLoad weight;
  weight.mass_kg = s.hold.object->mass_kg();
  weight.object_gravity_W = s.hold.gravity_W;
  const gfo::GraspSolution at_weight =
      gfo::Solve(physics::ProblemForLoad(s.hold, weight, s.options.planning), s.options.solve);
  ASSERT_EQ(at_weight.status, gfo::SolveStatus::kOptimal) << at_weight.message;
  const gfo::GraspSolution at_world_mu = gfo::Solve(
      physics::ProblemForLoad(s.hold, weight, physics::PlanningOptions::None()), s.options.solve);
  ASSERT_EQ(at_world_mu.status, gfo::SolveStatus::kOptimal) << at_world_mu.message;
  const double capacity = at_weight.capacity;
  ASSERT_TRUE(std::isfinite(capacity) && capacity > 1.0) << capacity;
  ASSERT_GE(at_world_mu.capacity, capacity);  // fewer constraints never hold less
  // 5 % beyond it: the extra force (also applied in Bullet) makes the load 1.05 capacity times
  // the weight. 5 % is far beyond the solver's 1e-9 tolerances, so the solve must say
  // infeasible, and no joint torques within the limits hold the object.
  constexpr double kBeyond = 1.05;
  const double beyond = kBeyond * std::max(capacity, at_world_mu.capacity);
  const Eigen::Vector3d weight_N = weight.mass_kg * s.hold.gravity_W;
  s.options.extra_wrench_W.head<3>() = (beyond - 1.0) * weight_N;
  const physics::ValidationReport r = physics::Validate(s.hold, s.options);
  EXPECT_EQ(r.solver.status, gfo::SolveStatus::kInfeasible) << r.solver.message;
  EXPECT_EQ(r.verdict, physics::Verdict::kFail) << physics::Summary(r);

  // The validator does not simulate an infeasible plan, so Bullet must show the drop itself:
  // the best the grasp can do, the plan for 99.9 % of its capacity (optimal, joints at their
  // limits), held under the load beyond it. The object leaves the grasp (past the 5 mm verdict
  // threshold; it falls that far in 32 ms of free fall, well inside the 0.7 s run).
  physics::HoldLoad at_limit = weight;
  at_limit.extra_wrench_W.head<3>() = (0.999 * capacity - 1.0) * weight_N;
  const gfo::GraspSolution best =
      gfo::Solve(physics::ProblemForLoad(s.hold, at_limit, s.options.planning), s.options.solve);
  ASSERT_EQ(best.status, gfo::SolveStatus::kOptimal) << best.message;
  physics::HoldLoad overload = weight;
  overload.name = "beyond capacity";
  overload.extra_wrench_W.head<3>() = (beyond - 1.0) * weight_N;
  physics::ValidatorOptions hold_options = s.options;
  hold_options.extra_wrench_W.setZero();  // the load carries it
  const physics::HoldReport dropped = physics::RunHold(s.hold, best, overload, hold_options);
  ASSERT_TRUE(dropped.simulated);
  EXPECT_GT(dropped.translation_mm.max, physics::HoldThresholds().max_translation_mm);
  EXPECT_EQ(dropped.verdict, physics::Verdict::kFail);
  std::printf(
      "%s at %.3f x capacity %.3f (%.3f at the world's mu): %s, %s; the plan for 0.999 "
      "x capacity under it: %.4g mm, %.4g deg, %d saturated steps\n",
      GetParam().c_str(), kBeyond, capacity, at_world_mu.capacity, gfo::ToString(r.solver.status),
      physics::ToString(r.verdict), dropped.translation_mm.max, dropped.rotation_deg.max,
      dropped.saturation_steps);
}

INSTANTIATE_TEST_SUITE_P(PaperScenarios, NegativeControlTest,
                         ::testing::Values("rugby_symmetric", "rugby_semisymmetric",
                                           "rugby_irregular", "detergent_a", "detergent_b",
                                           "detergent_c"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

}  // namespace
}  // namespace bigrasp::plugin
