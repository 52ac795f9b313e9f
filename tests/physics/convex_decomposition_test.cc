#include "bigrasp/physics/convex_decomposition.h"

#include <gtest/gtest.h>

#include <BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <btBulletDynamicsCommon.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "bigrasp/gfo/internal/math_constants.h"
#include "bigrasp/physics/contact_query.h"
#include "bigrasp/physics/object_model.h"
#include "bigrasp/physics/simulation_world.h"

namespace bigrasp::physics {
namespace {

using bigrasp::internal::kPi;

std::string MugPath() { return std::string(BIGRASP_SOURCE_DIR) + "/assets/objects/mug.obj"; }

// Largest signed distance of p to the face planes of a closed convex mesh: <= 0 inside.
double ConvexPlaneDistance(const TriangleMesh& convex, const Eigen::Vector3d& p) {
  double worst = -1e300;
  for (const Eigen::Vector3i& t : convex.triangles) {
    const Eigen::Vector3d& a = convex.vertices[t[0]];
    const Eigen::Vector3d n =
        (convex.vertices[t[1]] - a).cross(convex.vertices[t[2]] - a).normalized();
    worst = std::max(worst, n.dot(p - a));
  }
  return worst;
}

bool InsideSomePiece(const std::vector<TriangleMesh>& pieces, const Eigen::Vector3d& p,
                     double tolerance) {
  for (const TriangleMesh& piece : pieces) {
    if (ConvexPlaneDistance(piece, p) <= tolerance) return true;
  }
  return false;
}

// Points of the mug (generate_mug.py): the cavity's axis half-way up, and the middle of the
// handle's opening. Both lie inside the convex hull and outside the mug.
const Eigen::Vector3d kCavity(0.0, 0.0, 0.05);
const Eigen::Vector3d kHandleOpening(0.063, 0.0, 0.0525);

TEST(ConvexDecompositionTest, MugPiecesCoverTheMeshButNotItsCavityOrHandleOpening) {
  ASSERT_TRUE(std::ifstream(MugPath()).good()) << MugPath() << " is missing";
  const TriangleMesh mug = LoadTriangleMesh(MugPath());
  EXPECT_EQ(ConnectedComponents(mug).size(), 2u);  // body and handle
  const ConvexDecomposition d = DecomposeConvex(mug);
  ASSERT_GE(d.pieces.size(), 3u);
  double pieces_volume = 0.0;
  for (const TriangleMesh& piece : d.pieces)
    pieces_volume += ComputeMassProperties(piece).volume_m3;
  const double mesh_volume = ComputeMassProperties(mug).volume_m3;
  const double hull_volume = ComputeMassProperties(ConvexHull(mug)).volume_m3;
  std::printf("[ measured ] mug: %zu pieces, volume %.4g m^3 (mesh %.4g, hull %.4g)\n",
              d.pieces.size(), pieces_volume, mesh_volume, hull_volume);
  // Every mesh vertex is in a piece (pieces are hulls of mesh vertices: rounding only).
  for (const Eigen::Vector3d& v : mug.vertices) {
    ASSERT_TRUE(InsideSomePiece(d.pieces, v, 1e-9)) << v.transpose();
  }
  // The concavities stay empty, while the hull holds them: the cavity's axis and the opening's
  // centre are at least 5 mm outside every piece's face planes (a lower bound of the distance),
  // the clearance a 19.6 mm finger link has on each side in the 30 mm opening. Measured: 33 mm
  // and 9.6 mm (HACD lets one corner piece of the handle cut 5 mm into the opening).
  EXPECT_LT(ConvexPlaneDistance(ConvexHull(mug), kCavity), 0.0);
  EXPECT_LT(ConvexPlaneDistance(ConvexHull(mug), kHandleOpening), 0.0);
  double cavity_gap = 1e300, opening_gap = 1e300;
  for (const TriangleMesh& piece : d.pieces) {
    cavity_gap = std::min(cavity_gap, ConvexPlaneDistance(piece, kCavity));
    opening_gap = std::min(opening_gap, ConvexPlaneDistance(piece, kHandleOpening));
  }
  std::printf(
      "[ measured ] clearance (plane distance) of the cavity point %.4g m, opening %.4g m\n",
      cavity_gap, opening_gap);
  EXPECT_GT(cavity_gap, 0.005);
  EXPECT_GT(opening_gap, 0.005);
  // The pieces hug the surface: together they are far smaller than the hull. (They need not
  // fill the interior: a flat cluster, such as the inner face of the wall, is thickened by the
  // concavity bound only. Measured: 93 % of the mesh volume.)
  EXPECT_LT(pieces_volume, 0.5 * hull_volume);

  // Cached by content: the same mesh again is a lookup; a changed mesh is not.
  const ConvexDecomposition again = DecomposeConvex(mug);
  EXPECT_TRUE(again.from_cache);
  EXPECT_EQ(again.content_hash, d.content_hash);
  EXPECT_EQ(again.pieces.size(), d.pieces.size());
  TriangleMesh moved = mug;
  moved.vertices[0].x() += 1e-6;
  const ConvexDecomposition other = DecomposeConvex(moved);
  EXPECT_FALSE(other.from_cache);
  EXPECT_NE(other.content_hash, d.content_hash);
}

TEST(ConvexDecompositionTest, ConvexComponentsAreOnePieceEach) {
  TriangleMesh two = MakeBoxMesh(Eigen::Vector3d(0.01, 0.02, 0.03));
  const TriangleMesh second = MakeBoxMesh(Eigen::Vector3d(0.01, 0.01, 0.01));
  const int offset = two.num_vertices();
  for (const Eigen::Vector3d& v : second.vertices)
    two.vertices.push_back(v + Eigen::Vector3d(0.1, 0, 0));
  for (const Eigen::Vector3i& t : second.triangles) {
    two.triangles.push_back(t + Eigen::Vector3i::Constant(offset));
  }
  const ConvexDecomposition d = DecomposeConvex(two);
  ASSERT_EQ(d.pieces.size(), 2u);
  EXPECT_NEAR(ComputeMassProperties(d.pieces[0]).volume_m3, 0.02 * 0.04 * 0.06, 1e-18);
  EXPECT_NEAR(ComputeMassProperties(d.pieces[1]).volume_m3, 0.02 * 0.02 * 0.02, 1e-18);
  ConvexDecompositionOptions bad;
  bad.concavity_fraction = 0.0;
  EXPECT_THROW(DecomposeConvex(two, bad), std::invalid_argument);
}

// Contact points Bullet makes between a static collider at p_W and the mug at rest at the
// origin, in a SimulationWorld (its collision dispatch, one detection pass).
struct BulletContacts {
  int points = 0;
  double min_distance = 1e300;
  Eigen::Vector3d p_W_on_object = Eigen::Vector3d::Zero();
};

BulletContacts Collide(const ObjectModel& mug, btCollisionShape& shape,
                       const Eigen::Vector3d& p_W) {
  SimulationWorld sim;
  std::unique_ptr<btRigidBody> object = mug.MakeRigidBody(Eigen::Isometry3d::Identity(), 1.0);
  btCompoundShape link(/*enableDynamicAabbTree=*/false, 1);  // as hand link colliders are
  link.addChildShape(btTransform::getIdentity(), &shape);
  btCollisionObject collider;
  collider.setCollisionShape(&link);
  btTransform X_WC = btTransform::getIdentity();
  X_WC.setOrigin(btVector3(p_W.x(), p_W.y(), p_W.z()));
  collider.setWorldTransform(X_WC);
  sim.world().addRigidBody(object.get());
  sim.world().addCollisionObject(&collider);
  sim.world().performDiscreteCollisionDetection();
  BulletContacts out;
  btDispatcher* dispatcher = sim.world().getDispatcher();
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    for (int k = 0; k < manifold->getNumContacts(); ++k) {
      const btManifoldPoint& pt = manifold->getContactPoint(k);
      ++out.points;
      if (pt.getDistance() < out.min_distance) {
        out.min_distance = pt.getDistance();
        const btVector3 p = manifold->getBody0() == object.get() ? pt.getPositionWorldOnA()
                                                                 : pt.getPositionWorldOnB();
        out.p_W_on_object = Eigen::Vector3d(p.x(), p.y(), p.z());
      }
    }
  }
  sim.world().removeCollisionObject(&collider);
  sim.world().removeRigidBody(object.get());
  return out;
}

// The negative control of the decomposition: a finger-link-sized box (10 mm cube) in the
// mug's cavity or in its handle's opening touches nothing, but Bullet finds it deep inside the
// convex hull. A fingertip sphere against the inner wall has one contact, on the exact mesh,
// with either shape.
TEST(ConvexDecompositionTest, BulletSeesTheConcavitiesOnlyWithTheDecomposition) {
  ASSERT_TRUE(std::ifstream(MugPath()).good()) << MugPath() << " is missing";
  const ObjectModel hull = ObjectModel::FromMeshFile(MugPath(), 0.15);
  const ObjectModel pieces =
      ObjectModel::FromMeshFile(MugPath(), 0.15, ObjectModel::MeshCollision::kConvexDecomposition);
  EXPECT_EQ(hull.mesh_collision(), ObjectModel::MeshCollision::kConvexHull);
  EXPECT_EQ(pieces.mesh_collision(), ObjectModel::MeshCollision::kConvexDecomposition);
  EXPECT_EQ(pieces.mass_kg(), hull.mass_kg());
  EXPECT_EQ(pieces.p_OCom(), hull.p_OCom());
  btBoxShape box(btVector3(0.005, 0.005, 0.005));
  box.setMargin(0.0005);
  for (const Eigen::Vector3d& p : {kCavity, kHandleOpening}) {
    const BulletContacts with_hull = Collide(hull, box, p);
    const BulletContacts with_pieces = Collide(pieces, box, p);
    std::printf("[ measured ] box at (%g, %g, %g): hull %d points (deepest %.4g m), pieces %d\n",
                p.x(), p.y(), p.z(), with_hull.points, with_hull.min_distance, with_pieces.points);
    EXPECT_GT(with_hull.points, 0);
    EXPECT_LT(with_hull.min_distance, -0.005);  // more than the box's half size deep
    EXPECT_EQ(with_pieces.points, 0);
  }
  // A 12 mm fingertip in the cavity, 0.1 mm into the inner wall, one contact on the exact mesh.
  // The inner wall is a 48-gon of radius 34 mm with a vertex column at -x.
  const ContactQuery query(pieces);
  constexpr double kRadius = 0.012;
  btSphereShape tip(kRadius);
  // Facing the middle of the facet next to that column, the closest point is unique: Bullet's
  // contact is the planner's point, to rounding.
  const double facet_angle = kPi + kPi / 48.0;
  const double facet_inradius = 0.034 * std::cos(kPi / 48.0);
  const double r_facet = facet_inradius - kRadius + 1e-4;
  const Eigen::Vector3d facing_facet(r_facet * std::cos(facet_angle),
                                     r_facet * std::sin(facet_angle), 0.05);
  const SphereContact expected = query.Query(Eigen::Isometry3d::Identity(), facing_facet, kRadius);
  ASSERT_TRUE(expected.in_contact);
  // The file stores coordinates to 1 nm, which moves the facet by up to that much.
  EXPECT_NEAR(expected.signed_distance_m, -1e-4, 1e-9);
  for (const ObjectModel* model : {&hull, &pieces}) {
    const BulletContacts c = Collide(*model, tip, facing_facet);
    EXPECT_EQ(c.points, 1);
    EXPECT_LT((c.p_W_on_object - expected.p_WC).norm(), 1e-12);
    EXPECT_NEAR(c.min_distance, expected.signed_distance_m, 1e-12);
  }
  // Facing the column itself, the two facets beside it are equally close (by symmetry about the
  // x axis), so either foot point is exact: the contact must be at the closest distance and on
  // the mesh, on one facet or the other (their foot points are 1.6 mm apart, at y = -+0.8 mm).
  const Eigen::Vector3d facing_column(-(0.034 - kRadius + 1e-4), 0.0, 0.05);
  const SphereContact tie = query.Query(Eigen::Isometry3d::Identity(), facing_column, kRadius);
  ASSERT_TRUE(tie.in_contact);
  for (const ObjectModel* model : {&hull, &pieces}) {
    const BulletContacts c = Collide(*model, tip, facing_column);
    EXPECT_EQ(c.points, 1);
    EXPECT_NEAR(c.min_distance, tie.signed_distance_m, 1e-12);
    EXPECT_NEAR((c.p_W_on_object - facing_column).norm(), kRadius + tie.signed_distance_m, 1e-12);
    EXPECT_NEAR(query.SurfaceDistance(c.p_W_on_object), 0.0, 1e-12);
    EXPECT_GT(std::abs(c.p_W_on_object.y()), 5e-4);  // on a facet, not on the column
  }
}

}  // namespace
}  // namespace bigrasp::physics
