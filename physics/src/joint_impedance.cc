#include "bigrasp/physics/joint_impedance.h"

#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace bigrasp::physics {

const char* ToString(ImpedanceLaw law) {
  switch (law) {
    case ImpedanceLaw::kAuto:
      return "auto";
    case ImpedanceLaw::kImplicit:
      return "implicit";
    case ImpedanceLaw::kExplicit:
      return "explicit";
  }
  return "?";
}

bool ParseImpedanceLaw(const std::string& s, ImpedanceLaw* law) {
  if (s == "auto") {
    *law = ImpedanceLaw::kAuto;
  } else if (s == "implicit") {
    *law = ImpedanceLaw::kImplicit;
  } else if (s == "explicit") {
    *law = ImpedanceLaw::kExplicit;
  } else {
    return false;
  }
  return true;
}

double ExplicitStableStep(double inertia, const JointGains& gains) {
  const double kp = gains.kp;
  const double kd = gains.kd;
  if (kp <= 0.0 && kd <= 0.0) return std::numeric_limits<double>::infinity();
  return 4.0 * inertia / (kd + std::sqrt(kd * kd + 4.0 * kp * inertia));
}

Eigen::MatrixXd JointSpaceMassMatrix(const btMultiBody& body) {
  const int n = body.getNumDofs();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  btAlignedObjectArray<btScalar> jac;
  jac.resize(6 + n);
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_m;
  const btVector3 zero(0, 0, 0);
  Eigen::MatrixXd J_v(3, n);
  Eigen::MatrixXd J_w(3, n);
  for (int link = 0; link < body.getNumLinks(); ++link) {
    const btVector3 p_W = body.localPosToWorld(link, zero);
    for (int row = 0; row < 3; ++row) {
      btVector3 e(0, 0, 0);
      e[row] = 1.0;
      body.fillConstraintJacobianMultiDof(link, p_W, zero, e, &jac[0], scratch_r, scratch_v,
                                          scratch_m);
      for (int k = 0; k < n; ++k) J_v(row, k) = jac[6 + k];
      body.fillConstraintJacobianMultiDof(link, p_W, e, zero, &jac[0], scratch_r, scratch_v,
                                          scratch_m);
      for (int k = 0; k < n; ++k) J_w(row, k) = jac[6 + k];
    }
    // Bullet's link frame is the link's principal centre-of-mass frame: I_W = R diag(I) R'.
    const btMatrix3x3 R_WL = body.localFrameToWorld(link, btMatrix3x3::getIdentity());
    Eigen::Matrix3d R;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R(i, j) = R_WL[i][j];
    const btVector3& I_L = body.getLinkInertia(link);
    const Eigen::Matrix3d I_W =
        R * Eigen::Vector3d(I_L[0], I_L[1], I_L[2]).asDiagonal() * R.transpose();
    M.noalias() += body.getLinkMass(link) * J_v.transpose() * J_v;
    M.noalias() += J_w.transpose() * I_W * J_w;
  }
  return M;
}

double LargestStableStep(const btMultiBody& body, const JointGains& gains, ImpedanceLaw law) {
  if (law != ImpedanceLaw::kExplicit || body.getNumDofs() == 0)
    return std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd M = JointSpaceMassMatrix(body);
  const double smallest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M, Eigen::EigenvaluesOnly)
                              .eigenvalues()
                              .minCoeff();
  return ExplicitStableStep(std::max(smallest, 0.0), gains);
}

namespace internal {

// One soft joint row (the class comment of ImplicitJointImpedance has the law). Bullet's
// sequential-impulse row update is
//   delta = rhs - cfm lambda - jacDiagABInv (J dv),
// so at convergence lambda cfm + jacDiagABInv (v' - v_free) = rhs. With A = J M^-1 J' (Bullet's
// own 1 / jacDiagABInv of a hard row), gamma = 1 / (h (h Kp + Kd)) and
// b = Kp (q0 - q) / (h Kp + Kd), the choice jacDiagABInv = 1 / (A + gamma),
// cfm = gamma jacDiagABInv and rhs = (b - v_free) jacDiagABInv makes that v' + gamma lambda = b.
class ImpedanceRow final : public btMultiBodyConstraint {
 public:
  ImpedanceRow(btMultiBody* body, int link)
      : btMultiBodyConstraint(body, body, link, body->getLink(link).m_parent, 1, true,
                              MULTIBODY_CONSTRAINT_1DOF_JOINT_MOTOR) {}

  void Set(double q0, const JointGains& gains) {
    q0_ = q0;
    gains_ = gains;
  }
  void set_active(bool active) { active_ = active; }
  void SetBounds(double lower, double upper) {
    lower_ = lower;
    upper_ = upper;
  }
  double last_torque() const { return last_h_ > 0.0 ? AppliedImpulse() / last_h_ : 0.0; }
  bool last_saturated() const {
    if (!(last_h_ > 0.0)) return false;
    const double impulse = AppliedImpulse();
    return impulse <= lower_ * last_h_ || impulse >= upper_ * last_h_;
  }

