#pragma once
// The one value of g in bigrasp.

namespace bigrasp::physics {

/// Standard gravity (m/s^2): the default gravity of every world and hold, and the g that turns a
/// weight (N) into a mass (kg), so the paper's 2.13858 N rugby ball is 0.218 kg and its 2.923 N
/// bottle 0.29796 kg.
inline constexpr double kStandardGravity = 9.81;

}  // namespace bigrasp::physics
