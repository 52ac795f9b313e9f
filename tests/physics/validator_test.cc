// Tests of the validator on a two-finger pinch whose forces are known in closed form.
//
// The scene: a solid sphere of radius R = 30 mm (an ObjectModel ellipsoid with equal semi-axes)
// held between two single-finger "hands" on the world x axis. Each finger is a Cartesian
// finger: a prismatic "lift" joint along world z, then a prismatic "squeeze" joint pointing at
// the sphere, carrying a fingertip sphere of radius r = 10 mm. Its contact Jacobian is constant
// and exact (columns e_z and the squeeze axis), so the antipodal pinch has the closed-form
// answer f_right = (-N, 0, W/2), f_left = (N, 0, W/2), tau = J^T f = (W/2, N), with W = m g and
// N = k W / (2 mu): k = 1 puts both contacts on the cone boundary, k > 1 inside it.
#include "bigrasp/physics/validator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <string>

#include "bigrasp/physics/articulated_body.h"
#include "bigrasp/physics/grasp_stiffness.h"
#include "bigrasp/physics/kinematics.h"
#include "bigrasp/physics/object_model.h"
#include "bigrasp/physics/urdf_loader.h"

namespace bigrasp::physics {
namespace {

constexpr double kG = 9.81;
constexpr double kObjectRadius = 0.03;  // m
constexpr double kTipRadius = 0.01;     // m
constexpr double kPi = 3.14159265358979323846;

std::string WriteFingerUrdf(double effort) {
  // One file per test: ctest runs the tests of this file in parallel processes, and two
  // writing the same path let one read it half-written.
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const std::string path = std::string(BIGRASP_BINARY_DIR) + "/validator_test_finger_" + test +
                           "_" + std::to_string(static_cast<int>(effort * 1000)) + ".urdf";
  std::ofstream out(path);
  const std::string e = std::to_string(effort);
  out << R"(<?xml version="1.0"?>
<robot name="cartesian_finger">
  <link name="base">
    <inertial><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="lift" type="prismatic">
    <parent link="base"/><child link="carriage"/><axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="0.05" effort=")"
      << e << R"(" velocity="1"/>
  </joint>
  <link name="carriage">
    <inertial><mass value="0.02"/><inertia ixx="2e-6" iyy="2e-6" izz="2e-6" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="squeeze" type="prismatic">
    <parent link="carriage"/><child link="tip"/><axis xyz="1 0 0"/>
    <limit lower="-0.05" upper="0.05" effort=")"
      << e << R"(" velocity="1"/>
  </joint>
  <link name="tip">
    <inertial><mass value="0.02"/><inertia ixx="8e-7" iyy="8e-7" izz="8e-7" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><sphere radius=")"
      << kTipRadius << R"("/></geometry></collision>
  </link>
</robot>
)";
  return path;
}

/// The pinch scene: owns the two fingers and the object; `hold` borrows them.
struct Pinch {
  std::unique_ptr<ArticulatedBody> right;
  std::unique_ptr<ArticulatedBody> left;
  std::unique_ptr<ObjectModel> object;
  HoldScene hold;

  /// The load of an object of mass_kg under the scene's gravity.
  HoldLoad Weight(double mass_kg) const {
    HoldLoad load;
    load.mass_kg = mass_kg;
    load.object_gravity_W = hold.gravity_W;
    return load;
  }
};

std::unique_ptr<Pinch> MakePinch(double mass_kg, double mu, double effort) {
  auto pinch = std::make_unique<Pinch>();
  const std::string urdf = WriteFingerUrdf(effort);
  const double d = kObjectRadius + kTipRadius;  // tip centres touch the sphere at q = 0
  UrdfLoadOptions right_options;
  right_options.X_WR =
      Eigen::Translation3d(d, 0, 0) * Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ());
  UrdfLoadOptions left_options;
  left_options.X_WR = Eigen::Isometry3d(Eigen::Translation3d(-d, 0, 0));
  pinch->right = LoadUrdf(urdf, right_options);
  pinch->left = LoadUrdf(urdf, left_options);
  pinch->object = std::make_unique<ObjectModel>(
      ObjectModel::Ellipsoid(Eigen::Vector3d::Constant(kObjectRadius), mass_kg));

  HoldScene& s = pinch->hold;
  s.object = pinch->object.get();
  s.X_WO = Eigen::Isometry3d::Identity();
  s.mu = mu;
  s.gravity_W = Eigen::Vector3d(0, 0, -kG);
  s.problem.mu = mu;
  const char* names[2] = {"right", "left"};
  ArticulatedBody* bodies[2] = {pinch->right.get(), pinch->left.get()};
  for (int h = 0; h < 2; ++h) {
    ArticulatedBody& body = *bodies[h];
    HoldHand hand;
    hand.name = names[h];
    hand.body = &body;
    hand.q0 = Eigen::VectorXd::Zero(body.num_dofs());
    hand.tau_max = body.EffortLimits();
    s.hands.push_back(hand);

    body.SetJointPositions(hand.q0);
    HoldContact contact;
    contact.hand = h;
    contact.link = body.LinkIndex("tip");
    contact.dofs = {body.JointDofIndex("lift"), body.JointDofIndex("squeeze")};
    s.contacts.push_back(contact);

    const double side = h == 0 ? 1.0 : -1.0;  // right finger on +x
    gfo::Contact c;
    c.hand = names[h];
    c.finger = "pinch";
    c.p_WC = Eigen::Vector3d(side * kObjectRadius, 0, 0);
    c.nhat_W = Eigen::Vector3d(-side, 0, 0);
    c.J_WC = PointJacobian(body, contact.link, c.p_WC, contact.dofs);
    c.tau_max = Eigen::Vector2d(effort, effort);
    c.link = "tip";
    c.joints = {"lift", "squeeze"};
    s.problem.contacts.push_back(c);
  }
  s.problem.p_WRef = Eigen::Vector3d::Zero();
  s.problem.w_e << 0, 0, -mass_kg * kG, 0, 0, 0;
  return pinch;
}

