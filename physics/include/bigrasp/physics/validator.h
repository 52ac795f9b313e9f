#pragma once
// The validator: applies the optimiser's joint torques to the hands in a Bullet
// double-precision multibody world, with the object a free rigid body under its load, and
// measures from Bullet's own contact manifolds whether the grasp holds.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "bigrasp/gfo/grasp_problem.h"
#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/grasp_stiffness.h"
#include "bigrasp/physics/joint_impedance.h"
#include "bigrasp/physics/simulation_world.h"
#include "bigrasp/physics/standard_gravity.h"

namespace bigrasp::physics {

class ArticulatedBody;
class ObjectModel;

/// Thrown by a hold that passes ValidatorOptions::deadline.
class TimeLimitExceeded : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How each finger joint is driven (joint_controller.h):
///   tau_cmd = tau_gfo + tau_gravity(q) + Kp (q0 - q) - Kd qdot, clamped to +-tau_max.
enum class ControlMode {
  kTorque,     ///< feedforward only: tau_gfo + gravity compensation + a small damping (Kp = 0)
  kImpedance,  ///< feedforward plus joint stiffness about the grasp configuration (the default)
  kPdOnly,     ///< no tau_gfo: gravity compensation + PD only (the negative control: must drop)
};
const char* ToString(ControlMode mode);  ///< "torque" | "impedance" | "pd_only"
bool ParseControlMode(const std::string& s, ControlMode* mode);

/// The robust-planning constraints a scenario's GFO problems carry (GraspProblem fields of the
/// same names): the plan is made for the nominal model, and leaves room for a real hand's
/// friction, mass and pose that differ from it. The nominal values are the smallest that hold
/// every paper grasp through the robustness suite (docs/robust_planning.md has the study);
/// None() is the paper's problem, exactly what `bigrasp solve` answers for a file without them.
struct PlanningOptions {
  /// Every planned force lies in the cone of mu (1 - friction_margin); in [0, 1). Nominal 0.1:
  /// a margin must exceed the friction error it covers (the suite's 5 %); 0.06 holds every paper
  /// grasp through every case, and 0.1 also the grasps on concave mug walls through the pose
  /// case (they drop below it).
  double friction_margin = 0.1;
  /// Every planned contact presses with f.n >= this (N), >= 0. Nominal 0.2 N: the smallest, on
  /// a 0.025 N grid, under which every paper grasp passes every case.
  double min_normal_force_N = 0.2;

  static PlanningOptions None() { return {0.0, 0.0}; }
  bool IsValid(std::string* why) const;
  /// Writes both fields onto `problem` (its mu stays the scene's).
  void ApplyTo(gfo::GraspProblem* problem) const;
};

/// Pass/fail thresholds of one hold. Each may be overridden per scenario.
struct HoldThresholds {
  double max_translation_mm = 5.0;  ///< largest allowed object translation from its start (mm)
  double max_rotation_deg = 3.0;    ///< largest allowed object rotation from its start (deg)
  bool allow_contact_loss = false;  ///< if false, any lost planned contact fails the hold
  /// If false, any step after settling in which a planned contact's friction exceeds its cone
  /// (HoldReport::friction.violation_steps > 0) fails the hold.
  bool allow_friction_violation = false;

  bool IsValid(std::string* why) const;
};

/// The robustness suite: the plan made for the nominal model (the gravity load's), held
/// without re-planning in worlds that differ from that model as a real hand's would. Each case
/// passes or fails on the hold thresholds. Nominal values: the perturbations a grasp planner
/// should survive (5 % friction and mass, half a millimetre and half a degree of pose, a push
/// of 5 % of the weight).
struct RobustnessOptions {
  double friction_scale = 0.95;  ///< Bullet's mu as a fraction of the planned mu, in (0, 1]
  double mass_scale = 1.05;      ///< the object's mass in Bullet as a fraction of the planned
  double pose_offset_m = 5e-4;   ///< the object starts this far from its planned pose (m)
  double pose_offset_deg = 0.5;  ///< and turned by this much about its CoM (deg)
  /// Pose cases: this many seeded directions (translation and rotation axis uniform on the
  /// sphere); the worst (a failing one first, then the largest translation) is reported.
  int pose_trials = 4;
  std::uint64_t seed = 1;  ///< of the pose directions
  /// Disturbance cases: an unplanned force of this fraction of the weight on the object's CoM,
  /// along +x, -x, +y, -y, +z, -z of the world in turn.
  double disturbance_fraction = 0.05;

