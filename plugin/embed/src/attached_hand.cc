#include "attached_hand.h"

#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <stdexcept>
#include <utility>

#include "bigrasp/physics/internal/bullet_eigen_conversions.h"
#include "bigrasp/physics/kinematics.h"

namespace bigrasp::plugin {
namespace {

using physics::internal::ToBullet;
using physics::internal::ToEigen;

// URDF hand: everything through the physics module (kinematics.h, JointController).
class UrdfHand final : public AttachedHand {
 public:
  UrdfHand(std::unique_ptr<physics::ArticulatedBody> body, HandDescription description)
      : AttachedHand(body->multibody(), std::move(description)), owned_(std::move(body)) {
    for (const physics::Fingertip& tip : physics::FindFingertips(*owned_)) tips_.push_back(tip);
    if (tips_.size() != this->description().fingertips.size()) {
      throw std::logic_error("UrdfHand: fingertips differ from the description");
    }
  }
  ~UrdfHand() override {
    StopControl();
    owned_->RemoveFromWorld();
  }

  physics::ArticulatedBody* articulated() const override { return owned_.get(); }

  Eigen::Vector3d TipCenter_W(int t) const override {
    return physics::TipCenter_W(*owned_, tips_.at(t));
  }
  Eigen::Matrix3Xd PointJacobian(int link, const Eigen::Vector3d& p_W,
                                 const std::vector<int>& dofs) const override {
    return physics::PointJacobian(*owned_, link, p_W, dofs);
  }
  Eigen::Matrix3Xd AngularJacobian(int link, const std::vector<int>& dofs) const override {
    return physics::AngularJacobian(*owned_, link, dofs);
  }

  void RemoveFromWorld() override {
    StopControl();
    owned_->RemoveFromWorld();
  }

 protected:
  std::unique_ptr<physics::JointController> MakeController(btMultiBodyDynamicsWorld&,
                                                           const Eigen::VectorXd& q0,
                                                           const physics::JointGains& gains,
                                                           const Eigen::Vector3d& g_W,
                                                           physics::ImpedanceLaw law) override {
    return std::make_unique<physics::JointController>(*owned_, q0, description().tau_max, gains,
                                                      g_W, law);
  }

 private:
  std::unique_ptr<physics::ArticulatedBody> owned_;
  std::vector<physics::Fingertip> tips_;
};

// User-built hand: Bullet's own Jacobian, and the validator's control law
// (physics::JointController) on the bare btMultiBody.
class UserHand final : public AttachedHand {
 public:
  UserHand(btMultiBody& body, HandDescription description)
      : AttachedHand(body, std::move(description)) {}
  ~UserHand() override { StopControl(); }

  Eigen::Vector3d TipCenter_W(int t) const override {
    const FingertipDescription& tip = description().fingertips.at(t);
    return ToEigen(body().localPosToWorld(tip.link, ToBullet(tip.p_LcS)));
  }
  Eigen::Matrix3Xd PointJacobian(int link, const Eigen::Vector3d& p_W,
                                 const std::vector<int>& dofs) const override {
    return BulletJacobian(body(), link, p_W, dofs, false);
  }
  Eigen::Matrix3Xd AngularJacobian(int link, const std::vector<int>& dofs) const override {
    return BulletJacobian(body(), link, Eigen::Vector3d::Zero(), dofs, true);
  }

