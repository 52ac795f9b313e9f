#include "bigrasp/physics/urdf_loader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "bigrasp/physics/kinematics.h"
#include "bigrasp/physics/simulation_world.h"
#include "multibody_test_urdfs.h"

namespace bigrasp::physics {
namespace {

using testing::Pose;
using testing::ReferenceFk;
using testing::Rpy;
using testing::TestJoint;
using testing::TestLink;
using testing::TestRobot;
using testing::TestTree;
using testing::ToUrdf;
using testing::WriteTempFile;

std::string Load(const TestRobot& robot, const std::string& file) {
  return WriteTempFile(file, ToUrdf(robot));
}

// Error message of LoadUrdf, or "" if it loaded.
std::string LoadError(const std::string& path, const UrdfLoadOptions& options = {}) {
  try {
    LoadUrdf(path, options);
  } catch (const UrdfError& e) {
    return e.what();
  }
  return "";
}

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

Eigen::Matrix3d UrdfInertia(const TestLink& l) {
  const auto& I = l.inertia;
  Eigen::Matrix3d M;
  M << I[0], I[1], I[2], I[1], I[3], I[4], I[2], I[4], I[5];
  return M;
}

Eigen::Isometry3d SomeRootPose() {
  return Pose(Eigen::Vector3d(0.3, -0.2, 0.8), Eigen::Vector3d(0.4, -0.7, 2.1));
}

TEST(UrdfLoader, TreeStructureNamesAndDofOrder) {
  const auto body = LoadUrdf(Load(TestTree(), "tree.urdf"));
  EXPECT_EQ(body->num_links(), 6);
  EXPECT_EQ(body->num_dofs(), 5);
  // Dof order follows the joints' order in the file (depth first from the root).
  EXPECT_EQ(body->MovableJointNames(), (std::vector<std::string>{"j1", "j2", "j4", "j5", "j6"}));
  EXPECT_EQ(body->LinkIndex("base"), -1);
  EXPECT_EQ(body->LinkName(body->LinkIndex("l3")), "l3");
  EXPECT_EQ(body->JointLinkIndex("j3"), body->LinkIndex("l3"));
  EXPECT_EQ(body->JointDofIndex("j4"), 2);
  EXPECT_EQ(body->LinkDof(body->LinkIndex("l3")), -1);  // fixed joint
  EXPECT_EQ(body->ChainDofs(body->LinkIndex("l4")), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(body->ChainDofs(body->LinkIndex("b_tip")), (std::vector<int>{3, 4}));
  EXPECT_EQ(body->joints()[body->JointLinkIndex("j2")].type, JointType::kPrismatic);
  EXPECT_EQ(body->joints()[body->JointLinkIndex("j4")].type, JointType::kContinuous);
  double mass = 0.0;
  for (const TestLink& l : TestTree().links) mass += l.mass;
  EXPECT_DOUBLE_EQ(body->TotalMass(), mass);
  EXPECT_TRUE(Contains(body->source_path(), "tree.urdf"));
  try {
    body->LinkIndex("no_such_link");
    ADD_FAILURE() << "expected std::out_of_range";
  } catch (const std::out_of_range& e) {
    EXPECT_TRUE(Contains(e.what(), "no_such_link")) << e.what();
  }
  EXPECT_THROW(body->JointLinkIndex("no_such_joint"), std::out_of_range);
  EXPECT_THROW(body->JointDofIndex("j3"), std::out_of_range);
  EXPECT_THROW(body->SetJointPositions(std::map<std::string, double>{{"j3", 0.1}}),
               std::invalid_argument);
  EXPECT_THROW(body->SetJointPositions(std::map<std::string, double>{{"nope", 0.1}}),
               std::invalid_argument);
  EXPECT_THROW(body->SetJointPositions(Eigen::VectorXd::Zero(4)), std::invalid_argument);
}

// The pose of every URDF link frame equals the hand-computed URDF kinematics (rpy origins,
// non-unit axes, prismatic and fixed joints, offset and rotated inertial frames), at seeded
// random configurations and a rotated, translated root. Tolerance: a chain of 4 transforms of
// unit-scale rotations and 0.1 m offsets accumulates ~1e-16 relative rounding per operation;
// 1e-12 leaves a wide margin while still failing on any wrong frame (errors would be >= 1e-3).
TEST(UrdfLoader, ForwardKinematicsMatchesHandComputedChain) {
  const TestRobot robot = TestTree();
  UrdfLoadOptions options;
  options.X_WR = SomeRootPose();
  const auto body = LoadUrdf(Load(robot, "tree_fk.urdf"), options);
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::map<std::string, double> q;
    if (trial > 0) {
      q = {{"j1", 1.4 * u(rng)},
           {"j2", 0.02 * u(rng)},
           {"j4", 3.0 * u(rng)},
           {"j5", 1.0 * u(rng)},
           {"j6", 1.0 * u(rng)}};
    }
    body->SetJointPositions(q);
    const auto reference = ReferenceFk(robot, options.X_WR, q);
    for (const TestLink& l : robot.links) {
      const Eigen::Isometry3d X = body->X_WL(body->LinkIndex(l.name));
      const Eigen::Isometry3d& X_ref = reference.at(l.name);
      EXPECT_LT((X.translation() - X_ref.translation()).norm(), 1e-12) << l.name;
      EXPECT_LT((X.linear() - X_ref.linear()).norm(), 1e-12) << l.name;
    }
    for (const auto& [name, value] : q) {
      EXPECT_DOUBLE_EQ(body->GetJointPositions()[body->JointDofIndex(name)], value);
    }
  }
}

TEST(UrdfLoader, JointAxesAreNormalised) {
  const auto body = LoadUrdf(Load(TestTree(), "tree_axes.urdf"));
  for (const JointInfo& j : body->joints()) {
    if (j.type == JointType::kFixed) continue;
    EXPECT_NEAR(j.axis_J.norm(), 1.0, 1e-15) << j.name;
  }
  EXPECT_LT((body->joints()[body->JointLinkIndex("j1")].axis_J - Eigen::Vector3d::UnitZ()).norm(),
            1e-15);
  EXPECT_LT(
      (body->joints()[body->JointLinkIndex("j2")].axis_J - Eigen::Vector3d(1, 1, 0).normalized())
          .norm(),
      1e-15);
  // A prismatic displacement of 0.01 moves l2 by exactly 0.01 m (not 0.01 * |axis|).
  const Eigen::Vector3d p0 = body->X_WL(body->LinkIndex("l2")).translation();
  body->SetJointPositions(std::map<std::string, double>{{"j2", 0.01}});
  EXPECT_NEAR((body->X_WL(body->LinkIndex("l2")).translation() - p0).norm(), 0.01, 1e-15);
}

// The loaded inertia (Bullet's principal moments in the folded CoM frame) reproduces the URDF
// tensor exactly: R_LC diag(d) R_LC^T = R_LI I_I R_LI^T, in the link frame and in world.
// Tolerance 1e-12 relative to the largest moment: the symmetric eigen-solver is backward stable
// (error ~ 10 eps ||I||).
TEST(UrdfLoader, InertiaIsDiagonalisedIntoTheCentreOfMassFrame) {
  const TestRobot robot = TestTree();
  UrdfLoadOptions options;
  options.X_WR = SomeRootPose();
  const auto body = LoadUrdf(Load(robot, "tree_inertia.urdf"), options);
  body->SetJointPositions(Eigen::VectorXd::Constant(body->num_dofs(), 0.3));
  const btMultiBody& mb = body->multibody();
  for (const TestLink& l : robot.links) {
    const int index = body->LinkIndex(l.name);
    const LinkInfo& info = body->link(index);
    const Eigen::Matrix3d R_LI = Rpy(l.com_rpy);
    const Eigen::Matrix3d I_L = R_LI * UrdfInertia(l) * R_LI.transpose();
    const Eigen::Matrix3d R_LC = info.X_LC.linear();
    const double scale = I_L.norm();
    EXPECT_NEAR(R_LC.determinant(), 1.0, 1e-14) << l.name;
    EXPECT_LT((R_LC.transpose() * R_LC - Eigen::Matrix3d::Identity()).norm(), 1e-14) << l.name;
    EXPECT_LT((R_LC * info.principal_inertia.asDiagonal() * R_LC.transpose() - I_L).norm(),
              1e-12 * scale)
        << l.name;
    EXPECT_LT((info.X_LC.translation() - l.com_xyz).norm(), 1e-15) << l.name;
    // What Bullet itself holds: diagonal inertia in its link (= CoM) frame.
    const btVector3 d = index == -1 ? mb.getBaseInertia() : mb.getLinkInertia(index);
    const double m = index == -1 ? mb.getBaseMass() : mb.getLinkMass(index);
    EXPECT_DOUBLE_EQ(m, l.mass);
    const Eigen::Matrix3d R_WC = body->X_WC(index).linear();
    const Eigen::Matrix3d R_WL = body->X_WL(index).linear();
    const Eigen::Matrix3d I_W_bullet =
        R_WC * Eigen::Vector3d(d.x(), d.y(), d.z()).asDiagonal() * R_WC.transpose();
    EXPECT_LT((I_W_bullet - R_WL * I_L * R_WL.transpose()).norm(), 1e-12 * scale) << l.name;
    // The CoM is where the URDF says.
    EXPECT_LT((body->X_WC(index).translation() - body->X_WL(index) * l.com_xyz).norm(), 1e-12)
        << l.name;
  }
}

// End-to-end through Bullet's dynamics: a single pendulum with an offset, rotated, non-diagonal
// inertia about a non-unit axis, in zero gravity, from rest, under torque tau. One semi-implicit
// step gives qdot = tau dt / I_axis with I_axis = a^T (I_com + m ([r]x^T [r]x)) a (r from the
// axis to the CoM). The gyroscopic term vanishes at rest, so the relation is exact up to
// rounding (1e-10 relative).
TEST(UrdfLoader, RotatedInertiaGivesTheRightAxisInertiaInSimulation) {
  TestRobot robot;
  TestLink base;
  base.name = "base";
  TestLink arm;
  arm.name = "arm";
  arm.mass = 0.2;
  arm.com_xyz = {0.05, -0.01, 0.02};
  arm.com_rpy = {0.9, -0.3, 0.6};
  arm.inertia = {4e-4, 6e-5, -3e-5, 2.5e-4, 8e-5, 3e-4};
  robot.links = {base, arm};
  TestJoint j{"hinge", "continuous", "base", "arm"};
  j.xyz = {0.01, 0.02, 0.03};
  j.rpy = {0.2, 0.5, -0.1};
  j.axis = {0.0, 3.0, 4.0};  // |axis| = 5
  robot.joints = {j};
  WorldOptions world_options;
  world_options.gravity_W = Eigen::Vector3d::Zero();
  SimulationWorld world(world_options);
  const auto body = LoadUrdf(Load(robot, "pendulum_inertia.urdf"));
  body->AddToWorld(world.world());

  const Eigen::Vector3d a = j.axis.normalized();  // in the link frame (= joint frame)
  const Eigen::Matrix3d R_LI = Rpy(arm.com_rpy);
  const Eigen::Matrix3d I_com = R_LI * UrdfInertia(arm) * R_LI.transpose();
  const Eigen::Vector3d r = arm.com_xyz;  // the axis passes through the link origin
  const double I_axis = a.dot(I_com * a) + arm.mass * (r.squaredNorm() - std::pow(a.dot(r), 2));
  const double tau = 0.01;
  body->multibody().addJointTorque(0, tau);
  world.Step();
  const double qdot = body->GetJointVelocities()[0];
  const double expected = tau * world_options.time_step_s / I_axis;
  EXPECT_NEAR(qdot, expected, 1e-10 * std::abs(expected));
  body->RemoveFromWorld();
}

// A fixed base stays exactly at the requested root-link pose (not its CoM frame) while the
// links swing under gravity.
TEST(UrdfLoader, FixedBaseStaysAtTheGivenRootPose) {
  UrdfLoadOptions options;
  options.X_WR = SomeRootPose();
  SimulationWorld world;
  const auto body = LoadUrdf(Load(TestTree(), "tree_fixed.urdf"), options);
  EXPECT_TRUE(body->multibody().hasFixedBase());
  EXPECT_LT((body->X_WR().matrix() - options.X_WR.matrix()).norm(), 1e-15);
  // The base CoM frame differs from the root link frame in this URDF.
  EXPECT_GT((body->X_WC(-1).translation() - options.X_WR.translation()).norm(), 0.01);
  body->AddToWorld(world.world());
  world.Step(300);
  EXPECT_GT(body->GetJointVelocities().norm(), 0.1);  // the links do move
  EXPECT_LT((body->X_WR().matrix() - options.X_WR.matrix()).norm(), 1e-15);
}

TEST(UrdfLoader, MultibodyDefaultsAreSetExplicitly) {
  UrdfLoadOptions options;
  options.linear_damping = 0.01;
  options.angular_damping = 0.02;
  options.max_coordinate_velocity = 42.0;
  options.use_gyro_term = false;
  const auto body = LoadUrdf(Load(TestTree(), "tree_defaults.urdf"), options);
  const btMultiBody& mb = body->multibody();
  EXPECT_DOUBLE_EQ(mb.getLinearDamping(), 0.01);
  EXPECT_DOUBLE_EQ(mb.getAngularDamping(), 0.02);
  EXPECT_DOUBLE_EQ(mb.getMaxCoordinateVelocity(), 42.0);
  EXPECT_FALSE(mb.getUseGyroTerm());
  EXPECT_FALSE(mb.getCanSleep());
  const auto defaults = LoadUrdf(Load(TestTree(), "tree_defaults2.urdf"));
  EXPECT_EQ(defaults->multibody().getLinearDamping(), 0.0);  // not Bullet's 0.04
  EXPECT_EQ(defaults->multibody().getAngularDamping(), 0.0);
  EXPECT_TRUE(defaults->multibody().getUseGyroTerm());
  EXPECT_TRUE(defaults->multibody().hasSelfCollision());
}

TEST(UrdfLoader, CollisionGeometryIsDescribedAndPlaced) {
  const auto body = LoadUrdf(Load(TestTree(), "tree_geometry.urdf"));
  const std::vector<LinkSphere> spheres = body->Spheres();
  ASSERT_EQ(spheres.size(), 2u);
  EXPECT_EQ(spheres[0].link, "l4");
  EXPECT_DOUBLE_EQ(spheres[0].radius_m, 0.01);
  EXPECT_LT((spheres[0].p_LS - Eigen::Vector3d(0.025, 0.0, 0.002)).norm(), 1e-15);
  EXPECT_EQ(spheres[1].link, "b_tip");
  ASSERT_NE(body->Collider(-1), nullptr);
  ASSERT_EQ(body->Collider(body->LinkIndex("l1")), nullptr);
  // The Bullet sphere's world centre equals X_WL * p_LS.
  body->SetJointPositions(Eigen::VectorXd::Constant(body->num_dofs(), -0.2));
  const int l4 = body->LinkIndex("l4");
  const btMultiBodyLinkCollider* col = body->Collider(l4);
  ASSERT_NE(col, nullptr);
  const auto* compound = static_cast<const btCompoundShape*>(col->getCollisionShape());
  ASSERT_EQ(compound->getNumChildShapes(), 1);
  const btTransform X_WS_bullet = col->getWorldTransform() * compound->getChildTransform(0);
  const Eigen::Vector3d c_bullet(X_WS_bullet.getOrigin().x(), X_WS_bullet.getOrigin().y(),
                                 X_WS_bullet.getOrigin().z());
  EXPECT_LT((c_bullet - body->X_WL(l4) * spheres[0].p_LS).norm(), 1e-14);
  // Box margins keep the outer size.
  const auto* base = static_cast<const btCompoundShape*>(body->Collider(-1)->getCollisionShape());
  const auto* box = static_cast<const btBoxShape*>(base->getChildShape(0));
  const btVector3 h = box->getHalfExtentsWithMargin();
  EXPECT_NEAR(h.x(), 0.05, 1e-15);
  EXPECT_NEAR(h.y(), 0.04, 1e-15);
  EXPECT_NEAR(h.z(), 0.015, 1e-15);
  EXPECT_DOUBLE_EQ(box->getMargin(), UrdfLoadOptions().collision_margin_m);
}

// Links of different branches collide; a link never collides with its ancestors.
TEST(UrdfLoader, SelfCollisionOnlyBetweenDifferentBranches) {
  const auto body = LoadUrdf(Load(TestTree(), "tree_self.urdf"));
  const btMultiBodyLinkCollider* a = body->Collider(body->LinkIndex("l4"));
  const btMultiBodyLinkCollider* b = body->Collider(body->LinkIndex("b_tip"));
  const btMultiBodyLinkCollider* root = body->Collider(-1);
  EXPECT_TRUE(a->checkCollideWithOverride(b));
  EXPECT_TRUE(b->checkCollideWithOverride(a));
  EXPECT_FALSE(a->checkCollideWithOverride(root));
  EXPECT_FALSE(root->checkCollideWithOverride(a));
  UrdfLoadOptions off;
  off.self_collision = false;
  const auto body2 = LoadUrdf(Load(TestTree(), "tree_self2.urdf"), off);
  EXPECT_FALSE(body2->Collider(body2->LinkIndex("l4"))
                   ->checkCollideWithOverride(body2->Collider(body2->LinkIndex("b_tip"))));
}

TEST(UrdfLoader, JointLimitsBecomeConstraints) {
  SimulationWorld world;
  const auto body = LoadUrdf(Load(TestTree(), "tree_limits.urdf"));
  int limited = 0;
  for (const JointInfo& j : body->joints()) limited += j.has_position_limits ? 1 : 0;
  EXPECT_EQ(limited, 4);  // j1, j2, j5, j6; j4 is continuous, j3 fixed
  const JointInfo& j2 = body->joints()[body->JointLinkIndex("j2")];
  EXPECT_DOUBLE_EQ(j2.lower, -0.02);
  EXPECT_DOUBLE_EQ(j2.upper, 0.03);
  EXPECT_DOUBLE_EQ(j2.effort, 0.7);
  body->AddToWorld(world.world());
  EXPECT_EQ(world.NumMultiBodyConstraints(), 4);
  body->RemoveFromWorld();
  EXPECT_EQ(world.NumMultiBodyConstraints(), 0);
}

// A pendulum falling onto its upper limit stops there. The limit is a unilateral velocity
// constraint with Baumgarte correction (ERP 0.2): it can overshoot by at most one step of
// motion at impact speed, |qdot| dt, with |qdot| = sqrt(2 m g L sin(0.3) / I_axis) from energy
// conservation. Resting on the limit, the constraint acts on the velocity after gravity, so the
// penetration shrinks by (1 - ERP) per step: after ~900 steps of rest nothing measurable is
// left (1e-8 rad is rounding-level for a 0.3 rad angle accumulated over 1e3 steps).
TEST(UrdfLoader, JointLimitStopsTheJointInSimulation) {
  TestRobot robot;
  TestLink base;
  base.name = "base";
  TestLink arm;
  arm.name = "arm";
  arm.mass = 0.1;
  arm.com_xyz = {0.1, 0, 0};
  arm.inertia = {1e-5, 0, 0, 1e-4, 0, 1e-4};
  robot.links = {base, arm};
  TestJoint j{"hinge", "revolute", "base", "arm"};
  j.axis = {0, 1, 0};  // gravity -z pulls the arm (along +x) to positive q about +y
  j.lower = -0.5;
  j.upper = 0.3;
  robot.joints = {j};
  SimulationWorld world;
  const auto body = LoadUrdf(Load(robot, "pendulum_limit.urdf"));
  body->AddToWorld(world.world());
  double q_max = -1.0;
  for (int i = 0; i < 1000; ++i) {
    world.Step();
    q_max = std::max(q_max, body->GetJointPositions()[0]);
  }
  const double q_end = body->GetJointPositions()[0];
  std::printf("[ measured ] limit 0.3 rad: max q %.6f (overshoot %.2e rad), final %.8f\n", q_max,
              q_max - 0.3, q_end);
  const double I_axis = 1e-4 + 0.1 * 0.1 * 0.1;  // iyy + m L^2
  const double impact_speed = std::sqrt(2 * 0.1 * 9.81 * 0.1 * std::sin(0.3) / I_axis);
  EXPECT_LT(q_max, 0.3 + impact_speed * 1e-3);
  EXPECT_NEAR(q_end, 0.3, 1e-8);
  // Without the limit it swings far past 0.3 rad.
  UrdfLoadOptions options;
  TestRobot free = robot;
  free.joints[0].type = "continuous";
  SimulationWorld world2;
  const auto free_body = LoadUrdf(Load(free, "pendulum_nolimit.urdf"), options);
  free_body->AddToWorld(world2.world());
  world2.Step(300);
  EXPECT_GT(free_body->GetJointPositions()[0], 1.0);
}

// --- errors ---------------------------------------------------------------------------------

TEST(UrdfLoader, MissingInertialIsAnErrorNamingTheLink) {
  TestRobot robot = TestTree();
  robot.links[3].has_inertial = false;  // l3
  const std::string path = Load(robot, "no_inertial.urdf");
  const std::string error = LoadError(path);
  EXPECT_TRUE(Contains(error, "'l3'")) << error;
  EXPECT_TRUE(Contains(error, "no_inertial.urdf")) << error;
  EXPECT_TRUE(Contains(error, "inertial")) << error;
}

// With derive_inertia_density_kg_m3, a link without <inertial> gets the mass properties of its
// collision solids: here a rotated, offset box (m = rho abc, I = m/12 diag(b^2+c^2, ...)) and a
// sphere (2/5 m r^2), combined by the parallel-axis theorem.
TEST(UrdfLoader, DerivesInertiaFromCollisionGeometryWhenAsked) {
  TestRobot robot;
  TestLink base;
  base.name = "base";
  TestLink arm;
  arm.name = "arm";
  arm.has_inertial = false;
  arm.box_size = Eigen::Vector3d(0.04, 0.02, 0.01);
  arm.box_xyz = {0.03, 0.0, 0.0};
  arm.box_rpy = {0.0, 0.0, 0.5};
  arm.sphere_radius = 0.01;
  arm.sphere_xyz = {0.06, 0.0, 0.0};
  robot.links = {base, arm};
  robot.joints = {TestJoint{"hinge", "revolute", "base", "arm"}};
  const std::string path = Load(robot, "derive.urdf");
  EXPECT_TRUE(Contains(LoadError(path), "'arm'"));
  UrdfLoadOptions options;
  options.derive_inertia_density_kg_m3 = 1000.0;
  const auto body = LoadUrdf(path, options);
  const double rho = 1000.0;
  const double m_box = rho * 0.04 * 0.02 * 0.01;
  const double r = 0.01;
  const double m_sph = rho * 4.0 / 3.0 * M_PI * r * r * r;
  const LinkInfo& info = body->link(0);
  EXPECT_NEAR(info.mass_kg, m_box + m_sph, 1e-15);
  const Eigen::Vector3d c_box(0.03, 0, 0), c_sph(0.06, 0, 0);
  const Eigen::Vector3d com = (m_box * c_box + m_sph * c_sph) / (m_box + m_sph);
  EXPECT_LT((info.X_LC.translation() - com).norm(), 1e-15);
  const Eigen::Matrix3d R = Rpy(arm.box_rpy);
  const Eigen::Matrix3d I_box =
      R *
      (m_box / 12.0 *
       Eigen::Vector3d(0.02 * 0.02 + 0.01 * 0.01, 0.04 * 0.04 + 0.01 * 0.01,
                       0.04 * 0.04 + 0.02 * 0.02)
           .asDiagonal()
           .toDenseMatrix()) *
      R.transpose();
  const Eigen::Matrix3d I_sph = 0.4 * m_sph * r * r * Eigen::Matrix3d::Identity();
  auto shift = [](double m, const Eigen::Vector3d& d) -> Eigen::Matrix3d {
    return m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  };
  const Eigen::Matrix3d I_ref =
      I_box + shift(m_box, c_box - com) + I_sph + shift(m_sph, c_sph - com);
  const Eigen::Matrix3d R_LC = info.X_LC.linear();
  EXPECT_LT((R_LC * info.principal_inertia.asDiagonal() * R_LC.transpose() - I_ref).norm(),
            1e-12 * I_ref.norm());
}

TEST(UrdfLoader, UnsupportedJointTypesNameTheJoint) {
  for (const std::string type : {"planar", "floating"}) {
    TestRobot robot = TestTree();
    robot.joints[4].type = type;  // j5
    const std::string error = LoadError(Load(robot, "joint_" + type + ".urdf"));
    EXPECT_TRUE(Contains(error, "'j5'")) << error;
    EXPECT_TRUE(Contains(error, type)) << error;
  }
  // A type urdfdom does not know at all fails the parse; urdfdom's diagnostic (which names the
  // joint) is carried into the error together with the file name.
  TestRobot robot = TestTree();
  robot.joints[1].type = "ball_and_socket";  // j2
  const std::string error = LoadError(Load(robot, "joint_unknown.urdf"));
  EXPECT_TRUE(Contains(error, "joint_unknown.urdf")) << error;
  EXPECT_TRUE(Contains(error, "j2")) << error;
}

TEST(UrdfLoader, ZeroAxisAndMasslessMovableLinkAreErrors) {
  TestRobot robot = TestTree();
  robot.joints[0].axis = Eigen::Vector3d::Zero();
  std::string error = LoadError(Load(robot, "zero_axis.urdf"));
  EXPECT_TRUE(Contains(error, "'j1'")) << error;
  robot = TestTree();
  robot.links[1].mass = 0.0;
  error = LoadError(Load(robot, "massless.urdf"));
  EXPECT_TRUE(Contains(error, "'l1'")) << error;
}

TEST(UrdfLoader, MalformedOrMissingFileNamesTheFile) {
  const std::string bad = WriteTempFile("malformed.urdf", "<robot name=\"x\"><link name=\"a\">");
  std::string error = LoadError(bad);
  EXPECT_TRUE(Contains(error, "malformed.urdf")) << error;
  const std::string empty_robot = WriteTempFile("no_links.urdf", "<robot name=\"x\"></robot>");
  error = LoadError(empty_robot);
  EXPECT_TRUE(Contains(error, "no_links.urdf")) << error;
  error = LoadError("/nonexistent/dir/hand.urdf");
  EXPECT_TRUE(Contains(error, "/nonexistent/dir/hand.urdf")) << error;
}

// A unit cube [-0.5, 0.5]^3 * 20 (so 20 x 20 x 20 file units), as binary STL.
std::string CubeStlBinary() {
  const float h = 10.0f;
  const float v[8][3] = {{-h, -h, -h}, {h, -h, -h}, {h, h, -h}, {-h, h, -h},
                         {-h, -h, h},  {h, -h, h},  {h, h, h},  {-h, h, h}};
  const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  std::string out(80, '\0');
  const uint32_t n = 12;
  out.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : f) {
    const float normal[3] = {0, 0, 0};
    out.append(reinterpret_cast<const char*>(normal), 12);
    for (int k = 0; k < 3; ++k) out.append(reinterpret_cast<const char*>(v[t[k]]), 12);
    const uint16_t attr = 0;
    out.append(reinterpret_cast<const char*>(&attr), 2);
  }
  return out;
}

std::string MeshLink(const std::string& filename, const std::string& scale) {
  return "    <collision><origin xyz=\"0.01 0 0\" rpy=\"0 0 0\"/><geometry><mesh filename=\"" +
         filename + "\" scale=\"" + scale + "\"/></geometry></collision>\n";
}

TEST(UrdfLoader, PackageUrisResolveThroughPackagePaths) {
  const std::string stl = WriteTempFile("pkg_root/my_hand/meshes/cube.stl", CubeStlBinary());
  const std::string package_dir = std::filesystem::path(stl).parent_path().parent_path().string();
  TestRobot robot;
  TestLink base;
  base.name = "base";
  TestLink arm;
  arm.name = "arm";
  arm.has_inertial = false;
  arm.extra_xml = MeshLink("package://my_hand/meshes/cube.stl", "0.001 0.002 0.001");
  robot.links = {base, arm};
  robot.joints = {TestJoint{"hinge", "revolute", "base", "arm"}};
  const std::string path = Load(robot, "package_mesh.urdf");

  UrdfLoadOptions options;
  options.derive_inertia_density_kg_m3 = 500.0;
  // Without the package path: an error naming the package.
  std::string error = LoadError(path, options);
  EXPECT_TRUE(Contains(error, "my_hand")) << error;
  options.package_paths["my_hand"] = package_dir;
  const auto body = LoadUrdf(path, options);
  ASSERT_EQ(body->Geometries().size(), 1u);
  const LinkGeometry& g = body->Geometries()[0];
  EXPECT_EQ(g.shape, LinkGeometry::Shape::kConvexMesh);
  EXPECT_EQ(std::filesystem::path(g.mesh_file), std::filesystem::path(stl).lexically_normal());
  ASSERT_EQ(g.vertices_G.size(), 8u);
  for (const Eigen::Vector3d& v : g.vertices_G) {  // scaled to 0.02 x 0.04 x 0.02 m
    EXPECT_NEAR(std::abs(v.x()), 0.01, 1e-9);
    EXPECT_NEAR(std::abs(v.y()), 0.02, 1e-9);
    EXPECT_NEAR(std::abs(v.z()), 0.01, 1e-9);
  }
  // Mass from the hull at 500 kg/m^3; STL floats are exact here (10.0f), so only the scale
  // multiplication rounds.
  EXPECT_NEAR(body->link(0).mass_kg, 500.0 * 0.02 * 0.04 * 0.02, 1e-12);
  EXPECT_LT((body->link(0).X_LC.translation() - Eigen::Vector3d(0.01, 0, 0)).norm(), 1e-12);
  EXPECT_EQ(ResolveUrdfUri("package://my_hand/meshes/cube.stl", path, options.package_paths),
            std::filesystem::path(stl).lexically_normal().string());
  // Relative paths are relative to the URDF's directory.
  EXPECT_EQ(ResolveUrdfUri("meshes/a.stl", "/x/y/robot.urdf", {}), "/x/y/meshes/a.stl");
  EXPECT_EQ(ResolveUrdfUri("file:///abs/a.stl", "/x/y/robot.urdf", {}), "/abs/a.stl");
}

TEST(UrdfLoader, MissingMeshNamesTheFile) {
  TestRobot robot;
  TestLink base;
  base.name = "base";
  base.extra_xml = MeshLink("meshes/not_there.stl", "1 1 1");
  robot.links = {base};
  const std::string error = LoadError(Load(robot, "missing_mesh.urdf"));
  EXPECT_TRUE(Contains(error, "not_there.stl")) << error;
  EXPECT_TRUE(Contains(error, "'base'")) << error;
}

TEST(UrdfLoader, AsciiStlAndObjMeshesLoad) {
  const std::string obj = WriteTempFile(
      "meshes/tet.obj",
      "v 0 0 0\nv 0.02 0 0\nv 0 0.02 0\nv 0 0 0.02\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  const std::string ascii = WriteTempFile(
      "meshes/tet_ascii.stl",
      "solid t\n facet normal 0 0 0\n  outer loop\n   vertex 0 0 0\n   vertex 0 0.02 0\n   vertex "
      "0.02 0 0\n  endloop\n endfacet\n facet normal 0 0 0\n  outer loop\n   vertex 0 0 0\n   "
      "vertex 0.02 0 0\n   vertex 0 0 0.02\n  endloop\n endfacet\n facet normal 0 0 0\n  outer "
      "loop\n   vertex 0 0 0\n   vertex 0 0 0.02\n   vertex 0 0.02 0\n  endloop\n endfacet\n facet "
      "normal 0 0 0\n  outer loop\n   vertex 0.02 0 0\n   vertex 0 0.02 0\n   vertex 0 0 0.02\n  "
      "endloop\n endfacet\nendsolid t\n");
  for (const std::string& file : {obj, ascii}) {
    TestRobot robot;
    TestLink base;
    base.name = "base";
    base.extra_xml = MeshLink(file, "1 1 1");
    robot.links = {base};
    const auto body = LoadUrdf(Load(robot, "mesh_formats.urdf"));
    ASSERT_EQ(body->Geometries().size(), 1u) << file;
    EXPECT_EQ(body->Geometries()[0].vertices_G.size(), 4u) << file;
  }
}

TEST(UrdfLoader, OptionsValidation) {
  std::string why;
  EXPECT_TRUE(UrdfLoadOptions().IsValid(&why)) << why;
  UrdfLoadOptions o;
  o.collision_margin_m = -1e-3;
  EXPECT_FALSE(o.IsValid(&why));
  o = UrdfLoadOptions();
  o.derive_inertia_density_kg_m3 = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  o = UrdfLoadOptions();
  o.X_WR.linear() *= 2.0;
  EXPECT_FALSE(o.IsValid(&why));
  o = UrdfLoadOptions();
  o.max_coordinate_velocity = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_THROW(LoadUrdf(Load(TestTree(), "opts.urdf"), o), std::invalid_argument);
}

// --- the project's hand models ----------------------------------------------------------------

TEST(UrdfLoader, ProjectHandsLoad) {
  for (const std::string side : {"right", "left"}) {
    const std::string path = testing::SourceFile("assets/hands/" + side + "_hand.urdf");
    ASSERT_FALSE(path.empty()) << "assets/hands/" << side << "_hand.urdf is missing";
    UrdfLoadOptions options;
    options.X_WR = SomeRootPose();
    const auto body = LoadUrdf(path, options);
    EXPECT_EQ(body->num_dofs(), 16) << side;
    const Eigen::VectorXd effort = body->EffortLimits();
    EXPECT_EQ(effort.minCoeff(), 0.7);
    EXPECT_EQ(effort.maxCoeff(), 0.7);
    const std::vector<Fingertip> tips = FindFingertips(*body);
    ASSERT_EQ(tips.size(), 4u) << side;
    for (const Fingertip& tip : tips) {
      EXPECT_EQ(tip.dofs.size(), 4u) << tip.link;
      EXPECT_NEAR(tip.radius_m, 0.012, 1e-3) << tip.link;
    }
    EXPECT_LT((body->X_WR().matrix() - options.X_WR.matrix()).norm(), 1e-15);
  }
}

// --- fixtures of tests/physics/data (README there) ---------------------------------------------

std::string DataDir() { return testing::SourceFile("tests/physics/data"); }

nlohmann::json Expected() {
  std::ifstream in(DataDir() + "/expected.json");
  return nlohmann::json::parse(in);
}

Eigen::Vector3d J3(const nlohmann::json& a) { return Eigen::Vector3d(a[0], a[1], a[2]); }
Eigen::Matrix3d J33(const nlohmann::json& a) {
  Eigen::Matrix3d M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = a[r][c];
  return M;
}

// Checks a loaded model against expected.json: masses, CoMs, inertia tensors (as R diag R^T),
// principal moments, joints, and the URDF link frames in the root frame at the listed q.
// expected.json stores 12 significant digits, so: 1e-11 relative for inertias and moments,
// 1e-11 m / 1e-11 for positions / rotation entries (unit-scale values).
void CheckAgainstExpected(ArticulatedBody& body, const nlohmann::json& expected,
                          const Eigen::Isometry3d& X_WR) {
  EXPECT_EQ(body.LinkName(-1), expected["root"].get<std::string>());
  for (const auto& [name, link] : expected["links"].items()) {
    const LinkInfo& info = body.link(body.LinkIndex(name));
    EXPECT_NEAR(info.mass_kg, link["mass"].get<double>(), 1e-12) << name;
    EXPECT_LT((info.X_LC.translation() - J3(link["com_in_link"])).norm(), 1e-12) << name;
    const Eigen::Matrix3d I_ref = J33(link["inertia_about_com_in_link_axes"]);
    const Eigen::Matrix3d R = info.X_LC.linear();
    const Eigen::Matrix3d I = R * info.principal_inertia.asDiagonal() * R.transpose();
    EXPECT_LT((I - I_ref).norm(), 1e-11 * I_ref.norm()) << name;
    EXPECT_LT((info.principal_inertia - J3(link["principal_moments_ascending"])).norm(),
              1e-11 * I_ref.norm())
        << name;
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14) << name;
  }
  for (const auto& [name, joint] : expected["joints"].items()) {
    const JointInfo& j = body.joints()[body.JointLinkIndex(name)];
    EXPECT_EQ(ToString(j.type), joint["type"].get<std::string>()) << name;
    EXPECT_EQ(j.parent_link, joint["parent"].get<std::string>()) << name;
    EXPECT_EQ(j.child_link, joint["child"].get<std::string>()) << name;
    if (j.type == JointType::kFixed) continue;
    EXPECT_LT((j.axis_J - J3(joint["unit_axis_in_child"])).norm(), 1e-11) << name;
    EXPECT_DOUBLE_EQ(j.effort, joint["effort"].get<double>()) << name;
    EXPECT_DOUBLE_EQ(j.velocity, joint["velocity"].get<double>()) << name;
    if (j.has_position_limits) {
      EXPECT_DOUBLE_EQ(j.lower, joint["lower"].get<double>()) << name;
      EXPECT_DOUBLE_EQ(j.upper, joint["upper"].get<double>()) << name;
    }
  }
  for (const auto& sample : expected["forward_kinematics"]) {
    std::map<std::string, double> q;
    for (const auto& [name, value] : sample["q"].items()) q[name] = value.get<double>();
    body.SetJointPositions(q);
    for (const auto& [name, frame] : sample["link_frames_in_root"].items()) {
      const Eigen::Isometry3d X_RL = X_WR.inverse() * body.X_WL(body.LinkIndex(name));
      EXPECT_LT((X_RL.translation() - J3(frame["p"])).norm(), 1e-11) << name;
      EXPECT_LT((X_RL.linear() - J33(frame["R"])).norm(), 1e-11) << name;
    }
  }
}

