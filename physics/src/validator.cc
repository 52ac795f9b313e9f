#include "bigrasp/physics/validator.h"

#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "bigrasp/gfo/internal/fail.h"
#include "bigrasp/gfo/internal/math_constants.h"
#include "bigrasp/gfo/internal/parse_by_name.h"
#include "bigrasp/physics/articulated_body.h"
#include "bigrasp/physics/contact_measurement.h"
#include "bigrasp/physics/grasp_stiffness.h"
#include "bigrasp/physics/hold_tracking.h"
#include "bigrasp/physics/internal/bullet_eigen_conversions.h"
#include "bigrasp/physics/joint_controller.h"
#include "bigrasp/physics/object_model.h"
#include "bigrasp/physics/simulation_world.h"

namespace bigrasp::physics {
namespace {

using bigrasp::internal::Fail;
using bigrasp::internal::kPi;
using internal::ToBullet;
using internal::ToEigen;

std::string Format(const char* fmt, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), fmt, a, b);
  return buf;
}

bool SameDouble(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

template <typename Derived>
bool SameMatrix(const Eigen::MatrixBase<Derived>& a, const Eigen::MatrixBase<Derived>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!SameDouble(a.derived().data()[i], b.derived().data()[i])) return false;
  return true;
}

/// Restores what a run changed on the borrowed bodies and takes everything out of the world,
/// also when the run throws.
class RunGuard {
 public:
  explicit RunGuard(btMultiBodyDynamicsWorld& world) : world_(world) {}
  ~RunGuard() {
    if (object_ != nullptr) world_.removeRigidBody(object_);
    for (Hand& hand : hands_) {
      hand.body->RemoveFromWorld();
      for (auto& [collider, friction] : hand.frictions) collider->setFriction(friction);
      // Bullet's step renormalises even a fixed base's quaternion (a last-bit change); the
      // next hold in this scene must start where this one did.
      hand.body->multibody().setBasePos(hand.p_WB);
      hand.body->multibody().setWorldToBaseRot(hand.q_BW);
      hand.body->SetJointPositions(hand.body->GetJointPositions());
    }
  }
  RunGuard(const RunGuard&) = delete;
  RunGuard& operator=(const RunGuard&) = delete;

  /// Sets every collider of the hand to friction mu (the object has friction 1, and Bullet
  /// multiplies the two: the fingertip-object coefficient is exactly mu) and adds the hand.
  void AddHand(ArticulatedBody& body, double mu) {
    std::vector<std::pair<btMultiBodyLinkCollider*, double>> frictions;
    for (int link = -1; link < body.num_links(); ++link) {
      btMultiBodyLinkCollider* collider = body.Collider(link);
      if (collider == nullptr) continue;
      frictions.emplace_back(collider, collider->getFriction());
      collider->setFriction(mu);
      collider->setRollingFriction(0.0);
      collider->setSpinningFriction(0.0);
    }
    hands_.push_back({&body, std::move(frictions), body.multibody().getBasePos(),
                      body.multibody().getWorldToBaseRot()});
    body.AddToWorld(world_);
  }
  void AddObject(btRigidBody* object) {
    world_.addRigidBody(object);
    object_ = object;
  }

 private:
  btMultiBodyDynamicsWorld& world_;
  struct Hand {
    ArticulatedBody* body;
    std::vector<std::pair<btMultiBodyLinkCollider*, double>> frictions;  // the colliders' own
    // The base pose before the run, as Bullet stores it (a btTransform would round it).
    btVector3 p_WB;
    btQuaternion q_BW;
  };
  btRigidBody* object_ = nullptr;
  std::vector<Hand> hands_;
};

/// Per-contact accumulators of one run.
struct ContactTrack {
  ContactLossTracker loss;
  bool have_reference = false;
  Eigen::Vector3d p_B_reference = Eigen::Vector3d::Zero();  // contact point in the body frame
  Eigen::Vector3d force_sum_W = Eigen::Vector3d::Zero();
  int force_samples = 0;
};

void Judge(const HoldThresholds& t, HoldReport* r) {
  r->reasons.clear();
  if (!r->simulated) {
    r->reasons.push_back("not simulated: no joint torques to apply");
  } else {
    if (!(r->translation_mm.max <= t.max_translation_mm)) {
      r->reasons.push_back(
          Format("translation %.3g mm > %.3g mm", r->translation_mm.max, t.max_translation_mm));
    }
    if (!(r->rotation_deg.max <= t.max_rotation_deg)) {
      r->reasons.push_back(
          Format("rotation %.3g deg > %.3g deg", r->rotation_deg.max, t.max_rotation_deg));
    }
    if (!t.allow_contact_loss && r->contacts_lost > 0) {
      std::string lost;
      for (const ContactHoldMetrics& c : r->contacts)
        if (c.lost) lost += (lost.empty() ? "" : ", ") + c.hand + "/" + c.finger;
      r->reasons.push_back(std::to_string(r->contacts_lost) + " contact(s) lost (" + lost + ")");
    }
    if (!t.allow_friction_violation && r->friction.violation_steps > 0) {
      r->reasons.push_back(std::to_string(r->friction.violation_steps) +
                           " step(s) with a contact force outside its friction cone");
    }
  }
  r->verdict = r->reasons.empty() ? Verdict::kPass : Verdict::kFail;
}

}  // namespace

const char* ToString(ControlMode mode) {
  switch (mode) {
    case ControlMode::kTorque:
      return "torque";
    case ControlMode::kImpedance:
      return "impedance";
    case ControlMode::kPdOnly:
      return "pd_only";
  }
  return "?";
}

bool ParseControlMode(const std::string& s, ControlMode* mode) {
  return bigrasp::internal::ParseByName(
      s, {ControlMode::kTorque, ControlMode::kImpedance, ControlMode::kPdOnly}, mode);
}

const char* ToString(Verdict verdict) { return verdict == Verdict::kPass ? "pass" : "fail"; }

bool HoldThresholds::IsValid(std::string* why) const {
  if (!(max_translation_mm >= 0.0)) return Fail(why, "max_translation_mm: must be >= 0");
  if (!(max_rotation_deg >= 0.0)) return Fail(why, "max_rotation_deg: must be >= 0");
  return true;
}

namespace {

// The gains of `mode` in `options`, const or not.
template <typename Options>
auto& GainsOfMode(Options& options, ControlMode mode) {
  switch (mode) {
    case ControlMode::kTorque:
      return options.torque_gains;
    case ControlMode::kPdOnly:
      return options.pd_only_gains;
    case ControlMode::kImpedance:
      break;
  }
  return options.impedance_gains;
}

}  // namespace

JointGains& ValidatorOptions::GainsOf(ControlMode of) { return GainsOfMode(*this, of); }

const JointGains& ValidatorOptions::gains() const { return GainsOfMode(*this, mode); }

