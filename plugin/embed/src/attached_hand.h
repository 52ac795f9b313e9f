#pragma once
// Private to the plugin module: one hand of a GraspAttachment, either loaded from URDF by
// bigrasp (physics::ArticulatedBody: kinematics.h and JointController do the work) or built by
// the user (a bare btMultiBody and a HandDescription: Bullet's own constraint Jacobian does it).

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "bigrasp/physics/articulated_body.h"
#include "bigrasp/physics/joint_controller.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/hand_description.h"

namespace bigrasp::plugin {

class AttachedHand {
 public:
  virtual ~AttachedHand() = default;

  const HandDescription& description() const { return description_; }
  btMultiBody& body() const { return *body_; }
  int num_dofs() const { return body_->getNumDofs(); }
  /// The ArticulatedBody of a URDF hand, or nullptr.
  virtual physics::ArticulatedBody* articulated() const { return nullptr; }

  /// World position of fingertip t's sphere centre at the current configuration (m).
  virtual Eigen::Vector3d TipCenter_W(int t) const = 0;
  /// Translational Jacobian (3 x dofs.size()) of the material point of `link` at p_W.
  virtual Eigen::Matrix3Xd PointJacobian(int link, const Eigen::Vector3d& p_W,
                                         const std::vector<int>& dofs) const = 0;
  /// Angular-velocity Jacobian (3 x dofs.size()) of `link`.
  virtual Eigen::Matrix3Xd AngularJacobian(int link, const std::vector<int>& dofs) const = 0;

  /// Controller (physics::JointController in `world`): holds q0 with `gains` by `law`,
  /// compensating gravity g_W, clamping to tau_max. A second call restarts it.
  void StartControl(btMultiBodyDynamicsWorld& world, const Eigen::VectorXd& q0,
                    const physics::JointGains& gains, const Eigen::Vector3d& g_W,
                    physics::ImpedanceLaw law);
  void SetFeedforward(const Eigen::VectorXd& tau_ff);
  /// Adds the explicit command of the coming step (step_s long) with addJointTorque and records
  /// it; returns the number of joints whose explicit part was clamped.
  int ApplyTorques(double step_s);
  /// The explicit law's stable step on this hand (JointController::explicit_stable_step_s).
  double ExplicitStableStep() const;
  /// After a step: the joints whose command was held at +-tau_max in it.
  int SaturatedJoints() const;
  /// Takes the controller (and its implicit rows) out of the world.
  void StopControl() { controller_.reset(); }
  bool controlling() const { return controller_ != nullptr; }

  /// Takes the torques recorded by the last ApplyTorques() back out of Bullet's joint-torque
  /// accumulator (addJointTorque of their negatives), so that the next internal step does not
  /// apply them again. Bullet 3.24 (BT_USE_VIRTUAL_CLEARFORCES_AND_GRAVITY) clears multibody
  /// forces and torques once per stepSimulation() call, after ALL its internal sub-steps: a
  /// command added every sub-step would otherwise be summed, k commands in sub-step k.
  /// Idempotent: a second call removes nothing.
  void RemoveAppliedTorques();

  /// Takes out of the world what the attachment added for this hand (URDF hands only).
  virtual void RemoveFromWorld() {}

  /// The Bullet collider of a link, or null.
  const btCollisionObject* Collider(int link) const;

 protected:
  AttachedHand(btMultiBody& body, HandDescription description);

  /// A JointController for this hand's body (URDF hands use their ArticulatedBody's kinematics).
  virtual std::unique_ptr<physics::JointController> MakeController(btMultiBodyDynamicsWorld& world,
                                                                   const Eigen::VectorXd& q0,
                                                                   const physics::JointGains& gains,
                                                                   const Eigen::Vector3d& g_W,
                                                                   physics::ImpedanceLaw law) = 0;

 private:
  physics::JointController& Controller() const;

  btMultiBody* body_;
  HandDescription description_;
  std::vector<int> dof_link_;
  std::unique_ptr<physics::JointController> controller_;
  Eigen::VectorXd applied_;  // added since the last RemoveAppliedTorques (dof order, N m)
  bool have_applied_ = false;
};

/// A hand loaded by AddUrdfHand: owns the ArticulatedBody, added to the world.
std::unique_ptr<AttachedHand> MakeUrdfHand(std::unique_ptr<physics::ArticulatedBody> body,
                                           const std::string& name);

/// A user-built hand: borrows the btMultiBody. The description must be valid for it.
std::unique_ptr<AttachedHand> MakeUserHand(btMultiBody& body, const HandDescription& description);

/// Bullet's constraint Jacobian (btMultiBody::fillConstraintJacobianMultiDof, the rows the
/// multibody solver itself uses for contacts): translational rows of the material point of
/// `link` at p_W when `angular` is false, angular-velocity rows otherwise; columns `dofs`.
Eigen::Matrix3Xd BulletJacobian(const btMultiBody& body, int link, const Eigen::Vector3d& p_W,
                                const std::vector<int>& dofs, bool angular);

}  // namespace bigrasp::plugin