TEST(UrdfFixtures, AllegroStylePackageLoadsThroughPackagePaths) {
  ASSERT_FALSE(DataDir().empty()) << "tests/physics/data is missing";
  const std::string urdf = DataDir() + "/allegro_style_description/urdf/allegro_style_right.urdf";
  UrdfLoadOptions options;
  options.X_WR = SomeRootPose();
  // Without the package path the first mesh's package is named.
  const std::string error = LoadError(urdf, options);
  EXPECT_TRUE(Contains(error, "allegro_style_description")) << error;
  options.package_paths["allegro_style_description"] = DataDir() + "/allegro_style_description";
  const auto body = LoadUrdf(urdf, options);
  EXPECT_EQ(body->num_dofs(), 16);
  EXPECT_EQ(body->MovableJointNames().front(), "joint_0.0");
  CheckAgainstExpected(*body, Expected()["allegro_style_right"], options.X_WR);
  // The icosphere tip meshes become exact 12 mm spheres; the fingertips are found by them.
  const std::vector<Fingertip> tips = FindFingertips(*body);
  ASSERT_EQ(tips.size(), 4u);
  std::vector<std::string> links;
  for (const Fingertip& t : tips) {
    links.push_back(t.link);
    EXPECT_NEAR(t.radius_m, 0.012, 1e-9) << t.link;  // vertices written to 12 digits
    EXPECT_LT(t.p_LS.norm(), 1e-9) << t.link;        // centred on the tip link origin
    EXPECT_EQ(t.dofs.size(), 4u);
  }
  EXPECT_EQ(links, (std::vector<std::string>{"link_3.0_tip", "link_7.0_tip", "link_11.0_tip",
                                             "link_15.0_tip"}));
  // Every other mesh is a convex hull (boxes: 8 vertices).
  int hulls = 0;
  for (const LinkGeometry& g : body->Geometries()) {
    if (g.shape == LinkGeometry::Shape::kConvexMesh) {
      ++hulls;
      EXPECT_EQ(g.vertices_G.size(), 8u) << g.link;
    }
  }
  EXPECT_EQ(hulls, 17);  // base_link + 16 finger links
  // base_link.stl is in millimetres, scaled by 0.001: its hull spans centimetres, not metres.
  for (const LinkGeometry& g : body->Geometries()) {
    if (g.link != "base_link") continue;
    double extent = 0.0;
    for (const Eigen::Vector3d& v : g.vertices_G)
      extent = std::max(extent, v.cwiseAbs().maxCoeff());
    EXPECT_GT(extent, 0.01);
    EXPECT_LT(extent, 0.2);
  }
}