  bool IsValid(std::string* why) const;
};

/// Everything that defines a validation run. Defaults are what `bigrasp validate` uses.
struct ValidatorOptions {
  ControlMode mode = ControlMode::kImpedance;

  /// Gains per mode (joint space, the same for every finger joint).
  /// torque: no stiffness, and only enough damping to remove solver chatter; 2e-4 N m s/rad
  /// damps a 0.1 m finger link at ~2e-2 N s/m at the tip, negligible against the grasp.
  JointGains torque_gains{0.0, 2e-4};
  /// impedance: 1 N m/rad, 1e-3 N m s/rad: stiff enough to catch a creeping contact, soft
  /// enough not to saturate 0.7 N m joints (the measurements: docs/measurements.md).
  JointGains impedance_gains{1.0, 1e-3};
  /// pd_only: the impedance gains, so that pd_only differs from impedance only by tau_gfo.
  JointGains pd_only_gains{1.0, 1e-3};
  /// impedance: each hold's stiffness follows its plan (grasp_stiffness.h):
  /// Kp = StiffnessRule::Kp with nominal_kp = impedance_gains.kp (the buckling and the
  /// unplanned-load deflection terms). false holds
  /// every plan at impedance_gains.kp (a scenario's validate.kp, or the --kp flag, sets that).
  bool stiffness_from_plan = true;
  /// How the joint impedance enters each step (joint_impedance.h): auto is explicit up to
  /// kAutoExplicitFraction of the explicit law's stable step on the hands and implicit beyond,
  /// where the explicit law alone would shake the fingers apart (docs/step_size.md).
  ImpedanceLaw impedance_law = ImpedanceLaw::kAuto;
  StiffnessRule stiffness_rule;  ///< its nominal_kp is impedance_gains.kp

