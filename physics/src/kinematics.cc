#include "bigrasp/physics/kinematics.h"

#include <stdexcept>

#include "bigrasp/physics/internal/bullet_eigen_conversions.h"

namespace bigrasp::physics {
namespace {

using internal::ToBullet;
using internal::ToEigen;

bool IsAncestorOrSelf(const btMultiBody& mb, int ancestor, int link) {
  for (int i = link; i != -1; i = mb.getParent(i)) {
    if (i == ancestor) return true;
  }
  return false;
}

// World-frame axis and a point on it for the joint of Bullet link `j` (current configuration),
// from Bullet's own joint data: the motion-subspace axis in the link's CoM frame and the
// pivot-to-CoM offset m_dVector.
struct JointAxis_W {
  bool revolute = true;
  Eigen::Vector3d a_W;      // unit axis
  Eigen::Vector3d pivot_W;  // a point on the axis (revolute)
};

JointAxis_W AxisOf(const btMultiBody& mb, int j) {
  const btMultibodyLink& link = mb.getLink(j);
  JointAxis_W out;
  switch (link.m_jointType) {
    case btMultibodyLink::eRevolute:
      out.revolute = true;
      out.a_W = ToEigen(mb.localDirToWorld(j, link.getAxisTop(0)));
      out.pivot_W = ToEigen(mb.localPosToWorld(j, -link.m_dVector));
      break;
    case btMultibodyLink::ePrismatic:
      out.revolute = false;
      out.a_W = ToEigen(mb.localDirToWorld(j, link.getAxisBottom(0)));
      out.pivot_W = Eigen::Vector3d::Zero();
      break;
    default:
      throw std::logic_error("kinematics: dof on a joint that is neither revolute nor prismatic");
  }
  return out;
}

void CheckDofs(const ArticulatedBody& body, const std::vector<int>& dofs) {
  for (int d : dofs) {
    if (d < 0 || d >= body.num_dofs()) {
      throw std::out_of_range(body.source_path() + ": dof index " + std::to_string(d) +
                              " out of range");
    }
  }
}

int DofLink(const ArticulatedBody& body, int dof) {
  // dof -> Bullet link: Bullet stores the first dof of each link in m_dofOffset.
  const btMultiBody& mb = body.multibody();
  for (int i = 0; i < mb.getNumLinks(); ++i) {
    if (mb.getLink(i).m_dofCount > 0 && mb.getLink(i).m_dofOffset == dof) return i;
  }
  throw std::out_of_range("kinematics: no link for dof " + std::to_string(dof));
}

std::string StripSuffix(const std::string& name) {
  for (const char* suffix : {"_fingertip", "_tip", "tip", "_link"}) {
    const std::string s(suffix);
    if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) {
      return name.substr(0, name.size() - s.size());
    }
  }
  return name;
}

// The 3 x dofs.size() Jacobian of `link`: column c is column(axis) for the joint of dofs[c] when
// that joint moves the link (is the link or an ancestor of it), and zero otherwise.
template <typename Column>
Eigen::Matrix3Xd JacobianOfLink(const ArticulatedBody& body, int link, const std::vector<int>& dofs,
                                Column column) {
  body.link(link);  // range check
  CheckDofs(body, dofs);
  const btMultiBody& mb = body.multibody();
  Eigen::Matrix3Xd J = Eigen::Matrix3Xd::Zero(3, dofs.size());
  for (std::size_t c = 0; c < dofs.size(); ++c) {
    const int j = DofLink(body, dofs[c]);
    if (IsAncestorOrSelf(mb, j, link)) J.col(c) = column(AxisOf(mb, j));
  }
  return J;
}

}  // namespace

Eigen::Matrix3Xd PointJacobian(const ArticulatedBody& body, int link, const Eigen::Vector3d& p_W,
                               const std::vector<int>& dofs) {
  return JacobianOfLink(body, link, dofs, [&p_W](const JointAxis_W& axis) -> Eigen::Vector3d {
    return axis.revolute ? Eigen::Vector3d(axis.a_W.cross(p_W - axis.pivot_W)) : axis.a_W;
  });
}

Eigen::Matrix3Xd AngularJacobian(const ArticulatedBody& body, int link,
                                 const std::vector<int>& dofs) {
  return JacobianOfLink(body, link, dofs, [](const JointAxis_W& axis) -> Eigen::Vector3d {
    return axis.revolute ? axis.a_W : Eigen::Vector3d::Zero();
  });
}

Eigen::VectorXd GravityTorques(const ArticulatedBody& body, const Eigen::Vector3d& g_W) {
  return GravityTorques(body.multibody(), g_W);
}