TEST(UrdfFixtures, SmallModelsMatchExpectedValues) {
  ASSERT_FALSE(DataDir().empty()) << "tests/physics/data is missing";
  for (const std::string model : {"pendulum_rotated_inertia", "prismatic_slider"}) {
    UrdfLoadOptions options;
    options.X_WR = SomeRootPose();
    const auto body = LoadUrdf(DataDir() + "/urdf/" + model + ".urdf", options);
    SCOPED_TRACE(model);
    CheckAgainstExpected(*body, Expected()[model], options.X_WR);
  }
}

TEST(UrdfFixtures, BadFilesNameTheirDefect) {
  ASSERT_FALSE(DataDir().empty()) << "tests/physics/data is missing";
  const std::string bad = DataDir() + "/bad/";
  struct Case {
    std::string file, must_name;
  };
  for (const Case& c : std::vector<Case>{{"missing_inertial.urdf", "'proximal'"},
                                         {"unsupported_joint_type.urdf", "'wrist_slide'"},
                                         {"missing_mesh.urdf", "does_not_exist.stl"},
                                         {"unknown_package.urdf", "no_such_package"},
                                         {"zero_size_geometry.urdf", "'proximal'"},
                                         {"malformed.urdf", "malformed.urdf"}}) {
    const std::string error = LoadError(bad + c.file);
    EXPECT_TRUE(Contains(error, c.must_name)) << c.file << ": " << error;
    EXPECT_TRUE(Contains(error, c.file)) << c.file << ": " << error;
  }
  // missing_inertial.urdf loads when inertia may be derived from its collision geometry.
  UrdfLoadOptions derive;
  derive.derive_inertia_density_kg_m3 = 1100.0;
  const auto body = LoadUrdf(bad + "missing_inertial.urdf", derive);
  EXPECT_GT(body->link(body->LinkIndex("proximal")).mass_kg, 0.0);
}