  // Simulation (WorldOptions of simulation_world.h). 2 ms steps with 30 iterations every step:
  // the accuracy study (bench/validator_accuracy.cc, docs/speed.md) accepts them, every verdict
  // of the six paper grasps (gravity hold, six directions, robustness suite) as with 1 ms steps
  // and 200 iterations, and every drift within max(10 %, 1 um) of it; 20 iterations at 2 ms move
  // one drift out. The mug scenarios (tests/scenario/mug_*.yaml) need the start in shorter steps
  // (start_s) at 2 ms.
  double time_step_s = 2e-3;   ///< fixed step (s)
  int solver_iterations = 30;  ///< multibody sequential-impulse iterations per step (reported);
                               ///< with solver_residual_threshold > 0 the cap per step
  /// Convergence test of Bullet's sequential-impulse loop ((m/s)^2; 0 runs every iteration).
  /// Bullet (btSequentialImpulseConstraintSolver::solveGroupCacheFriendlyIterations, with
  /// btMultiBodyConstraintSolver::solveSingleIteration for the multibody rows) ends a step's
  /// iterations when the largest squared row residual of one iteration is <= this. A row's
  /// residual is its impulse change times J M^-1 J^T, i.e. the change of its constraint-space
  /// velocity in that iteration: m/s for contact normal and friction rows, rad/s (or m/s) for
  /// joint-limit rows; a friction-cone pair reports the sum of its two rows. So 1e-16 stops
  /// once no row's velocity moves by more than 10 nm/s in an iteration. Default 0 (off): a small
  /// change per iteration is not convergence. With 1e-16 the paper grasps keep every verdict and
  /// drift at 19-40 iterations per step (5 % faster than 30 fixed ones), but the two-finger pinch
  /// of validator_test stops after 6-11 iterations and moves 20-90 um where any fixed count from
  /// 20 up moves it 1e-11 um, and a plan ON the cone boundary can drop with it.
  double solver_residual_threshold = 0.0;
  /// Contact penetration correction as a rate (1/s): Bullet's contact ERP (m_erp2, the fraction
  /// of a penetration removed per step) is this times time_step_s, so that a penetration (the
  /// pose case of the robustness suite starts with one) is corrected over the same time whatever
  /// the step. 200/s is Bullet's default 0.2 per 1 ms step. IsValid: (0, 1 / time_step_s].
  double contact_erp_per_s = 200.0;
  /// The start of every hold, integrated with shorter steps: during the first start_s (s), each
  /// step of time_step_s is taken as ceil(time_step_s / start_max_step_s) equal substeps
  /// (SimulationWorld::StepSubdivided: the torques re-applied and the correction rates per second
  /// kept in every substep). A hold starts out of equilibrium, and in the pose case some
  /// fingertips start off the object: in the first step they travel under their planned torques
  /// with no contact point to stop them, and Bullet's contact catches them only in the next, so
  /// the length of the first steps decides the impact. With 2 ms steps this start alone drops
  /// mug_handle_cavity's pose case and turns mug_cavity_spread 1.57 deg, where 1 ms steps hold
  /// them (1.16 and 0.59 deg); 1 ms substeps for the first 10 ms give the 1 ms results
  /// (docs/robust_planning.md). Nothing is subdivided while time_step_s <= start_max_step_s
  /// (1 ms steps hold bit for bit as without it), or with start_s = 0.
  double start_s = 0.01;
  double start_max_step_s = 1e-3;  ///< (s), in [1e-6, 0.01]
  double settle_s = 0.2;  ///< settle phase (s): the controller runs, metrics other than motion
                          ///< and saturation are not judged yet
  double hold_s = 2.0;    ///< hold phase after settling (s)
  /// Upper bounds that IsValid enforces, so that a typo cannot start a run that never ends:
  /// each phase at most an hour of simulated time, a step at most 10 ms (Bullet's multibody
  /// contacts are unusable beyond), and at most 1e7 steps per run (about 40 min of CPU at
  /// 4x real time).
  static constexpr double kMaxPhaseSeconds = 3600.0;
  static constexpr double kMaxTimeStepSeconds = 0.01;
  static constexpr double kMaxStepsPerRun = 1e7;
  static constexpr int kMaxSolverIterations = 10000;
  static constexpr int kMaxRampSteps = 1000;
  /// Largest solver_residual_threshold IsValid accepts ((m/s)^2): 1e-4 is a 1 cm/s velocity
  /// correction, beyond which the early exit would stop before any contact is resolved.
  static constexpr double kMaxSolverResidualThreshold = 1e-4;

  // Disturbances.
  /// 1: the gravity load only. 6: additionally the six-direction test: the load m g acts along
  /// +x, -x, +y, -y, +z, -z of the WORLD frame in turn (the object's own gravity vector is
  /// turned; the hands stay in real gravity), each with its own GFO solve and its own hold.
  int directions = 1;
  /// An extra wrench on the object, added to the load of every run: [force (N); moment about
  /// the object's centre of mass (N m)], world frame. Applied in Bullet every step and included
  /// in the GFO problem's w_e.
  gfo::Vector6d extra_wrench_W = gfo::Vector6d::Zero();
  /// Load ramp (the paper's +100 g steps): after the gravity run, the object mass is raised by
  /// ramp_increment_kg ramp_steps times; each step is re-solved with the previous solution as
  /// warm start and held from the start pose. 0 disables the ramp.
  int ramp_steps = 0;
  double ramp_increment_kg = 0.1;  ///< (kg)

