#pragma once
// Fingertip spheres for hands whose tips are collision meshes: a sphere fitted to the pad, the
// distal end of the tip link's mesh.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace bigrasp::physics {

/// Options of FitPadSphere() and FitFingertipPads().
struct PadFitOptions {
  /// Depth of the pad (m): the pad is the mesh vertices whose coordinate along the distal
  /// direction lies within this distance of the most distal vertex's. > 0.
  double pad_depth_m = 0.004;
  /// Fewest pad vertices a fit accepts (>= 4, the fewest that determine a sphere).
  int min_pad_vertices = 8;
  /// Largest fitted radius accepted (m): a pad fitted by a larger sphere is (nearly) flat. > 0.
  double max_radius_m = 0.1;

  bool IsValid(std::string* why) const;
};

/// A sphere fitted to a fingertip pad, in the link frame L.
struct PadSphere {
  Eigen::Vector3d p_LS = Eigen::Vector3d::Zero();  ///< the sphere's centre in L (m)
  /// The tip radius (m): the largest distance of a pad vertex from p_LS, so that the sphere
  /// covers the pad and no pad vertex stands out of it.
  double radius_m = 0.0;
  double fit_radius_m = 0.0;    ///< the least-squares radius (m), <= radius_m
  double rms_residual_m = 0.0;  ///< rms over the pad of |v - p_LS| - fit_radius_m (m)
  Eigen::Vector3d distal_L = Eigen::Vector3d::UnitZ();  ///< the unit distal direction in L
  int num_pad_vertices = 0;
};

/// The distal direction of a fingertip link: the unit vector from the link origin (the joint
/// that moves the tip) to the centre of the bounding box of the mesh's vertices in L. Throws
/// std::invalid_argument when there are no vertices or that centre is within 0.1 mm of the
/// origin (a mesh centred on its link frame has no distal end).
Eigen::Vector3d DistalDirection(const std::vector<Eigen::Vector3d>& vertices_L);

/// Fits the pad of a fingertip mesh (its vertices in L): the pad vertices (PadFitOptions::
/// pad_depth_m along DistalDirection), then the sphere minimising the sum of squared distances
/// |v - c| - r over them (Gauss-Newton from the algebraic fit). Throws std::invalid_argument
/// naming the reason: too few pad vertices, a flat pad, a fit that does not converge.
PadSphere FitPadSphere(const std::vector<Eigen::Vector3d>& vertices_L,
                       const PadFitOptions& options = {});

/// A fingertip link of a URDF and its fitted pad sphere.
struct FittedFingertip {
  std::string link;  ///< the URDF link; also the finger's name
  PadSphere pad;
};

/// The mesh fingertips of a URDF, each fitted (FitPadSphere on the vertices of all its collision
/// meshes, placed by their <origin> and scaled). A fingertip link is a leaf of the URDF tree or,
/// when a leaf has no <collision>, the nearest link above it through fixed joints that has one.
/// Sorted by link name. Reads the URDF and its collision meshes only (no inertials needed).
/// Throws UrdfError naming the file and link: a tip whose colliders include a sphere (it is a
/// sphere tip, found without a fit), a tip with no collision mesh, a mesh that does not load or
/// fit, or no fingertip link with a collision mesh at all.
std::vector<FittedFingertip> FitFingertipPads(
    const std::string& urdf_path, const std::map<std::string, std::string>& package_paths,
    const PadFitOptions& options = {});

}  // namespace bigrasp::physics
