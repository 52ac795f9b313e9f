#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "bigrasp/physics/articulated_body.h"

namespace bigrasp::physics {

/// Kinematics taken from the same btMultiBody that is simulated: Bullet's cached link frames
/// (btMultiBody::localPosToWorld / localFrameToWorld, kept current by setJointPos and by each
/// simulation step) and Bullet's joint axes and pivots. All results are in the world frame.

/// World-frame translational Jacobian (3 x dofs.size()) of the material point of `link` that is
/// currently at p_W, with respect to the joint positions listed in `dofs` (dof indices). Columns
/// of dofs that are not ancestors of `link` are zero. Units: m/rad (revolute), 1 (prismatic).
Eigen::Matrix3Xd PointJacobian(const ArticulatedBody& body, int link, const Eigen::Vector3d& p_W,
                               const std::vector<int>& dofs);

/// World-frame angular-velocity Jacobian (3 x dofs.size()) of `link` (zero columns for
/// prismatic joints and non-ancestors).
Eigen::Matrix3Xd AngularJacobian(const ArticulatedBody& body, int link,
                                 const std::vector<int>& dofs);

/// Joint torques (num_dofs, N m or N) that exactly balance the links' own weight at the
/// current configuration: tau_g = -sum_links J_com^T m g_W. Applying +tau_g
/// (btMultiBody::addJointTorque) with zero velocity gives zero joint acceleration.
Eigen::VectorXd GravityTorques(const ArticulatedBody& body, const Eigen::Vector3d& g_W);

/// The same for any btMultiBody whose moving joints are revolute or prismatic (one dof each;
/// fixed joints allowed), e.g. a hand in a user's world: getNumDofs() torques in Bullet's dof
/// order (N m or N), from Bullet's cached link frames. O(links): one pass accumulates each
/// subtree's mass and first mass moment, and a joint's torque is its axis against the subtree's
/// weight, tau_j = -a_j . ((S_j - M_j p_j) x g_W) (revolute, p_j on the axis) or
/// -a_j . (M_j g_W) (prismatic).
Eigen::VectorXd GravityTorques(const btMultiBody& mb, const Eigen::Vector3d& g_W);

/// A fingertip: a leaf link carrying a sphere collider, with the movable-joint chain to it.
struct Fingertip {
  std::string finger;   ///< finger name derived from the link name (see FindFingertips)
  std::string link;     ///< URDF name of the fingertip link
  int link_index = -1;  ///< its Bullet link index
  double radius_m = 0.0;
  Eigen::Vector3d p_LS = Eigen::Vector3d::Zero();  ///< sphere centre in the link frame (m)
  std::vector<int> dofs;            ///< dof indices from the root to the tip, root first
  std::vector<std::string> joints;  ///< the URDF names of those joints
};

/// Fingertips of a body. Rule: a link is a fingertip if it is a leaf of the URDF tree (no child
/// links) and carries at least one sphere collider; with several spheres the largest is the tip
/// (the first in URDF order on ties). Returned in Bullet link order. The finger name is the link
/// name without a trailing "_fingertip", "_tip", "tip" or "_link" (e.g. "index_tip" -> "index");
/// a link name without such a suffix is used as is; a leading "left_" or "right_" is then removed
/// too ("right_index_tip" -> "index"), since the hand is named separately. A body loaded with
/// UrdfLoadOptions::fingertips has exactly those fingertips instead (declared_fingertips(): the
/// user's finger names, leaf links or not, each link's largest sphere).
std::vector<Fingertip> FindFingertips(const ArticulatedBody& body);

/// World position of a fingertip sphere's centre at the body's current configuration.
Eigen::Vector3d TipCenter_W(const ArticulatedBody& body, const Fingertip& tip);

}  // namespace bigrasp::physics
