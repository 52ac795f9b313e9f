#pragma once
// Test batches: seeded variants of a scenario template, written as a grasp set (grasp_set.h).

#include <cstdint>
#include <string>

#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin {

/// How far each variant strays from the template. Every perturbation is uniform in
/// [-spread, +spread], drawn from a 64-bit Mersenne Twister (std::mt19937_64, whose sequence
/// the C++ standard fixes) seeded with `seed`, so a seed gives the same set everywhere.
struct GraspSetGeneratorOptions {
  int count = 100;         ///< grasps (in [1, kMaxCount])
  std::uint64_t seed = 1;  ///< the generator's seed
  /// Angle targets (contact_targets hands): added to azimuth and elevation (deg). The bundled
  /// rugby grasps: at 11 deg about a third of the variants lose a finger or fail the hold.
  double angle_spread_deg = 11.0;
  /// Point targets: added to each coordinate in the object frame (m); the set-up projects the
  /// point back onto the surface.
  double point_spread_m = 0.01;
  /// Joint angles of joint_positions hands: added to each joint the template names (rad).
  double joint_spread_rad = 0.05;
  /// Object mass: scaled by 1 + u, u uniform in [-mass_spread, +mass_spread] (0: unchanged).
  double mass_spread = 0.0;

  static constexpr int kMaxCount = 10000000;

  bool IsValid(std::string* why) const;
};

/// The grasp set: `options.count` lines with ids "g000000", "g000001", ...; each line
/// perturbs every contact target of the template's contact_targets hands, every named joint of
/// its joint_positions hands, and (with mass_spread > 0) the mass. Throws
/// std::invalid_argument for invalid options.
std::string GenerateGraspSet(const Scenario& scenario_template,
                             const GraspSetGeneratorOptions& options);

}  // namespace bigrasp::plugin
