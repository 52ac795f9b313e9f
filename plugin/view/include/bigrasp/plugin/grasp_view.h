#pragma once
// The 3-D view of a grasp: one self-contained HTML file (three.js and the page's script inlined,
// nothing fetched when it is opened) that draws the hands at the grasp pose, the object, the
// contacts with their planned and measured forces and friction cones, and the recorded motion
// of every hold of a validation (HoldReport::trajectory).

#include <string>

#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/physics/validator.h"

namespace bigrasp::plugin {

/// What the page shows besides the scene.
struct GraspViewOptions {
  std::string title = "bigrasp grasp";  ///< the page's title and heading
  std::string source;                   ///< the scenario file, shown under the title
  /// The recording rate the holds were run with (Hz; ValidatorOptions::record_rate_hz), shown
  /// in the panel.
  double record_rate_hz = 0.0;
};

/// The page's data (JSON text): the scene at the plan (hands' link geometry and grasp poses, the
/// object, the contacts), `plan` (its forces and friction utilisation), and when `report` is
/// given one run per hold (gravity, directions, ramp, robustness cases) with its verdict,
/// metrics and recorded samples. `scene` must be as MakeHoldScene left it (hands at q0).
std::string GraspViewJson(const physics::HoldScene& scene, const gfo::GraspSolution& plan,
                          const physics::ValidationReport* report,
                          const GraspViewOptions& options = {});

/// The whole HTML page for GraspViewJson's data.
std::string GraspViewHtml(const physics::HoldScene& scene, const gfo::GraspSolution& plan,
                          const physics::ValidationReport* report,
                          const GraspViewOptions& options = {});

/// The three.js version inlined into every page.
const char* GraspViewThreeVersion();

}  // namespace bigrasp::plugin