/// The closed-form pinch answer for total load `w` (force part only; no moment) with squeeze
/// factor k (N = k |w_t| / (2 mu) where w_t is the load's part along y and z).
gfo::GraspSolution AnalyticPinch(const HoldScene& s, const Eigen::Vector3d& load_W, double k) {
  // Each finger carries half the tangential (y, z) load by friction; the normal pushes cancel.
  const Eigen::Vector3d t_half(0, -0.5 * load_W.y(), -0.5 * load_W.z());
  const double n = k * t_half.norm() / s.mu;
  gfo::GraspSolution sol;
  sol.status = gfo::SolveStatus::kOptimal;
  for (int i = 0; i < 2; ++i) {
    const gfo::Contact& c = s.problem.contacts[i];
    gfo::ContactSolution cs;
    cs.f_W = n * c.nhat_W + t_half;
    cs.tau = c.J_WC.transpose() * cs.f_W;
    sol.contacts.push_back(cs);
  }
  return sol;
}

ValidatorOptions ShortHold(ControlMode mode) {
  ValidatorOptions o;
  o.mode = mode;
  // Cartesian fingers: prismatic joints, gains in N/m and N s/m. 2000 N/m at the fingertip is
  // the prototype's stiff impedance. Kd = 5 N s/m damps the 20-40 g finger links at
  // zeta ~ 0.3-0.4 (Kd / (2 sqrt(Kp m))) and keeps explicit damping stable (Kd dt / m = 0.25 < 2).
  o.impedance_gains = {2000.0, 5.0};
  o.pd_only_gains = {2000.0, 5.0};
  o.torque_gains = {0.0, 0.05};
  o.settle_s = 0.1;
  o.hold_s = 0.4;  // short: full 2 s holds belong to scenario runs and the benchmark
  // The paper's problem: these tests compare Bullet with the closed-form optimum, which the
  // robust defaults would move inside the cone. Robust planning has its own tests below.
  o.planning = PlanningOptions::None();
  // The solver settings these closed-form comparisons were made with (1 ms steps, 100
  // iterations every step; plans on the cone boundary need every iteration: validator.h,
  // solver_residual_threshold), not the validator's defaults, whose accuracy study is
  // bench/validator_accuracy.cc (and DefaultSolverSettingsKeepARobustPlansHold below).
  o.time_step_s = 1e-3;
  o.solver_iterations = 100;
  o.solver_residual_threshold = 0.0;
  return o;
}

TEST(ValidatorTest, ClosedFormPinchHoldsAndMeasuredForcesMatchThePlan) {
  const double mass = 0.1, mu = 0.5;
  auto pinch = MakePinch(mass, mu, 5.0);
  const HoldScene& s = pinch->hold;
  // The Jacobian taken from the btMultiBody equals the closed form: columns e_z (lift) and
  // the squeeze axis (towards the object), to rounding of the base rotation (1e-12 m/m).
  EXPECT_TRUE(s.problem.contacts[0].J_WC.isApprox(
      (Eigen::Matrix<double, 3, 2>() << 0, -1, 0, 0, 1, 0).finished(), 1e-12));
  EXPECT_TRUE(s.problem.contacts[1].J_WC.isApprox(
      (Eigen::Matrix<double, 3, 2>() << 0, 1, 0, 0, 1, 0).finished(), 1e-12));

  HoldLoad load;
  load.mass_kg = mass;
  load.object_gravity_W = s.gravity_W;
  const gfo::GraspSolution plan = AnalyticPinch(s, load.Wrench().head<3>(), 1.5);
  const HoldReport r = RunHold(s, plan, load, ShortHold(ControlMode::kImpedance));
  std::printf(
      "pinch impedance: translation %.4g mm, rotation %.4g deg, friction max %.4f, "
      "force error max %.4g mean-force %.4g, slip %.4g mm, %d boundary steps\n",
      r.translation_mm.max, r.rotation_deg.max, r.friction.max_utilization, r.force_error.max_rel,
      r.force_error.max_mean_rel, r.max_slip_mm, r.friction.boundary_steps);
  EXPECT_TRUE(r.simulated);
  EXPECT_EQ(r.verdict, Verdict::kPass) << (r.reasons.empty() ? "" : r.reasons[0]);
  // The hold targets for exact torques: <= 2 mm and <= 1 deg.
  EXPECT_LE(r.translation_mm.max, 2.0);
  EXPECT_LE(r.rotation_deg.max, 1.0);
  EXPECT_EQ(r.contacts_lost, 0);
  EXPECT_EQ(r.saturation_steps, 0);
  // Planned utilisation is 1/k = 2/3 at both contacts; the measured one matches it when the
  // measured forces match (checked next), so it stays well inside the cone.
  EXPECT_LT(r.friction.max_utilization, 0.8);
  EXPECT_EQ(r.friction.boundary_steps, 0);
  // The end-to-end check: the forces Bullet applies equal the plan within 10 %, the target.
  EXPECT_LT(r.force_error.max_rel, 0.10);
  // Static balance of the measured forces: the object is at rest, so their sum cancels the
  // weight. The hold-averaged momentum change is < m * (max speed) / T; with sub-millimetre
  // motion this is far below 1% of W (0.01 N).
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const ContactHoldMetrics& c : r.contacts) sum += c.mean_measured_force_W;
  EXPECT_LT((sum + load.Wrench().head<3>()).norm(), 0.01 * mass * kG);
}