  // Measurement.
  /// A planned contact is present in a step when Bullet's manifold between its fingertip link
  /// and the object has a point at distance <= this (m). 1 mm: twice the object's 0.5 mm Bullet
  /// margin, so a contact resting on the margin is never counted as gone.
  double contact_distance_tolerance_m = 1e-3;
  /// A planned contact is lost after this many consecutive steps (after settling) without any
  /// manifold point within the tolerance. 20 steps = 40 ms at the default 2 ms step (20 ms at
  /// 1 ms): longer than a solver chatter flicker, shorter than any drop.
  int contact_lost_steps = 20;
  /// A step after settling in which a planned contact's utilisation |f_t| / (mu f_n) exceeds
  /// 1 + this counts as a friction violation. Bullet's implicit cone projects the friction
  /// impulse onto the disc mu f_n of the final normal impulse (atan2/sin/cos, rounding ~1e-15),
  /// so with kImplicitCone a violation cannot occur beyond rounding and sliding shows as
  /// boundary steps, slip and motion instead; the pyramid model clamps the two directions
  /// separately and does exceed 1 (up to sqrt 2) when the load is diagonal.
  double friction_violation_tolerance = 1e-6;
  /// A contact whose utilisation is >= 1 - this is at the cone boundary: it slides or is about
  /// to (reported as boundary_steps; not part of the verdict, whose motion limits judge slip).
  double friction_boundary_tolerance = 1e-3;
  /// Friction model of the multibody solver. kImplicitCone is the cone the optimiser plans with;
  /// kPyramid exists to show what the pyramid does (and that the violation check can fail).
  FrictionModel friction_model = FrictionModel::kImplicitCone;
  /// Bullet's friction anchors (btCollisionObject::CF_HAS_FRICTION_ANCHOR on the object): a
  /// contact point is kept while its friction impulse is strictly inside the cone, and the
  /// friction rows then also pull the anchored points back together, with
  /// friction_anchor_erp (the fraction of the anchor's drift corrected per step): static
  /// friction. Off: friction is a velocity-level constraint that lets a loaded contact creep.
  bool friction_anchors = false;
  double friction_anchor_erp = 0.2;  ///< Bullet's default m_frictionERP
  /// Planned forces smaller than this fraction of the largest planned force in the run are
  /// compared against that floor, so a near-zero planned force does not turn a small absolute
  /// error into a huge relative one (force_error.max_rel).
  double force_error_floor_fraction = 0.05;

  /// The robust-planning constraints of every GFO problem the validator solves.
  PlanningOptions planning;

  /// Runs the robustness suite (RobustnessOptions) and the six-direction test after the
  /// gravity hold (ValidationReport::robustness).
  bool robustness = false;
  RobustnessOptions robustness_options;

  HoldThresholds thresholds;
  /// Runs the gravity hold twice in fresh worlds and compares the two HoldReports bit for bit
  /// (ValidationReport::deterministic).
  bool check_determinism = false;
  /// Progress callback period (s of wall time); progress is reported only for runs longer than
  /// this. <= 0 disables it.
  double progress_period_s = 1.0;

  /// How the GFO problem of each run is solved (method, cost, tolerances).
  gfo::SolveOptions solve;

  /// Records every hold's motion (HoldReport::trajectory) at this rate (Hz): a sample every
  /// round(1 / (rate dt)) steps (at least every step), and after the first and the last step.
  /// 0 records nothing. 50 Hz draws a 2.2 s hold in 111 samples, smooth to the eye.
  double record_rate_hz = 0.0;

  /// Every hold stops with TimeLimitExceeded once the wall clock passes this instant (checked
  /// every 64 steps of each hold, so a validation overruns it by at most 64 steps). The default
  /// never comes. A grasp batch sets it per grasp (GraspBatchOptions::grasp_timeout_s), so that
  /// one grasp that stalls cannot hold up the rest.
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();