bool ValidatorOptions::IsValid(std::string* why) const {
  const std::pair<const char*, const JointGains*> all_gains[] = {
      {"torque_gains", &torque_gains},
      {"impedance_gains", &impedance_gains},
      {"pd_only_gains", &pd_only_gains}};
  for (const auto& [name, g] : all_gains) {
    if (!(std::isfinite(g->kp) && g->kp >= 0.0))
      return Fail(why, std::string(name) + ".kp: must be finite and >= 0");
    if (!(std::isfinite(g->kd) && g->kd >= 0.0))
      return Fail(why, std::string(name) + ".kd: must be finite and >= 0");
  }
  if (torque_gains.kp != 0.0) return Fail(why, "torque_gains.kp: torque mode has no stiffness");
  if (!(time_step_s > 0.0 && time_step_s <= kMaxTimeStepSeconds))
    return Fail(why, "time_step_s: must be in (0, 0.01] s");
  if (solver_iterations < 1 || solver_iterations > kMaxSolverIterations)
    return Fail(why,
                "solver_iterations: must be in [1, " + std::to_string(kMaxSolverIterations) + "]");
  if (!(solver_residual_threshold >= 0.0 &&
        solver_residual_threshold <= kMaxSolverResidualThreshold))
    return Fail(why, "solver_residual_threshold: must be in [0, 1e-4] (m/s)^2");
  if (!(contact_erp_per_s > 0.0 && contact_erp_per_s * time_step_s <= 1.0)) {
    std::ostringstream text;
    text << "contact_erp_per_s: must be in (0, 1 / time_step_s] 1/s (" << contact_erp_per_s
         << " 1/s at a " << time_step_s
         << " s step corrects more than the whole penetration in one step; the longest step at "
         << contact_erp_per_s << " 1/s is " << 1.0 / contact_erp_per_s << " s)";
    return Fail(why, text.str());
  }
  if (!(start_s >= 0.0 && start_s <= kMaxPhaseSeconds))
    return Fail(why, "start_s: must be in [0, 3600] s");
  if (!(start_max_step_s >= 1e-6 && start_max_step_s <= kMaxTimeStepSeconds))
    return Fail(why, "start_max_step_s: must be in [1e-6, 0.01] s");
  if (start_s / start_max_step_s > kMaxStepsPerRun)
    return Fail(why, "start_s: start_s / start_max_step_s exceeds 1e7 steps per run");
  if (!(settle_s >= 0.0 && settle_s <= kMaxPhaseSeconds))
    return Fail(why, "settle_s: must be in [0, 3600] s");
  if (!(hold_s >= time_step_s && hold_s <= kMaxPhaseSeconds))
    return Fail(why, "hold_s: must be in [time_step_s, 3600] s");
  if ((settle_s + hold_s) / time_step_s > kMaxStepsPerRun)
    return Fail(why, "hold_s: (settle_s + hold_s) / time_step_s exceeds 1e7 steps per run");
  if (directions != 1 && directions != 6) return Fail(why, "directions: must be 1 or 6");
  if (!extra_wrench_W.allFinite()) return Fail(why, "extra_wrench: not finite");
  if (ramp_steps < 0 || ramp_steps > kMaxRampSteps)
    return Fail(why, "ramp_steps: must be in [0, " + std::to_string(kMaxRampSteps) + "]");
  if (!(ramp_increment_kg > 0.0 && std::isfinite(ramp_increment_kg)))
    return Fail(why, "ramp_increment_kg: must be > 0");
  if (!(contact_distance_tolerance_m >= 0.0 && std::isfinite(contact_distance_tolerance_m)))
    return Fail(why, "contact_distance_tolerance_m: must be >= 0");
  if (contact_lost_steps < 1) return Fail(why, "contact_lost_steps: must be >= 1");
  if (!(friction_violation_tolerance >= 0.0 && std::isfinite(friction_violation_tolerance)))
    return Fail(why, "friction_violation_tolerance: must be finite and >= 0");
  if (!(friction_boundary_tolerance >= 0.0 && friction_boundary_tolerance < 1.0))
    return Fail(why, "friction_boundary_tolerance: must be in [0, 1)");
  if (!(force_error_floor_fraction >= 0.0 && force_error_floor_fraction <= 1.0))
    return Fail(why, "force_error_floor_fraction: must be in [0, 1]");
  if (!(friction_anchor_erp >= 0.0 && friction_anchor_erp <= 1.0))
    return Fail(why, "friction_anchor_erp: must be in [0, 1]");
  if (!(record_rate_hz >= 0.0 && std::isfinite(record_rate_hz)))
    return Fail(why, "record_rate_hz: must be finite and >= 0 (0: no recording)");
  std::string sub;
  if (!planning.IsValid(&sub)) return Fail(why, sub);
  if (!robustness_options.IsValid(&sub)) return Fail(why, "robustness." + sub);
  if (!thresholds.IsValid(&sub)) return Fail(why, "thresholds." + sub);
  if (!stiffness_rule.IsValid(&sub)) return Fail(why, "stiffness_rule." + sub);
  if (!solve.IsValid(&sub)) return Fail(why, "solve." + sub);
  return true;
}

bool HoldScene::IsValid(std::string* why) const {
  if (object == nullptr) return Fail(why, "object: null");
  if (hands.empty()) return Fail(why, "hands: empty");
  for (size_t h = 0; h < hands.size(); ++h) {
    const std::string at = "hands[" + std::to_string(h) + "]";
    const HoldHand& hand = hands[h];
    if (hand.body == nullptr) return Fail(why, at + ".body: null");
    const int n = hand.body->num_dofs();
    if (hand.q0.size() != n) return Fail(why, at + ".q0: needs " + std::to_string(n) + " entries");
    if (!hand.q0.allFinite()) return Fail(why, at + ".q0: not finite");
    if (hand.tau_max.size() != n)
      return Fail(why, at + ".tau_max: needs " + std::to_string(n) + " entries");
    for (int k = 0; k < n; ++k)
      if (!(hand.tau_max[k] > 0.0))
        return Fail(why, at + ".tau_max[" + std::to_string(k) + "]: must be > 0");
  }
  if (!(mu >= 0.0 && std::isfinite(mu))) return Fail(why, "mu: must be finite and >= 0");
  if (mu != problem.mu) return Fail(why, "mu: differs from problem.mu");
  if (!gravity_W.allFinite()) return Fail(why, "gravity_W: not finite");
  std::string sub;
  if (!problem.IsValid(&sub)) return Fail(why, "problem." + sub);
  if (contacts.size() != problem.contacts.size())
    return Fail(why, "contacts: " + std::to_string(contacts.size()) + " records for " +
                         std::to_string(problem.contacts.size()) + " problem contacts");
  for (size_t i = 0; i < contacts.size(); ++i) {
    const std::string at = "contacts[" + std::to_string(i) + "]";
    const HoldContact& c = contacts[i];
    if (c.hand < 0 || c.hand >= static_cast<int>(hands.size()))
      return Fail(why, at + ".hand: no such hand");
    const ArticulatedBody& body = *hands[c.hand].body;
    if (c.link < 0 || c.link >= body.num_links()) return Fail(why, at + ".link: no such link");
    if (static_cast<int>(c.dofs.size()) != problem.contacts[i].num_joints())
      return Fail(why, at + ".dofs: one per Jacobian column");
    for (int dof : c.dofs)
      if (dof < 0 || dof >= body.num_dofs()) return Fail(why, at + ".dofs: out of range");
    if (body.Collider(c.link) == nullptr) return Fail(why, at + ".link: has no collider");
  }
  return true;
}