// --- what a URDF lacks, supplied by UrdfLoadOptions ------------------------------------------

// A two-link arm: base (with <inertial>) and "arm" (without), whose collision is the given XML.
std::string ArmWithCollision(const std::string& file, const std::string& collision_xml,
                             double effort = 0.7) {
  TestRobot robot;
  TestLink base;
  base.name = "base";
  TestLink arm;
  arm.name = "arm";
  arm.has_inertial = false;
  arm.extra_xml = collision_xml;
  robot.links = {base, arm};
  TestJoint hinge{"hinge", "revolute", "base", "arm"};
  hinge.effort = effort;
  robot.joints = {hinge};
  return Load(robot, file);
}

// An L-shaped closed solid: the union of [0, 0.04] x [0, 0.01] x [0, 0.01] and
// [0, 0.01] x [0.01, 0.04] x [0, 0.01] (m), 12 vertices, outward winding, as OBJ text. It is not
// convex: its hull (the profile without the corner (0.01, 0.01), area 11.5 cm^2) has volume
// 1.15e-5 m^3 against its own 7e-6 m^3.
std::string LShapeObj() {
  // Profile in x-y (counter-clockwise seen from +z), extruded over z in [0, 0.01].
  const double p[6][2] = {{0, 0}, {0.04, 0}, {0.04, 0.01}, {0.01, 0.01}, {0.01, 0.04}, {0, 0.04}};
  std::ostringstream out;
  out.precision(17);
  for (double z : {0.0, 0.01}) {
    for (const auto& v : p) out << "v " << v[0] << " " << v[1] << " " << z << "\n";
  }
  // Bottom (z = 0, outward -z: clockwise seen from +z) and top as fans over convex pieces.
  out << "f 1 4 2\nf 2 4 3\nf 1 6 4\nf 4 6 5\n";         // bottom: 1-based, reversed
  out << "f 7 8 10\nf 8 9 10\nf 7 10 12\nf 10 11 12\n";  // top
  for (int i = 0; i < 6; ++i) {                          // sides
    const int a = i + 1, b = (i + 1) % 6 + 1;
    out << "f " << a << " " << b << " " << b + 6 << "\nf " << a << " " << b + 6 << " " << a + 6
        << "\n";
  }
  return out.str();
}