TEST(ValidatorTest, RecordsTheHoldAtTheRequestedRate) {
  auto pinch = MakePinch(0.1, 0.5, 5.0);
  HoldLoad load = pinch->Weight(0.1);
  const gfo::GraspSolution plan = AnalyticPinch(pinch->hold, load.Wrench().head<3>(), 1.5);
  ValidatorOptions o = ShortHold(ControlMode::kImpedance);
  const HoldReport off = RunHold(pinch->hold, plan, load, o);
  EXPECT_TRUE(off.trajectory.empty());
  o.record_rate_hz = 50.0;  // a sample every 20 steps of 1 ms
  const HoldReport r = RunHold(pinch->hold, plan, load, o);
  const int steps = r.steps;
  // After step 1, every 20th step, and the last: 1 + steps / 20 (+1 if the last is not one).
  const int expected = 1 + steps / 20 + (steps % 20 != 0 ? 1 : 0);
  ASSERT_EQ(static_cast<int>(r.trajectory.size()), expected);
  EXPECT_DOUBLE_EQ(r.trajectory.front().t_s, o.time_step_s);
  EXPECT_NEAR(r.trajectory[1].t_s, 0.020, 1e-12);
  EXPECT_NEAR(r.trajectory.back().t_s, r.simulated_s, 1e-12);
  // Recording observes only: the metrics are bit for bit those of the run without it.
  HoldReport without_trajectory = r;
  without_trajectory.trajectory.clear();
  EXPECT_TRUE(SameHold(off, without_trajectory));
  // The samples agree with the report: the largest recorded translation is at most the
  // per-step maximum, and the last sample is the final pose.
  const Eigen::Vector3d p_W0 = pinch->hold.X_WO.translation();
  double max_recorded_mm = 0.0;
  for (const HoldSample& s : r.trajectory) {
    max_recorded_mm = std::max(max_recorded_mm, 1e3 * (s.X_WO.translation() - p_W0).norm());
    ASSERT_EQ(s.X_WL.size(), pinch->hold.hands.size());
    for (size_t h = 0; h < s.X_WL.size(); ++h)
      EXPECT_EQ(static_cast<int>(s.X_WL[h].size()), pinch->hold.hands[h].body->num_links() + 1);
    ASSERT_EQ(s.measured_force_W.size(), pinch->hold.contacts.size());
  }
  // The object's frame is its CoM for this sphere, so the pose offsets are the CoM's; the
  // pinch starts exactly at its planned pose (no pose offset), so translations agree to
  // rounding (1e-9 mm).
  EXPECT_LE(max_recorded_mm, r.translation_mm.max + 1e-9);
  EXPECT_NEAR(1e3 * (r.trajectory.back().X_WO.translation() - p_W0).norm(), r.translation_mm.final,
              1e-9);
  // The fingertip link's first recorded pose is one step from the grasp configuration, where
  // RunHold leaves the body: within 0.1 mm (a finger moves micrometres in 1 ms).
  const ArticulatedBody& right = *pinch->hold.hands[0].body;
  const int tip = pinch->hold.contacts[0].link;
  EXPECT_LT(
      (r.trajectory.front().X_WL[0][tip + 1].translation() - right.X_WL(tip).translation()).norm(),
      1e-4);
  // The mean of the recorded hold-phase forces is close to the per-step mean over the hold
  // (50 Hz subsamples a force that settles within the 0.1 s settle phase): within 2 % of the
  // planned force's magnitude.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (const HoldSample& s : r.trajectory) {
    if (s.t_s <= o.settle_s + 1e-12) continue;
    sum += s.measured_force_W[0];
    ++count;
  }
  ASSERT_GT(count, 0);
  EXPECT_LT((sum / count - r.contacts[0].mean_measured_force_W).norm(),
            0.02 * r.contacts[0].planned_force_W.norm());

  o.record_rate_hz = -1.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("record_rate_hz"), std::string::npos);
}

TEST(ValidatorTest, PdOnlyDropsTheObject) {
  auto pinch = MakePinch(0.1, 0.5, 5.0);
  HoldLoad load = pinch->Weight(0.1);
  const gfo::GraspSolution plan = AnalyticPinch(pinch->hold, load.Wrench().head<3>(), 1.5);
  const HoldReport r = RunHold(pinch->hold, plan, load, ShortHold(ControlMode::kPdOnly));
  std::printf("pinch pd_only: translation max %.4g mm, %d contacts lost\n", r.translation_mm.max,
              r.contacts_lost);
  EXPECT_EQ(r.verdict, Verdict::kFail);
  // Free fall over the 0.5 s run is g t^2 / 2 = 1.2 m; anything that held would be < 5 mm.
  EXPECT_GT(r.translation_mm.max, 100.0);
  EXPECT_EQ(r.contacts_lost, 2);
}

TEST(ValidatorTest, OverloadSaturatesAndFails) {
  // tau_max = 1 N: the pinch holds at most W = 2 mu tau_max = 1 N (0.102 kg). A 0.3 kg object
  // needs N = 1.5 * 2.94 / 1 = 4.4 N per finger; the controller clamps it to 1 N and it slides.
  auto pinch = MakePinch(0.3, 0.5, 1.0);
  HoldLoad load = pinch->Weight(0.3);
  const gfo::GraspSolution plan = AnalyticPinch(pinch->hold, load.Wrench().head<3>(), 1.5);
  const HoldReport r = RunHold(pinch->hold, plan, load, ShortHold(ControlMode::kImpedance));
  std::printf("pinch overload: translation max %.4g mm, saturated %d steps\n", r.translation_mm.max,
              r.saturation_steps);
  EXPECT_EQ(r.verdict, Verdict::kFail);
  EXPECT_GT(r.saturation_steps, 0);
  EXPECT_GT(r.translation_mm.max, 5.0);
}

TEST(ValidatorTest, TwoRunsAreIdenticalBitForBit) {
  auto pinch = MakePinch(0.1, 0.5, 5.0);
  HoldLoad load = pinch->Weight(0.1);
  const gfo::GraspSolution plan = AnalyticPinch(pinch->hold, load.Wrench().head<3>(), 1.5);
  ValidatorOptions o = ShortHold(ControlMode::kImpedance);
  o.hold_s = 0.2;
  const HoldReport a = RunHold(pinch->hold, plan, load, o);
  const HoldReport b = RunHold(pinch->hold, plan, load, o);
  EXPECT_TRUE(SameHold(a, b));
  // And SameHold is not trivially true: a different load differs.
  HoldLoad heavier = load;
  heavier.mass_kg = 0.11;
  EXPECT_FALSE(SameHold(a, RunHold(pinch->hold, plan, heavier, o)));
}

// The start in shorter steps (ValidatorOptions::start_s) subdivides the first steps of a hold
// only when the step is longer than start_max_step_s: at 1 ms it changes nothing, bit for bit;
// at 2 ms it changes the hold of an object started off its pose, and a start_max_step_s of the
// step itself is the hold without it. The hold keeps its step count.
TEST(ValidatorTest, StartInShorterStepsSubdividesOnlyLongerSteps) {
  auto pinch = MakePinch(0.1, 0.5, 5.0);
  HoldLoad load = pinch->Weight(0.1);
  load.pose_offset_p_W = Eigen::Vector3d(0.6, 0.0, 0.8) * 5e-4;
  load.pose_offset_r_W = Eigen::Vector3d(0, 1, 0) * (0.5 * kPi / 180.0);
  const gfo::GraspSolution plan = AnalyticPinch(pinch->hold, load.Wrench().head<3>(), 1.5);
  ValidatorOptions o = ShortHold(ControlMode::kImpedance);
  o.settle_s = 0.05;
  o.hold_s = 0.1;
  ValidatorOptions off = o;
  off.start_s = 0.0;
  ASSERT_EQ(o.time_step_s, o.start_max_step_s);
  EXPECT_TRUE(SameHold(RunHold(pinch->hold, plan, load, o), RunHold(pinch->hold, plan, load, off)));

  o.time_step_s = off.time_step_s = 2e-3;
  const HoldReport with_start = RunHold(pinch->hold, plan, load, o);
  const HoldReport without = RunHold(pinch->hold, plan, load, off);
  EXPECT_FALSE(SameHold(with_start, without));
  EXPECT_EQ(with_start.steps, 75);
  EXPECT_EQ(with_start.steps, without.steps);
  ValidatorOptions step_long = o;
  step_long.start_max_step_s = 2e-3;
  EXPECT_TRUE(SameHold(RunHold(pinch->hold, plan, load, step_long), without));
  std::string why;
  o.start_max_step_s = 1e-7;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("start_max_step_s"), std::string::npos);
}

