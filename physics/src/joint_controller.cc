#include "bigrasp/physics/joint_controller.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "bigrasp/physics/kinematics.h"

namespace bigrasp::physics {
namespace {

void CheckSize(const Eigen::Ref<const Eigen::VectorXd>& v, int n, const char* what) {
  if (v.size() != n) {
    throw std::invalid_argument(std::string("JointController: ") + what + " has " +
                                std::to_string(v.size()) + " entries, the body has " +
                                std::to_string(n) + " dofs");
  }
}

}  // namespace

JointController::JointController(ArticulatedBody& body, const Eigen::Ref<const Eigen::VectorXd>& q0,
                                 const Eigen::Ref<const Eigen::VectorXd>& tau_max,
                                 const JointGains& gains, const Eigen::Vector3d& gravity_W)
    : body_(&body), q0_(q0), tau_max_(tau_max), gains_(gains), gravity_W_(gravity_W) {
  const int n = body.num_dofs();
  CheckSize(q0, n, "q0");
  CheckSize(tau_max, n, "tau_max");
  if (!q0.allFinite()) throw std::invalid_argument("JointController: q0 is not finite");
  for (int k = 0; k < n; ++k) {
    // +inf is allowed (no clamp); NaN and non-positive limits are not.
    if (!(tau_max[k] > 0.0)) {
      throw std::invalid_argument("JointController: tau_max[" + std::to_string(k) +
                                  "] must be > 0 (or +inf)");
    }
  }
  if (!std::isfinite(gains.kp) || !std::isfinite(gains.kd) || gains.kp < 0.0 || gains.kd < 0.0) {
    throw std::invalid_argument("JointController: gains must be finite and >= 0");
  }
  if (!gravity_W.allFinite()) throw std::invalid_argument("JointController: gravity not finite");
  tau_ff_ = Eigen::VectorXd::Zero(n);
  tau_raw_ = Eigen::VectorXd::Zero(n);
  tau_cmd_ = Eigen::VectorXd::Zero(n);
  dof_link_.assign(n, -1);
  for (int link = 0; link < body.num_links(); ++link) {
    const int dof = body.LinkDof(link);
    if (dof >= 0) dof_link_[dof] = link;
  }
}

void JointController::set_feedforward(const Eigen::Ref<const Eigen::VectorXd>& tau_ff) {
  CheckSize(tau_ff, body_->num_dofs(), "tau_ff");
  if (!tau_ff.allFinite()) throw std::invalid_argument("JointController: tau_ff not finite");
  tau_ff_ = tau_ff;
}

int JointController::ApplyTorques() {
  const Eigen::VectorXd q = body_->GetJointPositions();
  const Eigen::VectorXd qdot = body_->GetJointVelocities();
  const Eigen::VectorXd tau_g = GravityTorques(*body_, gravity_W_);
  tau_raw_ = tau_ff_ + tau_g + gains_.kp * (q0_ - q) - gains_.kd * qdot;
  int clamped = 0;
  btMultiBody& mb = body_->multibody();
  for (int k = 0; k < tau_raw_.size(); ++k) {
    const double limit = tau_max_[k];
    double tau = tau_raw_[k];
    if (tau > limit) {
      tau = limit;
      ++clamped;
    } else if (tau < -limit) {
      tau = -limit;
      ++clamped;
    }
    tau_cmd_[k] = tau;
    mb.addJointTorque(dof_link_[k], tau);
  }
  return clamped;
}

}  // namespace bigrasp::physics
