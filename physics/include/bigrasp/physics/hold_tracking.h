#pragma once
// What a hold tracks from step to step, for everyone who judges a grasp in Bullet (the
// validator's holds and the embedding controller's running metrics): how far the object has
// moved from its start pose, and whether a contact has been gone long enough to count as lost.

#include <Eigen/Core>

namespace bigrasp::physics {

/// The object's motion from a reference pose (X_W0): the distance its reference point moved and
/// the angle it turned.
class PoseDrift {
 public:
  /// The reference pose: position p_W0 (m) and orientation R_W0 (a rotation matrix).
  PoseDrift(const Eigen::Vector3d& p_W0, const Eigen::Matrix3d& R_W0);

  /// |p_W - p_W0| in millimetres.
  double TranslationMm(const Eigen::Vector3d& p_W) const;
  /// The angle of R_W0^T R_W in degrees, in [0, 180]; robust near 0 and 180.
  double RotationDeg(const Eigen::Matrix3d& R_W) const;

 private:
  Eigen::Vector3d p_W0_;
  Eigen::Matrix3d R_W0_;
};

/// Whether one contact is lost: absent for `lost_after_steps` consecutive steps. A short gap (a
/// manifold point that Bullet drops for a step and finds again) is not a loss; once lost, the
/// contact stays lost for the rest of the hold.
class ContactLossTracker {
 public:
  /// `lost_after_steps` >= 1 (the caller's options validate it).
  explicit ContactLossTracker(int lost_after_steps = 1) : lost_after_steps_(lost_after_steps) {}

  /// Records one step; returns lost().
  bool Update(bool present) {
    consecutive_absent_ = present ? 0 : consecutive_absent_ + 1;
    if (consecutive_absent_ >= lost_after_steps_) lost_ = true;
    return lost_;
  }
  bool lost() const { return lost_; }

 private:
  int lost_after_steps_;
  int consecutive_absent_ = 0;
  bool lost_ = false;
};

}  // namespace bigrasp::physics