 protected:
  std::unique_ptr<physics::JointController> MakeController(btMultiBodyDynamicsWorld& world,
                                                           const Eigen::VectorXd& q0,
                                                           const physics::JointGains& gains,
                                                           const Eigen::Vector3d& g_W,
                                                           physics::ImpedanceLaw law) override {
    return std::make_unique<physics::JointController>(world, body(), q0, description().tau_max,
                                                      gains, g_W, law);
  }
};

}  // namespace

AttachedHand::AttachedHand(btMultiBody& body, HandDescription description)
    : body_(&body), description_(std::move(description)) {
  dof_link_.assign(body.getNumDofs(), -1);
  for (int i = 0; i < body.getNumLinks(); ++i) {
    if (body.getLink(i).m_dofCount == 1) dof_link_[body.getLink(i).m_dofOffset] = i;
  }
}

void AttachedHand::StartControl(btMultiBodyDynamicsWorld& world, const Eigen::VectorXd& q0,
                                const physics::JointGains& gains, const Eigen::Vector3d& g_W,
                                physics::ImpedanceLaw law) {
  controller_.reset();  // its rows leave the world before the new ones enter
  controller_ = MakeController(world, q0, gains, g_W, law);
}

physics::JointController& AttachedHand::Controller() const {
  if (!controller_) throw std::logic_error("hand '" + description_.name + "': not controlled");
  return *controller_;
}

void AttachedHand::SetFeedforward(const Eigen::VectorXd& tau_ff) {
  Controller().set_feedforward(tau_ff);
}

int AttachedHand::ApplyTorques(double step_s) {
  const int clamped = Controller().ApplyTorques(step_s);
  const Eigen::VectorXd& tau = controller_->added_torques();
  if (have_applied_) {
    applied_ += tau;
  } else {
    applied_ = tau;
  }
  have_applied_ = true;
  return clamped;
}

int AttachedHand::SaturatedJoints() const { return Controller().SaturatedJoints(); }

double AttachedHand::ExplicitStableStep() const { return Controller().explicit_stable_step_s(); }

void AttachedHand::RemoveAppliedTorques() {
  if (!have_applied_) return;
  have_applied_ = false;
  // t + (-t) is exactly 0, so an accumulator that held only our command is exactly clear again,
  // and a user's own torque added in the same step is kept up to one rounding of the sum.
  for (Eigen::Index k = 0; k < applied_.size(); ++k) {
    if (applied_[k] != 0.0) body_->addJointTorque(dof_link_[k], -applied_[k]);
  }
}

const btCollisionObject* AttachedHand::Collider(int link) const {
  if (link == -1) return body_->getBaseCollider();
  if (link < 0 || link >= body_->getNumLinks()) return nullptr;
  return body_->getLink(link).m_collider;
}

std::unique_ptr<AttachedHand> MakeUrdfHand(std::unique_ptr<physics::ArticulatedBody> body,
                                           const std::string& name) {
  HandDescription description = DescribeHand(*body, name);
  return std::make_unique<UrdfHand>(std::move(body), std::move(description));
}

std::unique_ptr<AttachedHand> MakeUserHand(btMultiBody& body, const HandDescription& description) {
  std::string why;
  if (!description.IsValid(body, &why)) {
    throw std::invalid_argument("hand '" + description.name + "': " + why);
  }
  return std::make_unique<UserHand>(body, description);
}

Eigen::Matrix3Xd BulletJacobian(const btMultiBody& body, int link, const Eigen::Vector3d& p_W,
                                const std::vector<int>& dofs, bool angular) {
  const int n = body.getNumDofs();
  btAlignedObjectArray<btScalar> jac;
  jac.resize(6 + n);
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_m;
  Eigen::Matrix3Xd J(3, dofs.size());
  const btVector3 zero(0, 0, 0);
  for (int row = 0; row < 3; ++row) {
    btVector3 e(0, 0, 0);
    e[row] = 1.0;
    // Row `row` of the Jacobian is e^T J: the constraint Jacobian of direction e (linear rows
    // for a point velocity, angular rows for the link's angular velocity). Entries 0..5 are the
    // base's; the joint entries follow in dof order.
    body.fillConstraintJacobianMultiDof(link, ToBullet(p_W), angular ? e : zero, angular ? zero : e,
                                        &jac[0], scratch_r, scratch_v, scratch_m);
    for (size_t c = 0; c < dofs.size(); ++c) J(row, c) = jac[6 + dofs[c]];
  }
  return J;
}

}  // namespace bigrasp::plugin