// Mass properties from a closed mesh collider are the mesh's own (divergence theorem), not its
// convex hull's: the L-shape weighs rho * 7e-6 m^3 with the CoM and inertia of its two boxes
// (parallel-axis theorem). An open mesh encloses no volume and counts with its hull.
TEST(UrdfLoader, ClosedMeshColliderMassIsTheMeshVolumeNotItsHull) {
  const std::string obj = WriteTempFile("l_shape.obj", LShapeObj());
  const std::string path =
      ArmWithCollision("l_shape.urdf", "    <collision><geometry><mesh filename=\"" + obj +
                                           "\"/></geometry></collision>\n");
  UrdfLoadOptions options;
  options.derive_inertia_density_kg_m3 = 2000.0;
  const auto body = LoadUrdf(path, options);
  const LinkInfo& arm = body->link(0);
  const double rho = 2000.0;
  // Two boxes: A = 0.04 x 0.01 x 0.01 at (0.02, 0.005, 0.005), B = 0.01 x 0.03 x 0.01 at
  // (0.005, 0.025, 0.005).
  const double mA = rho * 4e-6, mB = rho * 3e-6;
  const Eigen::Vector3d cA(0.02, 0.005, 0.005), cB(0.005, 0.025, 0.005);
  const Eigen::Vector3d com = (mA * cA + mB * cB) / (mA + mB);
  auto box = [](double m, double a, double b, double c) -> Eigen::Matrix3d {
    return (m / 12.0 * Eigen::Vector3d(b * b + c * c, a * a + c * c, a * a + b * b)).asDiagonal();
  };
  auto shift = [](double m, const Eigen::Vector3d& d) -> Eigen::Matrix3d {
    return m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  };
  const Eigen::Matrix3d I_ref = box(mA, 0.04, 0.01, 0.01) + shift(mA, cA - com) +
                                box(mB, 0.01, 0.03, 0.01) + shift(mB, cB - com);
  // Rounding only: the OBJ holds the vertices to 17 digits.
  EXPECT_NEAR(arm.mass_kg, mA + mB, 1e-15);
  EXPECT_NEAR(arm.collision_volume_m3, 7e-6, 1e-20);
  EXPECT_LT((arm.X_LC.translation() - com).norm(), 1e-15);
  const Eigen::Matrix3d R = arm.X_LC.linear();
  EXPECT_LT((R * arm.principal_inertia.asDiagonal() * R.transpose() - I_ref).norm(),
            1e-12 * I_ref.norm());
  EXPECT_TRUE(arm.inertia_derived);
  EXPECT_TRUE(arm.open_meshes.empty());
  EXPECT_FALSE(body->link(-1).inertia_derived);

  // The same L without its top face: open, so the hull's volume (1.15e-5 m^3) is used. The hull's
  // vertices are the input points (ConvexHull), so only rounding separates it from the value.
  std::string open = LShapeObj();
  open.replace(open.find("f 7 8 10\nf 8 9 10\nf 7 10 12\nf 10 11 12\n"), 40, "");
  const std::string open_obj = WriteTempFile("l_shape_open.obj", open);
  const auto open_body = LoadUrdf(
      ArmWithCollision("l_shape_open.urdf", "    <collision><geometry><mesh filename=\"" +
                                                open_obj + "\"/></geometry></collision>\n"),
      options);
  EXPECT_NEAR(open_body->link(0).collision_volume_m3, 1.15e-5, 1e-18);
  ASSERT_EQ(open_body->link(0).open_meshes.size(), 1u);
  EXPECT_TRUE(Contains(open_body->link(0).open_meshes[0], "l_shape_open.obj"));
}

