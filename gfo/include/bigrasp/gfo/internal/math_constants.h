#pragma once
// Internal to bigrasp (gfo, physics and plugin share it). C++17 has no std::numbers::pi, and
// Eigen's EIGEN_PI is a long double: mixed into double arithmetic it would promote it.

namespace bigrasp::internal {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace bigrasp::internal
