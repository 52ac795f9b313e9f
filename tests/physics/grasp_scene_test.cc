#include "bigrasp/physics/grasp_scene.h"

#include <gtest/gtest.h>

#include <cmath>

#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/physics/grasp_stiffness.h"
#include "bigrasp/physics/simulation_world.h"
#include "bigrasp/physics/validator.h"

namespace bigrasp::physics {
namespace {

const std::string kAssets = std::string(BIGRASP_SOURCE_DIR) + "/assets";
const Eigen::Vector3d kRugbyAxes(0.14, 0.09, 0.09);
constexpr double kPi = 3.14159265358979323846;

// Palm frame with x (towards the fingers) and z (palm normal) given in W.
Eigen::Isometry3d Palm(const Eigen::Vector3d& p_W, const Eigen::Vector3d& x_W,
                       const Eigen::Vector3d& z_W) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p_W;
  X.linear().col(0) = x_W;
  X.linear().col(2) = z_W;
  X.linear().col(1) = z_W.cross(x_W);
  return X;
}

ContactTarget Angles(double az_deg, double el_deg) {
  return ContactTarget::Angles(az_deg * kPi / 180, el_deg * kPi / 180);
}

// configs/rugby_symmetric.yaml written in C++: the left hand is the mirror of
// the right through the world x-z plane.
SceneSpec SymmetricRugby() {
  SceneSpec spec;
  spec.name = "rugby_symmetric_cc";
  spec.object.shape = ObjectShape::kEllipsoid;
  spec.object.semi_axes_m = kRugbyAxes;
  spec.object.mass_kg = 2.13858 / kStandardGravity;
  spec.mu = 0.4;
  for (const double side : {-1.0, 1.0}) {
    HandSpec hand;
    hand.name = side < 0 ? "right" : "left";
    hand.urdf_path = kAssets + "/hands/" + hand.name + "_hand.urdf";
    // The mirror M = diag(1, -1, 1) of the right palm frame, with its y axis
    // flipped to stay right-handed (assets/hands/README.md).
    hand.X_WR = Palm(Eigen::Vector3d(0.10, 0.125 * side, 0), -Eigen::Vector3d::UnitX(),
                     Eigen::Vector3d(0, -side, 0));
    hand.setup.mode = GraspSetupMode::kContactTargets;
    const double s = -side;  // azimuths of the right hand are negative
    hand.setup.targets = {{"index", Angles(-110 * s, -30)},
                          {"middle", Angles(-115 * s, 0)},
                          {"ring", Angles(-110 * s, 30)},
                          {"thumb", Angles(-60 * s, -45)}};
    spec.hands.push_back(hand);
  }
  return spec;
}

class GraspSceneTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { scene_ = BuildGraspScene(SymmetricRugby()).release(); }
  static void TearDownTestSuite() {
    delete scene_;
    scene_ = nullptr;
  }
  static GraspScene* scene_;
};
GraspScene* GraspSceneTest::scene_ = nullptr;

TEST_F(GraspSceneTest, EightContactsOnTheEllipsoidWithExactNormals) {
  ASSERT_EQ(scene_->contacts().size(), 8u);
  for (const SceneContact& c : scene_->contacts()) {
    SCOPED_TRACE(c.hand + "/" + c.finger);
    // On the surface: (x/a)^2 + (y/b)^2 + (z/c)^2 = 1 to rounding.
    EXPECT_NEAR(c.p_WC.cwiseQuotient(kRugbyAxes).squaredNorm(), 1.0, 1e-12);
    // The inward normal is minus the normalised analytic gradient.
    const Eigen::Vector3d grad = c.p_WC.cwiseQuotient(kRugbyAxes.cwiseAbs2());
    EXPECT_LT((c.nhat_W + grad.normalized()).norm(), 1e-12);
    // The sphere sits on the contact: centre = p - r n to the IK tolerance (1e-6 m).
    EXPECT_LT((c.tip_center_W - (c.p_WC - c.tip_radius_m * c.nhat_W)).norm(), 2e-6);
    EXPECT_LE(std::abs(c.signed_distance_m), 1e-6);
    EXPECT_EQ(c.tip_radius_m, 0.012);
    EXPECT_EQ(c.joints.size(), 4u);
    EXPECT_EQ(c.J_WC.cols(), 4);
    EXPECT_EQ(c.tau_max, Eigen::VectorXd::Constant(4, 0.7));  // URDF effort limits
  }
}

