#pragma once
// The grasped object described by a one-link URDF, as the object datasets ship them (YCB, Google
// Scanned Objects, pybullet's and MuJoCo's assets): an <inertial>, a visual mesh, collision
// elements (often one OBJ of many convex pieces), and a <contact> block.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bigrasp/physics/triangle_mesh.h"

namespace bigrasp::physics {

/// The <inertial> of an object URDF, in the link frame O.
struct ObjectUrdfInertial {
  double mass_kg = 0.0;                               ///< > 0
  Eigen::Vector3d p_OCom = Eigen::Vector3d::Zero();   ///< centre of mass (m)
  Eigen::Matrix3d I_Com_O = Eigen::Matrix3d::Zero();  ///< about the CoM, axes of O (kg m^2)
};

/// One <visual> or <collision> geometry of an object URDF.
struct ObjectUrdfGeometry {
  enum class Kind { kMesh, kBox, kSphere, kCylinder };
  Kind kind = Kind::kMesh;
  Eigen::Isometry3d X_OG = Eigen::Isometry3d::Identity();  ///< its <origin> in O
  std::string mesh_file;                                   ///< kMesh: resolved path
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();         ///< kMesh: <mesh scale>
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Zero();    ///< kBox: full sizes (m)
  double radius_m = 0.0;                                   ///< kSphere, kCylinder (m)
  double length_m = 0.0;                                   ///< kCylinder, along z of G (m)
};

/// What a one-link object URDF says (ParseObjectUrdf). O is the URDF link frame.
struct ObjectUrdf {
  std::string path;
  std::string link;
  std::optional<ObjectUrdfInertial> inertial;  ///< unset: the URDF has no <inertial>
  ObjectUrdfGeometry visual;                   ///< the exact surface (a mesh)
  std::vector<ObjectUrdfGeometry> collisions;  ///< the Bullet shape; may be empty
  std::optional<double> lateral_friction;      ///< <contact><lateral_friction value>
};

/// Parses a one-link object URDF without reading its meshes (their files must exist). Mesh URIs
/// resolve as the hands' do (ResolveUrdfUri: package://, file://, relative to the URDF). Throws
/// UrdfError naming the file and the element: a file that does not parse, more than one link or
/// any joint, not exactly one <visual> or a visual that is not a mesh, a missing mesh file, a bad
/// scale or size, a negative or zero <inertial> mass or an inertia that is not a physical one
/// (CheckInertia), a lateral_friction that is not a number >= 0.
ObjectUrdf ParseObjectUrdf(const std::string& path,
                           const std::map<std::string, std::string>& package_paths = {});

/// The exact surface: the visual mesh in O (its scale and <origin> applied), loaded with
/// `options` (require_closed as given). Throws MeshError naming the mesh file.
TriangleMesh LoadVisualSurface(const ObjectUrdf& urdf, const MeshLoadOptions& options = {});

/// The convex pieces in O of every <collision> element: a mesh gives one piece per OBJ `o`/`g`
/// group (LoadConvexPieces), a box its 8 corners, a sphere or a cylinder a polytope inscribed in
/// it (a prism on a 48-gon for the cylinder, 24 latitudes by 48 longitudes for the sphere; both
/// within 0.5 % of the radius). Throws UrdfError naming the URDF and the collision mesh.
std::vector<TriangleMesh> LoadCollisionPieces(const ObjectUrdf& urdf);

/// Empty when I_Com (kg m^2, about the centre of mass) is a physical inertia tensor: finite,
/// symmetric, positive principal moments satisfying the triangle inequality (each at most the
/// sum of the other two, to a relative 1e-9); else why not, in a few words.
std::string CheckInertia(const Eigen::Matrix3d& I_Com);

}  // namespace bigrasp::physics