// derive_total_mass_kg: links with <inertial> keep theirs, the rest of the total is spread by
// collision volume at one density; the body then weighs exactly the total.
TEST(UrdfLoader, TotalMassIsSpreadOverLinksWithoutInertialByVolume) {
  TestRobot robot = TestTree();
  for (TestLink& l : robot.links) {
    if (l.name == "l1" || l.name == "l2") {
      l.has_inertial = false;
      l.box_size = Eigen::Vector3d(0.02, 0.01, 0.01);
    }
  }
  robot.links[2].box_size = Eigen::Vector3d(0.03, 0.01, 0.01);  // l2: 1.5 x l1's volume
  const std::string path = Load(robot, "total_mass.urdf");
  double urdf_mass = 0.0;
  for (const TestLink& l : robot.links) urdf_mass += l.has_inertial ? l.mass : 0.0;
  UrdfLoadOptions options;
  options.derive_total_mass_kg = urdf_mass + 0.05;
  const auto body = LoadUrdf(path, options);
  EXPECT_NEAR(body->TotalMass(), urdf_mass + 0.05, 1e-15);
  const LinkInfo& l1 = body->link(body->LinkIndex("l1"));
  const LinkInfo& l2 = body->link(body->LinkIndex("l2"));
  EXPECT_NEAR(l1.mass_kg, 0.02, 1e-15);  // 0.05 kg in the volume ratio 2 : 3
  EXPECT_NEAR(l2.mass_kg, 0.03, 1e-15);
  ASSERT_TRUE(body->derived_inertia().has_value());
  EXPECT_TRUE(body->derived_inertia()->from_total_mass);
  EXPECT_NEAR(body->derived_inertia()->density_kg_m3, 0.05 / 5e-6, 1e-9);
  // A total below the <inertial> links' mass leaves nothing to spread: an error naming it.
  options.derive_total_mass_kg = 0.5 * urdf_mass;
  const std::string error = LoadError(path, options);
  EXPECT_TRUE(Contains(error, "total_mass.urdf") && Contains(error, "mass_kg")) << error;
  // Both ways at once are refused by the options.
  options.derive_inertia_density_kg_m3 = 1000.0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
}