TEST_F(GraspSceneTest, JacobianMatchesFiniteDifferences) {
  // J_WC: the velocity of the tip link's material point at p_WC per joint rate.
  // Central differences of that point's forward kinematics with h = 1e-6 rad:
  // truncation ~ h^2 |d3x/dq3| < 1e-12 m/rad (links < 0.2 m), rounding
  // ~ 1e-16 * 0.3 m / 1e-6 = 3e-11; so 1e-7 has a wide margin.
  for (const SceneContact& c : scene_->contacts()) {
    SCOPED_TRACE(c.hand + "/" + c.finger);
    ArticulatedBody& hand = scene_->hand(c.hand_index);
    const Eigen::VectorXd q0 = hand.GetJointPositions();
    const Eigen::Vector3d p_L = hand.X_WL(c.link_index).inverse() * c.p_WC;
    const double h = 1e-6;
    for (size_t j = 0; j < c.dofs.size(); ++j) {
      Eigen::VectorXd q = q0;
      q[c.dofs[j]] += h;
      hand.SetJointPositions(q);
      const Eigen::Vector3d plus = hand.X_WL(c.link_index) * p_L;
      q[c.dofs[j]] -= 2 * h;
      hand.SetJointPositions(q);
      const Eigen::Vector3d minus = hand.X_WL(c.link_index) * p_L;
      const Eigen::Vector3d fd = (plus - minus) / (2 * h);
      EXPECT_LT((fd - c.J_WC.col(j)).norm(), 1e-7) << "column " << j;
    }
    hand.SetJointPositions(q0);
  }
}

TEST_F(GraspSceneTest, LeftHandMirrorsRightHand) {
  const Eigen::Matrix3d M = Eigen::Vector3d(1, -1, 1).asDiagonal();
  for (const SceneContact& r : scene_->contacts()) {
    if (r.hand != "right") continue;
    for (const SceneContact& l : scene_->contacts()) {
      if (l.hand != "left" || l.finger != r.finger) continue;
      SCOPED_TRACE(r.finger);
      // Both IK runs converge to 1e-6 m on mirrored targets.
      EXPECT_LT((l.p_WC - M * r.p_WC).norm(), 2e-6);
      EXPECT_LT((l.nhat_W - M * r.nhat_W).norm(), 1e-4);
    }
  }
}

TEST_F(GraspSceneTest, ProblemCarriesWeightGeometryAndScene) {
  const gfo::GraspProblem p = ToGraspProblem(*scene_);
  std::string why;
  ASSERT_TRUE(p.IsValid(&why)) << why;
  EXPECT_EQ(p.mu, 0.4);
  EXPECT_EQ(p.num_contacts(), 8);
  EXPECT_EQ(p.p_WRef, Eigen::Vector3d::Zero());  // the ellipsoid's centre is its CoM
  gfo::Vector6d w = gfo::Vector6d::Zero();
  w[2] = -2.13858;
  EXPECT_LT((p.w_e - w).norm(), 1e-12);  // m g with m = 2.13858 / 9.81
  EXPECT_EQ(p.HandNames(), (std::vector<std::string>{"right", "left"}));
  for (int i = 0; i < p.num_contacts(); ++i) {
    const gfo::Contact& c = p.contacts[i];
    const SceneContact& sc = scene_->contacts()[i];
    EXPECT_EQ(c.p_WC, sc.p_WC);
    EXPECT_EQ(c.nhat_W, sc.nhat_W);
    EXPECT_EQ(c.J_WC, sc.J_WC);
    EXPECT_EQ(c.link, c.hand + "_" + c.finger + "_tip");
    EXPECT_EQ(c.joints.front(), c.hand + "_" + c.finger + "_joint_0");
    EXPECT_FALSE(c.soft.has_value());
  }
  for (const char* key :
       {"\"hands\"", "\"base_pose\"", "\"quat_wxyz\"", "\"joint_positions\"",
        "\"right_index_joint_1\"", "\"shape\": \"ellipsoid\"", "\"semi_axes\"", "\"mass_kg\""}) {
    EXPECT_NE(p.scene_json.find(key), std::string::npos) << key << " in " << p.scene_json;
  }
  GraspProblemOptions soft;
  soft.soft_gamma_m = 0.005;
  const gfo::GraspProblem ps = ToGraspProblem(*scene_, soft);
  ASSERT_TRUE(ps.contacts[0].soft.has_value());
  EXPECT_EQ(ps.contacts[0].soft->gamma_m, 0.005);
  EXPECT_EQ(ps.contacts[0].soft->Jr_W, scene_->contacts()[0].Jr_W);
  // Each revolute column of the rotational Jacobian is a unit joint axis.
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(scene_->contacts()[0].Jr_W.col(j).norm(), 1.0, 1e-12);
}

TEST_F(GraspSceneTest, AddAndRemoveLeaveTheWorldEmpty) {
  SimulationWorld world;
  scene_->AddToWorld(world.world());
  EXPECT_EQ(world.NumMultiBodies(), 2);
  EXPECT_EQ(world.NumRigidBodies(), 1);
  EXPECT_THROW(scene_->AddToWorld(world.world()), std::logic_error);
  scene_->RemoveFromWorld();
  scene_->RemoveFromWorld();  // idempotent
  EXPECT_EQ(world.NumMultiBodies(), 0);
  EXPECT_EQ(world.NumRigidBodies(), 0);
  EXPECT_EQ(world.NumCollisionObjects(), 0);
  EXPECT_EQ(world.NumMultiBodyConstraints(), 0);
}

