#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace bigrasp::gfo {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Soft-finger (torsional) contact data: the fingertip may also apply a moment
/// m_n about the contact normal with |m_n| <= gamma * f_n.
struct SoftFinger {
  double gamma_m = 0.0;  ///< torsional friction radius gamma (m)
  Eigen::Matrix3Xd
      Jr_W;  ///< rotational Jacobian of the fingertip link (rad/s per joint rate), 3 x m
};

/// One fingertip contact on the object, everything expressed in the world frame W.
struct Contact {
  std::string hand;                                   ///< e.g. "left", "right"
  std::string finger;                                 ///< e.g. "index", "thumb"
  Eigen::Vector3d p_WC = Eigen::Vector3d::Zero();     ///< contact point C on the object (m)
  Eigen::Vector3d nhat_W = Eigen::Vector3d::UnitZ();  ///< unit normal pointing INTO the object
  Eigen::Matrix3Xd J_WC;    ///< Jacobian of C w.r.t. this finger's joints, 3 x m (m/rad or m/m)
  Eigen::VectorXd tau_max;  ///< per-joint torque limit, m entries (N m or N)
  std::optional<SoftFinger> soft;  ///< set for a soft-finger contact

  // Provenance only; solvers ignore these (docs/formats.md).
  std::vector<std::string> joints;  ///< URDF joint names of the Jacobian's columns, or empty
  std::string link;                 ///< fingertip link name, or empty
  std::optional<Eigen::Vector3d> tip_center_W;  ///< fingertip sphere centre (m)
  std::optional<double> tip_radius_m;           ///< fingertip sphere radius (m)

  int num_joints() const { return static_cast<int>(J_WC.cols()); }
};

/// A grasp force optimisation problem: n contacts holding one object against
/// the external wrench w_e = [force (N); moment about p_WRef (N m)].
struct GraspProblem {
  double mu = 0.4;                                   ///< Coulomb friction coefficient (>= 0)
  Eigen::Vector3d p_WRef = Eigen::Vector3d::Zero();  ///< reference point c, the object's CoM (m)
  Vector6d w_e = Vector6d::Zero();                   ///< external wrench on the object
  std::vector<Contact> contacts;
  /// Robust planning: every planned contact force lies in the cone of mu (1 - friction_margin),
  /// so a fraction of each cone is left for friction, mass and pose that differ from the model.
  /// In [0, 1); 0 plans with mu itself (the paper's problem).
  double friction_margin = 0.0;
  /// Robust planning: every contact presses with f.n >= this (N), so that no finger is left
  /// idle to lose its contact. >= 0; 0 imposes nothing beyond f.n >= 0.
  double min_normal_force_N = 0.0;
  std::string scene_json;  ///< opaque "scene" object of the problem file, echoed by exporters

  /// Checks every field; on failure writes a message naming the offending item
  /// (e.g. "contacts[3].normal: zero length") to *why and returns false.
  bool IsValid(std::string* why) const;

  int num_contacts() const { return static_cast<int>(contacts.size()); }
  int num_joints() const;  ///< total joints over all contacts

  /// Grasp matrix G (6 x 3n): column block i is [I_3; [p_i - c]x], so that
  /// G f + w_e = 0 is equilibrium (paper eq. 1).
  Eigen::MatrixXd GraspMatrix() const;

  /// The friction coefficient the forces are planned with: mu (1 - friction_margin).
  double planning_mu() const { return mu * (1.0 - friction_margin); }
  /// True when friction_margin or min_normal_force_N is set (the problem is not the paper's).
  bool has_robust_constraints() const {
    return friction_margin != 0.0 || min_normal_force_N != 0.0;
  }

  /// Names of the hands, in order of first appearance in `contacts`.
  std::vector<std::string> HandNames() const;
};

/// Skew-symmetric cross-product matrix: Skew(a) * b == a.cross(b).
Eigen::Matrix3d Skew(const Eigen::Vector3d& a);

}  // namespace bigrasp::gfo
