#pragma once
// The grasp controller for a user's Bullet world: installed as the world's
// internal pre-tick callback, it applies the optimiser's joint torques plus gravity compensation
// and joint impedance every internal step, re-solves when the load changes or the contacts move,
// and keeps running metrics (drift, friction use, contacts lost) measured from Bullet's own
// contact manifolds after every step.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/physics/contact_measurement.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/grasp_attachment.h"
#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin {

struct GraspMetrics;

/// Options of a GraspController. Defaults match the validator's (physics::ValidatorOptions).
struct ControllerOptions {
  /// impedance (default): tau_gfo + gravity + Kp (q0 - q) - Kd qdot; torque: Kp = 0; pd_only:
  /// no tau_gfo (the negative control).
  physics::ControlMode mode = physics::ControlMode::kImpedance;
  /// Joint gains; unset: the validator's defaults for `mode` (ValidatorOptions::gains()).
  std::optional<physics::JointGains> gains;
  /// How the joint impedance enters each internal step (physics/joint_impedance.h). The auto
  /// law (the default) is explicit at steps well inside the explicit law's stable step and
  /// implicit beyond: one soft constraint row per joint in the world's solver, stable at every
  /// step size. The explicit law alone is stable only below physics::LargestStableStep
  /// (Enable() warns past it). docs/embedding.md measures both.
  physics::ImpedanceLaw impedance_law = physics::ImpedanceLaw::kAuto;
  /// The internal step the world will take (s), for Enable()'s check of the law's stable step;
  /// unset: the world's solver info (the step it last took, Bullet's default 1/60 s before its
  /// first). Every tick's real step is checked too (GraspMetrics::step_warning).
  std::optional<double> time_step_s;
  /// Method, cost and tolerances of every solve (warm_start is managed by the controller).
  gfo::SolveOptions solve;
  /// Robust-planning constraints of every plan (the first and every re-solve), as the
  /// validator's (physics::PlanningOptions, the same nominal values): the plan leaves
  /// friction_margin of every cone unused and presses every contact with at least
  /// min_normal_force_N, while the world keeps its mu. Friction use is measured against the
  /// world's mu. PlanningOptions::None() plans the paper's optimum, whose loaded contacts sit on
  /// the cone boundary, where Bullet's velocity-level friction lets them creep.
  physics::PlanningOptions planning;

  // Re-solve triggers, checked before every internal step.
  /// Re-solve when the load's force changes by more than this (N). 0.01 N is 1 g of mass, 0.5 %
  /// of the 218 g rugby ball's weight: far below what changes the plan's feasibility, far above
  /// rounding.
  double resolve_force_change_N = 0.01;
  /// Re-solve when the load's moment about the CoM changes by more than this (N m): 0.01 N at a
  /// 0.1 m arm.
  double resolve_moment_change_Nm = 1e-3;
  /// Re-solve when a planned contact point (FCL, world frame) has moved more than this (m) since
  /// the plan. 1 mm: twice the 0.5 mm Bullet margin (so resting on the margin does not trigger)
  /// and < 1 % of a 9-14 cm object's moment arms.
  double resolve_contact_move_m = 1e-3;
  /// Re-solve when a planned contact normal has turned more than this (rad) since the plan.
  double resolve_normal_change_rad = 0.02;
  /// Also re-solve when the set of touching fingertips changes (a contact lost or made).
  bool resolve_on_contact_change = true;
  /// At least this many internal steps between two solves (>= 1), so a trigger that stays set
  /// (e.g. a slow slide) costs one solve every this many steps, not every step.
  int min_steps_between_solves = 10;
  /// Warm-start each re-solve from the previous answer when the contact count is unchanged.
  bool warm_start = true;

  // Measurement (as the validator measures, validator.h).
  /// A planned contact is present in a step when Bullet's manifold between its fingertip link
  /// and the object has a point at distance <= this (m): twice the object's 0.5 mm margin.
  double contact_distance_tolerance_m = 1e-3;
  /// A planned contact is lost after this many consecutive steps without such a point (after
  /// settling): 20 steps = 20 ms at 1 ms, longer than solver chatter, shorter than a drop.
  int contact_lost_steps = 20;
  /// A step counts as a friction violation when a planned contact's |f_t| / (mu f_n) exceeds
  /// 1 + this (Bullet's implicit cone keeps it <= 1 up to rounding).
  double friction_violation_tolerance = 1e-6;
  /// Friction use and contact loss are judged only after this much simulated time from Enable()
  /// or ResetMetrics() (s); drift and saturation are measured from the start.
  double settle_s = 0.2;

