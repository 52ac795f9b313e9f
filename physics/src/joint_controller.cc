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
                                 const JointGains& gains, const Eigen::Vector3d& gravity_W,
                                 ImpedanceLaw law)
    : JointController(body.multibody(), &body, nullptr, q0, tau_max, gains, gravity_W, law) {}

JointController::JointController(btMultiBodyDynamicsWorld& world, btMultiBody& body,
                                 const Eigen::Ref<const Eigen::VectorXd>& q0,
                                 const Eigen::Ref<const Eigen::VectorXd>& tau_max,
                                 const JointGains& gains, const Eigen::Vector3d& gravity_W,
                                 ImpedanceLaw law)
    : JointController(body, nullptr, &world, q0, tau_max, gains, gravity_W, law) {}

JointController::JointController(btMultiBody& body, const ArticulatedBody* articulated,
                                 btMultiBodyDynamicsWorld* world,
                                 const Eigen::Ref<const Eigen::VectorXd>& q0,
                                 const Eigen::Ref<const Eigen::VectorXd>& tau_max,
                                 const JointGains& gains, const Eigen::Vector3d& gravity_W,
                                 ImpedanceLaw law)
    : body_(&body),
      articulated_(articulated),
      world_(world),
      q0_(q0),
      tau_max_(tau_max),
      gains_(gains),
      gravity_W_(gravity_W),
      law_(law) {
  Init();
}

JointController::~JointController() = default;

void JointController::Init() {
  const int n = body_->getNumDofs();
  CheckSize(q0_, n, "q0");
  CheckSize(tau_max_, n, "tau_max");
  if (!q0_.allFinite()) throw std::invalid_argument("JointController: q0 is not finite");
  for (int k = 0; k < n; ++k) {
    // +inf is allowed (no clamp); NaN and non-positive limits are not.
    if (!(tau_max_[k] > 0.0)) {
      throw std::invalid_argument("JointController: tau_max[" + std::to_string(k) +
                                  "] must be > 0 (or +inf)");
    }
  }
  if (!std::isfinite(gains_.kp) || !std::isfinite(gains_.kd) || gains_.kp < 0.0 ||
      gains_.kd < 0.0) {
    throw std::invalid_argument("JointController: gains must be finite and >= 0");
  }
  if (!gravity_W_.allFinite()) throw std::invalid_argument("JointController: gravity not finite");
  dof_link_.assign(n, -1);
  for (int link = 0; link < body_->getNumLinks(); ++link) {
    const btMultibodyLink& l = body_->getLink(link);
    if (l.m_dofCount == 1) {
      dof_link_[l.m_dofOffset] = link;
    } else if (l.m_dofCount != 0) {
      throw std::invalid_argument("JointController: link " + std::to_string(link) + " has " +
                                  std::to_string(l.m_dofCount) + " dofs (one or none allowed)");
    }
  }
  tau_ff_ = Eigen::VectorXd::Zero(n);
  tau_raw_ = Eigen::VectorXd::Zero(n);
  tau_added_ = Eigen::VectorXd::Zero(n);
  explicit_stable_step_s_ = LargestStableStep(*body_, gains_, ImpedanceLaw::kExplicit);
}

bool JointController::UseImplicit(double step_s) const {
  switch (law_) {
    case ImpedanceLaw::kImplicit:
      return true;
    case ImpedanceLaw::kExplicit:
      return false;
    case ImpedanceLaw::kAuto:
      return step_s > kAutoExplicitFraction * explicit_stable_step_s_;
  }
  return false;
}

void JointController::set_feedforward(const Eigen::Ref<const Eigen::VectorXd>& tau_ff) {
  CheckSize(tau_ff, body_->getNumDofs(), "tau_ff");
  if (!tau_ff.allFinite()) throw std::invalid_argument("JointController: tau_ff not finite");
  tau_ff_ = tau_ff;
}

int JointController::ApplyTorques(double step_s) {
  if (!(step_s > 0.0) || !std::isfinite(step_s)) {
    throw std::invalid_argument("JointController::ApplyTorques: step_s must be finite and > 0");
  }
  implicit_step_ = UseImplicit(step_s);
  if (implicit_step_ && !implicit_) {
    btMultiBodyDynamicsWorld* world = articulated_ ? articulated_->world() : world_;
    if (world == nullptr) {
      throw std::logic_error("JointController: the implicit law needs the body in a world");
    }
    implicit_ = std::make_unique<ImplicitJointImpedance>(*world, *body_);
    implicit_->SetTarget(q0_, gains_);
  }
  if (implicit_) implicit_->SetActive(implicit_step_);
  const int n = body_->getNumDofs();
  Eigen::VectorXd q(n), qdot(n);
  for (int k = 0; k < n; ++k) {
    q[k] = body_->getJointPos(dof_link_[k]);
    qdot[k] = body_->getJointVel(dof_link_[k]);
  }
  const Eigen::VectorXd tau_g =
      articulated_ ? GravityTorques(*articulated_, gravity_W_) : GravityTorques(*body_, gravity_W_);
  tau_raw_ = tau_ff_ + tau_g + gains_.kp * (q0_ - q) - gains_.kd * qdot;
  tau_added_ = implicit_step_ ? Eigen::VectorXd(tau_ff_ + tau_g) : tau_raw_;
  explicit_clamped_ = 0;
  for (int k = 0; k < n; ++k) {
    const double limit = tau_max_[k];
    double& tau = tau_added_[k];
    if (tau > limit) {
      tau = limit;
      ++explicit_clamped_;
    } else if (tau < -limit) {
      tau = -limit;
      ++explicit_clamped_;
    }
    body_->addJointTorque(dof_link_[k], tau);
  }
  if (implicit_step_) implicit_->SetTorqueBounds(-tau_max_ - tau_added_, tau_max_ - tau_added_);
  return explicit_clamped_;
}

Eigen::VectorXd JointController::last_command() const {
  if (!implicit_step_) return tau_added_;
  return tau_added_ + implicit_->LastTorques();
}

int JointController::SaturatedJoints() const {
  if (!implicit_step_) return explicit_clamped_;
  // A joint whose explicit part is clamped leaves its row a bound of 0: it counts once.
  int n = 0;
  for (Eigen::Index k = 0; k < tau_added_.size(); ++k) {
    if (std::abs(tau_added_[k]) >= tau_max_[k] || implicit_->RowSaturated(k)) ++n;
  }
  return n;
}

}  // namespace bigrasp::physics