HoldScene MakeHoldScene(GraspScene& scene, const GraspProblemOptions& problem_options) {
  if (scene.in_world()) {
    throw std::invalid_argument("MakeHoldScene: scene '" + scene.spec().name +
                                "' is in a world; the validator adds it to its own");
  }
  HoldScene hold;
  for (int h = 0; h < scene.num_hands(); ++h) {
    ArticulatedBody& body = scene.hand(h);
    HoldHand hand;
    hand.name = scene.spec().hands[h].name;
    hand.body = &body;
    hand.q0 = body.GetJointPositions();
    hand.tau_max = body.EffortLimits();
    for (Eigen::Index k = 0; k < hand.tau_max.size(); ++k)
      if (!(hand.tau_max[k] > 0.0)) hand.tau_max[k] = std::numeric_limits<double>::infinity();
    hold.hands.push_back(std::move(hand));
  }
  hold.object = &scene.object();
  hold.X_WO = scene.X_WO();
  hold.mu = scene.spec().mu;
  hold.gravity_W = scene.spec().gravity_W;
  hold.problem = ToGraspProblem(scene, problem_options);
  for (const SceneContact& c : scene.contacts()) {
    HoldContact contact;
    contact.hand = c.hand_index;
    contact.link = c.link_index;
    contact.dofs = c.dofs;
    hold.contacts.push_back(std::move(contact));
  }
  return hold;
}

gfo::Vector6d HoldLoad::Wrench() const {
  gfo::Vector6d w = extra_wrench_W;
  w.head<3>() += mass_kg * object_gravity_W;
  return w;
}

bool RobustnessOptions::IsValid(std::string* why) const {
  if (!(friction_scale > 0.0 && friction_scale <= 1.0))
    return Fail(why, "friction_scale: must be in (0, 1]");
  if (!(mass_scale > 0.0 && std::isfinite(mass_scale)))
    return Fail(why, "mass_scale: must be finite and > 0");
  if (!(pose_offset_m >= 0.0 && pose_offset_m <= 0.01))
    return Fail(why, "pose_offset_m: must be in [0, 0.01] m");
  if (!(pose_offset_deg >= 0.0 && pose_offset_deg <= 10.0))
    return Fail(why, "pose_offset_deg: must be in [0, 10] deg");
  if (pose_trials < 1 || pose_trials > 100) return Fail(why, "pose_trials: must be in [1, 100]");
  if (!(disturbance_fraction >= 0.0 && disturbance_fraction <= 10.0))
    return Fail(why, "disturbance_fraction: must be in [0, 10]");
  return true;
}

bool PlanningOptions::IsValid(std::string* why) const {
  if (!(friction_margin >= 0.0 && friction_margin < 1.0))
    return Fail(why, "friction_margin: must be in [0, 1)");
  if (!(min_normal_force_N >= 0.0 && std::isfinite(min_normal_force_N)))
    return Fail(why, "min_normal_force_n: must be finite and >= 0 (N)");
  return true;
}

void PlanningOptions::ApplyTo(gfo::GraspProblem* problem) const {
  problem->friction_margin = friction_margin;
  problem->min_normal_force_N = min_normal_force_N;
}

gfo::GraspProblem ProblemForLoad(const HoldScene& scene, const HoldLoad& load,
                                 const PlanningOptions& planning) {
  std::string why;
  if (!planning.IsValid(&why)) throw std::invalid_argument("ProblemForLoad: " + why);
  gfo::GraspProblem p = scene.problem;
  p.mu = scene.mu;
  planning.ApplyTo(&p);
  p.p_WRef = scene.X_WO * scene.object->p_OCom();
  p.w_e = load.Wrench();
  return p;
}

namespace {

// The object's start pose: the planned one, moved by the load's pose offset about the CoM.
Eigen::Isometry3d OffsetPose(const HoldScene& scene, const HoldLoad& load) {
  Eigen::Isometry3d X_WO = scene.X_WO;
  if (load.pose_offset_p_W.isZero(0.0) && load.pose_offset_r_W.isZero(0.0)) return X_WO;
  const Eigen::Vector3d p_WCom = scene.X_WO * scene.object->p_OCom();
  const double angle = load.pose_offset_r_W.norm();
  const Eigen::Matrix3d R_delta =
      angle > 0.0 ? Eigen::AngleAxisd(angle, load.pose_offset_r_W / angle).toRotationMatrix()
                  : Eigen::Matrix3d::Identity();
  X_WO.linear() = R_delta * scene.X_WO.linear();
  X_WO.translation() = p_WCom + load.pose_offset_p_W - X_WO.linear() * scene.object->p_OCom();
  return X_WO;
}

// The gains of one hold: the mode's, with the impedance stiffness from the plan's stiffness
// check when the options ask for it.
JointGains HoldGains(const HoldScene& scene, const gfo::GraspSolution& solution, bool have_answer,
                     const ValidatorOptions& options, HoldReport* report) {
  JointGains gains = options.gains();
  if (!have_answer) return gains;
  const StiffnessCheck check = CheckGraspStiffness(scene, solution);
  report->critical_kp = check.critical_kp;
  if (options.mode != ControlMode::kImpedance) return gains;
  const StiffnessRule& rule = options.stiffness_rule;
  if (options.stiffness_from_plan) {
    StiffnessRule from_plan = rule;
    from_plan.nominal_kp = gains.kp;
    gains.kp = from_plan.Kp(check);
  }
  const double force_N = rule.unplanned_load_fraction * check.planned_load_N;
  double deflection_m = 0.0;
  for (int axis = 0; axis < 3; ++axis) {
    deflection_m =
        std::max(deflection_m, check.Deflection(gains.kp, force_N * Eigen::Vector3d::Unit(axis)));
  }
  report->unplanned_deflection_mm = 1e3 * deflection_m;
  return gains;
}

}  // namespace

