#pragma once
// A loaded hand as bigrasp uses it, and where each value came from: the `hands` section of the
// validation report and the output of `bigrasp hand-info`.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "bigrasp/physics/articulated_body.h"

namespace bigrasp::plugin {

/// The fingers, joints and links of a loaded hand, with the source of every value that a URDF
/// may lack (mass properties, effort limits, fingertips).
struct HandInfo {
  struct Finger {
    std::string name;  ///< the contacts' finger name
    std::string link;  ///< URDF link carrying the tip sphere
    double tip_radius_m = 0.0;
    Eigen::Vector3d center_m = Eigen::Vector3d::Zero();  ///< the tip sphere's centre in the link
    /// "fingertips" (named by the user) | "naming_convention" | "fit_fingertips" (fitted to the
    /// pad of the tip's collision mesh)
    std::string source;
    std::vector<std::string> joints;  ///< movable joints from the root to the tip
  };
  struct Joint {
    std::string name;
    std::string type;  ///< physics::ToString(JointType)
    bool has_position_limits = false;
    double lower = 0.0, upper = 0.0;  ///< rad or m, when has_position_limits
    double effort = 0.0;              ///< the effort limit used (N m or N); 0: none
    double urdf_effort = 0.0;         ///< the URDF's (0: none)
    std::string effort_source;        ///< "urdf" | "effort_limits_nm" | "none"
  };
  struct Link {
    std::string name;
    double mass_kg = 0.0;
    std::string mass_source;  ///< "urdf" (<inertial>) | "collision_geometry"
    double collision_volume_m3 = 0.0;
    std::vector<std::string> open_meshes;  ///< open collision meshes (hull volume used)
  };
  std::string name;  ///< the hand's name in the scenario (empty for hand-info)
  std::string urdf;
  /// "urdf" (every link has <inertial>) | "inertia_density_kg_m3" | "mass_kg"
  std::string mass_source;
  std::optional<double> density_kg_m3;  ///< density given to links without <inertial>
  double total_mass_kg = 0.0;
  std::vector<Finger> fingers;
  std::vector<Joint> joints;  ///< movable joints, dof order
  std::vector<Link> links;    ///< root first, then Bullet link order
  /// What still keeps the hand from a grasp, one line each naming the file and element: a
  /// finger joint without an effort limit, no fingertip. Empty when usable.
  std::vector<std::string> missing;
};

/// The HandInfo of a body loaded by physics::LoadUrdf.
HandInfo DescribeLoadedHand(const physics::ArticulatedBody& body, const std::string& name = "");

/// The HandInfo as a JSON object (2-space indent): name, urdf, mass_source, density_kg_m3 (null
/// when not derived), total_mass_kg, fingers [{name, link, tip_radius_m, center_m, source,
/// joints}], joints [{name, type, lower, upper (null without limits), effort, urdf_effort,
/// effort_source}], links [{name, mass_kg, mass_source, collision_volume_m3, open_meshes}],
/// missing [..].
std::string HandInfoJson(const HandInfo& info);

/// The HandInfo as text for a terminal (fingers, joints, masses, what is missing).
std::string HandInfoText(const HandInfo& info);

}  // namespace bigrasp::plugin
