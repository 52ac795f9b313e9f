#pragma once

#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace bigrasp::physics {

/// URDF joint kinds the loader supports. Continuous is a revolute joint without limits.
enum class JointType { kRevolute, kContinuous, kPrismatic, kFixed };
const char* ToString(JointType type);  ///< "revolute" | "continuous" | "prismatic" | "fixed"

/// One URDF joint as loaded. Every joint (fixed ones too) becomes one Bullet link: the joint's
/// child link. Limits are SI: rad or m, N m or N, rad/s or m/s.
struct JointInfo {
  std::string name;  ///< URDF joint name
  JointType type = JointType::kFixed;
  std::string parent_link;  ///< URDF parent link name
  std::string child_link;   ///< URDF child link name
  int link_index = 0;       ///< Bullet link index of the child link (>= 0)
  int dof_index = -1;       ///< index in the joint-position vector; -1 for fixed joints
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitX();  ///< unit axis in the joint (= child) frame
  bool has_position_limits = false;  ///< true when a btMultiBodyJointLimitConstraint is added
  double lower = 0.0, upper = 0.0;   ///< position limits (rad or m), valid if has_position_limits
  double effort = 0.0;  ///< effort limit (N m or N): the URDF's, or the one supplied (below)
  /// The URDF's own effort limit (0 if the URDF gives none); differs from `effort` only when
  /// UrdfLoadOptions supplied one (default_effort_limit, effort_limits).
  double urdf_effort = 0.0;
  bool effort_supplied = false;  ///< `effort` came from UrdfLoadOptions, not from the URDF
  double velocity = 0.0;         ///< URDF velocity limit (rad/s or m/s); 0 if the URDF gives none
  double damping = 0.0;          ///< URDF <dynamics damping>, stored only (Bullet ignores it)
  double friction = 0.0;         ///< URDF <dynamics friction>, stored only (Bullet ignores it)
};

/// One URDF link as loaded.
struct LinkInfo {
  std::string name;       ///< URDF link name
  int index = -1;         ///< Bullet link index; -1 for the root (the btMultiBody base)
  int parent_index = -1;  ///< Bullet index of the parent link; -1 for the root's children
  double mass_kg = 0.0;
  Eigen::Vector3d principal_inertia = Eigen::Vector3d::Zero();  ///< about the CoM (kg m^2)
  /// Pose of the link's centre-of-mass (principal) frame C in the URDF link frame L. Bullet's
  /// link and base world transforms are this C frame: X_WL = X_WC * X_LC.inverse().
  Eigen::Isometry3d X_LC = Eigen::Isometry3d::Identity();
  std::vector<int> children;  ///< Bullet indices of the child links
  /// Mass and inertia were derived from the collision geometry (the link has no <inertial>).
  bool inertia_derived = false;
  /// Volume of the link's collision solids (m^3; overlapping solids count twice). A mesh counts
  /// with its own volume when it is closed, with its convex hull's otherwise.
  double collision_volume_m3 = 0.0;
  /// Names of the link's collision meshes that are open (their hull's volume was used).
  std::vector<std::string> open_meshes;
};

/// How the loader completed a URDF that lacks mass properties (UrdfLoadOptions).
struct DerivedInertia {
  double density_kg_m3 = 0.0;  ///< uniform density given to the links without <inertial>
  /// The density came from a total mass (derive_total_mass_kg), not a given density.
  bool from_total_mass = false;
  double total_mass_kg = 0.0;  ///< derive_total_mass_kg when from_total_mass
};

/// A fingertip named by the user (UrdfLoadOptions::fingertips), as the loader resolved it.
struct DeclaredFingertip {
  std::string finger;
  std::string link;
  int link_index = -1;
  double radius_m = 0.0;
  bool sphere_added = false;  ///< the link had no sphere collider; the loader added one
};

/// A sphere collider, described for FCL / contact computation.
struct LinkSphere {
  std::string link;     ///< URDF link name
  int link_index = -1;  ///< Bullet link index (-1 = base)
  double radius_m = 0.0;
  Eigen::Vector3d p_LS = Eigen::Vector3d::Zero();  ///< sphere centre in the URDF link frame (m)
};

