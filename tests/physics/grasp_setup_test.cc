#include "bigrasp/physics/grasp_setup.h"

#include <gtest/gtest.h>

#include <cmath>

#include "bigrasp/physics/contact_query.h"
#include "bigrasp/physics/kinematics.h"
#include "bigrasp/physics/urdf_loader.h"

namespace bigrasp::physics {
namespace {

const std::string kRightHand = std::string(BIGRASP_SOURCE_DIR) + "/assets/hands/right_hand.urdf";
const Eigen::Vector3d kRugbyAxes(0.14, 0.09, 0.09);
constexpr double kPi = 3.14159265358979323846;

// The right hand beside the rugby ball as in configs/rugby_symmetric.yaml: palm
// 35 mm from the ball's side (y = -0.125), fingers along world -x, palm normal +y.
Eigen::Isometry3d RightHandPose() {
  Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();
  X_WR.translation() = Eigen::Vector3d(0.10, -0.125, 0.0);
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitX();  // palm x: towards the fingers
  R.col(2) = Eigen::Vector3d::UnitY();   // palm z: normal, towards the ball
  R.col(1) = R.col(2).cross(R.col(0));
  X_WR.linear() = R;
  return X_WR;
}

std::unique_ptr<ArticulatedBody> LoadRightHand(const Eigen::Isometry3d& X_WR) {
  UrdfLoadOptions options;
  options.X_WR = X_WR;
  return LoadUrdf(kRightHand, options);
}

const Fingertip& Tip(const std::vector<Fingertip>& tips, const std::string& finger) {
  for (const Fingertip& t : tips) {
    if (t.finger == finger) return t;
  }
  throw std::runtime_error("no finger " + finger);
}

class GraspSetupTest : public ::testing::Test {
 protected:
  GraspSetupTest()
      : ball_(ObjectModel::Ellipsoid(kRugbyAxes, 0.218)),
        query_(ball_),
        hand_(LoadRightHand(RightHandPose())),
        tips_(FindFingertips(*hand_)) {}