// Effort limits fill only a URDF effort of 0 or none; naming an unknown or fixed joint, or one
// with a positive URDF effort, is an error naming the joint.
TEST(UrdfLoader, EffortLimitsFillOnlyMissingEfforts) {
  TestRobot robot = TestTree();
  for (TestJoint& j : robot.joints) j.effort = 0.0;
  robot.joints[1].effort = 2.5;
  const std::string path = Load(robot, "zero_effort.urdf");
  const std::string with_effort = robot.joints[1].name;
  UrdfLoadOptions options;
  const auto plain = LoadUrdf(path, options);
  EXPECT_EQ(plain->joints()[plain->JointLinkIndex(robot.joints[0].name)].effort, 0.0);
  options.default_effort_limit = 0.7;
  options.effort_limits[robot.joints[0].name] = 1.2;
  const auto body = LoadUrdf(path, options);
  for (const JointInfo& j : body->joints()) {
    if (j.type == JointType::kFixed) continue;
    const double want = j.name == robot.joints[0].name ? 1.2 : j.name == with_effort ? 2.5 : 0.7;
    EXPECT_EQ(j.effort, want) << j.name;
    EXPECT_EQ(j.effort_supplied, j.name != with_effort) << j.name;
    EXPECT_EQ(j.urdf_effort, j.name == with_effort ? 2.5 : 0.0) << j.name;
  }
  UrdfLoadOptions bad;
  bad.effort_limits[with_effort] = 1.0;
  std::string error = LoadError(path, bad);
  EXPECT_TRUE(Contains(error, "'" + with_effort + "'") && Contains(error, "effort_limits_nm"))
      << error;
  bad.effort_limits = {{"no_such_joint", 1.0}};
  error = LoadError(path, bad);
  EXPECT_TRUE(Contains(error, "no_such_joint") && Contains(error, "zero_effort.urdf")) << error;
  bad.effort_limits = {{"a", -1.0}};
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_TRUE(Contains(why, "effort_limits.a")) << why;
}