  /// The gains of `mode`.
  const JointGains& gains() const;
  /// The gains of mode `of` (torque_gains, impedance_gains or pd_only_gains).
  JointGains& GainsOf(ControlMode of);
  bool IsValid(std::string* why) const;
};

/// Metrics of one planned contact over one hold.
struct ContactHoldMetrics {
  std::string hand;
  std::string finger;
  /// max over the steps after settling of |f_t| / (mu f_n) from Bullet's impulses; 0 while
  /// the contact carries no normal force.
  double max_utilization = 0.0;
  int violation_steps = 0;  ///< steps after settling with utilisation > 1 + tolerance
  int boundary_steps = 0;   ///< steps after settling with utilisation >= 1 - tolerance
  bool lost = false;        ///< no manifold point within tolerance for contact_lost_steps steps
  int absent_steps = 0;     ///< steps after settling without a manifold point within tolerance
  /// Largest displacement (mm) of the contact point, tracked in the object frame, from where
  /// it was at the end of settling (includes rolling of the fingertip, not only sliding).
  double slip_mm = 0.0;
  Eigen::Vector3d planned_force_W = Eigen::Vector3d::Zero();  ///< f_i of the GFO answer (N)
  /// Mean over the hold of the force the finger applied to the object in Bullet (N, world):
  /// (m_appliedImpulse n + m_appliedImpulseLateral1 d1 + m_appliedImpulseLateral2 d2) / dt,
  /// summed over the manifold's points.
  Eigen::Vector3d mean_measured_force_W = Eigen::Vector3d::Zero();
  /// max over the steps after settling of |f_meas - f_plan| / max(|f_plan|, floor).
  double force_error_max_rel = 0.0;
  /// |mean f_meas - f_plan| / max(|f_plan|, floor): the error of the hold-averaged force.
  double force_error_mean_rel = 0.0;
};

/// One recorded instant of a hold (ValidatorOptions::record_rate_hz).
struct HoldSample {
  double t_s = 0.0;  ///< simulated time since the start of settling (s), after the step
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();  ///< the object frame O in W
  /// X_WL[h][k]: the URDF link frame of link k - 1 (the root first) of HoldScene::hands[h].
  std::vector<std::vector<Eigen::Isometry3d>> X_WL;
  /// The force each planned contact's finger applied to the object in this step, from Bullet's
  /// impulses (N, world; zero while the contact is absent), in problem order.
  std::vector<Eigen::Vector3d> measured_force_W;
};

enum class Verdict { kPass, kFail };
const char* ToString(Verdict verdict);  ///< "pass" | "fail"

/// One hold (one load case): metrics over the settle and hold phases.
struct HoldReport {
  std::string load;                           ///< "gravity", "+x", ..., "-z", or "ramp+0.300kg"
  gfo::Vector6d w_e = gfo::Vector6d::Zero();  ///< the load of this run (N, N m about the CoM)
  double mass_kg = 0.0;                       ///< object mass in this run
  bool simulated = false;  ///< false when there were no torques to apply (no GFO answer)
  JointGains gains;        ///< the joint gains of this hold
  /// The plan's buckling stiffness (StiffnessCheck::critical_kp, N m/rad); NaN without a plan.
  double critical_kp = std::numeric_limits<double>::quiet_NaN();
  /// The stiffness model's CoM deflection (mm) under the rule's unplanned force
  /// (StiffnessRule::unplanned_load_fraction of the planned load, the worst world axis) at this
  /// hold's Kp; NaN without a plan or outside impedance mode.
  double unplanned_deflection_mm = std::numeric_limits<double>::quiet_NaN();

  struct Motion {
    double max = 0.0;    ///< over settle and hold
    double final = 0.0;  ///< at the end of the hold
  };
  Motion translation_mm;  ///< |p_WO(t) - p_WO(0)| of the object's CoM (mm)
  Motion rotation_deg;    ///< angle of R_WO(0)^T R_WO(t) (deg)