  ObjectModel ball_;
  ContactQuery query_;
  std::unique_ptr<ArticulatedBody> hand_;
  std::vector<Fingertip> tips_;
  const Eigen::Isometry3d X_WO_ = Eigen::Isometry3d::Identity();
  const ContactQueryOptions contact_;
};

TEST_F(GraspSetupTest, AutoCloseStopsWithinATenthOfAMillimetre) {
  for (const std::string finger : {"index", "middle", "ring"}) {
    SCOPED_TRACE(finger);
    const Fingertip& tip = Tip(tips_, finger);
    hand_->SetJointPositions(Eigen::VectorXd::Zero(hand_->num_dofs()));
    // Flex MCP, PIP and DIP together.
    Eigen::VectorXd d = Eigen::VectorXd::Zero(hand_->num_dofs());
    for (size_t j = 1; j < tip.dofs.size(); ++j) d[tip.dofs[j]] = 1.0;
    AutoCloseOptions options;
    const FingerSetupResult r = AutoCloseFinger(*hand_, tip, query_, X_WO_, d, options, contact_);
    ASSERT_EQ(r.status, FingerSetupStatus::kInContact) << r.message;
    // Independent check of the final configuration with the contact query: the
    // bisection ends in [-0.1 mm, 0].
    const SphereContact c = query_.Query(X_WO_, TipCenter_W(*hand_, tip), tip.radius_m);
    EXPECT_LE(c.signed_distance_m, 0.0);
    EXPECT_GE(c.signed_distance_m, -options.tolerance_m);
    EXPECT_EQ(c.signed_distance_m, r.signed_distance_m);
    EXPECT_TRUE(c.in_contact);
    // Analytic cross-check of the query on the ellipsoid: the tip centre lies
    // radius + d from the surface along the normal at the contact point.
    const Eigen::Vector3d n_out = EllipsoidOutwardNormal(kRugbyAxes, c.p_WC);
    EXPECT_NEAR((TipCenter_W(*hand_, tip) - c.p_WC).dot(n_out), tip.radius_m + c.signed_distance_m,
                1e-9);
    // The configuration moved along d only (and stayed within the limits).
    Eigen::VectorXd lower, upper;
    JointLimits(*hand_, &lower, &upper);
    const Eigen::VectorXd q = hand_->GetJointPositions();
    EXPECT_TRUE((q.array() >= lower.array()).all() && (q.array() <= upper.array()).all());
    EXPECT_EQ(q[tip.dofs[0]], 0.0);
    EXPECT_GT(r.link_clearance_m, 0.0) << r.closest_link;
  }
}

TEST_F(GraspSetupTest, AutoCloseWithoutTouchingIsReported) {
  // The ball 0.5 m away: the finger curls to its limits and never touches.
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(0, 0.5, 0);
  const Fingertip& tip = Tip(tips_, "index");
  hand_->SetJointPositions(Eigen::VectorXd::Zero(hand_->num_dofs()));
  Eigen::VectorXd d = Eigen::VectorXd::Zero(hand_->num_dofs());
  for (size_t j = 1; j < tip.dofs.size(); ++j) d[tip.dofs[j]] = 1.0;
  const FingerSetupResult r = AutoCloseFinger(*hand_, tip, query_, far, d, {}, contact_);
  EXPECT_EQ(r.status, FingerSetupStatus::kNoContact);
  EXPECT_GT(r.signed_distance_m, 0.2);  // the gap left, reported
  EXPECT_NE(r.message.find("without touching"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("mm left"), std::string::npos) << r.message;
}

TEST_F(GraspSetupTest, ContactTargetsAreReachedWithinTolerance) {
  const std::map<std::string, std::pair<double, double>> targets = {
      {"index", {-110, -30}}, {"middle", {-115, 0}}, {"ring", {-110, 30}}, {"thumb", {-60, -45}}};
  InverseKinematicsOptions options;
  Eigen::VectorXd lower, upper;
  JointLimits(*hand_, &lower, &upper);
  for (const auto& [finger, angles] : targets) {
    SCOPED_TRACE(finger);
    const Fingertip& tip = Tip(tips_, finger);
    const double az = angles.first * kPi / 180, el = angles.second * kPi / 180;
    const FingerSetupResult r = ReachContactTarget(
        *hand_, tip, query_, X_WO_, ContactTarget::Angles(az, el), options, contact_);
    ASSERT_EQ(r.status, FingerSetupStatus::kInContact) << r.message;
    // Residual reported and within the IK tolerance (1e-6 m).
    EXPECT_LE(r.residual_m, options.tolerance_m);
    std::printf("[ residual ] %s: %.3g m after %d iterations\n", finger.c_str(), r.residual_m,
                r.iterations);
    // Independent: the analytic target centre p + r n of the ellipsoid.
    const Eigen::Vector3d p = EllipsoidSurfacePoint(kRugbyAxes, az, el);
    const Eigen::Vector3d c_expected = p + tip.radius_m * EllipsoidOutwardNormal(kRugbyAxes, p);
    EXPECT_LE((TipCenter_W(*hand_, tip) - c_expected).norm(), options.tolerance_m + 1e-12);
    // The sphere touches at the target: |d| is at most the residual.
    const SphereContact c = query_.Query(X_WO_, TipCenter_W(*hand_, tip), tip.radius_m);
    EXPECT_LE(std::abs(c.signed_distance_m), r.residual_m + 1e-12);
    EXPECT_LE((c.p_WC - p).norm(), 2 * r.residual_m + 1e-12);
    const Eigen::VectorXd q = hand_->GetJointPositions();
    EXPECT_TRUE((q.array() >= lower.array()).all() && (q.array() <= upper.array()).all());
  }
}

TEST_F(GraspSetupTest, UnreachableTargetIsReportedWithTheDistanceLeft) {
  // The far side of the ball (+y), out of reach of a hand on the -y side.
  const Fingertip& tip = Tip(tips_, "middle");
  InverseKinematicsOptions options;
  const FingerSetupResult r = ReachContactTarget(
      *hand_, tip, query_, X_WO_, ContactTarget::Angles(kPi / 2, 0.0), options, contact_);
  EXPECT_EQ(r.status, FingerSetupStatus::kUnreachable);
  EXPECT_GT(r.residual_m, 0.05);  // 180 mm across the ball, minus the finger's reach
  EXPECT_NE(r.message.find("cannot reach its target"), std::string::npos) << r.message;
  // The joint limits still hold.
  Eigen::VectorXd lower, upper;
  JointLimits(*hand_, &lower, &upper);
  const Eigen::VectorXd q = hand_->GetJointPositions();
  EXPECT_TRUE((q.array() >= lower.array()).all() && (q.array() <= upper.array()).all());
}

TEST_F(GraspSetupTest, RunGraspSetupIsDeterministicAndMovesOnlyFingerJoints) {
  GraspSetup setup;
  setup.mode = GraspSetupMode::kContactTargets;
  setup.targets = {{"index", ContactTarget::Angles(-110 * kPi / 180, -30 * kPi / 180)},
                   {"middle", ContactTarget::Angles(-115 * kPi / 180, 0)},
                   {"ring", ContactTarget::Angles(-110 * kPi / 180, 30 * kPi / 180)},
                   {"thumb", ContactTarget::Angles(-60 * kPi / 180, -45 * kPi / 180)}};
  const GraspSetupResult a = RunGraspSetup(*hand_, query_, X_WO_, setup, contact_);
  EXPECT_TRUE(a.AllInContact()) << a.Summary();
  const Eigen::VectorXd qa = hand_->GetJointPositions();
  auto hand2 = LoadRightHand(RightHandPose());
  const GraspSetupResult b = RunGraspSetup(*hand2, query_, X_WO_, setup, contact_);
  // Bit for bit: same inputs, same arithmetic.
  EXPECT_EQ(qa, hand2->GetJointPositions());
  EXPECT_EQ(a.joint_positions, b.joint_positions);
  EXPECT_EQ(a.joint_positions.size(), 16u);
}

TEST_F(GraspSetupTest, JointPositionsModeChecksEveryRequiredFinger) {
  GraspSetup setup;
  setup.mode = GraspSetupMode::kJointPositions;
  // All joints at 0: the straight fingers do not reach the ball.
  GraspSetupResult r = RunGraspSetup(*hand_, query_, X_WO_, setup, contact_);
  ASSERT_EQ(r.fingers.size(), 4u);
  EXPECT_FALSE(r.AllInContact());
  for (const FingerSetupResult& f : r.fingers) {
    EXPECT_EQ(f.status, FingerSetupStatus::kNoContact) << f.finger;
    EXPECT_GT(f.signed_distance_m, contact_.contact_tolerance_m);
  }
  // Only the thumb required: the others are free, so the set-up is complete
  // exactly when the thumb touches.
  setup.fingers = {"thumb"};
  r = RunGraspSetup(*hand_, query_, X_WO_, setup, contact_);
  for (const FingerSetupResult& f : r.fingers) {
    EXPECT_EQ(f.status == FingerSetupStatus::kFree, f.finger != "thumb") << f.finger;
  }
}

TEST_F(GraspSetupTest, BadSetupsThrowNamingTheField) {
  GraspSetup setup;
  setup.mode = GraspSetupMode::kJointPositions;
  setup.joint_positions = {{"no_such_joint", 0.1}};
  try {
    RunGraspSetup(*hand_, query_, X_WO_, setup, contact_);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint_positions.no_such_joint"), std::string::npos);
  }
  setup.joint_positions = {{"right_index_joint_1", 3.0}};  // beyond the 1.61 rad limit
  try {
    RunGraspSetup(*hand_, query_, X_WO_, setup, contact_);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("outside the limits"), std::string::npos) << e.what();
  }
  setup = GraspSetup();
  setup.mode = GraspSetupMode::kContactTargets;
  setup.targets = {{"pinky", ContactTarget::Point(Eigen::Vector3d::Zero())}};
  try {
    RunGraspSetup(*hand_, query_, X_WO_, setup, contact_);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no finger 'pinky'"), std::string::npos) << e.what();
  }
  // A palm inside the ball.
  auto inside = LoadRightHand(Eigen::Isometry3d::Identity());
  setup = GraspSetup();
  try {
    RunGraspSetup(*inside, query_, X_WO_, setup, contact_);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("base_pose: link right_palm touches"), std::string::npos)
        << e.what();
  }
}

TEST_F(GraspSetupTest, LinkClearanceMatchesTheSphereDistanceForTheTip) {
  // The tip link carries only its sphere: with spheres included the clearance is
  // the exact sphere distance of the contact query.
  const Fingertip& tip = Tip(tips_, "index");
  hand_->SetJointPositions(Eigen::VectorXd::Zero(hand_->num_dofs()));
  const double d_query =
      query_.Query(X_WO_, TipCenter_W(*hand_, tip), tip.radius_m).signed_distance_m;
  EXPECT_NEAR(LinkClearance(*hand_, tip.link_index, query_, X_WO_, false), d_query, 1e-12);
  EXPECT_TRUE(std::isinf(LinkClearance(*hand_, tip.link_index, query_, X_WO_, true)));
}

}  // namespace
}  // namespace bigrasp::physics