/// One collision primitive of a link, described independently of Bullet (for FCL).
struct LinkGeometry {
  /// kCapsule is reserved: urdfdom 3.0 parses no capsule geometry.
  enum class Shape { kSphere, kBox, kCylinder, kCapsule, kConvexMesh };
  std::string link;
  int link_index = -1;
  Shape shape = Shape::kSphere;
  Eigen::Isometry3d X_LG = Eigen::Isometry3d::Identity();  ///< geometry frame in link frame
  double radius_m = 0.0;                                   ///< sphere, cylinder, capsule
  double length_m = 0.0;                                   ///< cylinder, capsule (along G's z)
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Zero();    ///< full box extents
  std::vector<Eigen::Vector3d> vertices_G;  ///< convex mesh: (scaled) mesh vertices in G
  std::string mesh_file;                    ///< convex mesh: resolved file path
};

/// A btMultiBody built from a URDF, together with everything it needs in a Bullet world: its
/// link colliders, their collision shapes and its joint-limit constraints. It owns all of them
/// and knows the URDF names.
///
/// Index conventions: link index -1 is the URDF root link (Bullet's base), 0..num_links()-1 are
/// Bullet link indices. Dof index k is the k-th movable joint in Bullet's link order (depth-first
/// over the URDF tree, children in URDF order); every vector of joint positions, velocities or
/// torques uses this order (MovableJointNames()).
///
/// Frames: X_WL(link) is the pose of the URDF link frame, never the centre-of-mass frame.
class ArticulatedBody {
 public:
  /// Built by LoadUrdf(); the constructor takes ownership of everything.
  ArticulatedBody(std::unique_ptr<btMultiBody> multibody, std::vector<LinkInfo> links,
                  std::vector<JointInfo> joints, std::string source_path);
  ~ArticulatedBody();  ///< removes itself from its world if still added
  ArticulatedBody(const ArticulatedBody&) = delete;
  ArticulatedBody& operator=(const ArticulatedBody&) = delete;

  /// Adds the multibody, its colliders and its limit constraints to `world`. Idempotent for the
  /// same world; throws std::logic_error if already in a different world.
  /// Colliders of a fixed base are static (group StaticFilter); links use DefaultFilter.
  void AddToWorld(btMultiBodyDynamicsWorld& world);
  /// Removes everything AddToWorld added. Idempotent. The world must still exist.
  void RemoveFromWorld();
  bool in_world() const { return world_ != nullptr; }
  /// The world the body was added to, or nullptr.
  btMultiBodyDynamicsWorld* world() const { return world_; }

  btMultiBody& multibody() { return *multibody_; }
  const btMultiBody& multibody() const { return *multibody_; }

  /// Bullet index of the URDF link (-1 = root). Throws std::out_of_range naming the link.
  int LinkIndex(const std::string& link) const;
  /// URDF name of a Bullet link index (-1 = root). Throws std::out_of_range.
  const std::string& LinkName(int link) const;
  /// Bullet link index of the joint's child link. Throws std::out_of_range naming the joint.
  int JointLinkIndex(const std::string& joint) const;
  /// Dof index of a movable joint. Throws std::out_of_range naming the joint (also if fixed).
  int JointDofIndex(const std::string& joint) const;
  /// Movable joint names, in dof order.
  std::vector<std::string> MovableJointNames() const;
  /// Dof index of the joint of Bullet link `link`, or -1 if that joint is fixed (or link = -1).
  int LinkDof(int link) const;

  int num_dofs() const;
  int num_links() const;
  /// Links: index -1 (root) first, then Bullet links 0..num_links()-1.
  const LinkInfo& link(int index) const;
  /// All joints, in Bullet link order (joints()[i] is the joint of link i).
  const std::vector<JointInfo>& joints() const { return joints_; }
  /// URDF effort limits of the movable joints in dof order (N m or N).
  Eigen::VectorXd EffortLimits() const;