  struct Friction {
    double max_utilization = 0.0;  ///< max over contacts of ContactHoldMetrics::max_utilization
    int violation_steps = 0;       ///< steps in which at least one contact exceeded its cone
    int boundary_steps = 0;        ///< steps in which at least one contact was at its cone boundary
  } friction;
  int contacts_lost = 0;     ///< planned contacts lost after settling
  int saturation_steps = 0;  ///< steps in which at least one joint command was clamped
  /// Steps (substeps of the start counted once each) whose joint impedance was implicit
  /// (ValidatorOptions::impedance_law; with auto: the steps past its switch point).
  int implicit_impedance_steps = 0;
  /// The explicit law's stable step on the hands (the smallest over them; s), NaN when not run.
  double explicit_stable_step_s = std::numeric_limits<double>::quiet_NaN();
  double max_slip_mm = 0.0;  ///< max over contacts of slip_mm
  struct ForceError {
    double max_rel = 0.0;       ///< max over contacts of force_error_max_rel
    double max_mean_rel = 0.0;  ///< max over contacts of force_error_mean_rel
  } force_error;
  /// Unplanned contacts: steps in which a non-fingertip link (or an unplanned finger) touched
  /// the object with a non-zero normal impulse.
  int unplanned_contact_steps = 0;
  std::vector<ContactHoldMetrics> contacts;  ///< one per planned contact, in problem order
  /// The motion, when ValidatorOptions::record_rate_hz > 0 (empty otherwise).
  std::vector<HoldSample> trajectory;

  int steps = 0;  ///< simulated steps (settle + hold)
  /// Sequential-impulse iterations Bullet ran per step (the largest over the step's solver
  /// calls): the mean and the max over all steps. At most solver_iterations; equal to it in
  /// every step with contacts when ValidatorOptions::solver_residual_threshold = 0 (Bullet then
  /// stops early only on a residual of exactly 0).
  struct SolverIterations {
    double mean = 0.0;
    int max = 0;
  } solver_iterations_used;
  double simulated_s = 0.0;
  double wall_time_s = 0.0;

  Verdict verdict = Verdict::kFail;
  std::vector<std::string> reasons;  ///< why it failed, one line each; empty on pass
};

/// One disturbance case: its GFO answer and its hold.
struct LoadCaseReport {
  gfo::GraspSolution solution;
  HoldReport hold;
};

/// One case of the robustness suite.
struct RobustnessCase {
  /// "friction-5%", "mass+5%", "pose", "push+x" ... "push-z", "direction+x" ... "direction-z"
  std::string name;
  /// False for a direction the GFO cannot hold at all (no optimal answer): it is reported, with
  /// the solver's status in `note`, and neither passes nor fails the suite.
  bool judged = true;
  Verdict verdict = Verdict::kFail;
  std::string note;  ///< what was perturbed, or why the case was not judged
  HoldReport hold;
};

/// The whole validation.
struct ValidationReport {
  Verdict verdict = Verdict::kFail;
  std::vector<std::string> reasons;  ///< the failing cases and why
  gfo::Method method = gfo::Method::kExact;
  gfo::Cost cost = gfo::Cost::kLinf;
  ControlMode mode = ControlMode::kImpedance;
  JointGains gains;  ///< the gains used
  double mass_kg = 0.0;
  double planning_mu = 0.0;  ///< mu of the GFO problems' cones: scene mu (1 - friction_margin)
  PlanningOptions planning;  ///< the robust-planning constraints of every GFO problem

  gfo::GraspSolution solver;               ///< the GFO answer for the gravity load (+ extra wrench)
  HoldReport hold;                         ///< its hold
  std::vector<LoadCaseReport> directions;  ///< the six-direction test (options.directions == 6)
  std::vector<LoadCaseReport> ramp;        ///< the load ramp (options.ramp_steps > 0)
  std::vector<RobustnessCase> robustness;  ///< the robustness suite (options.robustness)
  int robustness_passed = 0;               ///< judged cases that pass
  int robustness_judged = 0;               ///< cases judged