  void finalizeMultiDof() override {
    allocateJacobiansMultiDof();
    jacobianA(0)[6 + m_bodyA->getLink(m_linkA).m_dofOffset] = 1;
    m_numDofsFinalized = m_jacSizeBoth;
  }
  int getIslandIdA() const override { return IslandOf(m_bodyA, m_linkA); }
  int getIslandIdB() const override { return IslandOf(m_bodyB, m_linkB); }
  void debugDraw(btIDebugDraw*) override {}

  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override {
    if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
    internalSetAppliedImpulse(0, 0.0);
    last_h_ = 0.0;
    const double h = info.m_timeStep;
    const double compliance = h * (h * gains_.kp + gains_.kd);  // 1 / gamma
    if (!active_ || !(compliance > 0.0) || !(h > 0.0)) return;
    btMultiBodySolverConstraint& row = rows.expandNonInitializing();
    const btVector3 zero(0, 0, 0);
    const double v_free =
        fillMultiBodyConstraint(row, data, jacobianA(0), jacobianB(0), zero, zero, zero, zero, 0.0,
                                info, lower_ * h, upper_ * h, false, 1.0, false, 0.0);
    const double q = m_bodyA->getJointPos(m_linkA);
    const double gamma = 1.0 / compliance;
    const double b = gains_.kp * (q0_ - q) / (h * gains_.kp + gains_.kd);
    const double A = row.m_jacDiagABInv > 0.0 ? 1.0 / row.m_jacDiagABInv : 0.0;
    row.m_jacDiagABInv = 1.0 / (A + gamma);
    row.m_cfm = gamma * row.m_jacDiagABInv;
    row.m_rhs = (b - v_free) * row.m_jacDiagABInv;
    row.m_rhsPenetration = 0.0;
    row.m_orgConstraint = this;
    row.m_orgDofIndex = 0;
    last_h_ = h;
  }

 private:
  // The solver's impulse of the last step (internalSetAppliedImpulse writes row 0 of m_data;
  // Bullet's getAppliedImpulse is not const).
  double AppliedImpulse() const { return m_data[0]; }
  // The simulation island of the row: its link's collider's, or, for a link without one, that
  // of any other moving link of the body (Bullet joins a multibody's link colliders into one
  // island). A row of island -1 would be left out of a world that splits its islands.
  static int IslandOf(const btMultiBody* body, int link) {
    auto tag = [](const btMultiBodyLinkCollider* c) { return c ? c->getIslandTag() : -1; };
    const int own = tag(link < 0 ? body->getBaseCollider() : body->getLink(link).m_collider);
    if (own >= 0) return own;
    for (int other = 0; other < body->getNumLinks(); ++other) {
      const int t = tag(body->getLink(other).m_collider);
      if (t >= 0) return t;
    }
    return tag(body->getBaseCollider());
  }

  bool active_ = true;
  double q0_ = 0.0;
  JointGains gains_;
  double lower_ = -std::numeric_limits<double>::infinity();
  double upper_ = std::numeric_limits<double>::infinity();
  double last_h_ = 0.0;  // the step of the last created row; 0 when none was created
};

}  // namespace internal

ImplicitJointImpedance::ImplicitJointImpedance(btMultiBodyDynamicsWorld& world, btMultiBody& body)
    : world_(&world) {
  rows_.resize(body.getNumDofs());
  for (int link = 0; link < body.getNumLinks(); ++link) {
    const btMultibodyLink& l = body.getLink(link);
    if (l.m_dofCount == 0) continue;
    if (l.m_dofCount != 1 || (l.m_jointType != btMultibodyLink::eRevolute &&
                              l.m_jointType != btMultibodyLink::ePrismatic)) {
      throw std::invalid_argument("ImplicitJointImpedance: link " + std::to_string(link) +
                                  " has a joint that is not revolute or prismatic");
    }
    rows_[l.m_dofOffset] = std::make_unique<internal::ImpedanceRow>(&body, link);
  }
  for (auto& row : rows_) world_->addMultiBodyConstraint(row.get());
}

ImplicitJointImpedance::~ImplicitJointImpedance() {
  for (auto& row : rows_) world_->removeMultiBodyConstraint(row.get());
}

void ImplicitJointImpedance::SetTarget(const Eigen::Ref<const Eigen::VectorXd>& q0,
                                       const JointGains& gains) {
  if (q0.size() != static_cast<Eigen::Index>(rows_.size())) {
    throw std::invalid_argument("ImplicitJointImpedance: q0 has the wrong size");
  }
  for (size_t k = 0; k < rows_.size(); ++k) rows_[k]->Set(q0[k], gains);
}

void ImplicitJointImpedance::SetActive(bool active) {
  for (auto& row : rows_) row->set_active(active);
}

void ImplicitJointImpedance::SetTorqueBounds(const Eigen::Ref<const Eigen::VectorXd>& lower,
                                             const Eigen::Ref<const Eigen::VectorXd>& upper) {
  const auto n = static_cast<Eigen::Index>(rows_.size());
  if (lower.size() != n || upper.size() != n) {
    throw std::invalid_argument("ImplicitJointImpedance: bounds have the wrong size");
  }
  for (Eigen::Index k = 0; k < n; ++k) rows_[k]->SetBounds(lower[k], upper[k]);
}

Eigen::VectorXd ImplicitJointImpedance::LastTorques() const {
  Eigen::VectorXd tau(rows_.size());
  for (size_t k = 0; k < rows_.size(); ++k) tau[k] = rows_[k]->last_torque();
  return tau;
}

bool ImplicitJointImpedance::RowSaturated(Eigen::Index k) const {
  return rows_.at(static_cast<size_t>(k))->last_saturated();
}

}  // namespace bigrasp::physics