HoldReport RunHold(const HoldScene& scene, const gfo::GraspSolution& solution, const HoldLoad& load,
                   const ValidatorOptions& options, const ProgressCallback& progress,
                   const WorldObserver& observer) {
  std::string why;
  if (!scene.IsValid(&why)) throw std::invalid_argument("validator scene: " + why);
  if (!options.IsValid(&why)) throw std::invalid_argument("validator options: " + why);
  if (!(load.mass_kg > 0.0) || !load.object_gravity_W.allFinite() ||
      !load.extra_wrench_W.allFinite()) {
    throw std::invalid_argument("validator load '" + load.name + "': bad mass or wrench");
  }
  if (!(load.friction_scale > 0.0 && std::isfinite(load.friction_scale)) ||
      !load.unplanned_wrench_W.allFinite() || !load.pose_offset_p_W.allFinite() ||
      !load.pose_offset_r_W.allFinite()) {
    throw std::invalid_argument("validator load '" + load.name +
                                "': bad friction scale, unplanned wrench or pose offset");
  }
  const auto wall_start = std::chrono::steady_clock::now();
  const int n = static_cast<int>(scene.contacts.size());
  const double dt = options.time_step_s;
  const double mu = scene.mu * load.friction_scale;  // Bullet's; the plan's is scene.mu
  const bool use_feedforward = options.mode != ControlMode::kPdOnly;

  HoldReport r;
  r.load = load.name;
  r.w_e = load.Wrench();
  r.mass_kg = load.mass_kg;
  r.contacts.resize(n);
  const bool have_answer = static_cast<int>(solution.contacts.size()) == n;
  double largest_planned = 0.0;
  for (int i = 0; i < n; ++i) {
    r.contacts[i].hand = scene.problem.contacts[i].hand;
    r.contacts[i].finger = scene.problem.contacts[i].finger;
    if (have_answer) {
      r.contacts[i].planned_force_W = solution.contacts[i].f_W;
      largest_planned = std::max(largest_planned, solution.contacts[i].f_W.norm());
    }
  }
  if (use_feedforward && !have_answer) {
    Judge(options.thresholds, &r);
    return r;
  }
  for (int i = 0; use_feedforward && i < n; ++i) {
    if (solution.contacts[i].tau.size() != static_cast<int>(scene.contacts[i].dofs.size())) {
      throw std::invalid_argument("validator: solution contacts[" + std::to_string(i) +
                                  "].tau has the wrong size");
    }
  }
  const double force_floor = options.force_error_floor_fraction * largest_planned;

  WorldOptions world_options;
  world_options.time_step_s = dt;
  world_options.solver_iterations = options.solver_iterations;
  world_options.least_squares_residual_threshold = options.solver_residual_threshold;
  world_options.contact_erp = options.contact_erp_per_s * dt;
  world_options.gravity_W = scene.gravity_W;
  world_options.friction_model = options.friction_model;
  SimulationWorld sim(world_options);
  btMultiBodyDynamicsWorld& world = sim.world();
  // Without SOLVER_USE_2_FRICTION_DIRECTIONS the multibody solver makes ONE friction row per
  // contact (along btPlaneSpace1 of the normal): the orthogonal direction would be frictionless.
  // With it (and the implicit cone left on) the two rows are clamped jointly to the disc
  // mu f_n, the cone the optimiser plans with.
  world.getSolverInfo().m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
  if (options.friction_model == FrictionModel::kImplicitCone) {
    world.getSolverInfo().m_solverMode &= ~SOLVER_DISABLE_IMPLICIT_CONE_FRICTION;
  } else {
    world.getSolverInfo().m_solverMode |= SOLVER_DISABLE_IMPLICIT_CONE_FRICTION;
  }

  // Declared before the guard, so that the guard takes it out of the world before it is freed.
  std::unique_ptr<btRigidBody> object = scene.object->MakeRigidBody(OffsetPose(scene, load), 1.0);
  if (load.mass_kg != scene.object->mass_kg()) {
    // Same shape, different density: the inertia scales with the mass.
    const double scale = load.mass_kg / scene.object->mass_kg();
    object->setMassProps(load.mass_kg,
                         ToBullet(Eigen::Vector3d(scene.object->principal_moments() * scale)));
    object->updateInertiaTensor();
  }
  r.gains = HoldGains(scene, solution, have_answer, options, &r);
  RunGuard guard(world);
  std::vector<std::unique_ptr<JointController>> controllers;
  std::vector<std::pair<const btMultiBody*, int>> tracked_links;  // of contact i
  for (size_t h = 0; h < scene.hands.size(); ++h) {
    const HoldHand& hand = scene.hands[h];
    ArticulatedBody& body = *hand.body;
    body.SetJointPositions(hand.q0);
    body.SetJointVelocities(Eigen::VectorXd::Zero(body.num_dofs()));
    body.multibody().clearForcesAndTorques();
    guard.AddHand(body, mu);
    controllers.push_back(std::make_unique<JointController>(
        body, hand.q0, hand.tau_max, r.gains, scene.gravity_W, options.impedance_law));
  }
  for (const auto& controller : controllers) {
    if (!(controller->explicit_stable_step_s() >= r.explicit_stable_step_s))
      r.explicit_stable_step_s = controller->explicit_stable_step_s();
  }
  for (const HoldContact& c : scene.contacts)
    tracked_links.emplace_back(&scene.hands[c.hand].body->multibody(), c.link);
  if (use_feedforward) {
    std::vector<int> num_dofs;
    for (const HoldHand& hand : scene.hands) num_dofs.push_back(static_cast<int>(hand.q0.size()));
    const std::vector<Eigen::VectorXd> tau_ff =
        ContactFeedforward(num_dofs, scene.contacts, solution);
    for (size_t h = 0; h < controllers.size(); ++h) controllers[h]->set_feedforward(tau_ff[h]);
  }

  if (options.friction_anchors) {
    // Bullet keeps a contact point (and its friction anchor) only while its friction impulse is
    // strictly inside the cone, and pulls the anchored points together with m_frictionERP.
    object->setCollisionFlags(object->getCollisionFlags() |
                              btCollisionObject::CF_HAS_FRICTION_ANCHOR);
    world.getSolverInfo().m_frictionERP = options.friction_anchor_erp;
  }
  object->setFriction(1.0);
  object->setRollingFriction(0.0);
  object->setSpinningFriction(0.0);
  // The object's load may point anywhere (six-direction test): give it its own gravity.
  object->setFlags(object->getFlags() | BT_DISABLE_WORLD_GRAVITY);
  guard.AddObject(object.get());
  object->setGravity(ToBullet(load.object_gravity_W));

  const gfo::Vector6d applied_W = load.extra_wrench_W + load.unplanned_wrench_W;
  const btVector3 extra_force = ToBullet(Eigen::Vector3d(applied_W.head<3>()));
  const btVector3 extra_moment = ToBullet(Eigen::Vector3d(applied_W.tail<3>()));
  const bool apply_extra = !applied_W.isZero(0.0);

  const PoseDrift drift(ToEigen(object->getWorldTransform().getOrigin()),
                        ToEigen(object->getWorldTransform().getBasis()));
  // IsValid bounds both phases to kMaxStepsPerRun steps, so the counts fit an int.
  const int settle_steps = static_cast<int>(std::llround(options.settle_s / dt));
  const int hold_steps = std::max(1, static_cast<int>(std::llround(options.hold_s / dt)));
  const int total_steps = settle_steps + hold_steps;

  std::vector<ContactTrack> tracks(n);
  for (ContactTrack& track : tracks) track.loss = ContactLossTracker(options.contact_lost_steps);
  ContactMeasurementOptions measurement_options;
  measurement_options.contact_distance_tolerance_m = options.contact_distance_tolerance_m;
  const ContactMeasurement measurement(*object, tracked_links, measurement_options);
  auto last_progress = wall_start;
  double iterations_sum = 0.0;
  const int record_every =
      options.record_rate_hz > 0.0
          ? std::max(1, static_cast<int>(std::llround(1.0 / (options.record_rate_hz * dt))))
          : 0;

  // The start in shorter steps (ValidatorOptions::start_s): the first start_steps steps are taken
  // as start_substeps substeps each.
  const int start_substeps =
      options.start_s > 0.0
          ? std::max(1, static_cast<int>(std::ceil(dt / options.start_max_step_s - 1e-9)))
          : 1;
  const int start_steps =
      start_substeps > 1 ? static_cast<int>(std::ceil(options.start_s / dt - 1e-9)) : 0;

  for (int step = 0; step < total_steps; ++step) {
    if (step % 64 == 0 && std::chrono::steady_clock::now() > options.deadline) {
      throw TimeLimitExceeded("the hold '" + load.name + "' passed its wall-time limit at step " +
                              std::to_string(step) + " of " + std::to_string(total_steps));
    }
    const int substeps = step < start_steps ? start_substeps : 1;
    int clamped = 0;
    const double step_s = dt / substeps;
    for (auto& controller : controllers) controller->ApplyTorques(step_s);
    if (std::any_of(controllers.begin(), controllers.end(),
                    [](const auto& c) { return c->implicit_step(); }))
      ++r.implicit_impedance_steps;
    if (apply_extra) {
      object->applyCentralForce(extra_force);
      object->applyTorque(extra_moment);
    }
    if (observer && step == 0) observer(world, *object);
    if (substeps == 1) {
      sim.Step();
    } else {
      // Bullet clears torques and forces after each of its steps: the controllers and the
      // extra wrench act again in every substep after the first.
      int substep = 0;
      sim.StepSubdivided(substeps, [&] {
        if (substep++ == 0) return;
        for (auto& controller : controllers) {
          clamped += controller->SaturatedJoints();
          controller->ApplyTorques(step_s);
        }
        if (apply_extra) {
          object->applyCentralForce(extra_force);
          object->applyTorque(extra_moment);
        }
      });
    }
    for (auto& controller : controllers) clamped += controller->SaturatedJoints();
    if (clamped > 0) ++r.saturation_steps;
    const int iterations = sim.LastStepSolverIterations();
    iterations_sum += iterations;
    r.solver_iterations_used.max = std::max(r.solver_iterations_used.max, iterations);

    // Object motion, from the start pose (settle and hold).
    const btTransform& X_WB = object->getWorldTransform();
    const double translation_mm = drift.TranslationMm(ToEigen(X_WB.getOrigin()));
    const double rotation_deg = drift.RotationDeg(ToEigen(X_WB.getBasis()));
    r.translation_mm.max = std::max(r.translation_mm.max, translation_mm);
    r.rotation_deg.max = std::max(r.rotation_deg.max, rotation_deg);
    r.translation_mm.final = translation_mm;
    r.rotation_deg.final = rotation_deg;

    // Contacts, from Bullet's manifolds.
    // The impulses are the last (sub)step's.
    const StepContacts seen = measurement.Measure(*world.getDispatcher(), mu, dt / substeps);
    for (const MeasuredContact& m : seen.contacts) {
      if (m.num_points > 0 && std::abs(m.combined_friction - mu) > 1e-12 * std::max(1.0, mu)) {
        throw std::logic_error("validator: Bullet combined friction " +
                               std::to_string(m.combined_friction) + " differs from mu " +
                               std::to_string(mu));
      }
    }

    const bool holding = step >= settle_steps;
    if (holding) {
      if (seen.untracked_contact) ++r.unplanned_contact_steps;
      bool violation = false;
      bool boundary = false;
      for (int i = 0; i < n; ++i) {
        ContactHoldMetrics& c = r.contacts[i];
        ContactTrack& track = tracks[i];
        const MeasuredContact& m = seen.contacts[i];
        if (!m.present) ++c.absent_steps;
        c.lost = track.loss.Update(m.present);
        c.max_utilization = std::max(c.max_utilization, m.utilization);
        if (m.utilization > 1.0 + options.friction_violation_tolerance) {
          ++c.violation_steps;
          violation = true;
        }
        if (m.utilization >= 1.0 - options.friction_boundary_tolerance) {
          ++c.boundary_steps;
          boundary = true;
        }
        if (m.normal_impulse_Ns > 0.0) {
          const Eigen::Vector3d& p_B = m.p_B_mean;
          if (!track.have_reference) {
            track.p_B_reference = p_B;
            track.have_reference = true;
          }
          c.slip_mm = std::max(c.slip_mm, 1e3 * (p_B - track.p_B_reference).norm());
        }
        if (have_answer) {
          const double scale = std::max(c.planned_force_W.norm(), force_floor);
          if (scale > 0.0) {
            c.force_error_max_rel =
                std::max(c.force_error_max_rel, (m.force_W - c.planned_force_W).norm() / scale);
          }
        }
        track.force_sum_W += m.force_W;
        ++track.force_samples;
      }
      if (violation) ++r.friction.violation_steps;
      if (boundary) ++r.friction.boundary_steps;
    }

    if (record_every > 0 &&
        (step == 0 || (step + 1) % record_every == 0 || step + 1 == total_steps)) {
      HoldSample& sample = r.trajectory.emplace_back();
      sample.t_s = (step + 1) * dt;
      sample.X_WO = scene.object->ObjectPoseFromBodyPose(ToEigen(X_WB));
      for (const HoldHand& hand : scene.hands) {
        std::vector<Eigen::Isometry3d>& X_WL = sample.X_WL.emplace_back();
        for (int link = -1; link < hand.body->num_links(); ++link)
          X_WL.push_back(hand.body->X_WL(link));
      }
      for (const MeasuredContact& m : seen.contacts) sample.measured_force_W.push_back(m.force_W);
    }

    if (progress && options.progress_period_s > 0.0) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_progress).count() >= options.progress_period_s) {
        last_progress = now;
        progress(load.name, static_cast<double>(step + 1) / total_steps);
      }
    }
  }

  r.simulated = true;
  r.steps = total_steps;
  r.simulated_s = total_steps * dt;
  r.solver_iterations_used.mean = iterations_sum / total_steps;
  for (int i = 0; i < n; ++i) {
    ContactHoldMetrics& c = r.contacts[i];
    const ContactTrack& track = tracks[i];
    if (track.force_samples > 0) c.mean_measured_force_W = track.force_sum_W / track.force_samples;
    if (have_answer) {
      const double scale = std::max(c.planned_force_W.norm(), force_floor);
      if (scale > 0.0)
        c.force_error_mean_rel = (c.mean_measured_force_W - c.planned_force_W).norm() / scale;
    }
    r.friction.max_utilization = std::max(r.friction.max_utilization, c.max_utilization);
    r.max_slip_mm = std::max(r.max_slip_mm, c.slip_mm);
    r.force_error.max_rel = std::max(r.force_error.max_rel, c.force_error_max_rel);
    r.force_error.max_mean_rel = std::max(r.force_error.max_mean_rel, c.force_error_mean_rel);
    if (c.lost) ++r.contacts_lost;
  }
  Judge(options.thresholds, &r);
  r.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return r;
}

