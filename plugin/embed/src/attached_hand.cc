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
  ~UrdfHand() override { owned_->RemoveFromWorld(); }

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

  void StartControl(const Eigen::VectorXd& q0, const physics::JointGains& gains,
                    const Eigen::Vector3d& g_W) override {
    controller_ =
        std::make_unique<physics::JointController>(*owned_, q0, description().tau_max, gains, g_W);
  }
  void SetFeedforward(const Eigen::VectorXd& tau_ff) override {
    Controller().set_feedforward(tau_ff);
  }
  int ApplyTorques() override {
    const int clamped = Controller().ApplyTorques();
    RecordApplied(controller_->last_command());
    return clamped;
  }
  void StopControl() override { controller_.reset(); }
  void RemoveFromWorld() override { owned_->RemoveFromWorld(); }

 private:
  physics::JointController& Controller() {
    if (!controller_) throw std::logic_error("UrdfHand: controller not started");
    return *controller_;
  }

  std::unique_ptr<physics::ArticulatedBody> owned_;
  std::vector<physics::Fingertip> tips_;
  std::unique_ptr<physics::JointController> controller_;
};

// User-built hand: Bullet's own Jacobian, and the validator's control law
//   tau = tau_ff + tau_g(q) + Kp (q0 - q) - Kd qdot, clamped to +-tau_max,
// (physics::JointController, which needs an ArticulatedBody) on the bare btMultiBody.
class UserHand final : public AttachedHand {
 public:
  UserHand(btMultiBody& body, HandDescription description)
      : AttachedHand(body, std::move(description)) {}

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

  void StartControl(const Eigen::VectorXd& q0, const physics::JointGains& gains,
                    const Eigen::Vector3d& g_W) override {
    if (q0.size() != num_dofs() || !q0.allFinite()) {
      throw std::invalid_argument("UserHand: q0 needs " + std::to_string(num_dofs()) +
                                  " finite entries");
    }
    q0_ = q0;
    gains_ = gains;
    g_W_ = g_W;
    tau_ff_ = Eigen::VectorXd::Zero(num_dofs());
    started_ = true;
  }
  void SetFeedforward(const Eigen::VectorXd& tau_ff) override {
    if (tau_ff.size() != num_dofs() || !tau_ff.allFinite()) {
      throw std::invalid_argument("UserHand: tau_ff needs " + std::to_string(num_dofs()) +
                                  " finite entries");
    }
    tau_ff_ = tau_ff;
  }
  int ApplyTorques() override {
    if (!started_) throw std::logic_error("UserHand: controller not started");
    btMultiBody& mb = body();
    const Eigen::VectorXd tau_g = physics::GravityTorques(mb, g_W_);
    const Eigen::VectorXd& tau_max = description().tau_max;
    int clamped = 0;
    Eigen::VectorXd applied(num_dofs());
    for (int k = 0; k < num_dofs(); ++k) {
      const int link = dof_link(k);
      const double raw = tau_ff_[k] + tau_g[k] + gains_.kp * (q0_[k] - mb.getJointPos(link)) -
                         gains_.kd * mb.getJointVel(link);
      double tau = raw;
      if (tau > tau_max[k]) tau = tau_max[k];
      if (tau < -tau_max[k]) tau = -tau_max[k];
      if (tau != raw) ++clamped;
      mb.addJointTorque(link, tau);
      applied[k] = tau;
    }
    RecordApplied(applied);
    return clamped;
  }
  void StopControl() override { started_ = false; }

 private:
  bool started_ = false;
  Eigen::VectorXd q0_;
  physics::JointGains gains_;
  Eigen::Vector3d g_W_ = Eigen::Vector3d::Zero();
  Eigen::VectorXd tau_ff_;
};

}  // namespace

AttachedHand::AttachedHand(btMultiBody& body, HandDescription description)
    : body_(&body), description_(std::move(description)) {
  dof_link_.assign(body.getNumDofs(), -1);
  for (int i = 0; i < body.getNumLinks(); ++i) {
    if (body.getLink(i).m_dofCount == 1) dof_link_[body.getLink(i).m_dofOffset] = i;
  }
}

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
