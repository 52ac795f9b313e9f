#include "bigrasp/physics/kinematics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "bigrasp/physics/simulation_world.h"
#include "bigrasp/physics/urdf_loader.h"
#include "multibody_test_urdfs.h"

namespace bigrasp::physics {
namespace {

using testing::Pose;
using testing::TestTree;
using testing::ToUrdf;
using testing::WriteTempFile;

std::unique_ptr<ArticulatedBody> LoadTree(const std::string& file) {
  UrdfLoadOptions options;
  options.X_WR = Pose(Eigen::Vector3d(0.1, 0.2, 0.5), Eigen::Vector3d(-0.3, 0.8, 1.7));
  return LoadUrdf(WriteTempFile(file, ToUrdf(TestTree())), options);
}

std::unique_ptr<ArticulatedBody> LoadRightHand(const Eigen::Isometry3d& X_WR) {
  const std::string path = testing::SourceFile("assets/hands/right_hand.urdf");
  if (path.empty()) return nullptr;
  UrdfLoadOptions options;
  options.X_WR = X_WR;
  return LoadUrdf(path, options);
}

// Joint positions inside the limits (continuous joints: [-pi, pi]), seeded.
Eigen::VectorXd RandomConfiguration(const ArticulatedBody& body, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.05, 0.95);
  Eigen::VectorXd q(body.num_dofs());
  for (const JointInfo& j : body.joints()) {
    if (j.dof_index < 0) continue;
    const double lo = j.has_position_limits ? j.lower : -M_PI;
    const double hi = j.has_position_limits ? j.upper : M_PI;
    q[j.dof_index] = lo + (hi - lo) * u(*rng);
  }
  return q;
}

Eigen::Vector3d RotationLog(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

std::vector<int> AllDofs(const ArticulatedBody& body) {
  std::vector<int> dofs(body.num_dofs());
  for (int k = 0; k < body.num_dofs(); ++k) dofs[k] = k;
  return dofs;
}

// Central differences with step h: truncation error h^2/6 |d^3 p/dq^3| <= h^2/6 * 0.3 m
// (lever arms < 0.3 m) = 5e-12 for h = 1e-5, and rounding eps |p| / h = 2.2e-16 * 1 m / 1e-5
// = 2.2e-11. So the FD reference is good to ~3e-11; the assertion uses 1e-9 (which is tighter
// than the 1e-7 the contact Jacobians need) and the measured maximum is printed.
constexpr double kFdStep = 1e-5;
constexpr double kFdTolerance = 1e-9;

struct FdErrors {
  double linear = 0.0, angular = 0.0;
};

// Compares the analytic Jacobians of a material point of `link` (p_L in the link frame) with
// central differences of Bullet's forward kinematics, over all dofs (non-ancestors included).
FdErrors CompareWithFiniteDifferences(ArticulatedBody& body, int link, const Eigen::Vector3d& p_L,
                                      const Eigen::VectorXd& q) {
  const std::vector<int> dofs = AllDofs(body);
  body.SetJointPositions(q);
  const Eigen::Vector3d p_W = body.X_WL(link) * p_L;
  const Eigen::Matrix3Xd Jv = PointJacobian(body, link, p_W, dofs);
  const Eigen::Matrix3Xd Jw = AngularJacobian(body, link, dofs);
  FdErrors err;
  for (int k = 0; k < body.num_dofs(); ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp[k] += kFdStep;
    qm[k] -= kFdStep;
    body.SetJointPositions(qp);
    const Eigen::Isometry3d Xp = body.X_WL(link);
    body.SetJointPositions(qm);
    const Eigen::Isometry3d Xm = body.X_WL(link);
    const Eigen::Vector3d dp = (Xp * p_L - Xm * p_L) / (2 * kFdStep);
    // omega: R(q + h) R(q - h)^T = exp(2h [omega]x) + O(h^3).
    const Eigen::Vector3d w = RotationLog(Xp.linear() * Xm.linear().transpose()) / (2 * kFdStep);
    err.linear = std::max(err.linear, (dp - Jv.col(k)).cwiseAbs().maxCoeff());
    err.angular = std::max(err.angular, (w - Jw.col(k)).cwiseAbs().maxCoeff());
  }
  body.SetJointPositions(q);
  return err;
}

TEST(Kinematics, JacobiansMatchFiniteDifferencesOnTestTree) {
  auto body = LoadTree("kin_tree.urdf");
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  FdErrors worst;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = RandomConfiguration(*body, &rng);
    for (int link = 0; link < body->num_links(); ++link) {
      const Eigen::Vector3d p_L(u(rng), u(rng), u(rng));
      const FdErrors e = CompareWithFiniteDifferences(*body, link, p_L, q);
      worst.linear = std::max(worst.linear, e.linear);
      worst.angular = std::max(worst.angular, e.angular);
    }
  }
  std::printf("[ measured ] test tree: max |J - J_fd| linear %.2e m/rad, angular %.2e\n",
              worst.linear, worst.angular);
  EXPECT_LT(worst.linear, kFdTolerance);
  EXPECT_LT(worst.angular, kFdTolerance);
}

TEST(Kinematics, FingertipJacobiansMatchFiniteDifferencesOnRightHand) {
  auto body = LoadRightHand(Pose(Eigen::Vector3d(0.0, 0.1, 0.3), Eigen::Vector3d(1.2, 0.3, -0.4)));
  ASSERT_TRUE(body != nullptr) << "assets/hands/right_hand.urdf is missing";
  std::mt19937 rng(11);
  FdErrors worst;
  const std::vector<Fingertip> tips = FindFingertips(*body);
  ASSERT_EQ(tips.size(), 4u);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = RandomConfiguration(*body, &rng);
    for (const Fingertip& tip : tips) {
      // The contact point: on the tip sphere's surface, towards an arbitrary direction.
      const Eigen::Vector3d p_L = tip.p_LS + tip.radius_m * Eigen::Vector3d(1, -2, 2) / 3.0;
      const FdErrors e = CompareWithFiniteDifferences(*body, tip.link_index, p_L, q);
      worst.linear = std::max(worst.linear, e.linear);
      worst.angular = std::max(worst.angular, e.angular);
    }
  }
  std::printf("[ measured ] right hand tips: max |J - J_fd| linear %.2e m/rad, angular %.2e\n",
              worst.linear, worst.angular);
  EXPECT_LT(worst.linear, kFdTolerance);
  EXPECT_LT(worst.angular, kFdTolerance);
}