void FailUnlessOptimal(const gfo::GraspSolution& plan, HoldReport* hold) {
  if (plan.status == gfo::SolveStatus::kOptimal) return;
  std::string reason = std::string("GFO answer is ") + gfo::ToString(plan.status);
  if (plan.reason != gfo::InfeasibleReason::kNone)
    reason += std::string(" (") + gfo::ToString(plan.reason) + ")";
  if (std::isfinite(plan.phi0)) reason += Format(", Phi_0 = %.4g", plan.phi0);
  hold->reasons.insert(hold->reasons.begin(), reason);
  hold->verdict = Verdict::kFail;
}

namespace {

void AddCase(const std::string& prefix, const gfo::GraspSolution& solution, bool judge_solver,
             HoldReport* hold, ValidationReport* report) {
  if (judge_solver) FailUnlessOptimal(solution, hold);
  for (const std::string& why : hold->reasons) report->reasons.push_back(prefix + ": " + why);
  if (hold->verdict != Verdict::kPass) report->verdict = Verdict::kFail;
}

}  // namespace

namespace {

constexpr const char* kDirectionNames[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};

// +x, -x, +y, -y, +z, -z for d = 0..5.
Eigen::Vector3d AxisDirection(int d) {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  a[d / 2] = d % 2 == 0 ? 1.0 : -1.0;
  return a;
}

// A unit vector uniform on the sphere from two 53-bit uniforms of `rng` (the same on every
// platform, unlike std::uniform_real_distribution).
Eigen::Vector3d UnitVector(std::mt19937_64& rng) {
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  const double v = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  const double z = 2.0 * u - 1.0;
  const double phi = 2.0 * kPi * v;
  const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
  return Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z);
}