TEST(ValidatorTest, ResidualThresholdEndsIterationsEarlyAndIsDeterministic) {
  // Bullet's early exit (ValidatorOptions::solver_residual_threshold, off in ShortHold) against
  // the same hold with all 100 iterations, on the stiff (2000 N/m) closed-form pinch planned at
  // utilisation 2/3 (inside the cone).
  auto pinch = MakePinch(0.1, 0.5, 5.0);
  HoldLoad load = pinch->Weight(0.1);
  const gfo::GraspSolution plan = AnalyticPinch(pinch->hold, load.Wrench().head<3>(), 1.5);
  ValidatorOptions fixed = ShortHold(ControlMode::kImpedance);
  ASSERT_EQ(fixed.solver_residual_threshold, 0.0);  // ShortHold's: every iteration
  ValidatorOptions early = fixed;
  early.solver_residual_threshold = 1e-16;  // the value of the scenario study (validator.h)
  const HoldReport a = RunHold(pinch->hold, plan, load, fixed);
  const HoldReport b = RunHold(pinch->hold, plan, load, early);
  std::printf(
      "pinch iterations: fixed mean %.1f max %d, early exit mean %.1f max %d; force error max "
      "%.6g vs %.6g, translation max %.6g vs %.6g mm, friction max %.6f vs %.6f\n",
      a.solver_iterations_used.mean, a.solver_iterations_used.max, b.solver_iterations_used.mean,
      b.solver_iterations_used.max, a.force_error.max_rel, b.force_error.max_rel,
      a.translation_mm.max, b.translation_mm.max, a.friction.max_utilization,
      b.friction.max_utilization);
  // Without a threshold Bullet runs the cap every step (the pinch always has contacts).
  EXPECT_EQ(a.solver_iterations_used.max, fixed.solver_iterations);
  EXPECT_EQ(a.solver_iterations_used.mean, fixed.solver_iterations);
  // With it, never more than the cap, and on average far fewer.
  EXPECT_LE(b.solver_iterations_used.max, early.solver_iterations);
  EXPECT_LT(b.solver_iterations_used.mean, 0.5 * early.solver_iterations);
  // This interior plan still meets the hold targets (the same checks as the fixed-count
  // closed-form test above). It does NOT reproduce the fully iterated hold (measured: force
  // error 6.6e-4 against 5e-16, 0.024 mm against 1e-15 mm), and the cone-boundary pinch of
  // ExactSolverAnswerMatchesTheClosedFormAndHolds drops with it: why the default is 0.
  EXPECT_EQ(b.verdict, Verdict::kPass) << (b.reasons.empty() ? "" : b.reasons[0]);
  EXPECT_LE(b.translation_mm.max, 2.0);
  EXPECT_LT(b.force_error.max_rel, 0.10);
  EXPECT_LT(b.friction.max_utilization, 0.8);
  // Deterministic like the fixed count: the exit depends only on the state.
  EXPECT_TRUE(SameHold(b, RunHold(pinch->hold, plan, load, early)));

  ValidatorOptions bad = early;
  std::string why;
  bad.solver_residual_threshold = -1e-16;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("solver_residual_threshold"), std::string::npos);
  bad.solver_residual_threshold = 1e-3;  // above kMaxSolverResidualThreshold
  EXPECT_FALSE(bad.IsValid(&why));
  bad.solver_residual_threshold = std::nan("");
  EXPECT_FALSE(bad.IsValid(&why));
}

TEST(ValidatorTest, DefaultSolverSettingsKeepARobustPlansHold) {
  // The validator's default solver settings (2 ms steps, 30 iterations) against the accuracy
  // study's reference (1 ms steps, 200 iterations every step) on the pinch planned with the
  // default robust planning (inside the cone): the same verdict in every direction, and the
  // drift within max(10 %, 1 um) of the reference, the accuracy study's bound
  // (bench/validator_accuracy.cc) for the paper grasps.
  auto pinch = MakePinch(0.1, 0.5, 5.0);
  ValidatorOptions defaults = ShortHold(ControlMode::kImpedance);
  const ValidatorOptions validator_defaults;
  defaults.planning = validator_defaults.planning;
  defaults.time_step_s = validator_defaults.time_step_s;
  defaults.solver_iterations = validator_defaults.solver_iterations;
  defaults.solver_residual_threshold = validator_defaults.solver_residual_threshold;
  defaults.contact_erp_per_s = validator_defaults.contact_erp_per_s;
  defaults.directions = 6;
  ValidatorOptions reference = defaults;
  reference.time_step_s = 1e-3;
  reference.solver_iterations = 200;
  reference.solver_residual_threshold = 0.0;
  const ValidationReport a = Validate(pinch->hold, reference);
  const ValidationReport b = Validate(pinch->hold, defaults);
  ASSERT_EQ(a.directions.size(), b.directions.size());
  std::vector<std::pair<const HoldReport*, const HoldReport*>> holds = {{&a.hold, &b.hold}};
  for (size_t d = 0; d < a.directions.size(); ++d)
    holds.emplace_back(&a.directions[d].hold, &b.directions[d].hold);
  for (const auto& [ref, got] : holds) {
    std::printf("pinch %-8s reference %s %.4g um (%.1f iterations), defaults %s %.4g um (%.1f)\n",
                ref->load.c_str(), ToString(ref->verdict), 1e3 * ref->translation_mm.max,
                ref->solver_iterations_used.mean, ToString(got->verdict),
                1e3 * got->translation_mm.max, got->solver_iterations_used.mean);
    EXPECT_EQ(ref->verdict, got->verdict) << ref->load;
    EXPECT_LE(std::abs(got->translation_mm.max - ref->translation_mm.max),
              std::max(0.1 * ref->translation_mm.max, 1e-3))
        << ref->load;
  }
  EXPECT_EQ(a.verdict, b.verdict);
  EXPECT_EQ(b.hold.verdict, Verdict::kPass);
}

