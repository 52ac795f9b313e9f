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

  // The validator fails an infeasible solve without simulating it, so the verdict alone cannot
  // tell a load beyond the capacity from any other infeasibility. The capacity is checked from
  // both sides instead: 5 % inside it the same solve is optimal. So the infeasibility above is the
  // load exceeding the capacity, and a capacity off by more than 5 % either way fails here.
  // (A hold in Bullet cannot show the difference: the plan for 99.9 % of the capacity, its joints
  // at their limits, drops even under its own load; docs/measurements.md, Known gaps.)
  constexpr double kInside = 0.95;
  physics::HoldLoad inside = weight;
  inside.extra_wrench_W.head<3>() = (kInside * capacity - 1.0) * weight_N;
  const gfo::GraspSolution below =
      gfo::Solve(physics::ProblemForLoad(s.hold, inside, s.options.planning), s.options.solve);
  EXPECT_EQ(below.status, gfo::SolveStatus::kOptimal) << below.message;
  std::printf("%s: capacity %.3f (%.3f for the paper's problem); at %.2f x: %s, %s; at %.2f x: %s\n",
              GetParam().c_str(), capacity, at_world_mu.capacity, kBeyond,
              gfo::ToString(r.solver.status), physics::ToString(r.verdict), kInside,
              gfo::ToString(below.status));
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
