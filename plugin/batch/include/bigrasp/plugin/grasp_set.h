#pragma once
// Grasp sets (docs/formats.md, "Grasp sets"): JSON Lines, one grasp a line, each a variant of a
// scenario template: an id, and optional per-hand joint positions or contact targets, an object
// pose and a mass.

#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bigrasp/physics/grasp_setup.h"
#include "bigrasp/plugin/file_line_error.h"
#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin {

/// A grasp-set line that cannot be used. what() is one line:
/// "grasps.jsonl:12: hands.right.targets.index.angles_deg: expected 2 numbers".
class GraspSetError : public FileLineError {
 public:
  using FileLineError::FileLineError;
};

/// What one grasp changes in its hand of the template.
struct HandVariant {
  /// URDF joint name -> angle (rad), merged over the template's grasp.joint_positions (the
  /// configuration in mode joint_positions, the IK start pose in mode contact_targets).
  std::map<std::string, double> joint_positions;
  /// Finger -> target, merged over the template's grasp.targets (mode contact_targets only).
  std::map<std::string, physics::ContactTarget> targets;
};

/// One grasp of a set: the template with these fields replaced.
struct GraspVariant {
  std::string id;                            ///< unique in its set
  int line = 0;                              ///< 1-based line in its file
  std::map<std::string, HandVariant> hands;  ///< hand name -> changes
  std::optional<Eigen::Isometry3d> X_WO;     ///< object pose (object_pose)
  std::optional<double> mass_kg;             ///< object mass (kg, > 0)
};

/// Parses grasp-set text: one JSON object a line, blank lines skipped. Line numbers start at
/// `first_line` (a chunk of a larger file keeps its file's numbers). Hands must exist in
/// `scenario_template`, targets only for its contact_targets hands, ids must be unique. Throws
/// GraspSetError naming `file`, the line and the field.
std::vector<GraspVariant> ParseGraspSet(const std::string& text, const std::string& file,
                                        const Scenario& scenario_template, int first_line = 1);

/// Reads `path` and parses it.
std::vector<GraspVariant> ReadGraspSetFile(const std::string& path,
                                           const Scenario& scenario_template);

/// The template with the grasp's changes: the scene's name becomes "<template name>/<id>".
Scenario ApplyGraspVariant(const Scenario& scenario_template, const GraspVariant& grasp);

}  // namespace bigrasp::plugin