  Eigen::VectorXd GetJointPositions() const;
  Eigen::VectorXd GetJointVelocities() const;
  /// Sets all positions (size num_dofs(), dof order), updates Bullet's kinematic caches and the
  /// collider world transforms. Velocities are left unchanged. Throws std::invalid_argument.
  void SetJointPositions(const Eigen::Ref<const Eigen::VectorXd>& q);
  /// Sets the named joints only; unknown or fixed joint names throw std::invalid_argument.
  void SetJointPositions(const std::map<std::string, double>& q_by_name);
  void SetJointVelocities(const Eigen::Ref<const Eigen::VectorXd>& qdot);
  /// Positions by movable joint name.
  std::map<std::string, double> JointPositionMap() const;

  /// Pose of the root link frame in world.
  Eigen::Isometry3d X_WR() const { return X_WL(-1); }
  /// Moves the base so the URDF root link frame is at X_WR (fixed or floating base).
  void SetRootPose(const Eigen::Isometry3d& X_WR);
  /// Pose of the URDF link frame of `link` (-1 = root) in world, from Bullet's cached kinematics.
  Eigen::Isometry3d X_WL(int link) const;
  /// Pose of the link's centre-of-mass frame (Bullet's link frame) in world.
  Eigen::Isometry3d X_WC(int link) const;

  /// Every sphere collider of the body (for contacts with FCL).
  std::vector<LinkSphere> Spheres() const;
  /// Every collision primitive of the body.
  const std::vector<LinkGeometry>& Geometries() const { return geometries_; }
  /// The Bullet collision object of a link (-1 = root), or nullptr if it has no collision
  /// geometry. (A link without geometry still carries a placeholder collider in Bullet: an
  /// empty shape with collision mask 0 that never touches anything; it only gives the link's
  /// constraints a simulation island. It is not returned here.)
  btMultiBodyLinkCollider* Collider(int link) const;

  /// Dof indices of the movable joints from the root to `link` (inclusive), root first.
  std::vector<int> ChainDofs(int link) const;
  /// Total mass of all links, root included (kg).
  double TotalMass() const;
  /// The URDF file the body was loaded from.
  const std::string& source_path() const { return source_path_; }
  /// Set when links without <inertial> got mass properties from their collision geometry.
  const std::optional<DerivedInertia>& derived_inertia() const { return derived_inertia_; }
  /// The user's fingertips (UrdfLoadOptions::fingertips), in Bullet link order; empty when the
  /// naming convention of FindFingertips applies.
  const std::vector<DeclaredFingertip>& declared_fingertips() const { return declared_fingertips_; }

  // Used by the loader while building the body.
  void AddCollider(int link, std::unique_ptr<btMultiBodyLinkCollider> collider,
                   std::vector<std::unique_ptr<btCollisionShape>> shapes,
                   std::vector<LinkGeometry> geometries, bool placeholder = false);
  void AddLimitConstraint(std::unique_ptr<btMultiBodyJointLimitConstraint> limit);
  void SetDerivedInertia(const DerivedInertia& derived) { derived_inertia_ = derived; }
  void SetDeclaredFingertips(std::vector<DeclaredFingertip> tips) {
    declared_fingertips_ = std::move(tips);
  }
  /// Recomputes Bullet's kinematic caches and collider transforms from the current q.
  void UpdateKinematics();

 private:
  std::unique_ptr<btMultiBody> multibody_;
  std::vector<LinkInfo> links_;  // links_[0] is the root, links_[i + 1] is Bullet link i
  std::vector<JointInfo> joints_;
  std::string source_path_;
  std::map<std::string, int> link_by_name_;
  std::map<std::string, int> joint_by_name_;  // -> index into joints_
  std::vector<int> dof_link_;                 // dof -> Bullet link index
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders_;
  std::vector<int> collider_link_;          // parallel to colliders_
  std::vector<bool> collider_placeholder_;  // parallel to colliders_
  std::vector<LinkGeometry> geometries_;
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limits_;
  std::optional<DerivedInertia> derived_inertia_;
  std::vector<DeclaredFingertip> declared_fingertips_;
  btMultiBodyDynamicsWorld* world_ = nullptr;  // borrowed while added
};

}  // namespace bigrasp::physics