Eigen::VectorXd GravityTorques(const btMultiBody& mb, const Eigen::Vector3d& g_W) {
  // Gravity's generalised force is sum_i J_com,i^T m_i g; the balancing torque is its negative.
  // Summed per joint over the links it moves (its subtree) instead of per link over its chain,
  // and with every link frame from one forward pass over Bullet's parent-to-link rotations and
  // offsets (the recurrence of btMultiBody::updateCollisionObjectWorldTransforms) instead of a
  // walk to the root per query (localPosToWorld): the hold loop calls this every step.
  const int n = mb.getNumLinks();
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(mb.getNumDofs());
  // Link k's CoM frame: R_WL[k] (link to world) and its origin p_WL[k]; Bullet numbers a link
  // after its parent, so one forward pass reaches every link.
  btAlignedObjectArray<btMatrix3x3> R_WL;
  btAlignedObjectArray<btVector3> p_WL;
  R_WL.resize(n);
  p_WL.resize(n);
  const btMatrix3x3 R_WBase(mb.getWorldToBaseRot().inverse());
  const btVector3 p_WBase = mb.getBasePos();
  std::vector<double> M(n, 0.0);                               // subtree mass (kg)
  std::vector<Eigen::Vector3d> S(n, Eigen::Vector3d::Zero());  // subtree sum of m_i c_i (kg m)
  for (int i = 0; i < n; ++i) {
    const int parent = mb.getParent(i);
    if (parent >= i) throw std::logic_error("kinematics: a link numbered before its parent");
    const btMatrix3x3& R_WP = parent < 0 ? R_WBase : R_WL[parent];
    const btVector3& p_WP = parent < 0 ? p_WBase : p_WL[parent];
    // getRVector: the parent's origin to this link's origin, in this link's frame.
    R_WL[i] = R_WP * btMatrix3x3(mb.getParentToLocalRot(i).inverse());
    p_WL[i] = p_WP + R_WL[i] * mb.getRVector(i);
    M[i] = mb.getLinkMass(i);
    // Bullet's link frame is the link's centre-of-mass frame.
    S[i] = M[i] * ToEigen(p_WL[i]);
  }
  for (int i = n - 1; i >= 0; --i) {
    const int parent = mb.getParent(i);
    if (parent >= 0) {
      M[parent] += M[i];
      S[parent] += S[i];
    }
  }
  for (int j = 0; j < n; ++j) {
    const btMultibodyLink& link = mb.getLink(j);
    if (link.m_dofCount == 0) continue;
    if (link.m_dofCount != 1) {
      throw std::logic_error("kinematics: a joint with more than one dof");
    }
    double generalised = 0.0;
    switch (link.m_jointType) {
      case btMultibodyLink::eRevolute: {
        const Eigen::Vector3d a_W = ToEigen(R_WL[j] * link.getAxisTop(0));
        // m_dVector: the joint pivot to this link's CoM, in this link's frame.
        const Eigen::Vector3d pivot_W = ToEigen(p_WL[j] - R_WL[j] * link.m_dVector);
        generalised = a_W.dot((S[j] - M[j] * pivot_W).cross(g_W));
        break;
      }
      case btMultibodyLink::ePrismatic:
        generalised = ToEigen(R_WL[j] * link.getAxisBottom(0)).dot(M[j] * g_W);
        break;
      default:
        throw std::logic_error("kinematics: dof on a joint that is neither revolute nor prismatic");
    }
    tau[link.m_dofOffset] = -generalised;
  }
  return tau;
}

std::vector<Fingertip> FindFingertips(const ArticulatedBody& body) {
  std::vector<Fingertip> tips;
  const std::vector<LinkSphere> spheres = body.Spheres();
  const std::vector<DeclaredFingertip>& declared = body.declared_fingertips();
  for (int i = 0; i < body.num_links(); ++i) {
    const DeclaredFingertip* named = nullptr;
    for (const DeclaredFingertip& d : declared) {
      if (d.link_index == i) named = &d;
    }
    if (!declared.empty() && named == nullptr) continue;
    if (declared.empty() && !body.link(i).children.empty()) continue;
    const LinkSphere* best = nullptr;
    for (const LinkSphere& s : spheres) {
      if (s.link_index == i && (best == nullptr || s.radius_m > best->radius_m)) best = &s;
    }
    if (best == nullptr) continue;
    Fingertip tip;
    tip.link = body.link(i).name;
    tip.link_index = i;
    tip.finger = StripSuffix(tip.link);
    for (const char* prefix : {"left_", "right_"}) {
      const std::string p(prefix);
      if (tip.finger.size() > p.size() && tip.finger.compare(0, p.size(), p) == 0) {
        tip.finger = tip.finger.substr(p.size());
        break;
      }
    }
    if (named != nullptr) tip.finger = named->finger;
    tip.radius_m = best->radius_m;
    tip.p_LS = best->p_LS;
    tip.dofs = body.ChainDofs(i);
    const std::vector<std::string> names = body.MovableJointNames();
    for (int d : tip.dofs) tip.joints.push_back(names[d]);
    tips.push_back(tip);
  }
  return tips;
}

Eigen::Vector3d TipCenter_W(const ArticulatedBody& body, const Fingertip& tip) {
  return body.X_WL(tip.link_index) * tip.p_LS;
}

}  // namespace bigrasp::physics
