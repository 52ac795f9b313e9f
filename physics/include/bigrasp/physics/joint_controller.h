#pragma once
// Joint-torque controller of one hand in the validator, and the feedforward torques of a plan.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "bigrasp/physics/articulated_body.h"
#include "bigrasp/physics/validator.h"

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

/// Drives every movable joint of one ArticulatedBody with
///   tau_cmd = tau_ff + tau_gravity(q) + Kp (q0 - q) - Kd qdot,   clamped to [-tau_max, tau_max],
/// applied through btMultiBody::addJointTorque before each step (Bullet ignores the link fields
/// m_jointDamping, m_jointMaxForce, ..., so damping and limits are done here).
///
/// tau_ff is the optimiser's torque (zero in pd_only mode); tau_gravity(q) = GravityTorques(body,
/// g_W) exactly balances the links' own weight at the CURRENT configuration, so with tau_ff = 0
/// and the hand at rest in q0 the command produces no joint acceleration. All vectors are in the
/// body's dof order (ArticulatedBody::MovableJointNames()). The body is borrowed.
class JointController {
 public:
  /// q0 and tau_max have body.num_dofs() entries; tau_max entries are > 0 (N m or N) or +inf
  /// (no clamp). tau_ff starts at zero. Throws std::invalid_argument on a size mismatch, a
  /// non-positive or NaN limit, negative or non-finite gains, or a non-finite gravity.
  JointController(ArticulatedBody& body, const Eigen::Ref<const Eigen::VectorXd>& q0,
                  const Eigen::Ref<const Eigen::VectorXd>& tau_max, const JointGains& gains,
                  const Eigen::Vector3d& gravity_W);

  /// Sets the feedforward torque (num_dofs entries, N m). Throws std::invalid_argument.
  void set_feedforward(const Eigen::Ref<const Eigen::VectorXd>& tau_ff);
  const Eigen::VectorXd& feedforward() const { return tau_ff_; }
  const Eigen::VectorXd& q0() const { return q0_; }
  const Eigen::VectorXd& tau_max() const { return tau_max_; }
  const JointGains& gains() const { return gains_; }

  /// Computes tau_cmd from the body's current joint positions and velocities and adds it to
  /// the multibody with addJointTorque. Call once before every world step (Bullet clears the
  /// added torques after each step). Returns the number of joints whose command was clamped.
  int ApplyTorques();

  /// The last command applied (after clamping) and the unclamped one (N m).
  const Eigen::VectorXd& last_command() const { return tau_cmd_; }
  const Eigen::VectorXd& last_unclamped_command() const { return tau_raw_; }

 private:
  ArticulatedBody* body_;
  Eigen::VectorXd q0_;
  Eigen::VectorXd tau_max_;
  JointGains gains_;
  Eigen::Vector3d gravity_W_;
  Eigen::VectorXd tau_ff_;
  Eigen::VectorXd tau_raw_;
  Eigen::VectorXd tau_cmd_;
  std::vector<int> dof_link_;  // dof -> Bullet link index
};

}  // namespace bigrasp::physics
