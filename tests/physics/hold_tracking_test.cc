#include "bigrasp/physics/hold_tracking.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace bigrasp::physics {
namespace {

TEST(PoseDriftTest, TranslationIsTheDistanceInMillimetres) {
  const PoseDrift drift(Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Matrix3d::Identity());
  // A 3-4-5 triangle in metres: exactly 5 mm. Tolerance: one rounding of the norm.
  EXPECT_NEAR(drift.TranslationMm(Eigen::Vector3d(0.1 + 0.003, -0.2 + 0.004, 0.3)), 5.0, 1e-12);
  EXPECT_EQ(drift.TranslationMm(Eigen::Vector3d(0.1, -0.2, 0.3)), 0.0);
}

TEST(PoseDriftTest, RotationIsTheRelativeAngleFromAnyReference) {
  const Eigen::Matrix3d R_W0 =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const PoseDrift drift(Eigen::Vector3d::Zero(), R_W0);
  for (const double deg : {0.0, 1e-4, 0.5, 30.0, 179.9}) {
    const Eigen::Matrix3d R_W =
        R_W0 * Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d(0.3, -1, 0.2).normalized())
                   .toRotationMatrix();
    // Tolerance: the quaternion route keeps ~1e-12 deg near 0 and 180 (acos of the trace would
    // lose half the digits at 1e-4 deg, about 1e-6 deg of error).
    EXPECT_NEAR(drift.RotationDeg(R_W), deg, 1e-9) << deg;
  }
}

TEST(ContactLossTrackerTest, LostAfterTheGivenRunOfAbsentStepsAndStaysLost) {
  ContactLossTracker track(3);
  EXPECT_FALSE(track.Update(false));
  EXPECT_FALSE(track.Update(false));
  EXPECT_FALSE(track.Update(true));  // the run of absences starts again
  EXPECT_FALSE(track.Update(false));
  EXPECT_FALSE(track.Update(false));
  EXPECT_TRUE(track.Update(false));  // three in a row
  EXPECT_TRUE(track.Update(true));   // found again, but a lost contact stays lost
  EXPECT_TRUE(track.lost());
}

TEST(ContactLossTrackerTest, OneStepRuleLosesAtTheFirstAbsence) {
  ContactLossTracker track(1);
  EXPECT_FALSE(track.Update(true));
  EXPECT_TRUE(track.Update(false));
}

}  // namespace
}  // namespace bigrasp::physics