// Cross-check against a different Bullet code path: btMultiBody::fillContactJacobianMultiDof
// (the Jacobian the constraint solver itself uses), row by row for the world x, y, z normals.
// Both are exact formulas evaluated in double precision: 1e-13.
TEST(Kinematics, PointJacobianEqualsBulletsContactJacobian) {
  auto body = LoadTree("kin_bullet.urdf");
  std::mt19937 rng(3);
  const std::vector<int> dofs = AllDofs(*body);
  const int n = body->num_dofs();
  btAlignedObjectArray<btScalar> scratch_r;
  btAlignedObjectArray<btVector3> scratch_v;
  btAlignedObjectArray<btMatrix3x3> scratch_m;
  for (int trial = 0; trial < 5; ++trial) {
    body->SetJointPositions(RandomConfiguration(*body, &rng));
    for (int link = 0; link < body->num_links(); ++link) {
      const Eigen::Vector3d p_W = body->X_WL(link) * Eigen::Vector3d(0.01, -0.02, 0.015);
      const Eigen::Matrix3Xd J = PointJacobian(*body, link, p_W, dofs);
      for (int row = 0; row < 3; ++row) {
        std::vector<btScalar> jac(6 + n, 0.0);
        btVector3 normal(0, 0, 0);
        normal[row] = 1.0;
        body->multibody().fillContactJacobianMultiDof(link, btVector3(p_W.x(), p_W.y(), p_W.z()),
                                                      normal, jac.data(), scratch_r, scratch_v,
                                                      scratch_m);
        for (int k = 0; k < n; ++k) {
          EXPECT_NEAR(J(row, k), jac[6 + k], 1e-13) << "link " << link << " dof " << k;
        }
      }
    }
  }
}

// GravityTorques is the gradient of the potential energy V(q) = -sum m_i g . p_com,i(q): the
// torque that holds the configuration (tau = dV/dq). Checked by central differences of V
// (rounding eps |V| / h ~ 2e-16 * 1 J / 1e-5 = 2e-11; truncation h^2 |V'''| ~ 1e-10 * 1 J), and
// dynamically: at rest, applying it gives zero joint acceleration.
TEST(Kinematics, GravityTorquesAreThePotentialGradient) {
  auto body = LoadTree("kin_gravity.urdf");
  const Eigen::Vector3d g_W(0.3, -1.2, -9.7);
  auto potential = [&](const Eigen::VectorXd& q) {
    body->SetJointPositions(q);
    double V = 0.0;
    for (int i = 0; i < body->num_links(); ++i) {
      V -= body->link(i).mass_kg * g_W.dot(body->X_WC(i).translation());
    }
    return V;
  };
  std::mt19937 rng(5);
  double worst = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = RandomConfiguration(*body, &rng);
    body->SetJointPositions(q);
    const Eigen::VectorXd tau = GravityTorques(*body, g_W);
    for (int k = 0; k < body->num_dofs(); ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp[k] += kFdStep;
      qm[k] -= kFdStep;
      const double dV = (potential(qp) - potential(qm)) / (2 * kFdStep);
      worst = std::max(worst, std::abs(dV - tau[k]));
    }
  }
  std::printf("[ measured ] gravity torques vs dV/dq: max error %.2e N m\n", worst);
  EXPECT_LT(worst, 1e-9);
}