  double time_step_s = 0.0;
  int solver_iterations = 0;  ///< Bullet's multibody solver iterations per step (the cap)
  double solver_residual_threshold = 0.0;  ///< ValidatorOptions::solver_residual_threshold
  double start_s = 0.0;                    ///< ValidatorOptions::start_s (s)
  double start_max_step_s = 0.0;           ///< ValidatorOptions::start_max_step_s (s)
  bool determinism_checked = false;
  bool deterministic = false;  ///< valid when determinism_checked
  double wall_time_s = 0.0;
};

/// One hand as the validator drives it. The body is borrowed; the validator adds it to a fresh
/// world for each run and removes it again, and leaves it at q0 with zero velocity.
struct HoldHand {
  std::string name;  ///< the contacts' `hand`
  ArticulatedBody* body = nullptr;
  Eigen::VectorXd q0;       ///< the grasp configuration the problem was built at (num_dofs)
  Eigen::VectorXd tau_max;  ///< per-dof torque clamp (num_dofs; N m), > 0 or +inf
};

/// Where a planned contact (GraspProblem::contacts[i]) lives in the scene.
struct HoldContact {
  int hand = 0;           ///< index into HoldScene::hands
  int link = -1;          ///< Bullet link index of the fingertip link
  std::vector<int> dofs;  ///< dof index of each column of the contact's Jacobian
};

/// A set-up grasp as the validator sees it: hands at their grasp configuration, the object at its
/// grasp pose, and the GFO problem whose contacts were taken there. Everything is borrowed.
struct HoldScene {
  std::vector<HoldHand> hands;
  const ObjectModel* object = nullptr;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();  ///< object frame O in W at the grasp
  double mu = 0.4;  ///< fingertip-object friction; must equal problem.mu
  Eigen::Vector3d gravity_W = Eigen::Vector3d(0.0, 0.0, -kStandardGravity);  ///< (m/s^2)
  /// The GFO problem. Its contacts must match `contacts` one to one; its w_e and reference point
  /// are replaced by the validator for each load case (weight + extra wrench about the CoM).
  gfo::GraspProblem problem;
  std::vector<HoldContact> contacts;

  bool IsValid(std::string* why) const;
};

/// The HoldScene of a built GraspScene: its hands at their CURRENT configuration as q0 (call it
/// right after BuildGraspScene), URDF effort limits as tau_max (+inf where the URDF gives 0),
/// the object at spec().object.X_WO, and ToGraspProblem(scene, problem_options) with its
/// contacts' links and dofs. The scene must not be in a world while the validator runs.
HoldScene MakeHoldScene(GraspScene& scene, const GraspProblemOptions& problem_options = {});

/// The load of one hold.
struct HoldLoad {
  std::string name = "gravity";
  double mass_kg = 0.0;  ///< object mass in Bullet (its inertia is scaled with it)
  /// Acceleration of the object's own gravity (m/s^2): scene gravity for the gravity case, the
  /// turned vector for the six-direction test. The hands always feel scene.gravity_W.
  Eigen::Vector3d object_gravity_W = Eigen::Vector3d(0.0, 0.0, -kStandardGravity);
  gfo::Vector6d extra_wrench_W = gfo::Vector6d::Zero();  ///< (N; N m about the CoM)

  // What the simulated world has that the plan does not know of (the robustness suite).
  /// Bullet's fingertip-object friction is scene mu times this (> 0).
  double friction_scale = 1.0;
  /// A wrench applied in Bullet every step on top of the load, but left out of Wrench() and so
  /// of the plan: [force (N); moment about the CoM (N m)], world frame.
  gfo::Vector6d unplanned_wrench_W = gfo::Vector6d::Zero();
  /// The object starts this far from its planned pose: its CoM moved by p (m, world), and
  /// turned by the rotation vector r (rad, world) about its CoM.
  Eigen::Vector3d pose_offset_p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d pose_offset_r_W = Eigen::Vector3d::Zero();

