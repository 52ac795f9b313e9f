#pragma once
// What bigrasp needs to know about a hand that the user built as a btMultiBody:
// which links carry the fingertip spheres, where the spheres are, which joints move each
// fingertip, and the joint torque limits.

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "bigrasp/physics/articulated_body.h"

namespace bigrasp::plugin {

/// One fingertip of a hand: a sphere fixed to one link, and the joints whose columns form the
/// contact Jacobian.
struct FingertipDescription {
  std::string finger;     ///< names the contact ("index", "thumb"); unique within the hand
  int link = -1;          ///< Bullet link index of the link that carries the sphere (>= 0)
  double radius_m = 0.0;  ///< sphere radius (m), > 0
  /// Sphere centre in the link's Bullet frame Lc, i.e. the link's centre-of-mass frame, the frame
  /// of btMultiBody::localPosToWorld(link, .) (m). For a URDF link frame L: p_LcS = X_LC^-1 p_LS.
  Eigen::Vector3d p_LcS = Eigen::Vector3d::Zero();
  /// Bullet dof indices (btMultibodyLink::m_dofOffset) of the joints whose columns form the contact
  /// Jacobian, root first. Each must be a one-dof revolute or prismatic joint on the chain from the
  /// base to `link`.
  std::vector<int> dofs;
  /// Optional provenance: the joint names (empty, or one per dof) and the link name.
  std::vector<std::string> joint_names;
  std::string link_name;
};

/// A hand the user built: its name, fingertips and torque limits. The description refers to the
/// btMultiBody by Bullet link and dof indices; bigrasp never changes the body's structure.
struct HandDescription {
  std::string name;  ///< the contacts' hand name ("left", "right"); unique within an attachment
  std::vector<FingertipDescription> fingertips;
  /// Torque limit of every dof (N m, or N for a prismatic joint), body.getNumDofs() entries in
  /// Bullet dof order, each > 0 (+inf: no limit). The optimiser's tau_max of a fingertip's joints,
  /// and the controller's clamp of every joint.
  Eigen::VectorXd tau_max;

  /// Checks the description against `body`: a name, at least one fingertip, unique finger
  /// names, links and dofs in range, one-dof revolute/prismatic joints that are ancestors of the
  /// fingertip link (or the link itself), finite positive radii, tau_max size and values. On
  /// failure writes a message naming the field ("fingertips[2].dofs[1]: ...") and returns false.
  bool IsValid(const btMultiBody& body, std::string* why) const;
};

/// The description of a hand loaded by bigrasp (physics::LoadUrdf): its fingertips
/// (physics::FindFingertips, sphere centres moved into the link's centre-of-mass frame), their
/// chains' dofs and joint names, and the URDF effort limits as tau_max (a joint without an effort
/// limit gets +inf, which IsValid accepts but the optimiser does not: give it one).
HandDescription DescribeHand(const physics::ArticulatedBody& body, const std::string& name);

}  // namespace bigrasp::plugin