TEST(ValidatorTest, TorqueModeDriftsOffWhereImpedanceHolds) {
  // Torque mode has no stiffness about q0: nothing restores the object's position, so any
  // imbalance integrates into drift. This is a finding to report, not a failure to tune away.
  auto pinch = MakePinch(0.1, 0.5, 5.0);
  HoldLoad load = pinch->Weight(0.1);
  const gfo::GraspSolution plan = AnalyticPinch(pinch->hold, load.Wrench().head<3>(), 1.5);
  ValidatorOptions o = ShortHold(ControlMode::kTorque);
  o.hold_s = 1.0;
  const HoldReport torque = RunHold(pinch->hold, plan, load, o);
  const HoldReport impedance = RunHold(pinch->hold, plan, load, ShortHold(ControlMode::kImpedance));
  std::printf(
      "pinch torque mode (1.1 s): translation max %.4g mm final %.4g mm, rotation max "
      "%.4g deg, verdict %s; impedance (0.5 s): %.4g mm\n",
      torque.translation_mm.max, torque.translation_mm.final, torque.rotation_deg.max,
      ToString(torque.verdict), impedance.translation_mm.max);
  // The finding: the same plan that impedance mode holds (to rounding: measured 1.4e-15 mm)
  // drifts off in torque mode, past the verdict's 5 mm (measured: 403 mm in 1.1 s, the pinch
  // falls), so the verdict fails. The bounds are the verdict's own thresholds, not the
  // measured values: impedance within them, torque beyond them.
  const HoldThresholds limits;
  ASSERT_TRUE(torque.simulated);
  ASSERT_TRUE(impedance.simulated);
  EXPECT_EQ(impedance.verdict, Verdict::kPass);
  EXPECT_LT(impedance.translation_mm.max, limits.max_translation_mm);
  EXPECT_GT(torque.translation_mm.max, limits.max_translation_mm);
  EXPECT_EQ(torque.verdict, Verdict::kFail);
}

TEST(ValidatorTest, PyramidFrictionExceedsTheConeAndIsFlagged) {
  // A diagonal tangential load (y and z) planned at 1.2 x the cone's capacity: the implicit
  // cone cannot carry it (the contacts sit on the boundary and slide), while the pyramid clamps
  // y and z separately and carries up to sqrt(2) mu f_n, so the measured utilisation exceeds 1
  // and the violation check fires.
  const double mass = 0.05, mu = 0.5;
  auto pinch = MakePinch(mass, mu, 5.0);
  HoldLoad load = pinch->Weight(mass);
  load.extra_wrench_W << 0, -mass * kG, 0, 0, 0, 0;  // as large as the weight, along -y
  const gfo::GraspSolution plan = AnalyticPinch(pinch->hold, load.Wrench().head<3>(), 1.0 / 1.2);
  ValidatorOptions o = ShortHold(ControlMode::kImpedance);
  o.hold_s = 0.2;
  o.friction_model = FrictionModel::kPyramid;
  const HoldReport pyramid = RunHold(pinch->hold, plan, load, o);
  o.friction_model = FrictionModel::kImplicitCone;
  const HoldReport cone = RunHold(pinch->hold, plan, load, o);
  std::printf(
      "diagonal load 1.2 x cone: pyramid utilisation %.4f (%d violation steps), cone "
      "%.4f (%d violation, %d boundary steps, %.3g mm)\n",
      pyramid.friction.max_utilization, pyramid.friction.violation_steps,
      cone.friction.max_utilization, cone.friction.violation_steps, cone.friction.boundary_steps,
      cone.translation_mm.max);
  EXPECT_GT(pyramid.friction.max_utilization, 1.0 + o.friction_violation_tolerance);
  EXPECT_GT(pyramid.friction.violation_steps, 0);
  EXPECT_EQ(pyramid.verdict, Verdict::kFail);
  // The implicit cone cannot carry the load: the object slides out at once (a fail judged by
  // its motion), and the utilisation it measured never exceeded 1 beyond rounding.
  EXPECT_EQ(cone.verdict, Verdict::kFail);
  EXPECT_GT(cone.translation_mm.max, 5.0);
  EXPECT_LE(cone.friction.max_utilization, 1.0 + o.friction_violation_tolerance);
  EXPECT_EQ(cone.friction.violation_steps, 0);
}

TEST(ValidatorTest, PlanOnTheConeBoundaryIsMeasuredOnTheBoundary) {
  // k = 1: the minimum squeeze N = W / (2 mu), both contacts planned exactly on the cone
  // boundary (what a minimum-torque optimum typically does). Bullet then also holds them on
  // the boundary: the measured utilisation is 1 to within the force-error of the plan, and
  // every hold step counts as a boundary step. Whether it still holds is reported, not assumed.
  auto pinch = MakePinch(0.1, 0.5, 5.0);
  HoldLoad load = pinch->Weight(0.1);
  const gfo::GraspSolution plan = AnalyticPinch(pinch->hold, load.Wrench().head<3>(), 1.0);
  const ValidatorOptions o = ShortHold(ControlMode::kImpedance);
  const HoldReport r = RunHold(pinch->hold, plan, load, o);
  std::printf(
      "pinch on the cone boundary: utilisation %.6f, %d boundary steps of %d, "
      "translation max %.4g mm, force error max %.3g, verdict %s\n",
      r.friction.max_utilization, r.friction.boundary_steps, r.steps, r.translation_mm.max,
      r.force_error.max_rel, ToString(r.verdict));
  EXPECT_NEAR(r.friction.max_utilization, 1.0, o.friction_boundary_tolerance);
  EXPECT_GT(r.friction.boundary_steps, 0);
  EXPECT_EQ(r.friction.violation_steps, 0);
}