TEST(GraspSceneErrors, UnreachableFingerNamesScenarioHandAndFinger) {
  SceneSpec spec = SymmetricRugby();
  spec.hands[1].setup.targets["ring"] = Angles(-90, 0);  // the other side of the ball
  try {
    BuildGraspScene(spec);
    ADD_FAILURE() << "no error";
  } catch (const GraspSceneError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("scenario 'rugby_symmetric_cc'"), std::string::npos) << m;
    EXPECT_NE(m.find("hand 'left'"), std::string::npos) << m;
    EXPECT_NE(m.find("finger 'ring' unreachable"), std::string::npos) << m;
    EXPECT_NE(m.find("mm from where it must be"), std::string::npos) << m;
  }
}

TEST(GraspSceneErrors, BadSpecAndMissingFiles) {
  SceneSpec spec = SymmetricRugby();
  spec.object.mass_kg = -1;
  EXPECT_THROW(BuildGraspScene(spec), GraspSceneError);
  spec = SymmetricRugby();
  spec.hands[0].urdf_path = kAssets + "/hands/missing.urdf";
  try {
    BuildGraspScene(spec);
    ADD_FAILURE();
  } catch (const GraspSceneError& e) {
    EXPECT_NE(std::string(e.what()).find("hand 'right'"), std::string::npos) << e.what();
  }
  spec = SymmetricRugby();
  spec.hands[1].name = "right";
  std::string why;
  EXPECT_FALSE(spec.IsValid(&why));
  EXPECT_NE(why.find("duplicate hand name"), std::string::npos) << why;
}

TEST(GraspSceneMesh, BottleGraspFromPointTargets) {
  // One hand on the bottle's narrow side, targets given as points of the body.
  SceneSpec spec;
  spec.name = "bottle_one_hand";
  spec.object.shape = ObjectShape::kMesh;
  spec.object.mesh_file = kAssets + "/objects/detergent_bottle.obj";
  spec.object.mass_kg = 2.923 / kStandardGravity;
  HandSpec hand;
  hand.name = "right";
  hand.urdf_path = kAssets + "/hands/right_hand.urdf";
  hand.X_WR = Palm(Eigen::Vector3d(0.02, -0.087, -0.03), -Eigen::Vector3d::UnitX(),
                   Eigen::Vector3d::UnitY());
  hand.setup.mode = GraspSetupMode::kContactTargets;
  hand.setup.targets = {{"index", ContactTarget::Point(Eigen::Vector3d(-0.045, -0.045, -0.068))},
                        {"middle", ContactTarget::Point(Eigen::Vector3d(-0.045, -0.045, -0.03))},
                        {"ring", ContactTarget::Point(Eigen::Vector3d(-0.045, -0.045, 0.008))}};
  hand.setup.fingers = {"index", "middle", "ring"};
  spec.hands.push_back(hand);
  const std::unique_ptr<GraspScene> scene = BuildGraspScene(spec);
  EXPECT_EQ(scene->contacts().size(), 3u);
  // The reference point is the mesh's centre of mass (below the box centre).
  EXPECT_NEAR(scene->p_WCom().z(), -0.0221353, 1e-6);
  for (const SceneContact& c : scene->contacts()) {
    EXPECT_NEAR(c.nhat_W.norm(), 1.0, 1e-12);
    EXPECT_LE(std::abs(c.signed_distance_m), 1e-6);
  }
}

// A hold leaves the hands as it found them, so that holds run one after another in one scene
// (as each scene copy of `validate --jobs` does) do not depend on the holds before: the base
// pose bit for bit (Bullet's step renormalises even a fixed base's quaternion, and a quaternion
// from the rugby palm's rotation matrix is a last bit off unit length), and with it the grasp
// stiffness check, which reads the hands' kinematics.
TEST(HoldInAScene, LeavesTheHandsAsItFoundThem) {
  const std::unique_ptr<GraspScene> scene = BuildGraspScene(SymmetricRugby());
  const HoldScene hold = MakeHoldScene(*scene);
  HoldLoad load;
  load.mass_kg = hold.object->mass_kg();
  load.object_gravity_W = hold.gravity_W;
  ValidatorOptions o;
  o.settle_s = 0.02;
  o.hold_s = 0.02;
  const gfo::GraspSolution plan = gfo::Solve(ProblemForLoad(hold, load, o.planning), o.solve);
  ASSERT_EQ(plan.status, gfo::SolveStatus::kOptimal);
  const double critical_kp = CheckGraspStiffness(hold, plan).critical_kp;
  std::vector<btQuaternion> q_BW;
  std::vector<btVector3> p_WB;
  for (const HoldHand& hand : hold.hands) {
    q_BW.push_back(hand.body->multibody().getWorldToBaseRot());
    p_WB.push_back(hand.body->multibody().getBasePos());
  }
  RunHold(hold, plan, load, o);
  for (size_t h = 0; h < hold.hands.size(); ++h) {
    EXPECT_EQ(hold.hands[h].body->multibody().getWorldToBaseRot(), q_BW[h]);
    EXPECT_EQ(hold.hands[h].body->multibody().getBasePos(), p_WB[h]);
  }
  EXPECT_EQ(CheckGraspStiffness(hold, plan).critical_kp, critical_kp);
}

}  // namespace
}  // namespace bigrasp::physics