// A case is worse than another when it fails and the other passes, else when it moved more.
bool Worse(const HoldReport& a, const HoldReport& b) {
  if ((a.verdict == Verdict::kFail) != (b.verdict == Verdict::kFail))
    return a.verdict == Verdict::kFail;
  return a.translation_mm.max > b.translation_mm.max;
}

void AddRobustnessCase(RobustnessCase c, ValidationReport* report) {
  if (c.judged) {
    ++report->robustness_judged;
    if (c.verdict == Verdict::kPass) {
      ++report->robustness_passed;
    } else {
      report->verdict = Verdict::kFail;
      for (const std::string& why : c.hold.reasons)
        report->reasons.push_back("robustness " + c.name + ": " + why);
    }
  }
  report->robustness.push_back(std::move(c));
}

// A hold of the plan; `role` says where its report goes, `index` which direction, pose trial,
// push or ramp step it is.
PlannedHold MakePlannedHold(PlannedHold::Role role, int index, int solution, HoldLoad load,
                            std::string note = {}) {
  PlannedHold h;
  h.role = role;
  h.index = index;
  h.solution = solution;
  h.load = std::move(load);
  h.note = std::move(note);
  return h;
}

}  // namespace

ValidationPlan PlanValidation(const HoldScene& scene, const ValidatorOptions& options) {
  std::string why;
  if (!scene.IsValid(&why)) throw std::invalid_argument("validator scene: " + why);
  if (!options.IsValid(&why)) throw std::invalid_argument("validator options: " + why);
  const auto wall_start = std::chrono::steady_clock::now();
  using Role = PlannedHold::Role;
  ValidationPlan plan;
  plan.options = options;
  const PlanningOptions& planning = options.planning;

  HoldLoad gravity;
  gravity.name = "gravity";
  gravity.mass_kg = scene.object->mass_kg();
  gravity.object_gravity_W = scene.gravity_W;
  gravity.extra_wrench_W = options.extra_wrench_W;
  plan.solutions.push_back(gfo::Solve(ProblemForLoad(scene, gravity, planning), options.solve));
  plan.holds.push_back(MakePlannedHold(Role::kGravity, 0, 0, gravity));
  if (options.check_determinism)
    plan.holds.push_back(MakePlannedHold(Role::kGravityAgain, 0, 0, gravity));

  // The six-direction test: asked for, or part of the robustness suite.
  if (options.directions == 6 || options.robustness) {
    const double g = scene.gravity_W.norm();
    for (int d = 0; d < 6; ++d) {
      HoldLoad load = gravity;
      load.name = kDirectionNames[d];
      load.object_gravity_W = g * AxisDirection(d);
      plan.solutions.push_back(gfo::Solve(ProblemForLoad(scene, load, planning), options.solve));
      plan.holds.push_back(
          MakePlannedHold(Role::kDirection, d, static_cast<int>(plan.solutions.size()) - 1, load));
    }
  }

  // The robustness suite: the nominal plan, not re-planned, in perturbed worlds.
  if (options.robustness) {
    const RobustnessOptions& ro = options.robustness_options;
    HoldLoad friction = gravity;
    friction.friction_scale = ro.friction_scale;
    friction.name = Format("friction-%.3g%%", 100.0 * (1.0 - ro.friction_scale));
    plan.holds.push_back(MakePlannedHold(
        Role::kRobustness, 0, 0, friction,
        Format("Bullet's mu %.4g, planned %.4g", scene.mu * ro.friction_scale, scene.mu)));
    HoldLoad mass = gravity;
    mass.mass_kg = gravity.mass_kg * ro.mass_scale;
    mass.name = Format("mass%+.3g%%", 100.0 * (ro.mass_scale - 1.0));
    plan.holds.push_back(MakePlannedHold(
        Role::kRobustness, 1, 0, mass,
        Format("object %.4g kg in Bullet, planned %.4g kg", mass.mass_kg, gravity.mass_kg)));
    std::mt19937_64 rng(ro.seed);
    for (int k = 0; k < ro.pose_trials; ++k) {
      HoldLoad pose = gravity;
      pose.name = "pose";
      const Eigen::Vector3d p_dir = UnitVector(rng);
      const Eigen::Vector3d r_dir = UnitVector(rng);
      pose.pose_offset_p_W = ro.pose_offset_m * p_dir;
      pose.pose_offset_r_W = ro.pose_offset_deg * kPi / 180.0 * r_dir;
      char note[200];
      std::snprintf(note, sizeof(note),
                    "trial %d of %d: moved %.3g mm along (%.3f, %.3f, %.3f), turned %.3g deg "
                    "about (%.3f, %.3f, %.3f)",
                    k + 1, ro.pose_trials, 1e3 * ro.pose_offset_m, p_dir.x(), p_dir.y(), p_dir.z(),
                    ro.pose_offset_deg, r_dir.x(), r_dir.y(), r_dir.z());
      plan.holds.push_back(MakePlannedHold(Role::kPose, k, 0, pose, note));
    }
    const double weight_N = gravity.mass_kg * scene.gravity_W.norm();
    for (int d = 0; d < 6; ++d) {
      HoldLoad push = gravity;
      push.name = std::string("push") + kDirectionNames[d];
      push.unplanned_wrench_W.head<3>() = ro.disturbance_fraction * weight_N * AxisDirection(d);
      plan.holds.push_back(
          MakePlannedHold(Role::kRobustness, 2 + d, 0, push,
                          Format("unplanned %.4g N on the CoM (%.3g of the weight)",
                                 ro.disturbance_fraction * weight_N, ro.disturbance_fraction)));
    }
  }

  // The load ramp: each step re-solved from the previous step's answer.
  for (int k = 1; k <= options.ramp_steps; ++k) {
    HoldLoad load = gravity;
    load.mass_kg = gravity.mass_kg + k * options.ramp_increment_kg;
    load.name = "ramp+" + Format("%.3f", k * options.ramp_increment_kg) + "kg";
    const gfo::GraspSolution& previous = plan.solutions[k == 1 ? 0 : plan.solutions.size() - 1];
    gfo::SolveOptions solve = options.solve;
    const bool warm = previous.status == gfo::SolveStatus::kOptimal &&
                      previous.contacts.size() == scene.contacts.size();
    solve.warm_start = warm ? &previous : nullptr;
    gfo::GraspSolution solution = gfo::Solve(ProblemForLoad(scene, load, planning), solve);
    plan.solutions.push_back(std::move(solution));
    plan.holds.push_back(
        MakePlannedHold(Role::kRamp, k, static_cast<int>(plan.solutions.size()) - 1, load));
  }
  plan.solve_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return plan;
}

