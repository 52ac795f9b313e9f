// The grasps on the mug's concave parts (tests/scenario/mug_cavity_spread.yaml: four fingertips
// inside the cavity press outward on its inner wall; mug_handle_cavity.yaml: two inside the
// cavity and one inside the handle's loop). These tests show that every contact is on a concave
// part and that the grasp holds in Bullet only because Bullet sees those parts: the same scene
// and plan with the object's Bullet shape switched to its convex hull (the default) throw the
// mug off.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin {
namespace {

std::string ScenarioPath(const std::string& name) {
  return std::string(BIGRASP_SOURCE_DIR) + "/tests/scenario/" + name + ".yaml";
}

// assets/objects/generate_mug.py: the body a 48-gon, inner radius 34 mm, wall and floor 6 mm,
// rim at 95 mm; the handle's opening x in [48, 78] mm, z in [22, 83] mm, 12 mm deep in y.
constexpr double kPi = 3.14159265358979323846;
constexpr double kInnerRadiusM = 0.034;
constexpr double kWallM = 0.006;
constexpr double kOuterBarInnerFaceXM = 0.078;
constexpr double kHandleHalfDepthM = 0.006;
// The inner and outer rings share their azimuths, so at the centre of an inner facet the outer
// facet's plane lies 6 cos(pi/48) mm further out; the handle's side faces are 6 mm (half its
// depth) from its mid-plane and its outer face 7 mm from the outer bar's inner face. The least
// depth below the convex hull's surface of either kind of contact.
const double kLeastDepthM = kWallM * std::cos(kPi / 48.0);
// Contacts come from IK to 1e-6 m; twice that for a contact point's position.
constexpr double kPositionTolM = 2e-6;

/// Distance (m) from p_O to the surface of the convex mesh `hull`, positive inside: the least
/// distance to a face's plane, exact for a point inside a convex polyhedron.
double DepthInsideConvex(const physics::TriangleMesh& hull, const Eigen::Vector3d& p_O) {
  double depth = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3i& t : hull.triangles) {
    const Eigen::Vector3d& a = hull.vertices[t[0]];
    const Eigen::Vector3d n =
        (hull.vertices[t[1]] - a).cross(hull.vertices[t[2]] - a).normalized();  // outward
    depth = std::min(depth, n.dot(a - p_O));
  }
  return depth;
}

/// A scenario's scene, with the object's Bullet shape as given, set up as `bigrasp validate`
/// sets it up.
struct MugHold {
  Scenario scenario;
  std::unique_ptr<physics::GraspScene> scene;
  physics::HoldScene hold;
  physics::ValidatorOptions options;

  MugHold(const std::string& name, physics::ObjectModel::MeshCollision collision)
      : scenario(WithCollision(LoadScenario(ScenarioPath(name)), collision)),
        scene(physics::BuildGraspScene(scenario.scene)),
        hold(physics::MakeHoldScene(*scene)) {
    ApplyTo(scenario, &options);
  }
  static Scenario WithCollision(Scenario s, physics::ObjectModel::MeshCollision collision) {
    s.scene.object.mesh_collision = collision;
    return s;
  }
};

class ConcaveGraspTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ConcaveGraspTest, EveryContactIsOnTheInnerWallOrInsideTheHandleInsideTheHull) {
  MugHold mug(GetParam(), physics::ObjectModel::MeshCollision::kConvexDecomposition);
  ASSERT_GE(mug.scene->contacts().size(), 3u);
  const physics::ObjectModel& object = mug.scene->object();
  const Eigen::Isometry3d X_OW = mug.scene->X_WO().inverse();
  for (const physics::SceneContact& c : mug.scene->contacts()) {
    const std::string name = c.hand + "/" + c.finger;
    const Eigen::Vector3d p_OC = X_OW * c.p_WC;
    const Eigen::Vector3d nhat_O = X_OW.linear() * c.nhat_W;
    const Eigen::Vector3d radial(p_OC.x(), p_OC.y(), 0.0);
    if (radial.norm() < kInnerRadiusM + kWallM / 2) {
      // The inner wall, at the centre of a facet (34 cos(pi/48) mm from the axis), between the
      // floor (6 mm) and the rim (95 mm); the finger pushes the wall away from the axis. The
      // facet's normal is radial at its centre; 1e-6 m along the facet turns the radial
      // direction by 3e-5 rad (cos 1 - 5e-10).
      EXPECT_NEAR(radial.norm(), kInnerRadiusM * std::cos(kPi / 48.0), kPositionTolM) << name;
      EXPECT_GT(p_OC.z(), kWallM) << name;
      EXPECT_LT(p_OC.z(), 0.095) << name;
      EXPECT_GT(nhat_O.dot(radial.normalized()), 1.0 - 1e-8) << name;
    } else {
      // Inside the handle's loop, on the outer bar's inner face; the finger pulls it along +x.
      EXPECT_NEAR(p_OC.x(), kOuterBarInnerFaceXM, kPositionTolM) << name;
      EXPECT_LT(std::abs(p_OC.y()), kHandleHalfDepthM) << name;
      EXPECT_GT(p_OC.z(), 0.022) << name;
      EXPECT_LT(p_OC.z(), 0.083) << name;
      EXPECT_GT(nhat_O.x(), 1.0 - 1e-12) << name;
    }
    // A concave part: the hull's surface is at least a wall thickness away. A contact on the
    // convex part of the surface would be on the hull's surface (depth 0).
    const double depth = DepthInsideConvex(object.hull(), p_OC);
    EXPECT_GE(depth, kLeastDepthM - kPositionTolM) << name;
    std::printf("[ measured ] %s %s: contact %.2f mm inside the convex hull\n", GetParam().c_str(),
                name.c_str(), 1e3 * depth);
  }
}

