#pragma once
// Joint-torque controller of one hand in the validator, and the feedforward torques of a plan.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/physics/articulated_body.h"
#include "bigrasp/physics/joint_impedance.h"

namespace bigrasp::physics {

/// The feedforward torques of each hand (hand h has num_dofs[h] dofs): the plan's contact
/// torques tau_i = J_i' f_i, each added at the dofs of its contact. `contacts[i]` describes
/// plan.contacts[i] and has the members `hand` (an index into num_dofs) and `dofs` (the dof of
/// each entry of tau_i): HoldContact and the embedding API's ContactSource do.
template <typename ContactDofs>
std::vector<Eigen::VectorXd> ContactFeedforward(const std::vector<int>& num_dofs,
                                                const std::vector<ContactDofs>& contacts,
                                                const gfo::GraspSolution& plan) {
  std::vector<Eigen::VectorXd> tau_ff;
  for (int n : num_dofs) tau_ff.push_back(Eigen::VectorXd::Zero(n));
  for (size_t i = 0; i < contacts.size(); ++i) {
    const ContactDofs& c = contacts[i];
    for (size_t k = 0; k < c.dofs.size(); ++k) tau_ff[c.hand][c.dofs[k]] += plan.contacts[i].tau[k];
  }
  return tau_ff;
}

/// Drives every movable joint of one multibody hand with
///   tau_cmd = tau_ff + tau_gravity(q) + Kp (q0 - q) - Kd qdot,   clamped to [-tau_max, tau_max].
/// tau_ff + tau_gravity(q) is added through btMultiBody::addJointTorque before each step (Bullet
/// ignores the link fields m_jointDamping, m_jointMaxForce, ..., so damping and limits are done
/// here). The impedance Kp (q0 - q) - Kd qdot follows `law` (joint_impedance.h): explicitly, added
/// with the rest from the state at the start of the step, or implicitly, as a soft constraint
/// row per joint in the world's solver, bounded so that the whole command stays within tau_max.
/// The auto law (the default) chooses per step from the step's length.
///
/// tau_ff is the optimiser's torque (zero in pd_only mode); tau_gravity(q) = GravityTorques(body,
/// g_W) exactly balances the links' own weight at the CURRENT configuration, so with tau_ff = 0
/// and the hand at rest in q0 the command produces no joint acceleration. All vectors are in the
/// body's dof order. The body (and the world) are borrowed; the controller adds its constraint
/// rows to the world the first time a step needs them, and removes them when it is destroyed.
class JointController {
 public:
  /// A hand loaded by bigrasp; its implicit rows go into the body's world (the body must be in
  /// one by then). q0 and tau_max have body.num_dofs() entries; tau_max entries are > 0 (N m or
  /// N) or +inf (no clamp). tau_ff starts at zero. The auto law's stable step is evaluated at
  /// the body's configuration now. Throws std::invalid_argument on a size mismatch, a
  /// non-positive or NaN limit, negative or non-finite gains, or a non-finite gravity.
  JointController(ArticulatedBody& body, const Eigen::Ref<const Eigen::VectorXd>& q0,
                  const Eigen::Ref<const Eigen::VectorXd>& tau_max, const JointGains& gains,
                  const Eigen::Vector3d& gravity_W, ImpedanceLaw law = ImpedanceLaw::kAuto);
  /// A bare multibody in `world` (its joints revolute or prismatic, one dof each).
  JointController(btMultiBodyDynamicsWorld& world, btMultiBody& body,
                  const Eigen::Ref<const Eigen::VectorXd>& q0,
                  const Eigen::Ref<const Eigen::VectorXd>& tau_max, const JointGains& gains,
                  const Eigen::Vector3d& gravity_W, ImpedanceLaw law = ImpedanceLaw::kAuto);
  ~JointController();
  JointController(const JointController&) = delete;
  JointController& operator=(const JointController&) = delete;

  /// Sets the feedforward torque (num_dofs entries, N m). Throws std::invalid_argument.
  void set_feedforward(const Eigen::Ref<const Eigen::VectorXd>& tau_ff);
  const Eigen::VectorXd& feedforward() const { return tau_ff_; }
  const Eigen::VectorXd& q0() const { return q0_; }
  const Eigen::VectorXd& tau_max() const { return tau_max_; }
  const JointGains& gains() const { return gains_; }
  ImpedanceLaw law() const { return law_; }

  /// Prepares the coming step of length step_s (s): computes the explicit part of the command
  /// from the body's current joint positions and velocities and adds it with addJointTorque;
  /// with the implicit law for this step, bounds the rows (creating them in the world the first
  /// time). Call once before every world step (Bullet clears the added torques after each step).
  /// Returns the number of joints whose explicit part was clamped. Throws std::logic_error when
  /// a step needs the implicit rows and the body is in no world.
  int ApplyTorques(double step_s);
  /// Whether the last ApplyTorques() chose the implicit law for its step.
  bool implicit_step() const { return implicit_step_; }
  /// The explicit law's stable step on the body (LargestStableStep at the configuration the
  /// controller started in; s); the auto law goes implicit past kAutoExplicitFraction of it.
  double explicit_stable_step_s() const { return explicit_stable_step_s_; }

  /// The torques the last ApplyTorques() added with addJointTorque (after clamping, N m).
  const Eigen::VectorXd& added_torques() const { return tau_added_; }
  /// The whole command of the last step (N m): added_torques() plus, in an implicit step, the
  /// impedance torque the solver applied in it (read after the step).
  Eigen::VectorXd last_command() const;
  /// The command before clamping, with the impedance evaluated at the start of the step (N m).
  const Eigen::VectorXd& last_unclamped_command() const { return tau_raw_; }
  /// After a step: the joints whose command of that step was held at +-tau_max.
  int SaturatedJoints() const;

 private:
  JointController(btMultiBody& body, const ArticulatedBody* articulated,
                  btMultiBodyDynamicsWorld* world, const Eigen::Ref<const Eigen::VectorXd>& q0,
                  const Eigen::Ref<const Eigen::VectorXd>& tau_max, const JointGains& gains,
                  const Eigen::Vector3d& gravity_W, ImpedanceLaw law);
  void Init();  // checks the arguments and sizes the state
  bool UseImplicit(double step_s) const;

  btMultiBody* body_;
  const ArticulatedBody* articulated_ = nullptr;  // for its gravity torques and world, when given
  btMultiBodyDynamicsWorld* world_ = nullptr;     // of a bare multibody
  Eigen::VectorXd q0_;
  Eigen::VectorXd tau_max_;
  JointGains gains_;
  Eigen::Vector3d gravity_W_;
  ImpedanceLaw law_;
  Eigen::VectorXd tau_ff_;
  Eigen::VectorXd tau_raw_;
  Eigen::VectorXd tau_added_;
  int explicit_clamped_ = 0;
  bool implicit_step_ = false;
  double explicit_stable_step_s_ = 0.0;
  std::vector<int> dof_link_;  // dof -> Bullet link index
  std::unique_ptr<ImplicitJointImpedance> implicit_;
};

}  // namespace bigrasp::physics