TEST(Kinematics, GravityTorquesGiveZeroAccelerationAtRest) {
  WorldOptions world_options;
  world_options.gravity_W = Eigen::Vector3d(0.3, -1.2, -9.7);
  SimulationWorld world(world_options);
  auto body = LoadTree("kin_gravity_dyn.urdf");
  body->AddToWorld(world.world());
  std::mt19937 rng(9);
  body->SetJointPositions(RandomConfiguration(*body, &rng));
  // Without compensation one step from rest gives qdot = qddot dt of order g / L * dt.
  world.Step();
  const double uncompensated = body->GetJointVelocities().cwiseAbs().maxCoeff();
  body->SetJointVelocities(Eigen::VectorXd::Zero(body->num_dofs()));
  body->SetJointPositions(RandomConfiguration(*body, &rng));
  const Eigen::VectorXd tau = GravityTorques(*body, world_options.gravity_W);
  const std::vector<std::string> names = body->MovableJointNames();
  for (int k = 0; k < body->num_dofs(); ++k) {
    body->multibody().addJointTorque(body->JointLinkIndex(names[k]), tau[k]);
  }
  world.Step();
  const double compensated = body->GetJointVelocities().cwiseAbs().maxCoeff();
  std::printf("[ measured ] one step from rest: |qdot| %.2e uncompensated, %.2e compensated\n",
              uncompensated, compensated);
  EXPECT_GT(uncompensated, 1e-3);
  // Rounding in the articulated-body recursion: ~1e-12 of the uncompensated response.
  EXPECT_LT(compensated, 1e-10);
  body->RemoveFromWorld();
}

// Holds `body` at q0 for `duration_s` with GravityTorques (recomputed at the current q) added
// every step; returns max |q - q0| over the run. Fails the test if any contact occurs (the hold
// must test gravity compensation alone).
double GravityHoldDrift(ArticulatedBody& body, const Eigen::VectorXd& q0, double duration_s) {
  SimulationWorld world;
  body.AddToWorld(world.world());
  body.SetJointPositions(q0);
  body.SetJointVelocities(Eigen::VectorXd::Zero(body.num_dofs()));
  const std::vector<std::string> names = body.MovableJointNames();
  const Eigen::Vector3d g_W = world.options().gravity_W;
  double drift = 0.0;
  int contacts = 0;
  const int steps = static_cast<int>(std::lround(duration_s / world.options().time_step_s));
  for (int s = 0; s < steps; ++s) {
    const Eigen::VectorXd tau = GravityTorques(body, g_W);
    for (int k = 0; k < body.num_dofs(); ++k) {
      body.multibody().addJointTorque(body.JointLinkIndex(names[k]), tau[k]);
    }
    world.Step();
    drift = std::max(drift, (body.GetJointPositions() - q0).cwiseAbs().maxCoeff());
    btDispatcher* dispatcher = world.world().getDispatcher();
    for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
      contacts += dispatcher->getManifoldByIndexInternal(m)->getNumContacts();
    }
  }
  EXPECT_NEAR(world.time_s(), duration_s, 1e-12);
  EXPECT_EQ(contacts, 0) << "links touch: the hold would not test gravity compensation alone";
  body.RemoveFromWorld();
  return drift;
}

// Without compensation the same configuration sags within 0.2 s (so the hold test can fail).
double UncompensatedSag(ArticulatedBody& body, const Eigen::VectorXd& q0) {
  SimulationWorld world;
  body.AddToWorld(world.world());
  body.SetJointPositions(q0);
  body.SetJointVelocities(Eigen::VectorXd::Zero(body.num_dofs()));
  world.Step(200);
  const double sag = (body.GetJointPositions() - q0).cwiseAbs().maxCoeff();
  body.RemoveFromWorld();
  return sag;
}

Eigen::VectorXd FractionOfRange(const ArticulatedBody& body, double fraction) {
  Eigen::VectorXd q(body.num_dofs());
  for (const JointInfo& j : body.joints()) {
    if (j.dof_index >= 0) q[j.dof_index] = j.lower + fraction * (j.upper - j.lower);
  }
  return q;
}