TEST_P(ConcaveGraspTest, HoldsWithTheDecompositionAndNotWithTheConvexHull) {
  MugHold pieces(GetParam(), physics::ObjectModel::MeshCollision::kConvexDecomposition);
  MugHold hull(GetParam(), physics::ObjectModel::MeshCollision::kConvexHull);
  ASSERT_EQ(pieces.scene->object().mesh_collision(),
            physics::ObjectModel::MeshCollision::kConvexDecomposition);
  ASSERT_EQ(hull.scene->object().mesh_collision(),
            physics::ObjectModel::MeshCollision::kConvexHull);

  // The same plan: set-up, contacts and GFO problem come from FCL on the exact mesh, whatever
  // Bullet's shape, so they are equal bit for bit.
  const gfo::GraspProblem& a = pieces.hold.problem;
  const gfo::GraspProblem& b = hull.hold.problem;
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  for (size_t i = 0; i < a.contacts.size(); ++i) {
    EXPECT_EQ(a.contacts[i].p_WC, b.contacts[i].p_WC);
    EXPECT_EQ(a.contacts[i].nhat_W, b.contacts[i].nhat_W);
    EXPECT_EQ(a.contacts[i].J_WC, b.contacts[i].J_WC);
  }

  const physics::ValidationReport held = physics::Validate(pieces.hold, pieces.options);
  const physics::ValidationReport thrown = physics::Validate(hull.hold, hull.options);
  std::printf("[ measured ] %s, convex_decomposition: %s\n", GetParam().c_str(),
              physics::Summary(held).c_str());
  std::printf("[ measured ] %s, convex_hull: %s\n", GetParam().c_str(),
              physics::Summary(thrown).c_str());
  ASSERT_EQ(held.solver.status, gfo::SolveStatus::kOptimal) << held.solver.message;
  ASSERT_EQ(thrown.solver.status, gfo::SolveStatus::kOptimal) << thrown.solver.message;
  for (size_t i = 0; i < held.solver.contacts.size(); ++i) {
    EXPECT_EQ(held.solver.contacts[i].f_W, thrown.solver.contacts[i].f_W);
  }

  // With the pieces: held, every planned contact kept, and no other link pushes on the mug.
  EXPECT_EQ(held.verdict, physics::Verdict::kPass) << physics::Summary(held);
  EXPECT_EQ(held.hold.contacts_lost, 0);
  EXPECT_EQ(held.hold.unplanned_contact_steps, 0);

  // With the hull: the finger links in the cavity and the loop are inside Bullet's solid, which
  // throws the mug off; every planned contact is lost and the mug moves beyond the threshold.
  EXPECT_EQ(thrown.verdict, physics::Verdict::kFail);
  EXPECT_EQ(thrown.hold.contacts_lost, static_cast<int>(a.contacts.size()));
  EXPECT_GT(thrown.hold.translation_mm.max, hull.options.thresholds.max_translation_mm);
}

INSTANTIATE_TEST_SUITE_P(Mug, ConcaveGraspTest,
                         ::testing::Values("mug_cavity_spread", "mug_handle_cavity"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

}  // namespace
}  // namespace bigrasp::plugin