  /// w_e = [m g_obj + f_extra; m_extra] about the CoM: the load the plan is made for.
  gfo::Vector6d Wrench() const;
};

/// Called while a run progresses: the load name and the fraction of its steps done.
using ProgressCallback = std::function<void(const std::string& load, double fraction)>;

/// Sees the world of a hold once it is set up, right before its first step (the controllers'
/// torques and the object's extra forces applied): for tests and recorders.
using WorldObserver =
    std::function<void(const btMultiBodyDynamicsWorld& world, const btRigidBody& object)>;

/// Runs one hold of `solution` (its contacts' torques are tau_ff; ignored in pd_only mode) under
/// `load` in a fresh SimulationWorld. Deterministic: the same arguments give the same report bit
/// for bit (wall_time_s aside). Throws std::invalid_argument for an invalid scene or options.
HoldReport RunHold(const HoldScene& scene, const gfo::GraspSolution& solution, const HoldLoad& load,
                   const ValidatorOptions& options, const ProgressCallback& progress = {},
                   const WorldObserver& observer = {});

/// Fails `hold` when `plan` is not optimal: a plan that is not optimal holds nothing, whatever
/// Bullet measured. The solver's status (with its infeasibility reason and a finite Phi_0)
/// becomes the first reason. An optimal plan leaves `hold` as it is.
void FailUnlessOptimal(const gfo::GraspSolution& plan, HoldReport* hold);

/// The GFO problem of `load`: scene.problem with w_e = load.Wrench() about the object's CoM and
/// the robust-planning constraints of `planning` (mu stays scene.mu). Throws
/// std::invalid_argument for invalid planning options.
gfo::GraspProblem ProblemForLoad(const HoldScene& scene, const HoldLoad& load,
                                 const PlanningOptions& planning);

/// The whole protocol: solve and hold the gravity load (+ extra wrench), then the six
/// directions and the load ramp when asked, and give the verdict. A grasp that cannot be held
/// is a kFail verdict with reasons, never an exception. Throws std::invalid_argument for an
/// invalid scene or options.
ValidationReport Validate(const HoldScene& scene, const ValidatorOptions& options,
                          const ProgressCallback& progress = {});

/// One hold of a validation, as PlanValidation lists it.
struct PlannedHold {
  /// Where its report goes: the gravity hold (and its repetition for the determinism check),
  /// one of the six directions, a robustness case (friction, mass, push; the pose trials of which
  /// the worst is reported) or a ramp step.
  enum class Role { kGravity, kGravityAgain, kDirection, kRobustness, kPose, kRamp };
  Role role = Role::kGravity;
  int index = 0;     ///< the direction (0..5: +x..-z), pose trial, robustness case or ramp step
  int solution = 0;  ///< the plan it holds: ValidationPlan::solutions[solution]
  HoldLoad load;
  std::string note;  ///< a robustness case's RobustnessCase::note
};

/// A validation's GFO answers and the list of its holds: Validate() is PlanValidation, then
/// RunPlannedHold for every hold, then FinishValidation. The holds are independent of each
/// other, so they may run in any order and on several threads, each thread with its own copy of
/// the scene (a HoldScene's bodies are in one world at a time): MakeHoldScene of BuildGraspScene
/// of the same spec gives the same report bit for bit.
struct ValidationPlan {
  ValidatorOptions options;
  /// [0] the gravity load's answer (the nominal plan), then the six directions' (when run), then
  /// the ramp steps'.
  std::vector<gfo::GraspSolution> solutions;
  std::vector<PlannedHold> holds;  ///< in report order
  double solve_wall_s = 0.0;       ///< wall time of the GFO solves (s)

  int num_holds() const { return static_cast<int>(holds.size()); }
};

/// Solves every GFO problem of the validation and lists its holds. Throws std::invalid_argument
/// for an invalid scene or options.
ValidationPlan PlanValidation(const HoldScene& scene, const ValidatorOptions& options);

/// Runs hold `index` of `plan` in `scene` (the planning scene or a copy of it). Throws
/// std::out_of_range for an index outside the plan.
HoldReport RunPlannedHold(const HoldScene& scene, const ValidationPlan& plan, int index,
                          const ProgressCallback& progress = {});

/// The report of `plan` from the reports of its holds (holds[i] of plan.holds[i]): exactly what
/// Validate() returns, except that wall_time_s is the sum of the solves' and the holds' wall
/// times (the work, whichever threads did it).
ValidationReport FinishValidation(const HoldScene& scene, const ValidationPlan& plan,
                                  std::vector<HoldReport> holds);

/// True when the two reports are identical bit for bit, ignoring wall times.
bool SameHold(const HoldReport& a, const HoldReport& b);

/// A few lines for people: verdict, motion, friction, force error per load case.
std::string Summary(const ValidationReport& report);

}  // namespace bigrasp::physics