  // Dropping.
  /// The grasp has dropped when, after settling, the object's drift from its pose at
  /// Enable()/ResetMetrics() exceeds one of these (the validator's hold thresholds: 5 mm,
  /// 3 deg), or a planned contact is lost (contact_lost_steps), unless allow_contact_loss.
  /// allow_friction_violation is not used here.
  physics::HoldThresholds drop_thresholds;
  /// Called once, from inside the world's step (the post-tick callback), when the grasp drops;
  /// metrics() then has state kDropped, dropped_at_s and drop_reason. It must not throw (an
  /// exception faults the controller) and must not step the world.
  std::function<void(const GraspMetrics&)> on_drop;

  bool IsValid(std::string* why) const;
};

/// Copies a scenario's `validate:` keys that mean the same for an embedding controller onto
/// `options`: `mode`, `kp`/`kd` (the gains of the chosen mode; without either, options->gains is
/// left as it is), `settle_s`, `impedance_law`, the hold thresholds (as drop_thresholds),
/// `friction_margin`, and the scenario's method and cost. The
/// simulation keys (time step, iterations, hold, directions, ramp, thresholds) belong to the
/// validator or to the user's world and are not copied.
void ApplyTo(const Scenario& scenario, ControllerOptions* options);

enum class ControllerState {
  kDisabled,  ///< not installed
  kRunning,   ///< installed and applying torques
  kFaulted,   ///< installed, but an error stopped it: no torques are applied (see message)
  /// installed and still applying torques, but the grasp has dropped (drift past
  /// ControllerOptions::drop_thresholds, or a contact lost): see dropped_at_s and drop_reason.
  /// ResetMetrics() returns to kRunning.
  kDropped,
};
/// "disabled" | "running" | "faulted" | "dropped"
const char* ToString(ControllerState state);

/// Outcome of Enable().
struct EnableResult {
  enum class Status {
    kOk,
    kInvalidOptions,  ///< ControllerOptions invalid (message names the field)
    kNotReady,        ///< no hand or no object, or no fingertip touches the object
    kNoPlan,          ///< the first solve is not optimal (and mode is not pd_only)
    kWorldBusy,       ///< another GraspController is enabled on this world
    kAlreadyEnabled,
  };
  Status status = Status::kOk;
  std::string message;
  /// World settings that make Bullet's friction differ from the cone the optimiser plans with
  /// (one friction direction per multibody contact without SOLVER_USE_2_FRICTION_DIRECTIONS;
  /// a pyramid with SOLVER_DISABLE_IMPLICIT_CONE_FRICTION). bigrasp does not change them.
  ///
  /// Also, with the explicit impedance law, a world whose step (ControllerOptions::time_step_s)
  /// is longer than the largest stable step of a hand's joints (physics::LargestStableStep),
  /// which it names.
  std::vector<std::string> warnings;
  bool ok() const { return status == Status::kOk; }
};
const char* ToString(EnableResult::Status status);

/// Running metrics of one planned-or-once-planned fingertip.
struct ContactMetrics {
  std::string hand;
  std::string finger;
  bool planned = false;          ///< part of the current plan
  bool present = false;          ///< a manifold point within tolerance in the last step
  bool lost = false;             ///< absent for contact_lost_steps consecutive steps while planned
  double utilization = 0.0;      ///< |f_t| / (mu f_n) in the last step (0 without normal force)
  double max_utilization = 0.0;  ///< max after settling
  Eigen::Vector3d planned_force_W = Eigen::Vector3d::Zero();   ///< the plan's f_i (N)
  Eigen::Vector3d measured_force_W = Eigen::Vector3d::Zero();  ///< from Bullet's impulses / dt (N)
};

/// Running metrics since Enable() or ResetMetrics().
struct GraspMetrics {
  ControllerState state = ControllerState::kDisabled;
  std::string message;  ///< why it faulted, or the last solve's problem

  std::int64_t steps = 0;  ///< internal steps run by the controller
  double time_s = 0.0;     ///< simulated time of those steps (s)

  /// Drift of the object from its pose at Enable()/ResetMetrics(): centre-of-mass translation
  /// (mm) and rotation angle (deg), now and the maximum.
  double translation_mm = 0.0;
  double max_translation_mm = 0.0;
  double rotation_deg = 0.0;
  double max_rotation_deg = 0.0;

  double max_friction_utilization = 0.0;  ///< max over planned contacts and steps after settling
  int friction_violation_steps = 0;       ///< steps after settling with a contact above its cone
  int contacts_lost = 0;                  ///< fingertips lost while planned (after settling)
  int saturation_steps = 0;               ///< steps in which a joint command was clamped to tau_max