HoldReport RunPlannedHold(const HoldScene& scene, const ValidationPlan& plan, int index,
                          const ProgressCallback& progress) {
  if (index < 0 || index >= static_cast<int>(plan.holds.size()))
    throw std::out_of_range("RunPlannedHold: no hold " + std::to_string(index));
  const PlannedHold& h = plan.holds[index];
  return RunHold(scene, plan.solutions.at(h.solution), h.load, plan.options, progress);
}

ValidationReport FinishValidation(const HoldScene& scene, const ValidationPlan& plan,
                                  std::vector<HoldReport> holds) {
  if (holds.size() != plan.holds.size()) {
    throw std::invalid_argument("FinishValidation: " + std::to_string(holds.size()) +
                                " hold reports for " + std::to_string(plan.holds.size()) +
                                " planned holds");
  }
  using Role = PlannedHold::Role;
  const ValidatorOptions& options = plan.options;
  ValidationReport report;
  report.verdict = Verdict::kPass;
  report.method = options.solve.method;
  report.cost = options.solve.cost;
  report.mode = options.mode;
  report.gains = options.gains();
  report.mass_kg = scene.object->mass_kg();
  report.planning = options.planning;
  report.planning_mu = scene.mu * (1.0 - options.planning.friction_margin);
  report.time_step_s = options.time_step_s;
  report.solver_iterations = options.solver_iterations;
  report.solver_residual_threshold = options.solver_residual_threshold;
  report.start_s = options.start_s;
  report.start_max_step_s = options.start_max_step_s;
  report.wall_time_s = plan.solve_wall_s;
  for (const HoldReport& h : holds) report.wall_time_s += h.wall_time_s;
  // In pd_only mode the optimiser's answer is not applied, so its status does not judge the hold.
  const bool judge_solver = options.mode != ControlMode::kPdOnly;
  const gfo::GraspSolution& nominal = plan.solutions.at(0);
  report.solver = nominal;

  std::vector<LoadCaseReport> directions;
  std::vector<RobustnessCase> perturbed;  // friction, mass, pose (the worst trial), pushes
  RobustnessCase worst_pose;
  int pose_position = -1;  // where the pose case goes among `perturbed`
  const HoldReport* again = nullptr;
  for (size_t i = 0; i < holds.size(); ++i) {
    const PlannedHold& p = plan.holds[i];
    HoldReport& hold = holds[i];
    switch (p.role) {
      case Role::kGravity:
        report.hold = std::move(hold);
        break;
      case Role::kGravityAgain:
        again = &hold;
        break;
      case Role::kDirection: {
        LoadCaseReport c;
        c.solution = plan.solutions.at(p.solution);
        c.hold = std::move(hold);
        directions.push_back(std::move(c));
        break;
      }
      case Role::kRobustness:
      case Role::kPose: {
        // A plan that is not optimal holds nothing: its cases fail with the solver's status, as
        // the gravity case does.
        RobustnessCase c;
        c.name = p.load.name;
        c.note = p.note;
        c.hold = std::move(hold);
        FailUnlessOptimal(nominal, &c.hold);
        c.verdict = c.hold.verdict;
        if (p.role == Role::kRobustness) {
          perturbed.push_back(std::move(c));
        } else {
          if (p.index == 0 || Worse(c.hold, worst_pose.hold)) worst_pose = std::move(c);
          if (pose_position < 0) pose_position = static_cast<int>(perturbed.size());
        }
        break;
      }
      case Role::kRamp: {
        LoadCaseReport c;
        c.solution = plan.solutions.at(p.solution);
        c.hold = std::move(hold);
        report.ramp.push_back(std::move(c));
        break;
      }
    }
  }
  if (again != nullptr) {
    report.determinism_checked = true;
    report.deterministic = SameHold(report.hold, *again);
    if (!report.deterministic) report.reasons.push_back("gravity: two identical runs differ");
  }
  AddCase("gravity", report.solver, judge_solver, &report.hold, &report);
  if (report.determinism_checked && !report.deterministic) report.verdict = Verdict::kFail;

  if (options.directions == 6) {
    for (LoadCaseReport& c : directions) {
      AddCase(c.hold.load, c.solution, judge_solver, &c.hold, &report);
      report.directions.push_back(c);
    }
  }
  if (options.robustness) {
    if (pose_position >= 0) perturbed.insert(perturbed.begin() + pose_position, worst_pose);
    for (RobustnessCase& c : perturbed) AddRobustnessCase(std::move(c), &report);
    for (const LoadCaseReport& d : directions) {
      RobustnessCase c;
      c.name = "direction" + d.hold.load;
      c.hold = d.hold;
      c.judged = d.solution.status == gfo::SolveStatus::kOptimal;
      c.verdict = c.judged ? d.hold.verdict : Verdict::kFail;
      if (!c.judged) {
        c.note = std::string("not held: GFO ") + gfo::ToString(d.solution.status);
        if (d.solution.reason != gfo::InfeasibleReason::kNone)
          c.note += std::string(" (") + gfo::ToString(d.solution.reason) + ")";
      } else {
        c.note = "the weight along " + d.hold.load + ", re-planned";
      }
      AddRobustnessCase(std::move(c), &report);
    }
  }
  for (LoadCaseReport& c : report.ramp)
    AddCase(c.hold.load, c.solution, judge_solver, &c.hold, &report);
  return report;
}