TEST(ValidatorTest, ExactSolverAnswerMatchesTheClosedFormAndHolds) {
  // Min-max torque (linf) for the Cartesian pinch: x balance gives N1 = N2 = N, friction
  // f_iz <= mu N with f_1z + f_2z = W, so N >= W / (2 mu) = W for mu = 0.5, and the optimum is
  // f = (-+W, 0, W/2) with Phi_0 = W / tau_max: both contacts on the cone boundary.
  const double mass = 0.1, mu = 0.5, effort = 5.0, W = mass * kG;
  auto pinch = MakePinch(mass, mu, effort);
  ValidatorOptions o = ShortHold(ControlMode::kImpedance);
  o.hold_s = 0.2;
  o.directions = 6;
  o.check_determinism = true;
  const ValidationReport r = Validate(pinch->hold, o);
  std::printf("%s", Summary(r).c_str());
  ASSERT_EQ(r.solver.status, gfo::SolveStatus::kOptimal) << r.solver.message;
  // The interior-point solver stops at a 1e-9 relative gap; 1e-6 N on forces of ~1 N leaves
  // room for the conditioning of the boundary-touching optimum.
  EXPECT_NEAR(r.solver.objective, W / effort, 1e-6);
  EXPECT_TRUE(r.solver.contacts[0].f_W.isApprox(Eigen::Vector3d(-W, 0, W / 2), 1e-6));
  EXPECT_TRUE(r.solver.contacts[1].f_W.isApprox(Eigen::Vector3d(W, 0, W / 2), 1e-6));
  // Measured forces match the exact plan within 10 %, and the hold meets the
  // exact-torque targets (<= 2 mm, <= 1 deg).
  EXPECT_LT(r.hold.force_error.max_rel, 0.10);
  EXPECT_LE(r.hold.translation_mm.max, 2.0);
  EXPECT_LE(r.hold.rotation_deg.max, 1.0);
  EXPECT_TRUE(r.determinism_checked);
  EXPECT_TRUE(r.deterministic);
  ASSERT_EQ(r.directions.size(), 6u);
  // Each direction has its own solve and its own hold. Every direction is holdable by the
  // pinch, so every solve must be optimal (with a pure +-x load one finger's optimal force is
  // zero, at the cone apex, which the exact solver handles since its regularisation levels).
  // The +-x holds fail in Bullet: the optimum has no squeeze left, so nothing keeps the
  // unloaded finger in contact; printed as a finding, not asserted either way.
  for (const LoadCaseReport& c : r.directions) {
    std::printf("direction %s: solver %s, hold %s\n", c.hold.load.c_str(),
                gfo::ToString(c.solution.status), ToString(c.hold.verdict));
    EXPECT_EQ(c.solution.status, gfo::SolveStatus::kOptimal) << c.hold.load;
    EXPECT_EQ(c.hold.simulated, c.solution.contacts.size() == 2u) << c.hold.load;
    if (!c.hold.simulated) {
      EXPECT_EQ(c.hold.verdict, Verdict::kFail) << c.hold.load;
    }
  }
}