  int solves = 0;                 ///< solves since Enable() (the first one included)
  int failed_solves = 0;          ///< solves that were not optimal (the previous plan was kept)
  std::string last_solve_reason;  ///< "enable", "load", "contact moved", "contact set"
  std::optional<gfo::GraspSolution> plan;  ///< the answer whose torques are applied
  int planned_contacts = 0;
  /// Friction coefficient of the plan's cones: the world's mu (1 - planning.friction_margin).
  double planning_mu = 0.0;
  /// The problem `plan` answers, as it was solved (its mu is planning_mu; contacts, Jacobians
  /// and load at the moment of the solve).
  std::optional<gfo::GraspProblem> planned_problem;

  std::vector<ContactMetrics> contacts;  ///< one per fingertip of every hand, hand order

  /// Set when the grasp dropped (state kDropped): the simulated time since Enable() /
  /// ResetMetrics() of the step it happened in (s), and why ("translation 5.3 mm > 5 mm",
  /// "rotation ...", "contact right/thumb lost").
  double dropped_at_s = 0.0;
  std::string drop_reason;
  /// The largest internal step at which the impedance law is stable on every hand (s): +inf
  /// for the implicit and auto laws. A step longer than this (seen in any tick) is recorded in
  /// step_warning, once.
  double largest_stable_step_s = 0.0;
  std::string step_warning;
};

/// Drives the hands of a GraspAttachment inside the user's world.
///
/// Enable() installs the controller as the world's internal PRE-tick callback (control: the
/// user's previous pre-tick callback runs first, then the torques are computed and added with
/// btMultiBody::addJointTorque) and as the internal POST-tick callback (the user's previous
/// post-tick callback runs first, then the controller takes its torques back out of Bullet's
/// joint-torque accumulator and reads the step's manifolds and object pose). Taking them back
/// out matters: Bullet 3.24 clears multibody joint torques once per stepSimulation() call, after
/// all of its internal sub-steps, so with stepSimulation(1/60, 20, 1e-3) the commands of 16
/// sub-steps would otherwise pile up (sub-step k applying the sum of k commands). Both previous
/// callbacks are chained, and the world user info is never changed: the controller finds itself
/// through a process-wide table keyed by the world (Bullet's single world user info is shared
/// by the two callbacks, so replacing it would break a user post-tick callback that reads it).
/// Disable() puts the previous callbacks back. While enabled, do not replace the world's tick
/// callbacks (Disable() then leaves the replacement in place and says so in metrics().message).
///
/// No exception leaves a Bullet callback (both are noexcept): an error inside the controller, or
/// thrown by a chained user callback, is caught, recorded in metrics() (state kFaulted, message
/// naming the stage), and from then on no torques are applied and nothing is measured.
///
/// One enabled controller per world. Borrows the attachment, which must outlive it.
class GraspController {
 public:
  explicit GraspController(GraspAttachment& attachment,
                           const ControllerOptions& options = ControllerOptions());
  ~GraspController();  ///< Disable()
  GraspController(const GraspController&) = delete;
  GraspController& operator=(const GraspController&) = delete;

  /// Holds the hands at their current configuration q0, solves at the current state, and
  /// installs the callbacks. Metrics restart.
  EnableResult Enable();
  /// Restores the world's previous tick callbacks. Idempotent. Metrics are kept.
  void Disable();
  bool enabled() const { return metrics_.state != ControllerState::kDisabled; }
  /// Running or dropped: the torques are being applied.
  bool applying() const {
    return metrics_.state == ControllerState::kRunning ||
           metrics_.state == ControllerState::kDropped;
  }

  const GraspMetrics& metrics() const { return metrics_; }
  /// Restarts the drift reference at the object's current pose and the settle clock, and zeroes
  /// the step, friction, contact-loss and saturation counters (the plan and solve counts stay).
  void ResetMetrics();
  const ControllerOptions& options() const { return options_; }

 private:
  struct Impl;
  static void PreTick(btDynamicsWorld* world, btScalar dt) noexcept;
  static void PostTick(btDynamicsWorld* world, btScalar dt) noexcept;
  void Control(double dt);
  void Measure(double dt);
  bool Replan(const WorldProblem& now, const std::string& reason);
  std::string ResolveReason(const WorldProblem& now) const;
  void Fault(const char* stage, const char* what) noexcept;
  void CheckDropped();
  std::string StepWarning(double dt) const;
  void RemoveAppliedTorques() noexcept;

  GraspAttachment* attachment_;
  ControllerOptions options_;
  GraspMetrics metrics_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bigrasp::plugin
