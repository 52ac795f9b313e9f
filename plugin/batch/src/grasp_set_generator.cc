#include "bigrasp/plugin/grasp_set_generator.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>

#include "bigrasp/gfo/internal/math_constants.h"

namespace bigrasp::plugin {
namespace {

using bigrasp::internal::kPi;

bool NonNegativeFinite(double v) { return std::isfinite(v) && v >= 0.0; }

// Uniform in [-spread, spread] from the top 53 bits of one draw: the same on every platform
// (std::uniform_real_distribution's algorithm is left to the library).
double Uniform(std::mt19937_64& rng, double spread) {
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;  // [0, 1)
  return spread * (2.0 * u - 1.0);
}

}  // namespace

bool GraspSetGeneratorOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (count < 1 || count > kMaxCount)
    return fail("count: must be in [1, " + std::to_string(kMaxCount) + "]");
  if (!NonNegativeFinite(angle_spread_deg))
    return fail("angle_spread_deg: must be finite and >= 0");
  if (!NonNegativeFinite(point_spread_m)) return fail("point_spread_m: must be finite and >= 0");
  if (!NonNegativeFinite(joint_spread_rad))
    return fail("joint_spread_rad: must be finite and >= 0");
  if (!(NonNegativeFinite(mass_spread) && mass_spread < 1.0))
    return fail("mass_spread: must be in [0, 1)");
  return true;
}

std::string GenerateGraspSet(const Scenario& scenario_template,
                             const GraspSetGeneratorOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  std::mt19937_64 rng(options.seed);
  std::string out;
  for (int k = 0; k < options.count; ++k) {
    nlohmann::json line;
    char id[32];
    std::snprintf(id, sizeof(id), "g%06d", k);
    line["id"] = id;
    nlohmann::json hands = nlohmann::json::object();
    for (const physics::HandSpec& hand : scenario_template.scene.hands) {
      nlohmann::json changes = nlohmann::json::object();
      if (hand.setup.mode == physics::GraspSetupMode::kContactTargets) {
        for (const auto& [finger, target] : hand.setup.targets) {
          if (target.kind == physics::ContactTarget::Kind::kAngles) {
            const double azimuth = target.azimuth_rad * 180.0 / kPi;
            const double elevation = target.elevation_rad * 180.0 / kPi;
            changes["targets"][finger]["angles_deg"] = {
                azimuth + Uniform(rng, options.angle_spread_deg),
                elevation + Uniform(rng, options.angle_spread_deg)};
          } else {
            nlohmann::json point = nlohmann::json::array();
            for (int c = 0; c < 3; ++c)
              point.push_back(target.p_O[c] + Uniform(rng, options.point_spread_m));
            changes["targets"][finger]["point"] = point;
          }
        }
      } else if (hand.setup.mode == physics::GraspSetupMode::kJointPositions) {
        for (const auto& [joint, q] : hand.setup.joint_positions)
          changes["joint_positions"][joint] = q + Uniform(rng, options.joint_spread_rad);
      }
      if (!changes.empty()) hands[hand.name] = changes;
    }
    if (!hands.empty()) line["hands"] = hands;
    if (options.mass_spread > 0.0) {
      line["mass_kg"] =
          scenario_template.scene.object.mass_kg * (1.0 + Uniform(rng, options.mass_spread));
    }
    out += line.dump() + "\n";
  }
  return out;
}

}  // namespace bigrasp::plugin