TEST(ValidatorTest, FrictionMarginPlansInsideTheConeAndBulletMeasuresIt) {
  // friction_margin m: the optimiser plans with mu (1 - m), Bullet keeps mu. For the Cartesian
  // pinch the linf optimum then has N = W / (2 mu (1 - m)) and |f_t| = W / 2, so Bullet must
  // measure utilisation |f_t| / (mu N) = 1 - m at both contacts (closed form) and no contact on
  // the boundary. Tolerance: the measured forces match the plan within the run's force error
  // (asserted < 2 % here), so the utilisation, a ratio of
  // two such forces, is within 2 * 2 % of 1 - m.
  const double mass = 0.1, mu = 0.5, effort = 5.0, margin = 0.2, W = mass * kG;
  auto pinch = MakePinch(mass, mu, effort);
  HoldLoad load = pinch->Weight(mass);
  const PlanningOptions planning{margin, 0.0};
  const gfo::GraspProblem p = ProblemForLoad(pinch->hold, load, planning);
  EXPECT_EQ(p.mu, mu);
  EXPECT_EQ(p.friction_margin, margin);
  EXPECT_DOUBLE_EQ(p.planning_mu(), mu * (1.0 - margin));
  EXPECT_EQ(ProblemForLoad(pinch->hold, load, PlanningOptions::None()).friction_margin, 0.0);
  EXPECT_THROW(ProblemForLoad(pinch->hold, load, PlanningOptions{1.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(ProblemForLoad(pinch->hold, load, PlanningOptions{0.0, -1.0}),
               std::invalid_argument);

  ValidatorOptions o = ShortHold(ControlMode::kImpedance);
  o.hold_s = 0.2;
  o.planning = planning;
  const ValidationReport r = Validate(pinch->hold, o);
  std::printf("%s", Summary(r).c_str());
  ASSERT_EQ(r.solver.status, gfo::SolveStatus::kOptimal) << r.solver.message;
  EXPECT_DOUBLE_EQ(r.planning_mu, mu * (1.0 - margin));
  const double n_plan = W / (2.0 * mu * (1.0 - margin));
  // Solver tolerance as in ExactSolverAnswerMatchesTheClosedFormAndHolds.
  EXPECT_NEAR(r.solver.contacts[0].f_W.norm(), std::hypot(n_plan, W / 2), 1e-6);
  EXPECT_LT(r.hold.force_error.max_rel, 0.02);
  EXPECT_NEAR(r.hold.friction.max_utilization, 1.0 - margin, 2 * 0.02);
  EXPECT_EQ(r.hold.friction.boundary_steps, 0);
  EXPECT_EQ(r.verdict, Verdict::kPass);

  o.planning.friction_margin = 1.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("friction_margin"), std::string::npos);
  o.planning.friction_margin = -0.1;
  EXPECT_FALSE(o.IsValid(&why));
  o.planning = PlanningOptions{0.0, std::nan("")};
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("min_normal_force_n"), std::string::npos);
}

// What one hold's world looked like before its first step, read from Bullet.
struct WorldSeen {
  double object_mass_kg = 0.0;
  Eigen::Vector3d p_WCom = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  // Forces applied on the CoM before the step (Bullet adds the body's gravity inside the step).
  Eigen::Vector3d applied_force_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d gravity_W = Eigen::Vector3d::Zero();  // the object's own gravity (m/s^2)
  double friction_product = 0.0;  // object friction x fingertip collider friction
};

WorldSeen RunAndSee(const Pinch& pinch, const gfo::GraspSolution& plan, const HoldLoad& load,
                    const ValidatorOptions& o, HoldReport* report = nullptr) {
  WorldSeen seen;
  const HoldReport r = RunHold(
      pinch.hold, plan, load, o, {},
      [&seen, &pinch](const btMultiBodyDynamicsWorld&, const btRigidBody& object) {
        seen.object_mass_kg = 1.0 / object.getInvMass();
        const btVector3& p = object.getCenterOfMassPosition();
        seen.p_WCom = Eigen::Vector3d(p.x(), p.y(), p.z());
        const btQuaternion q = object.getOrientation();
        seen.q_WB = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
        const btVector3 f = object.getTotalForce();
        seen.applied_force_W = Eigen::Vector3d(f.x(), f.y(), f.z());
        const btVector3& g = object.getGravity();
        seen.gravity_W = Eigen::Vector3d(g.x(), g.y(), g.z());
        seen.friction_product = object.getFriction() *
                                pinch.right->Collider(pinch.right->LinkIndex("tip"))->getFriction();
      });
  if (report != nullptr) *report = r;
  return seen;
}

TEST(ValidatorTest, EachPerturbationChangesTheWorldAsStated) {
  const double mass = 0.1, mu = 0.5;
  auto pinch = MakePinch(mass, mu, 5.0);
  const HoldLoad nominal = pinch->Weight(mass);
  const gfo::GraspSolution plan = AnalyticPinch(pinch->hold, nominal.Wrench().head<3>(), 1.3);
  ValidatorOptions o = ShortHold(ControlMode::kImpedance);
  o.settle_s = 0.0;
  o.hold_s = 0.002;
  const WorldSeen base = RunAndSee(*pinch, plan, nominal, o);
  // Bullet combines frictions by product; the sphere's own friction is 1.
  EXPECT_DOUBLE_EQ(base.friction_product, mu);
  EXPECT_DOUBLE_EQ(base.object_mass_kg, mass);
  EXPECT_TRUE(base.p_WCom.isZero(1e-15));
  EXPECT_TRUE(base.applied_force_W.isZero(0.0));
  EXPECT_EQ(base.gravity_W, Eigen::Vector3d(0, 0, -kG));

  HoldLoad friction = nominal;
  friction.friction_scale = 0.95;
  EXPECT_DOUBLE_EQ(RunAndSee(*pinch, plan, friction, o).friction_product, 0.95 * mu);

  HoldLoad heavy = nominal;
  heavy.mass_kg = 1.05 * mass;
  EXPECT_DOUBLE_EQ(RunAndSee(*pinch, plan, heavy, o).object_mass_kg, 1.05 * mass);

  HoldLoad pose = nominal;
  pose.pose_offset_p_W = Eigen::Vector3d(0, 0.6, 0.8) * 5e-4;
  pose.pose_offset_r_W = Eigen::Vector3d(1, 0, 0) * (0.5 * kPi / 180.0);
  const WorldSeen moved = RunAndSee(*pinch, plan, pose, o);
  EXPECT_NEAR((moved.p_WCom - base.p_WCom).norm(), 5e-4, 1e-15);
  EXPECT_NEAR(moved.q_WB.angularDistance(base.q_WB), 0.5 * kPi / 180.0, 1e-12);

  HoldLoad push = nominal;
  push.unplanned_wrench_W << 0.05 * mass * kG, 0, 0, 0, 0, 0;
  const WorldSeen pushed = RunAndSee(*pinch, plan, push, o);
  EXPECT_NEAR(pushed.applied_force_W.x(), 0.05 * mass * kG, 1e-15);
  EXPECT_EQ(pushed.applied_force_W.y(), 0.0);
  EXPECT_EQ(pushed.applied_force_W.z(), 0.0);
  EXPECT_EQ(pushed.gravity_W, base.gravity_W);
  // The push is not part of the plan's load.
  EXPECT_EQ(push.Wrench(), nominal.Wrench());
}

TEST(ValidatorTest, BoundaryPlanFailsTheFrictionPerturbationAndARobustPlanPassesIt) {
  // Negative control. The paper's optimum of the pinch sits on the cone boundary (N = W/(2 mu));
  // with Bullet's mu 5 % below the planned one, friction can carry only 95 % of the weight and
  // the sphere slides out. A plan 10 % inside the cone (N = W / (2 mu 0.9)) keeps 5 % of the
  // cone in reserve and holds.
  const double mass = 0.1, mu = 0.5;
  auto pinch = MakePinch(mass, mu, 5.0);
  ValidatorOptions o = ShortHold(ControlMode::kImpedance);
  o.robustness = true;
  o.hold_s = 0.5;
  const ValidationReport boundary = Validate(pinch->hold, o);
  std::printf("%s", Summary(boundary).c_str());
  ASSERT_EQ(boundary.solver.status, gfo::SolveStatus::kOptimal);
  ASSERT_FALSE(boundary.robustness.empty());
  const RobustnessCase& low_friction = boundary.robustness[0];
  EXPECT_EQ(low_friction.name, "friction-5%");
  EXPECT_EQ(low_friction.verdict, Verdict::kFail);
  EXPECT_GT(low_friction.hold.translation_mm.max, o.thresholds.max_translation_mm);
  EXPECT_EQ(boundary.verdict, Verdict::kFail);

  o.planning = PlanningOptions{0.1, 0.0};
  const ValidationReport robust = Validate(pinch->hold, o);
  std::printf("%s", Summary(robust).c_str());
  ASSERT_FALSE(robust.robustness.empty());
  EXPECT_EQ(robust.robustness[0].verdict, Verdict::kPass);
  EXPECT_LT(robust.robustness[0].hold.translation_mm.max, 0.1);
}

TEST(GraspStiffnessTest, SqueezedPinchBucklesBelowTheClosedFormStiffness) {
  // The Cartesian pinch (grasp_stiffness.h's model, prismatic joints: J constant, so the finger
  // Hessians are 0). Turning the sphere by d about y moves the contacts at +-a x by -+a d along
  // z, which the lift joints follow: joint energy 2 (Kp/2) (a d)^2. The squeeze N at the
  // contacts (f . r = -a N each) gives the object term sum_i (f_i . r_i) = -2 a N about y, so
  // the motion is stable iff Kp a^2 > a N: the critical stiffness is N / a (N/m). Rotation about
  // the pinch axis moves no joint and is left out; translations are resisted by Kp alone. The
  // check is linear algebra on exact data (the finite differences of a constant Jacobian are
  // exactly 0): 1e-9 relative.
  const double mass = 0.1, mu = 0.5;
  auto pinch = MakePinch(mass, mu, 5.0);
  for (double k : {1.0, 1.3, 2.0}) {
    const HoldLoad load = pinch->Weight(mass);
    const gfo::GraspSolution plan = AnalyticPinch(pinch->hold, load.Wrench().head<3>(), k);
    const double squeeze = k * 0.5 * mass * kG / mu;
    const StiffnessCheck check = CheckGraspStiffness(pinch->hold, plan);
    EXPECT_EQ(check.loaded_contacts, 2);
    EXPECT_NEAR(check.critical_kp, squeeze / kObjectRadius, 1e-9 * squeeze / kObjectRadius)
        << "k = " << k;
    // The buckling rule (the deflection term left out): nominal, or twice the critical
    // stiffness when that is larger.
    const StiffnessRule rule{10.0, 2.0, 0.05, std::numeric_limits<double>::infinity()};
    EXPECT_EQ(rule.Kp(check), std::max(10.0, 2.0 * check.critical_kp));
  }
  // No load, no forces: nothing to buckle.
  gfo::GraspSolution idle = AnalyticPinch(pinch->hold, Eigen::Vector3d::Zero(), 1.0);
  EXPECT_EQ(CheckGraspStiffness(pinch->hold, idle).critical_kp, 0.0);
  std::string why;
  EXPECT_FALSE((StiffnessRule{1.0, 0.5}).IsValid(&why));
  EXPECT_EQ(why, "safety_factor: must be finite and >= 1");
}

TEST(GraspStiffnessTest, PushedPinchDeflectsAsTwoJointSprings) {
  // The same Cartesian pinch under a force F on the CoM. Along x both squeeze joints follow the
  // object and along z both lift joints: 2 springs of Kp, so the deflection is F / (2 Kp). The
  // sum of the contact offsets is 0, so translation does not couple to the (buckling) rotation
  // about y. Along y no joint can follow a contact: the contacts hold the object rigidly (0).
  // Linear algebra on exact data again: 1e-9 relative.
  const double mass = 0.1, mu = 0.5;
  auto pinch = MakePinch(mass, mu, 5.0);
  const HoldLoad load = pinch->Weight(mass);
  const gfo::GraspSolution plan = AnalyticPinch(pinch->hold, load.Wrench().head<3>(), 1.0);
  const StiffnessCheck check = CheckGraspStiffness(pinch->hold, plan);
  EXPECT_NEAR(check.planned_load_N, mass * kG, 1e-12);
  const double force = 0.05 * mass * kG;
  for (double factor : {1.5, 3.0, 10.0}) {
    const double kp = factor * check.critical_kp;
    const double expected = force / (2.0 * kp);
    EXPECT_NEAR(check.Deflection(kp, force * Eigen::Vector3d::UnitX()), expected, 1e-9 * expected);
    EXPECT_NEAR(check.Deflection(kp, force * Eigen::Vector3d::UnitZ()), expected, 1e-9 * expected);
    EXPECT_NEAR(check.Deflection(kp, force * Eigen::Vector3d::UnitY()), 0.0, 1e-9 * expected);
  }
  // At or below the buckling stiffness nothing holds the object: an infinite deflection.
  EXPECT_TRUE(std::isinf(check.Deflection(check.critical_kp, force * Eigen::Vector3d::UnitX())));

  // The rule's deflection term: the smallest Kp with F / (2 Kp) <= d is F / (2 d); the bisection
  // stops within 1e-6 of it, on the side that meets the bound.
  StiffnessRule rule{1.0, 2.0, 0.05, 1e-4};
  const double needed = force / (2.0 * 1e-4);
  ASSERT_GT(needed, 2.0 * check.critical_kp);
  EXPECT_GE(rule.Kp(check), needed * (1 - 1e-12));
  EXPECT_LE(rule.Kp(check), needed * (1 + 1e-6));
  // A deflection bound the buckling Kp already meets leaves the buckling rule.
  rule.max_unplanned_deflection_m = 1.0;
  EXPECT_EQ(rule.Kp(check), 2.0 * check.critical_kp);
  rule.max_unplanned_deflection_m = std::numeric_limits<double>::infinity();
  EXPECT_EQ(rule.Kp(check), 2.0 * check.critical_kp);
  std::string why;
  rule.max_unplanned_deflection_m = 0.0;
  EXPECT_FALSE(rule.IsValid(&why));
  EXPECT_EQ(why, "max_unplanned_deflection_m: must be > 0 (m; +inf: not used)");
}

TEST(ValidatorTest, LoadRampFailsAboveCapacity) {
  // tau_max = 1 N: the capacity is W = 2 mu tau_max = 1 N, i.e. 0.102 kg. From 0.06 kg, the
  // +0.1 kg ramp step (0.16 kg) is beyond it: the optimiser reports torque limits and the
  // validation fails; the 0.06 kg start holds.
  auto pinch = MakePinch(0.06, 0.5, 1.0);
  ValidatorOptions o = ShortHold(ControlMode::kImpedance);
  o.hold_s = 0.2;
  o.ramp_steps = 1;
  o.ramp_increment_kg = 0.1;
  const ValidationReport r = Validate(pinch->hold, o);
  std::printf("%s", Summary(r).c_str());
  EXPECT_EQ(r.hold.verdict, Verdict::kPass);
  ASSERT_EQ(r.ramp.size(), 1u);
  EXPECT_EQ(r.ramp[0].solution.status, gfo::SolveStatus::kInfeasible);
  EXPECT_EQ(r.ramp[0].hold.verdict, Verdict::kFail);
  EXPECT_EQ(r.verdict, Verdict::kFail);
}

TEST(ValidatorTest, RejectsInvalidInput) {
  auto pinch = MakePinch(0.1, 0.5, 5.0);
  std::string why;
  EXPECT_TRUE(pinch->hold.IsValid(&why)) << why;
  HoldScene bad = pinch->hold;
  bad.contacts.pop_back();
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("contacts"), std::string::npos);
  bad = pinch->hold;
  bad.contacts[0].dofs = {0};
  EXPECT_FALSE(bad.IsValid(&why));
  bad = pinch->hold;
  bad.mu = 0.3;
  EXPECT_FALSE(bad.IsValid(&why));

  ValidatorOptions o;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.directions = 3;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("directions"), std::string::npos);
  o = ValidatorOptions();
  o.torque_gains.kp = 1.0;
  EXPECT_FALSE(o.IsValid(&why));
  o = ValidatorOptions();
  o.hold_s = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  HoldLoad load;
  load.mass_kg = 0.1;
  EXPECT_THROW(RunHold(bad, gfo::GraspSolution(), load, ValidatorOptions()), std::invalid_argument);

  ControlMode mode;
  EXPECT_TRUE(ParseControlMode("pd_only", &mode));
  EXPECT_EQ(mode, ControlMode::kPdOnly);
  EXPECT_STREQ(ToString(mode), "pd_only");
  EXPECT_FALSE(ParseControlMode("pd-only", &mode));
}

}  // namespace
}  // namespace bigrasp::physics