// Fingertips by name: a link's own sphere (radius checked), or a sphere added at the link origin;
// exactly the named fingers, leaf links or not.
TEST(UrdfLoader, FingertipsByNameOverrideTheNamingConvention) {
  TestRobot robot;
  TestLink base;
  base.name = "base";
  TestLink a;
  a.name = "finger_a";
  a.sphere_radius = 0.01;
  a.sphere_xyz = {0.0, 0.0, 0.03};
  TestLink b;
  b.name = "finger_b";
  b.box_size = Eigen::Vector3d(0.01, 0.01, 0.02);
  robot.links = {base, a, b};
  robot.joints = {TestJoint{"ja", "revolute", "base", "finger_a"},
                  TestJoint{"jb", "revolute", "base", "finger_b"}};
  const std::string path = Load(robot, "named_tips.urdf");
  const auto plain = LoadUrdf(path);
  ASSERT_EQ(FindFingertips(*plain).size(), 1u);  // only finger_a has a sphere
  EXPECT_EQ(FindFingertips(*plain)[0].finger, "finger_a");
  UrdfLoadOptions options;
  options.fingertips = {{"thumb", "finger_b", 0.008, std::nullopt},
                        {"index", "finger_a", 0.01, std::nullopt}};
  const auto body = LoadUrdf(path, options);
  const std::vector<Fingertip> tips = FindFingertips(*body);
  ASSERT_EQ(tips.size(), 2u);
  EXPECT_EQ(tips[0].finger, "index");
  EXPECT_EQ(tips[0].link, "finger_a");
  EXPECT_LT((tips[0].p_LS - Eigen::Vector3d(0, 0, 0.03)).norm(), 1e-15);
  EXPECT_EQ(tips[1].finger, "thumb");
  EXPECT_EQ(tips[1].radius_m, 0.008);
  EXPECT_LT(tips[1].p_LS.norm(), 1e-15);
  ASSERT_EQ(body->declared_fingertips().size(), 2u);
  EXPECT_TRUE(body->declared_fingertips()[1].sphere_added);
  EXPECT_EQ(body->Spheres().size(), 2u);  // the added sphere is a real collider
  // The added sphere adds no mass.
  EXPECT_EQ(body->link(body->LinkIndex("finger_b")).mass_kg,
            plain->link(plain->LinkIndex("finger_b")).mass_kg);

  UrdfLoadOptions bad;
  bad.fingertips = {{"index", "finger_a", 0.012, std::nullopt}};
  std::string error = LoadError(path, bad);
  EXPECT_TRUE(Contains(error, "fingertips.index.tip_radius_m") && Contains(error, "0.01")) << error;
  bad.fingertips = {{"index", "no_link", 0.01, std::nullopt}};
  error = LoadError(path, bad);
  EXPECT_TRUE(Contains(error, "fingertips.index.link") && Contains(error, "no_link")) << error;
  bad.fingertips = {{"index", "base", 0.01, std::nullopt}};
  error = LoadError(path, bad);
  EXPECT_TRUE(Contains(error, "root link")) << error;
  bad.fingertips = {{"index", "finger_a", 0.01, std::nullopt},
                    {"index", "finger_b", 0.01, std::nullopt}};
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_TRUE(Contains(why, "fingertips.index")) << why;

  // center_m: the added sphere sits there (in the link frame, so it moves with the link); on a
  // link with a sphere collider it must be that sphere's centre.
  const Eigen::Vector3d p_LS(0.004, -0.003, 0.025);
  UrdfLoadOptions centred;
  centred.fingertips = {{"thumb", "finger_b", 0.008, p_LS},
                        {"index", "finger_a", 0.01, Eigen::Vector3d(0, 0, 0.03)}};
  const auto moved = LoadUrdf(path, centred);
  const std::vector<Fingertip> moved_tips = FindFingertips(*moved);
  ASSERT_EQ(moved_tips.size(), 2u);
  EXPECT_EQ(moved_tips[1].finger, "thumb");
  EXPECT_LT((moved_tips[1].p_LS - p_LS).norm(), 1e-15);
  EXPECT_LT(
      (TipCenter_W(*moved, moved_tips[1]) - moved->X_WL(moved_tips[1].link_index) * p_LS).norm(),
      1e-15);
  bad.fingertips = {{"index", "finger_a", 0.01, Eigen::Vector3d(0, 0, 0.02)}};
  error = LoadError(path, bad);
  EXPECT_TRUE(Contains(error, "fingertips.index.center_m") && Contains(error, "0.03")) << error;
  bad.fingertips = {{"index", "finger_a", 0.01, Eigen::Vector3d(0, std::nan(""), 0)}};
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_TRUE(Contains(why, "fingertips.index.center_m")) << why;
}

// The public description's style (tests/physics/data README): nothing but package paths fails
// on the first link without <inertial>; the gaps are listed; the hand keys load it completely.
TEST(UrdfFixtures, PublicStyleHandLoadsWithTheHandKeysAndNothingElse) {
  ASSERT_FALSE(DataDir().empty()) << "tests/physics/data is missing";
  for (const std::string side : {"right", "left"}) {
    const std::string urdf =
        DataDir() + "/allegro_style_description/urdf/allegro_style_public_" + side + ".urdf";
    UrdfLoadOptions options;
    options.package_paths["allegro_style_description"] = DataDir() + "/allegro_style_description";
    const std::string error = LoadError(urdf, options);
    EXPECT_TRUE(Contains(error, "'base_link'") && Contains(error, "<inertial>")) << error;
    int inertial_gaps = 0, effort_gaps = 0;
    for (const UrdfGap& gap : FindUrdfGaps(urdf, options)) {
      inertial_gaps += gap.kind == "inertial" && !gap.supplied;
      effort_gaps += gap.kind == "effort" && !gap.supplied;
    }
    EXPECT_EQ(inertial_gaps, 21) << side;  // every link
    EXPECT_EQ(effort_gaps, 16) << side;    // every movable joint

    options.derive_inertia_density_kg_m3 = 1100.0;
    options.default_effort_limit = 0.7;
    const char* fingers[4][2] = {{"index", "link_3.0_tip"},
                                 {"middle", "link_7.0_tip"},
                                 {"ring", "link_11.0_tip"},
                                 {"thumb", "link_15.0_tip"}};
    for (const auto& f : fingers) options.fingertips.push_back({f[0], f[1], 0.012, std::nullopt});
    for (const UrdfGap& gap : FindUrdfGaps(urdf, options)) EXPECT_TRUE(gap.supplied) << gap.message;
    const auto body = LoadUrdf(urdf, options);
    EXPECT_EQ(body->num_dofs(), 16);
    for (const JointInfo& j : body->joints()) {
      if (j.type != JointType::kFixed) {
        EXPECT_EQ(j.effort, 0.7) << j.name;
      }
    }
    // Box colliders: mass = density x box volume (link_1.0: 19.6 x 27.5 mm, 54 mm long).
    EXPECT_NEAR(body->link(body->LinkIndex("link_1.0")).mass_kg, 1100.0 * 0.0196 * 0.0275 * 0.054,
                1e-15);
    const std::vector<Fingertip> tips = FindFingertips(*body);
    ASSERT_EQ(tips.size(), 4u);
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(tips[k].finger, fingers[k][0]) << side;
      EXPECT_EQ(tips[k].link, fingers[k][1]) << side;
      EXPECT_EQ(tips[k].dofs.size(), 4u) << side;
      EXPECT_EQ(tips[k].radius_m, 0.012);
    }
  }
}
}  // namespace
}  // namespace bigrasp::physics