ValidationReport Validate(const HoldScene& scene, const ValidatorOptions& options,
                          const ProgressCallback& progress) {
  const auto wall_start = std::chrono::steady_clock::now();
  const ValidationPlan plan = PlanValidation(scene, options);
  std::vector<HoldReport> holds;
  for (int i = 0; i < plan.num_holds(); ++i)
    holds.push_back(RunPlannedHold(scene, plan, i, progress));
  ValidationReport report = FinishValidation(scene, plan, std::move(holds));
  report.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return report;
}

bool SameHold(const HoldReport& a, const HoldReport& b) {
  if (a.load != b.load || !SameMatrix(a.w_e, b.w_e) || !SameDouble(a.mass_kg, b.mass_kg) ||
      !SameDouble(a.gains.kp, b.gains.kp) || !SameDouble(a.gains.kd, b.gains.kd) ||
      !SameDouble(a.critical_kp, b.critical_kp) ||
      !SameDouble(a.unplanned_deflection_mm, b.unplanned_deflection_mm) ||
      a.simulated != b.simulated || !SameDouble(a.translation_mm.max, b.translation_mm.max) ||
      !SameDouble(a.translation_mm.final, b.translation_mm.final) ||
      !SameDouble(a.rotation_deg.max, b.rotation_deg.max) ||
      !SameDouble(a.rotation_deg.final, b.rotation_deg.final) ||
      !SameDouble(a.friction.max_utilization, b.friction.max_utilization) ||
      a.friction.violation_steps != b.friction.violation_steps ||
      a.friction.boundary_steps != b.friction.boundary_steps ||
      a.contacts_lost != b.contacts_lost || a.saturation_steps != b.saturation_steps ||
      a.implicit_impedance_steps != b.implicit_impedance_steps ||
      !SameDouble(a.explicit_stable_step_s, b.explicit_stable_step_s) ||
      !SameDouble(a.max_slip_mm, b.max_slip_mm) ||
      !SameDouble(a.force_error.max_rel, b.force_error.max_rel) ||
      !SameDouble(a.force_error.max_mean_rel, b.force_error.max_mean_rel) ||
      a.unplanned_contact_steps != b.unplanned_contact_steps || a.steps != b.steps ||
      !SameDouble(a.solver_iterations_used.mean, b.solver_iterations_used.mean) ||
      a.solver_iterations_used.max != b.solver_iterations_used.max ||
      !SameDouble(a.simulated_s, b.simulated_s) || a.verdict != b.verdict ||
      a.reasons != b.reasons || a.contacts.size() != b.contacts.size()) {
    return false;
  }
  for (size_t i = 0; i < a.contacts.size(); ++i) {
    const ContactHoldMetrics& x = a.contacts[i];
    const ContactHoldMetrics& y = b.contacts[i];
    if (x.hand != y.hand || x.finger != y.finger ||
        !SameDouble(x.max_utilization, y.max_utilization) ||
        x.violation_steps != y.violation_steps || x.boundary_steps != y.boundary_steps ||
        x.lost != y.lost || x.absent_steps != y.absent_steps || !SameDouble(x.slip_mm, y.slip_mm) ||
        !SameMatrix(x.planned_force_W, y.planned_force_W) ||
        !SameMatrix(x.mean_measured_force_W, y.mean_measured_force_W) ||
        !SameDouble(x.force_error_max_rel, y.force_error_max_rel) ||
        !SameDouble(x.force_error_mean_rel, y.force_error_mean_rel)) {
      return false;
    }
  }
  return true;
}

namespace {

void SummariseHold(const HoldReport& h, std::ostringstream& out) {
  char line[400];
  std::snprintf(line, sizeof(line),
                "  %-14s %s  translation max %.4g mm (final %.4g)  rotation max %.4g deg  "
                "friction max %.4f (%d over, %d at boundary)  lost %d  slip %.3g mm  "
                "force error max %.3g (mean-force %.3g)  saturated %d steps  kp %.3g\n",
                h.load.c_str(), ToString(h.verdict), h.translation_mm.max, h.translation_mm.final,
                h.rotation_deg.max, h.friction.max_utilization, h.friction.violation_steps,
                h.friction.boundary_steps, h.contacts_lost, h.max_slip_mm, h.force_error.max_rel,
                h.force_error.max_mean_rel, h.saturation_steps, h.gains.kp);
  out << line;
  if (h.implicit_impedance_steps > 0) {
    std::snprintf(line, sizeof(line),
                  "      joint impedance implicit in %d of %d steps (the explicit law's stable "
                  "step: %.3g ms)\n",
                  h.implicit_impedance_steps, h.steps, 1e3 * h.explicit_stable_step_s);
    out << line;
  }
  for (const std::string& why : h.reasons) out << "      - " << why << "\n";
}

}  // namespace

std::string Summary(const ValidationReport& report) {
  std::ostringstream out;
  char line[400];
  std::snprintf(line, sizeof(line),
                "verdict %s  method %s  cost %s  mode %s (kp %.4g N m/rad, kd %.4g N m s/rad)  "
                "mass %.4g kg\n",
                ToString(report.verdict), gfo::ToString(report.method), gfo::ToString(report.cost),
                ToString(report.mode), report.gains.kp, report.gains.kd, report.mass_kg);
  out << line;
  out << "  GFO: " << report.solver.BriefReport();
  std::snprintf(
      line, sizeof(line), " planning_mu=%.6g (friction_margin %.3g, min_normal_force %.3g N)\n",
      report.planning_mu, report.planning.friction_margin, report.planning.min_normal_force_N);
  out << line;
  SummariseHold(report.hold, out);
  for (const LoadCaseReport& c : report.directions) SummariseHold(c.hold, out);
  for (const LoadCaseReport& c : report.ramp) SummariseHold(c.hold, out);
  if (!report.robustness.empty()) {
    std::snprintf(line, sizeof(line), "  robustness: %d of %d cases pass (%zu not judged)\n",
                  report.robustness_passed, report.robustness_judged,
                  report.robustness.size() - report.robustness_judged);
    out << line;
    for (const RobustnessCase& c : report.robustness) {
      if (c.judged) {
        SummariseHold(c.hold, out);
      } else {
        out << "  " << c.name << "  " << c.note << "\n";
      }
    }
  }
  char iterations[120];
  if (report.solver_residual_threshold > 0.0) {
    std::snprintf(iterations, sizeof(iterations),
                  "at most %d solver iterations (residual threshold %.3g (m/s)^2; gravity hold "
                  "mean %.1f, max %d)",
                  report.solver_iterations, report.solver_residual_threshold,
                  report.hold.solver_iterations_used.mean, report.hold.solver_iterations_used.max);
  } else {
    std::snprintf(iterations, sizeof(iterations), "%d solver iterations", report.solver_iterations);
  }
  std::snprintf(
      line, sizeof(line), "  Bullet: dt %.4g s, %s%s; wall %.3f s\n", report.time_step_s,
      iterations,
      report.determinism_checked
          ? (report.deterministic ? ", deterministic (two runs identical)" : ", NOT deterministic")
          : "",
      report.wall_time_s);
  out << line;
  return out.str();
}

}  // namespace bigrasp::physics