// A hand with GravityTorques applied every step (recomputed at the current q) keeps
// its pose for 2 s within 1e-3 rad, in a rotated pose where gravity loads every joint.
TEST(Kinematics, GravityCompensatedHandHoldsItsPoseForTwoSeconds) {
  const Eigen::Isometry3d X_WR =
      Pose(Eigen::Vector3d(0.0, 0.0, 0.5), Eigen::Vector3d(M_PI / 2, 0.3, 0.2));
  auto body = LoadRightHand(X_WR);
  ASSERT_TRUE(body != nullptr) << "assets/hands/right_hand.urdf is missing";
  // Mid-range flexion: fingers curled, well inside every limit, not touching each other.
  const Eigen::VectorXd q0 = FractionOfRange(*body, 0.4);
  EXPECT_GT(UncompensatedSag(*body, q0), 1e-2);
  const double drift = GravityHoldDrift(*body, q0, 2.0);
  std::printf("[ measured ] gravity-compensated right hand, 2 s at 1 ms: max |q - q0| = %.3e rad\n",
              drift);
  EXPECT_LT(drift, 1e-3);
}

// The same on the Allegro-style ROS package (mesh hulls, rotated inertial frames, non-unit axes,
// a near-gimbal thumb origin).
TEST(Kinematics, GravityCompensatedAllegroStyleHandHoldsItsPose) {
  const std::string dir = testing::SourceFile("tests/physics/data/allegro_style_description");
  ASSERT_FALSE(dir.empty()) << "tests/physics/data is missing";
  UrdfLoadOptions options;
  options.package_paths["allegro_style_description"] = dir;
  options.X_WR = Pose(Eigen::Vector3d(0.0, 0.0, 0.5), Eigen::Vector3d(0.4, -M_PI / 2, 0.1));
  auto body = LoadUrdf(dir + "/urdf/allegro_style_right.urdf", options);
  const Eigen::VectorXd q0 = FractionOfRange(*body, 0.4);
  EXPECT_GT(UncompensatedSag(*body, q0), 1e-2);
  const double drift = GravityHoldDrift(*body, q0, 2.0);
  std::printf("[ measured ] gravity-compensated allegro-style hand, 2 s: max |q - q0| = %.3e rad\n",
              drift);
  EXPECT_LT(drift, 1e-3);
}

TEST(Kinematics, FindsFingertipsOnTestTree) {
  auto body = LoadTree("kin_tips.urdf");
  const std::vector<Fingertip> tips = FindFingertips(*body);
  ASSERT_EQ(tips.size(), 2u);
  EXPECT_EQ(tips[0].link, "l4");
  EXPECT_EQ(tips[0].finger, "l4");
  EXPECT_EQ(tips[0].joints, (std::vector<std::string>{"j1", "j2", "j4"}));
  EXPECT_EQ(tips[1].link, "b_tip");
  EXPECT_EQ(tips[1].finger, "b");
  EXPECT_EQ(tips[1].dofs, (std::vector<int>{3, 4}));
  EXPECT_DOUBLE_EQ(tips[1].radius_m, 0.012);
  EXPECT_LT((TipCenter_W(*body, tips[1]) -
             body->X_WL(tips[1].link_index) * Eigen::Vector3d(0.0, 0.015, 0.001))
                .norm(),
            1e-15);
}

TEST(Kinematics, FindsTheFourFingertipsOfTheRightHand) {
  auto body = LoadRightHand(Eigen::Isometry3d::Identity());
  ASSERT_TRUE(body != nullptr) << "assets/hands/right_hand.urdf is missing";
  const std::vector<Fingertip> tips = FindFingertips(*body);
  ASSERT_EQ(tips.size(), 4u);
  std::vector<std::string> fingers;
  for (const Fingertip& t : tips) fingers.push_back(t.finger);
  EXPECT_EQ(fingers, (std::vector<std::string>{"index", "middle", "ring", "thumb"}));
  for (const Fingertip& t : tips) {
    ASSERT_EQ(t.joints.size(), 4u);
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(t.joints[k], "right_" + t.finger + "_joint_" + std::to_string(k));
    }
  }
}

TEST(Kinematics, BadArgumentsThrow) {
  auto body = LoadTree("kin_bad.urdf");
  EXPECT_THROW(PointJacobian(*body, 17, Eigen::Vector3d::Zero(), {0}), std::out_of_range);
  EXPECT_THROW(PointJacobian(*body, 0, Eigen::Vector3d::Zero(), {9}), std::out_of_range);
  EXPECT_THROW(AngularJacobian(*body, -2, {0}), std::out_of_range);
  // The base does not move with any joint.
  EXPECT_EQ(PointJacobian(*body, -1, Eigen::Vector3d::Ones(), AllDofs(*body)).norm(), 0.0);
}

}  // namespace
}  // namespace bigrasp::physics
