// tests/scenario/mug_cavity_spread.yaml: four fingertips inside the mug's cavity press outward on
// its inner wall. These tests show that the grasp is on the concave part alone and that it holds
// in Bullet only because Bullet sees that part: the same scene and plan with the object's Bullet
// shape switched to its convex hull (the default) throw the mug off.

#include <gtest/gtest.h>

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

const std::string kScenario =
    std::string(BIGRASP_SOURCE_DIR) + "/tests/scenario/mug_cavity_spread.yaml";

// assets/objects/generate_mug.py: a 48-gon body, wall 6 mm. The inner and outer rings share
// their azimuths, so at the centre of an inner facet the outer facet's plane lies 6 cos(pi/48)
// mm further out: the least depth of an inner-wall point below the convex hull's surface.
constexpr double kPi = 3.14159265358979323846;
const double kWallAtFacetCentreM = 0.006 * std::cos(kPi / 48.0);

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

/// The scenario's scene, with the object's Bullet shape as given, set up as `bigrasp validate`
/// sets it up.
struct MugHold {
  Scenario scenario;
  std::unique_ptr<physics::GraspScene> scene;
  physics::HoldScene hold;
  physics::ValidatorOptions options;

  explicit MugHold(physics::ObjectModel::MeshCollision collision)
      : scenario(WithCollision(LoadScenario(kScenario), collision)),
        scene(physics::BuildGraspScene(scenario.scene)),
        hold(physics::MakeHoldScene(*scene)) {
    ApplyTo(scenario, &options);
  }
  static Scenario WithCollision(Scenario s, physics::ObjectModel::MeshCollision collision) {
    s.scene.object.mesh_collision = collision;
    return s;
  }
};

TEST(ConcaveGraspTest, EveryContactPressesOutwardOnTheInnerWallInsideTheHull) {
  MugHold mug(physics::ObjectModel::MeshCollision::kConvexDecomposition);
  ASSERT_EQ(mug.scene->contacts().size(), 4u);
  const physics::ObjectModel& object = mug.scene->object();
  const Eigen::Isometry3d X_OW = mug.scene->X_WO().inverse();
  for (const physics::SceneContact& c : mug.scene->contacts()) {
    const Eigen::Vector3d p_OC = X_OW * c.p_WC;
    const Eigen::Vector3d nhat_O = X_OW.linear() * c.nhat_W;
    // On the inner wall, at the centre of a facet: 34 cos(pi/48) mm from the axis (to within the
    // IK tolerance, 1e-6 m, twice), between the floor (6 mm) and the rim (95 mm).
    const Eigen::Vector3d radial(p_OC.x(), p_OC.y(), 0.0);
    EXPECT_NEAR(radial.norm(), 0.034 * std::cos(kPi / 48.0), 2e-6) << c.hand << "/" << c.finger;
    EXPECT_GT(p_OC.z(), 0.006);
    EXPECT_LT(p_OC.z(), 0.095);
    // The finger pushes the wall away from the axis (the facet's normal is radial at its centre;
    // 1e-6 m along the facet turns the radial direction by 3e-5 rad, cos 1 - 5e-10).
    EXPECT_GT(nhat_O.dot(radial.normalized()), 1.0 - 1e-8) << c.hand << "/" << c.finger;
    // A concave part: the hull is at least a wall thickness away. A contact on the convex part of
    // the surface would be on the hull's surface (depth 0).
    const double depth = DepthInsideConvex(object.hull(), p_OC);
    EXPECT_GE(depth, kWallAtFacetCentreM - 2e-6) << c.hand << "/" << c.finger;
    std::printf("[ measured ] %s/%s: contact %.2f mm inside the convex hull\n", c.hand.c_str(),
                c.finger.c_str(), 1e3 * depth);
  }
}

TEST(ConcaveGraspTest, HoldsWithTheDecompositionAndNotWithTheConvexHull) {
  MugHold pieces(physics::ObjectModel::MeshCollision::kConvexDecomposition);
  MugHold hull(physics::ObjectModel::MeshCollision::kConvexHull);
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
  std::printf("[ measured ] convex_decomposition: %s\n", physics::Summary(held).c_str());
  std::printf("[ measured ] convex_hull: %s\n", physics::Summary(thrown).c_str());
  ASSERT_EQ(held.solver.status, gfo::SolveStatus::kOptimal) << held.solver.message;
  ASSERT_EQ(thrown.solver.status, gfo::SolveStatus::kOptimal) << thrown.solver.message;
  for (size_t i = 0; i < held.solver.contacts.size(); ++i) {
    EXPECT_EQ(held.solver.contacts[i].f_W, thrown.solver.contacts[i].f_W);
  }

  // With the pieces: held, every planned contact kept, and no other link pushes on the mug.
  EXPECT_EQ(held.verdict, physics::Verdict::kPass) << physics::Summary(held);
  EXPECT_EQ(held.hold.contacts_lost, 0);
  EXPECT_EQ(held.hold.unplanned_contact_steps, 0);

  // With the hull: the distal links inside the cavity are inside Bullet's solid, which throws the
  // mug off; every planned contact is lost and the mug moves beyond the drift threshold.
  EXPECT_EQ(thrown.verdict, physics::Verdict::kFail);
  EXPECT_EQ(thrown.hold.contacts_lost, 4);
  EXPECT_GT(thrown.hold.translation_mm.max, hull.options.thresholds.max_translation_mm);
}

}  // namespace
}  // namespace bigrasp::plugin
