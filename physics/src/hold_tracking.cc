#include "bigrasp/physics/hold_tracking.h"

#include <Eigen/Geometry>

#include "bigrasp/gfo/internal/math_constants.h"

namespace bigrasp::physics {

PoseDrift::PoseDrift(const Eigen::Vector3d& p_W0, const Eigen::Matrix3d& R_W0)
    : p_W0_(p_W0), R_W0_(R_W0) {}

double PoseDrift::TranslationMm(const Eigen::Vector3d& p_W) const {
  return 1e3 * (p_W - p_W0_).norm();
}

double PoseDrift::RotationDeg(const Eigen::Matrix3d& R_W) const {
  // Through the quaternion: acos of the trace loses half the digits near 0 and 180 deg.
  const Eigen::Quaterniond q = Eigen::Quaterniond(R_W0_.transpose() * R_W).normalized();
  return Eigen::AngleAxisd(q).angle() * 180.0 / bigrasp::internal::kPi;
}

}  // namespace bigrasp::physics
