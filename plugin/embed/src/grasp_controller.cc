#include "bigrasp/plugin/grasp_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "attached_hand.h"
#include "bigrasp/gfo/internal/fail.h"
#include "bigrasp/physics/hold_tracking.h"
#include "bigrasp/physics/internal/bullet_eigen_conversions.h"
#include "bigrasp/physics/joint_controller.h"
#include "bigrasp/plugin/internal/tick_callbacks.h"

namespace bigrasp::plugin {
namespace {

using bigrasp::internal::Fail;
using internal::InternalPostTickCallback;
using internal::InternalPreTickCallback;
using physics::internal::ToEigen;

// The controllers enabled in this process, by world: Bullet hands a tick callback only the world
// pointer, and the world user info belongs to the user (see grasp_controller.h).
struct Registration {
  GraspController* controller = nullptr;
  btInternalTickCallback previous_pre = nullptr;
  btInternalTickCallback previous_post = nullptr;
};
std::mutex& RegistryMutex() {
  static std::mutex mutex;
  return mutex;
}
std::map<const btDynamicsWorld*, Registration>& Registry() {
  static std::map<const btDynamicsWorld*, Registration> registry;
  return registry;
}
bool Lookup(const btDynamicsWorld* world, Registration* out) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  const auto it = Registry().find(world);
  if (it == Registry().end()) return false;
  *out = it->second;
  return true;
}

Eigen::VectorXd JointPositions(const btMultiBody& body) {
  Eigen::VectorXd q(body.getNumDofs());
  for (int i = 0; i < body.getNumLinks(); ++i) {
    if (body.getLink(i).m_dofCount == 1) q[body.getLink(i).m_dofOffset] = body.getJointPos(i);
  }
  return q;
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

bool ControllerOptions::IsValid(std::string* why) const {
  if (gains && !(std::isfinite(gains->kp) && gains->kp >= 0.0 && std::isfinite(gains->kd) &&
                 gains->kd >= 0.0)) {
    return Fail(why, "gains: kp and kd must be finite and >= 0");
  }
  if (gains && mode == physics::ControlMode::kTorque && gains->kp != 0.0) {
    return Fail(why, "gains.kp: torque mode has no stiffness (kp must be 0)");
  }
  std::string sub;
  if (!solve.IsValid(&sub)) return Fail(why, "solve." + sub);
  const std::pair<const char*, double> nonneg[] = {
      {"resolve_force_change_N", resolve_force_change_N},
      {"resolve_moment_change_Nm", resolve_moment_change_Nm},
      {"resolve_contact_move_m", resolve_contact_move_m},
      {"resolve_normal_change_rad", resolve_normal_change_rad},
      {"contact_distance_tolerance_m", contact_distance_tolerance_m},
      {"friction_violation_tolerance", friction_violation_tolerance},
      {"settle_s", settle_s}};
  for (const auto& [name, value] : nonneg) {
    if (!(std::isfinite(value) && value >= 0.0)) {
      return Fail(why, std::string(name) + ": must be finite and >= 0");
    }
  }

  if (!planning.IsValid(&sub)) return Fail(why, "planning." + sub);
  if (!drop_thresholds.IsValid(&sub)) return Fail(why, "drop_thresholds." + sub);
  if (time_step_s && !(std::isfinite(*time_step_s) && *time_step_s > 0.0))
    return Fail(why, "time_step_s: must be finite and > 0 s");
  if (min_steps_between_solves < 1) return Fail(why, "min_steps_between_solves: must be >= 1");
  if (contact_lost_steps < 1) return Fail(why, "contact_lost_steps: must be >= 1");
  return true;
}

const char* ToString(ControllerState state) {
  switch (state) {
    case ControllerState::kDisabled:
      return "disabled";
    case ControllerState::kRunning:
      return "running";
    case ControllerState::kFaulted:
      return "faulted";
    case ControllerState::kDropped:
      return "dropped";
  }
  return "?";
}

const char* ToString(EnableResult::Status status) {
  switch (status) {
    case EnableResult::Status::kOk:
      return "ok";
    case EnableResult::Status::kInvalidOptions:
      return "invalid_options";
    case EnableResult::Status::kNotReady:
      return "not_ready";
    case EnableResult::Status::kNoPlan:
      return "no_plan";
    case EnableResult::Status::kWorldBusy:
      return "world_busy";
    case EnableResult::Status::kAlreadyEnabled:
      return "already_enabled";
  }
  return "?";
}

struct GraspController::Impl {
  btMultiBodyDynamicsWorld* world = nullptr;
  physics::JointGains gains;
  std::vector<Eigen::VectorXd> q0;                      // per hand
  Eigen::Vector3d g_hands_W = Eigen::Vector3d::Zero();  // gravity the hand controllers compensate
  WorldProblem planned;                 // the problem of metrics_.plan (at Enable: the first one)
  std::vector<Eigen::VectorXd> tau_ff;  // per hand, the feedforward being applied
  int steps_since_solve = 0;
  // Metrics bookkeeping.
  physics::PoseDrift drift{Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()};  // of the CoM
  double elapsed_s = 0.0;  // since Enable / ResetMetrics
  // Reads each step's manifolds for metrics_.contacts (one tracked link each, same order); null
  // when the object has no collision object.
  std::unique_ptr<physics::ContactMeasurement> meter;
  std::vector<std::vector<int>> contact_index;    // [hand][fingertip] -> metrics_.contacts
  std::vector<physics::ContactLossTracker> loss;  // per metrics_.contacts
};

GraspController::GraspController(GraspAttachment& attachment, const ControllerOptions& options)
    : attachment_(&attachment), options_(options), impl_(std::make_unique<Impl>()) {}

GraspController::~GraspController() { Disable(); }

void GraspController::ResetMetrics() {
  const GraspAttachment& a = *attachment_;
  const Eigen::Isometry3d X_WO = a.X_WO();
  impl_->drift = physics::PoseDrift(X_WO * a.object_model().p_OCom(), X_WO.linear());
  impl_->elapsed_s = 0.0;
  metrics_.steps = 0;
  metrics_.time_s = 0.0;
  metrics_.translation_mm = metrics_.max_translation_mm = 0.0;
  metrics_.rotation_deg = metrics_.max_rotation_deg = 0.0;
  metrics_.max_friction_utilization = 0.0;
  metrics_.friction_violation_steps = 0;
  metrics_.contacts_lost = 0;
  metrics_.saturation_steps = 0;
  if (metrics_.state == ControllerState::kDropped) metrics_.state = ControllerState::kRunning;
  metrics_.dropped_at_s = 0.0;
  metrics_.drop_reason.clear();
  for (ContactMetrics& c : metrics_.contacts) {
    c.present = false;
    c.lost = false;
    c.utilization = c.max_utilization = 0.0;
    c.measured_force_W.setZero();
  }
  impl_->loss.assign(metrics_.contacts.size(),
                     physics::ContactLossTracker(options_.contact_lost_steps));
}

EnableResult GraspController::Enable() {
  EnableResult r;
  auto fail = [&r](EnableResult::Status status, const std::string& message) {
    r.status = status;
    r.message = message;
    return r;
  };
  if (enabled()) return fail(EnableResult::Status::kAlreadyEnabled, "already enabled");
  std::string why;
  if (!options_.IsValid(&why)) {
    return fail(EnableResult::Status::kInvalidOptions, "ControllerOptions." + why);
  }
  btMultiBodyDynamicsWorld& world = attachment_->world();
  {
    std::lock_guard<std::mutex> lock(RegistryMutex());
    if (Registry().count(&world) != 0) {
      return fail(EnableResult::Status::kWorldBusy,
                  "another GraspController is enabled on this world");
    }
  }
  const WorldProblem now = attachment_->CurrentProblem();
  if (!now.ok()) return fail(EnableResult::Status::kNotReady, now.message);

  Impl& impl = *impl_;
  impl = Impl();
  impl.world = &world;
  physics::ValidatorOptions defaults;
  defaults.mode = options_.mode;
  impl.gains = options_.gains ? *options_.gains : defaults.gains();
  impl.g_hands_W = ToEigen(world.getGravity());
  metrics_ = GraspMetrics();
  std::vector<std::pair<const btMultiBody*, int>> tracked_links;
  for (int h = 0; h < attachment_->num_hands(); ++h) {
    AttachedHand& hand = attachment_->hand(h);
    impl.q0.push_back(JointPositions(hand.body()));
    hand.StartControl(world, impl.q0.back(), impl.gains, impl.g_hands_W, options_.impedance_law);
    impl.contact_index.emplace_back();
    const HandDescription& d = hand.description();
    for (int t = 0; t < static_cast<int>(d.fingertips.size()); ++t) {
      ContactMetrics c;
      c.hand = d.name;
      c.finger = d.fingertips[t].finger;
      impl.contact_index.back().push_back(static_cast<int>(metrics_.contacts.size()));
      tracked_links.emplace_back(&hand.body(), d.fingertips[t].link);
      metrics_.contacts.push_back(c);
    }
  }
  if (const btCollisionObject* object = attachment_->object_collision_object()) {
    physics::ContactMeasurementOptions meter_options;
    meter_options.contact_distance_tolerance_m = options_.contact_distance_tolerance_m;
    impl.meter =
        std::make_unique<physics::ContactMeasurement>(*object, tracked_links, meter_options);
  }
  impl.loss.assign(metrics_.contacts.size(),
                   physics::ContactLossTracker(options_.contact_lost_steps));
  for (const Eigen::VectorXd& q0 : impl.q0) impl.tau_ff.push_back(Eigen::VectorXd::Zero(q0.size()));
  impl.planned = now;  // mu and contacts for the measurement, also when the first solve fails

  if (!Replan(now, "enable") && options_.mode != physics::ControlMode::kPdOnly) {
    for (int h = 0; h < attachment_->num_hands(); ++h) attachment_->hand(h).StopControl();
    const std::string message = metrics_.message;
    metrics_ = GraspMetrics();
    return fail(EnableResult::Status::kNoPlan, message);
  }
  ResetMetrics();

  // Install: chain the user's callbacks, keep the world user info as it is.
  Registration reg;
  reg.controller = this;
  reg.previous_pre = InternalPreTickCallback(world);
  reg.previous_post = InternalPostTickCallback(world);
  {
    std::lock_guard<std::mutex> lock(RegistryMutex());
    Registry()[&world] = reg;
  }
  void* user_info = world.getWorldUserInfo();
  world.setInternalTickCallback(&GraspController::PreTick, user_info, true);
  world.setInternalTickCallback(&GraspController::PostTick, user_info, false);
  attachment_->set_controller_active(true);
  metrics_.state = ControllerState::kRunning;
  metrics_.largest_stable_step_s = std::numeric_limits<double>::infinity();
  for (int h = 0; h < attachment_->num_hands(); ++h) {
    metrics_.largest_stable_step_s =
        std::min(metrics_.largest_stable_step_s,
                 physics::LargestStableStep(attachment_->hand(h).body(), impl.gains,
                                            options_.impedance_law));
  }
  const std::string step =
      StepWarning(options_.time_step_s.value_or(world.getSolverInfo().m_timeStep));
  if (!step.empty()) r.warnings.push_back(step);
  const int solver_mode = world.getSolverInfo().m_solverMode;
  if ((solver_mode & SOLVER_USE_2_FRICTION_DIRECTIONS) == 0) {
    r.warnings.push_back(
        "the world's solver makes one friction row per multibody contact "
        "(SOLVER_USE_2_FRICTION_DIRECTIONS unset): the orthogonal tangent is frictionless");
  } else if ((solver_mode & SOLVER_DISABLE_IMPLICIT_CONE_FRICTION) != 0) {
    r.warnings.push_back(
        "the world's solver clamps the two friction rows separately "
        "(SOLVER_DISABLE_IMPLICIT_CONE_FRICTION): a pyramid, not the planned cone");
  }
  return r;
}

void GraspController::Disable() {
  if (!enabled()) return;
  btMultiBodyDynamicsWorld& world = *impl_->world;
  Registration reg;
  const bool registered = Lookup(&world, &reg);
  void* user_info = world.getWorldUserInfo();
  std::string note;
  if (registered) {
    if (InternalPreTickCallback(world) == &GraspController::PreTick) {
      world.setInternalTickCallback(reg.previous_pre, user_info, true);
    } else {
      note += "the world's pre-tick callback was replaced while enabled and is left as it is; ";
    }
    if (InternalPostTickCallback(world) == &GraspController::PostTick) {
      world.setInternalTickCallback(reg.previous_post, user_info, false);
    } else {
      note += "the world's post-tick callback was replaced while enabled and is left as it is; ";
    }
    std::lock_guard<std::mutex> lock(RegistryMutex());
    Registry().erase(&world);
  }
  RemoveAppliedTorques();  // only non-empty when disabled between a pre- and a post-tick
  for (int h = 0; h < attachment_->num_hands(); ++h) attachment_->hand(h).StopControl();
  attachment_->set_controller_active(false);
  metrics_.state = ControllerState::kDisabled;
  if (!note.empty()) {
    note.resize(note.size() - 2);
    metrics_.message = note;
  }
}

std::string GraspController::StepWarning(double dt) const {
  if (!(dt > metrics_.largest_stable_step_s)) return "";
  char text[256];
  std::snprintf(text, sizeof(text),
                "the world's step %.4g s is longer than the largest step at which the %s joint "
                "impedance is stable on these hands (%.4g s): use substeps of at most that, or "
                "the implicit law",
                dt, physics::ToString(options_.impedance_law), metrics_.largest_stable_step_s);
  return text;
}

void GraspController::Fault(const char* stage, const char* what) noexcept {
  metrics_.state = ControllerState::kFaulted;
  // No torque after a fault: the explicit ones stop with the state, the implicit rows go here.
  for (int h = 0; h < attachment_->num_hands(); ++h) {
    try {
      attachment_->hand(h).StopControl();
    } catch (...) {
      // hand(h) is in range by the loop; removing a constraint from a world does not throw.
    }
  }
  try {
    metrics_.message = std::string("controller stopped in ") + stage + ": " + what;
  } catch (...) {
    metrics_.message.clear();  // out of memory: the state still says faulted
  }
}

void GraspController::RemoveAppliedTorques() noexcept {
  for (int h = 0; h < attachment_->num_hands(); ++h) {
    try {
      attachment_->hand(h).RemoveAppliedTorques();
    } catch (...) {
      // hand(h) is in range by the loop; RemoveAppliedTorques does not allocate.
    }
  }
}

bool GraspController::Replan(const WorldProblem& now, const std::string& reason) {
  Impl& impl = *impl_;
  gfo::SolveOptions solve = options_.solve;
  solve.warm_start = nullptr;
  if (options_.warm_start && metrics_.plan &&
      metrics_.plan->contacts.size() == now.problem.contacts.size()) {
    solve.warm_start = &*metrics_.plan;
  }
  // The plan carries the robust-planning constraints; its mu, like `now`'s (and so
  // impl.planned's, which the measurement reads), is the world's.
  gfo::GraspProblem problem = now.problem;
  options_.planning.ApplyTo(&problem);
  gfo::GraspSolution solution = gfo::Solve(problem, solve);
  ++metrics_.solves;
  impl.steps_since_solve = 0;
  metrics_.last_solve_reason = reason;
  if (solution.status != gfo::SolveStatus::kOptimal) {
    ++metrics_.failed_solves;
    metrics_.message = std::string("solve (") + reason + ") " + gfo::ToString(solution.status) +
                       (solution.reason != gfo::InfeasibleReason::kNone
                            ? std::string(" (") + gfo::ToString(solution.reason) + ")"
                            : std::string()) +
                       (metrics_.plan ? ": the previous plan is kept" : ": no plan") +
                       (solution.message.empty() ? "" : "; " + solution.message);
    return false;
  }
  std::vector<int> num_dofs;
  for (int h = 0; h < attachment_->num_hands(); ++h)
    num_dofs.push_back(attachment_->hand(h).num_dofs());
  std::vector<Eigen::VectorXd> tau_ff = physics::ContactFeedforward(
      num_dofs,
      options_.mode != physics::ControlMode::kPdOnly ? now.sources : std::vector<ContactSource>(),
      solution);
  for (int h = 0; h < attachment_->num_hands(); ++h) attachment_->hand(h).SetFeedforward(tau_ff[h]);
  impl.tau_ff = std::move(tau_ff);
  for (ContactMetrics& c : metrics_.contacts) {
    c.planned = false;
    c.planned_force_W.setZero();
  }
  for (size_t i = 0; i < now.sources.size(); ++i) {
    ContactMetrics& c =
        metrics_.contacts[impl.contact_index[now.sources[i].hand][now.sources[i].fingertip]];
    c.planned = true;
    c.planned_force_W = solution.contacts[i].f_W;
  }
  metrics_.planned_contacts = static_cast<int>(now.sources.size());
  metrics_.planning_mu = problem.planning_mu();
  metrics_.planned_problem = std::move(problem);
  metrics_.plan = std::move(solution);
  impl.planned = now;
  return true;
}

// Which trigger, if any, asks for a new plan: "" when none.
std::string GraspController::ResolveReason(const WorldProblem& now) const {
  const WorldProblem& planned = impl_->planned;
  if (!metrics_.plan) return "no plan";
  const gfo::Vector6d dw = now.problem.w_e - planned.problem.w_e;
  if (dw.head<3>().norm() > options_.resolve_force_change_N ||
      dw.tail<3>().norm() > options_.resolve_moment_change_Nm) {
    return "load";
  }
  bool same_set = now.sources.size() == planned.sources.size();
  for (size_t i = 0; same_set && i < now.sources.size(); ++i) {
    same_set = now.sources[i].hand == planned.sources[i].hand &&
               now.sources[i].fingertip == planned.sources[i].fingertip;
  }
  if (!same_set) return options_.resolve_on_contact_change ? "contact set" : "";
  for (size_t i = 0; i < now.sources.size(); ++i) {
    const gfo::Contact& a = now.problem.contacts[i];
    const gfo::Contact& b = planned.problem.contacts[i];
    if ((a.p_WC - b.p_WC).norm() > options_.resolve_contact_move_m ||
        AngleBetween(a.nhat_W, b.nhat_W) > options_.resolve_normal_change_rad) {
      return "contact moved";
    }
  }
  return "";
}

void GraspController::Control(double dt) {
  if (!applying()) return;
  Impl& impl = *impl_;
  ++impl.steps_since_solve;
  // Gravity compensation follows a change of the world's gravity.
  const Eigen::Vector3d g_W = ToEigen(impl.world->getGravity());
  if (g_W != impl.g_hands_W) {
    impl.g_hands_W = g_W;
    for (int h = 0; h < attachment_->num_hands(); ++h) {
      AttachedHand& hand = attachment_->hand(h);
      hand.StartControl(*impl.world, impl.q0[h], impl.gains, g_W, options_.impedance_law);
    }
    for (int h = 0; h < attachment_->num_hands(); ++h) {
      attachment_->hand(h).SetFeedforward(impl.tau_ff[h]);
    }
  }
  if (impl.steps_since_solve >= options_.min_steps_between_solves) {
    const WorldProblem now = attachment_->CurrentProblem();
    if (now.ok()) {
      const std::string reason = ResolveReason(now);
      if (!reason.empty()) Replan(now, reason);
    } else if (now.status == ProblemStatus::kNoContacts && options_.resolve_on_contact_change) {
      metrics_.message = "no fingertip touches the object; the last plan is kept";
    }
  }
  for (int h = 0; h < attachment_->num_hands(); ++h) attachment_->hand(h).ApplyTorques(dt);
}

void GraspController::Measure(double dt) {
  if (!applying()) return;
  Impl& impl = *impl_;
  if (metrics_.step_warning.empty()) metrics_.step_warning = StepWarning(dt);
  int saturated = 0;
  for (int h = 0; h < attachment_->num_hands(); ++h) {
    if (attachment_->hand(h).controlling()) saturated += attachment_->hand(h).SaturatedJoints();
  }
  if (saturated > 0) ++metrics_.saturation_steps;
  ++metrics_.steps;
  metrics_.time_s += dt;
  impl.elapsed_s += dt;

  const GraspAttachment& a = *attachment_;
  const Eigen::Isometry3d X_WO = a.X_WO();
  metrics_.translation_mm = impl.drift.TranslationMm(X_WO * a.object_model().p_OCom());
  metrics_.rotation_deg = impl.drift.RotationDeg(X_WO.linear());
  metrics_.max_translation_mm = std::max(metrics_.max_translation_mm, metrics_.translation_mm);
  metrics_.max_rotation_deg = std::max(metrics_.max_rotation_deg, metrics_.rotation_deg);

  // Contacts, from Bullet's manifolds of this step (physics::ContactMeasurement).
  for (ContactMetrics& c : metrics_.contacts) {
    c.present = false;
    c.utilization = 0.0;
    c.measured_force_W.setZero();
  }
  if (impl.meter) {
    const physics::StepContacts step =
        impl.meter->Measure(*impl.world->getDispatcher(), impl.planned.problem.mu, dt);
    for (size_t i = 0; i < metrics_.contacts.size(); ++i) {
      ContactMetrics& c = metrics_.contacts[i];
      c.present = step.contacts[i].present;
      c.utilization = step.contacts[i].utilization;
      c.measured_force_W = step.contacts[i].force_W;
    }
  }
  CheckDropped();  // drift counts from the start; contact loss only after settling
  if (impl.elapsed_s <= options_.settle_s) return;
  bool violation = false;
  int lost = 0;
  for (size_t i = 0; i < metrics_.contacts.size(); ++i) {
    ContactMetrics& c = metrics_.contacts[i];
    if (c.planned) {
      c.max_utilization = std::max(c.max_utilization, c.utilization);
      metrics_.max_friction_utilization =
          std::max(metrics_.max_friction_utilization, c.utilization);
      violation = violation || c.utilization > 1.0 + options_.friction_violation_tolerance;
      c.lost = impl.loss[i].Update(c.present);
    }
    if (c.lost) ++lost;
  }
  if (violation) ++metrics_.friction_violation_steps;
  metrics_.contacts_lost = lost;
  CheckDropped();
}

void GraspController::CheckDropped() {
  if (metrics_.state != ControllerState::kRunning) return;
  const physics::HoldThresholds& t = options_.drop_thresholds;
  char reason[160] = "";
  if (metrics_.translation_mm > t.max_translation_mm) {
    std::snprintf(reason, sizeof(reason), "translation %.3g mm > %.3g mm", metrics_.translation_mm,
                  t.max_translation_mm);
  } else if (metrics_.rotation_deg > t.max_rotation_deg) {
    std::snprintf(reason, sizeof(reason), "rotation %.3g deg > %.3g deg", metrics_.rotation_deg,
                  t.max_rotation_deg);
  } else if (!t.allow_contact_loss) {
    for (const ContactMetrics& c : metrics_.contacts) {
      if (!c.lost) continue;
      std::snprintf(reason, sizeof(reason), "contact %s/%s lost", c.hand.c_str(), c.finger.c_str());
      break;
    }
  }
  if (reason[0] == '\0') return;
  metrics_.state = ControllerState::kDropped;
  metrics_.dropped_at_s = impl_->elapsed_s;
  metrics_.drop_reason = reason;
  if (options_.on_drop) options_.on_drop(metrics_);
}

// Bullet calls these from inside stepSimulation(); nothing may propagate through it. Everything,
// the registry lookup and the user's chained callback included, is inside the try, and Fault()
// itself cannot throw.
void GraspController::PreTick(btDynamicsWorld* world, btScalar dt) noexcept {
  GraspController* controller = nullptr;
  const char* stage = "pre-tick";
  try {
    Registration reg;
    if (!Lookup(world, &reg)) return;
    controller = reg.controller;
    // The user's callback first: it may change the load this step must balance.
    stage = "the chained user pre-tick callback";
    if (reg.previous_pre != nullptr) reg.previous_pre(world, dt);
    stage = "pre-tick";
    controller->Control(dt);
  } catch (const std::exception& e) {
    if (controller != nullptr) controller->Fault(stage, e.what());
  } catch (...) {
    if (controller != nullptr) controller->Fault(stage, "unknown exception");
  }
}

void GraspController::PostTick(btDynamicsWorld* world, btScalar dt) noexcept {
  GraspController* controller = nullptr;
  const char* stage = "post-tick";
  try {
    Registration reg;
    if (!Lookup(world, &reg)) return;
    controller = reg.controller;
    stage = "the chained user post-tick callback";
    if (reg.previous_post != nullptr) reg.previous_post(world, dt);
    stage = "post-tick";
    // This step's commands out of Bullet's accumulator before anything else (also when faulted:
    // a fault in Control() may follow commands already added for some hands).
    controller->RemoveAppliedTorques();
    controller->Measure(dt);
  } catch (const std::exception& e) {
    if (controller != nullptr) controller->Fault(stage, e.what());
  } catch (...) {
    if (controller != nullptr) controller->Fault(stage, "unknown exception");
  }
  if (controller != nullptr) controller->RemoveAppliedTorques();
}

}  // namespace bigrasp::plugin
