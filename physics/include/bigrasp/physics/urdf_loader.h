#pragma once

#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "bigrasp/physics/articulated_body.h"

namespace bigrasp::physics {

/// A URDF that cannot be loaded. The message names the file and the offending link, joint or
/// mesh file.
class UrdfError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A fingertip named by the user, for a URDF whose link names the naming convention of
/// FindFingertips does not read (or reads as the wrong finger names).
struct FingertipOverride {
  std::string finger;     ///< the finger's name ("index"); unique within the hand
  std::string link;       ///< URDF link that carries the tip
  double radius_m = 0.0;  ///< tip sphere radius (m), > 0
  /// The tip sphere's centre in the link frame (m). Unset: the link origin (a sphere the loader
  /// adds) or the centre of the link's sphere collider.
  std::optional<Eigen::Vector3d> p_LS;
};

/// Options of LoadUrdf().
struct UrdfLoadOptions {
  /// Pose of the URDF ROOT LINK frame in world (not of a centre-of-mass frame).
  Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();
  /// package name -> directory, for package://name/rest URIs of meshes.
  std::map<std::string, std::string> package_paths;
  /// When set, links without <inertial> get mass and inertia from their collision geometry at
  /// this uniform density (kg/m^3). Otherwise a missing <inertial> is a UrdfError naming the link.
  std::optional<double> derive_inertia_density_kg_m3;
  /// When set (and derive_inertia_density_kg_m3 is not), the hand's total mass (kg): links with
  /// <inertial> keep theirs, and the rest of the mass is spread over the links without one in
  /// proportion to their collision volume (one uniform density). The rest must be > 0.
  std::optional<double> derive_total_mass_kg;
  /// Effort limit (N m, or N for a prismatic joint) of every movable joint whose URDF effort is 0
  /// or absent and that effort_limits does not name. Unset: such joints keep 0.
  std::optional<double> default_effort_limit;
  /// Effort limit per movable joint name, for joints whose URDF effort is 0 or absent. Naming a
  /// joint that is unknown, fixed, or has a positive URDF effort is a UrdfError.
  std::map<std::string, double> effort_limits;
  /// When non-empty, exactly these are the body's fingertips (FindFingertips), whatever the link
  /// names. A link with sphere colliders keeps its largest one, whose radius (and centre, when
  /// p_LS is given) must be the override's (within 1e-6 m); a link without one gets a sphere
  /// collider of radius_m at p_LS (default the link origin), not counted in derived mass
  /// properties.
  std::vector<FingertipOverride> fingertips;
  /// Bullet collision margin of boxes, cylinders and convex hulls (m). Boxes and cylinders keep
  /// their exact outer size (Bullet shrinks the core); convex hulls are inflated by this margin.
  /// Spheres and capsules are exact (their radius is the margin).
  double collision_margin_m = 0.0005;
  /// Collisions between links of the same body that are not ancestor/descendant of each other
  /// (links of different fingers). A link never collides with its ancestors (adjacent links
  /// and, in a finger chain, every link closer to the root).
  bool self_collision = true;
  /// A mesh collider whose vertices all lie on one sphere (|v - c| within this fraction of the
  /// largest |v - c|, c the centre of the vertices' bounding box), such as an icosphere
  /// fingertip, becomes an exact sphere of the circumscribed radius (btSphereShape and a
  /// LinkGeometry kSphere), so that Bullet and FCL see the same tip. 0 keeps every mesh a hull.
  double sphere_mesh_tolerance = 0.01;
  bool fixed_base = true;                  ///< the root link is fixed at X_WR
  double linear_damping = 0.0;             ///< btMultiBody linear damping (Bullet default 0.04)
  double angular_damping = 0.0;            ///< btMultiBody angular damping (Bullet default 0.04)
  double max_coordinate_velocity = 100.0;  ///< joint speed clamp (rad/s or m/s)
  bool use_gyro_term = true;               ///< include the gyroscopic term in the dynamics
  /// Maximum impulse of each joint-limit constraint per step (N s or N m s).
  double limit_max_impulse = 1e3;
  /// Friction coefficient set on every link collider (Bullet multiplies the two bodies'
  /// coefficients at a contact unless a combine callback says otherwise).
  double friction = 1.0;

  bool IsValid(std::string* why) const;
};

/// Loads a URDF into a btMultiBody (not yet added to any world; call AddToWorld).
///
/// Supports any tree of revolute, continuous, prismatic and fixed joints; other types (planar,
/// floating) are a UrdfError naming the joint. Fixed joints are kept as fixed Bullet links (not
/// merged), so every URDF link stays addressable by name and its own CoM frame.
/// The inertia tensor of each link is diagonalised and the rotation folded into the link's
/// centre-of-mass frame (LinkInfo::X_LC). Joint axes are normalised (zero axis: UrdfError).
/// Colliders: box, sphere, cylinder and meshes (binary/ASCII STL, OBJ) as convex hulls
/// (urdfdom 3.0 parses no capsule). Links without geometry get a placeholder collider.
/// Joint limits become btMultiBodyJointLimitConstraint (revolute/prismatic with lower < upper).
/// The body is created at q = 0 with zero velocity, can never sleep, and the btMultiBody
/// defaults (damping, max coordinate velocity, gyro term, fixed base) are set from `options`.
/// Throws UrdfError (bad file / content) or std::invalid_argument (bad options).
std::unique_ptr<ArticulatedBody> LoadUrdf(const std::string& urdf_path,
                                          const UrdfLoadOptions& options = UrdfLoadOptions());

/// Something a URDF lacks that LoadUrdf needs (or that a grasp needs), with what supplies it.
struct UrdfGap {
  /// "inertial" (a link without <inertial>), "effort" (a movable joint with effort 0 or none),
  /// "fingertip_link" (a FingertipOverride naming an unknown link).
  std::string kind;
  std::string element;    ///< the link or joint name (empty for "fingertips")
  bool supplied = false;  ///< the options supply it (density / mass, effort limits, fingertips)
  std::string message;    ///< one line: file, element, what is missing, which option supplies it
};

/// Lists what the URDF lacks for a grasp: links without <inertial>, movable joints without a
/// positive effort, and fingertip overrides naming an unknown link, each marked as supplied or
/// not by `options`. (Whether fingertips are found needs the loaded body: FindFingertips.) Parses
/// the file only (no meshes are read). Throws UrdfError for a file that does not parse.
std::vector<UrdfGap> FindUrdfGaps(const std::string& urdf_path,
                                  const UrdfLoadOptions& options = UrdfLoadOptions());

/// Resolves a URDF mesh filename: package://pkg/rest via package_paths, file:// and relative
/// paths against the URDF's directory. Throws UrdfError naming the URI if the package is unknown.
std::string ResolveUrdfUri(const std::string& uri, const std::string& urdf_path,
                           const std::map<std::string, std::string>& package_paths);

}  // namespace bigrasp::physics
