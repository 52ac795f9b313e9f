#include "bigrasp/physics/internal/compound_aabb_cull.h"

#include <gtest/gtest.h>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <btBulletCollisionCommon.h>

#include <cmath>
#include <memory>
#include <vector>

#include "bigrasp/physics/simulation_world.h"

namespace bigrasp::physics {
namespace {

// One contact point as Bullet reports it, for a bitwise comparison.
struct Point {
  double distance;
  btVector3 p_WA, p_WB, nhat_WB;
};

std::vector<Point> Points(btCollisionWorld& world) {
  std::vector<Point> out;
  btDispatcher* dispatcher = world.getDispatcher();
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    for (int k = 0; k < manifold->getNumContacts(); ++k) {
      const btManifoldPoint& p = manifold->getContactPoint(k);
      out.push_back(
          {p.getDistance(), p.getPositionWorldOnA(), p.getPositionWorldOnB(), p.m_normalWorldOnB});
    }
  }
  return out;
}

// Two link-like compounds (a box and a fingertip sphere each, offset from the collider frame as
// a URDF collision origin is). The second moves past, into and out of the first, three times,
// in steps of up to 2.4 mm, so that the pair's broadphase AABBs (padded by 20 mm) overlap
// throughout while their own AABBs part and meet again; then in jumps. A SimulationWorld (which
// culls the compound pairs) must report exactly the contact points of a plain Bullet collision
// world at every step.
TEST(CompoundAabbCullTest, SamePointsAsBulletWhileTheAabbsPartAndMeet) {
  btBoxShape box(btVector3(0.010, 0.006, 0.004));
  box.setMargin(5e-4);
  btSphereShape tip(0.008);
  auto make_link = [&](btCompoundShape* link) {
    btTransform X_CG = btTransform::getIdentity();
    X_CG.setOrigin(btVector3(0.0, 0.0, 0.01));
    link->addChildShape(X_CG, &box);
    X_CG.setOrigin(btVector3(0.018, 0.0, 0.01));
    link->addChildShape(X_CG, &tip);
  };
  btCompoundShape link_a(/*enableDynamicAabbTree=*/false, 2);
  btCompoundShape link_b(/*enableDynamicAabbTree=*/false, 2);
  make_link(&link_a);
  make_link(&link_b);

  SimulationWorld culled;
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher(&configuration);
  btDbvtBroadphase broadphase;
  btCollisionWorld plain(&dispatcher, &broadphase, &configuration);

  btCollisionObject a[2], b[2];
  btCollisionWorld* worlds[2] = {&culled.world(), &plain};
  for (int w = 0; w < 2; ++w) {
    a[w].setCollisionShape(&link_a);
    b[w].setCollisionShape(&link_b);
    worlds[w]->addCollisionObject(&a[w]);
    worlds[w]->addCollisionObject(&b[w]);
  }
  int steps_with_points = 0, steps_apart = 0;
  for (int step = 0; step < 480; ++step) {
    // Along x through the first link and back, with a slow turn about z: in small steps, then
    // (from step 360) in jumps of up to 24 mm, from touching straight to apart and back, where a
    // stale manifold would show.
    const double period = step < 360 ? 120.0 : 11.0;
    const double s = std::sin(2.0 * M_PI * step / period);
    btTransform X_WB = btTransform::getIdentity();
    X_WB.setOrigin(btVector3(0.045 * s, 0.012, 0.004 * std::cos(2.0 * M_PI * step / 90.0)));
    X_WB.setRotation(btQuaternion(btVector3(0, 0, 1), 0.3 * s));
    for (int w = 0; w < 2; ++w) {
      b[w].setWorldTransform(X_WB);
      worlds[w]->performDiscreteCollisionDetection();
    }
    btVector3 min_a, max_a, min_b, max_b;
    link_a.getAabb(a[0].getWorldTransform(), min_a, max_a);
    link_b.getAabb(X_WB, min_b, max_b);
    if (!TestAabbAgainstAabb2(min_a, max_a, min_b, max_b)) ++steps_apart;
    const std::vector<Point> got = Points(culled.world());
    const std::vector<Point> want = Points(plain);
    ASSERT_EQ(got.size(), want.size()) << "step " << step;
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].distance, want[i].distance) << "step " << step;
      EXPECT_EQ(got[i].p_WA, want[i].p_WA) << "step " << step;
      EXPECT_EQ(got[i].p_WB, want[i].p_WB) << "step " << step;
      EXPECT_EQ(got[i].nhat_WB, want[i].nhat_WB) << "step " << step;
    }
    if (!got.empty()) ++steps_with_points;
  }
  // The path must exercise both regimes: contacts, and AABBs apart inside the padding.
  EXPECT_GT(steps_with_points, 30);
  EXPECT_GT(steps_apart, 100);
  for (int w = 0; w < 2; ++w) {
    worlds[w]->removeCollisionObject(&b[w]);
    worlds[w]->removeCollisionObject(&a[w]);
  }
}

TEST(CompoundAabbCullTest, RejectsNoConfiguration) {
  EXPECT_THROW(internal::CompoundAabbCullCreateFunc(nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace bigrasp::physics
