#include "bigrasp/physics/object_model.h"

#include <gtest/gtest.h>

#include <BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include "bigrasp/physics/contact_query.h"
#include "bigrasp/physics/simulation_world.h"
#include "tessellated_ellipsoid.h"

namespace bigrasp::physics {
namespace {

const Eigen::Vector3d kRugby(0.14, 0.09, 0.09);  // 280 mm long, 180 mm across
constexpr double kRugbyMass = 2.13858 / 9.81;    // the paper's weight, kg

Eigen::Vector3d ToEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
btVector3 ToBt(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Eigen::Vector3d RandomUnit(std::mt19937* rng) {
  std::normal_distribution<double> g;
  return Eigen::Vector3d(g(*rng), g(*rng), g(*rng)).normalized();
}

using testing::TessellatedEllipsoid;

std::string BottlePath() {
  return std::string(BIGRASP_SOURCE_DIR) + "/assets/objects/detergent_bottle.obj";
}

TEST(ObjectModelTest, EllipsoidInertiaClosedFormAndTessellationCrossCheck) {
  const ObjectModel ball = ObjectModel::Ellipsoid(kRugby, kRugbyMass);
  EXPECT_EQ(ball.shape(), ObjectModel::Shape::kEllipsoid);
  EXPECT_EQ(ball.mass_kg(), kRugbyMass);
  EXPECT_EQ(ball.p_OCom(), Eigen::Vector3d::Zero());
  const double a = kRugby.x(), b = kRugby.y();
  // Solid ellipsoid: I_xx = m (b^2 + c^2) / 5, I_yy = I_zz = m (a^2 + c^2) / 5.
  EXPECT_DOUBLE_EQ(ball.I_Com_O()(0, 0), kRugbyMass * 2 * b * b / 5);
  EXPECT_DOUBLE_EQ(ball.I_Com_O()(1, 1), kRugbyMass * (a * a + b * b) / 5);
  EXPECT_DOUBLE_EQ(ball.I_Com_O()(2, 2), kRugbyMass * (a * a + b * b) / 5);
  EXPECT_EQ(ball.I_Com_O()(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(ball.volume_m3(), 4.0 / 3.0 * M_PI * a * b * b);
  // A sphere reduces to 2/5 m r^2.
  EXPECT_DOUBLE_EQ(SolidEllipsoidInertia(Eigen::Vector3d::Constant(0.1), 3.0)(1, 1),
                   0.4 * 3.0 * 0.01);

  // Independent cross-check: mass properties of inscribed tessellations. The
  // error is O(h^2) in the facet size, so doubling the resolution must cut it
  // by ~4 (asserted > 3), and at 128 x 256 it is < 2e-4 relative.
  double previous_error = 0.0;
  for (int n : {32, 64, 128}) {
    const MassProperties p = ComputeMassProperties(TessellatedEllipsoid(kRugby, n, 2 * n));
    const Eigen::Matrix3d I = p.InertiaAboutCom(kRugbyMass);
    const double error = (I - ball.I_Com_O()).norm() / ball.I_Com_O().norm();
    EXPECT_LT(p.p_OCom.norm(), 1e-12);
    if (previous_error > 0.0) {
      EXPECT_GT(previous_error / error, 3.0) << "n = " << n;
    }
    previous_error = error;
  }
  EXPECT_LT(previous_error, 2e-4);
}

TEST(ObjectModelTest, RejectsBadMassAndAxes) {
  EXPECT_THROW(ObjectModel::Ellipsoid(kRugby, 0.0), std::invalid_argument);
  EXPECT_THROW(ObjectModel::Ellipsoid(kRugby, -1.0), std::invalid_argument);
  EXPECT_THROW(ObjectModel::Ellipsoid(kRugby, std::nan("")), std::invalid_argument);
  EXPECT_THROW(ObjectModel::Ellipsoid(Eigen::Vector3d(0.1, 0.0, 0.1), 1.0), std::invalid_argument);
  EXPECT_THROW(ObjectModel::FromMesh(MakeBoxMesh(Eigen::Vector3d::Ones()), 0.0, "box"),
               std::invalid_argument);
  const std::string missing = ::testing::TempDir() + "missing_object.stl";
  try {
    ObjectModel::FromMeshFile(missing, 1.0);
    ADD_FAILURE() << "no MeshError";
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  try {
    ObjectModel::FromMeshFile(missing, -2.0);
    ADD_FAILURE() << "no invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mass_kg"), std::string::npos) << e.what();
  }
}

TEST(EllipsoidShapeTest, SupportIsExactAndMaximal) {
  const double m = ObjectModel::kBulletMarginM;
  const ObjectModel ball = ObjectModel::Ellipsoid(kRugby, kRugbyMass);
  const auto& shape = dynamic_cast<const EllipsoidShape&>(ball.bullet_shape());
  EXPECT_EQ(shape.getShapeType(), CUSTOM_CONVEX_SHAPE_TYPE);
  EXPECT_DOUBLE_EQ(shape.getMargin(), m);
  const Eigen::Vector3d core = shape.core_semi_axes_m();
  EXPECT_TRUE(core.isApprox(kRugby - Eigen::Vector3d::Constant(m), 1e-15));

  // Dense samples of the core surface.
  std::mt19937 rng(3);
  std::vector<Eigen::Vector3d> samples;
  for (int i = 0; i < 20000; ++i) samples.push_back(core.cwiseProduct(RandomUnit(&rng)));
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d d = RandomUnit(&rng) * (0.1 + trial);  // support ignores |d|
    const Eigen::Vector3d s = ToEigen(shape.localGetSupportingVertexWithoutMargin(ToBt(d)));
    // On the core surface to rounding (a handful of ulps of 1).
    EXPECT_NEAR(s.cwiseQuotient(core).squaredNorm(), 1.0, 1e-14);
    // Support value h(d) = |A d| (closed form), and no sample beats it.
    const double h = s.dot(d);
    EXPECT_NEAR(h, core.cwiseProduct(d).norm(), 1e-15 * d.norm());
    double best_sample = -1e300;
    for (const Eigen::Vector3d& x : samples) best_sample = std::max(best_sample, x.dot(d));
    EXPECT_LE(best_sample, h + 1e-15 * d.norm());
    // With the margin: + m d/|d|.
    const Eigen::Vector3d full = ToEigen(shape.localGetSupportingVertex(ToBt(d)));
    EXPECT_LT((full - (s + m * d.normalized())).norm(), 1e-16);
  }
  // Batched equals single.
  btVector3 dirs[2] = {btVector3(1, 0, 0), ToBt(Eigen::Vector3d(1, 2, 3).normalized())};
  btVector3 out[2];
  shape.batchedUnitVectorGetSupportingVertexWithoutMargin(dirs, out, 2);
  EXPECT_EQ(out[0], btVector3(core.x(), 0, 0));
  EXPECT_EQ(out[1], shape.localGetSupportingVertexWithoutMargin(dirs[1]));
}

TEST(EllipsoidShapeTest, MarginDeviationFromTheTrueEllipsoidIsBounded) {
  // Bullet's surface is core (+) ball(m). Its support |(A - m) d| + m >= |A d|
  // (triangle inequality): it contains the true ellipsoid, and the Hausdorff
  // distance is max_d of the difference, bounded by m (1 - cos phi_max) with
  // cos phi_max = 2 sqrt(r) / (1 + r), r = (a - m) / (c - m) (largest angle
  // between d and (A - m) d).
  const double m = ObjectModel::kBulletMarginM;
  const Eigen::Vector3d core = kRugby - Eigen::Vector3d::Constant(m);
  const double r = core.maxCoeff() / core.minCoeff();
  const double bound = m * (1.0 - 2.0 * std::sqrt(r) / (1.0 + r));
  std::mt19937 rng(5);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const Eigen::Vector3d d = RandomUnit(&rng);
    const double diff = core.cwiseProduct(d).norm() + m - kRugby.cwiseProduct(d).norm();
    EXPECT_GE(diff, -1e-16);
    worst = std::max(worst, diff);
  }
  EXPECT_LE(worst, bound + 1e-16);
  std::printf(
      "[ measured ] rugby Bullet surface deviation: %.3g um (bound %.3g um, margin %.3g mm)\n",
      worst * 1e6, bound * 1e6, m * 1e3);
  // Exact at the axis vertices.
  EXPECT_NEAR(core.x() + m, kRugby.x(), 1e-16);
}

TEST(EllipsoidShapeTest, AabbIsTightAndInertiaMatches) {
  const ObjectModel ball = ObjectModel::Ellipsoid(kRugby, kRugbyMass);
  const btCollisionShape& shape = ball.bullet_shape();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    const Eigen::Vector3d t(u(rng), u(rng), u(rng));
    btTransform X(btQuaternion(q.x(), q.y(), q.z(), q.w()), ToBt(t));
    btVector3 lo, hi;
    shape.getAabb(X, lo, hi);
    const auto& convex = static_cast<const btConvexShape&>(shape);
    for (int i = 0; i < 3; ++i) {
      // The extent along +-e_i equals the support value of the rotated shape.
      Eigen::Vector3d e = Eigen::Vector3d::Zero();
      e[i] = 1.0;
      const Eigen::Vector3d d_local = q.conjugate() * e;
      const double up = (q * ToEigen(convex.localGetSupportingVertex(ToBt(d_local))) + t)[i];
      const double down = (q * ToEigen(convex.localGetSupportingVertex(ToBt(-d_local))) + t)[i];
      EXPECT_NEAR(hi[i], up, 1e-15);
      EXPECT_NEAR(lo[i], down, 1e-15);
    }
  }
  btVector3 inertia;
  shape.calculateLocalInertia(kRugbyMass, inertia);
  EXPECT_TRUE(ToEigen(inertia).isApprox(ball.I_Com_O().diagonal(), 1e-15));
}

TEST(EllipsoidShapeTest, BulletGjkSeesTheExactEllipsoid) {
  // Bullet's own GJK between the ellipsoid and a sphere against the exact
  // distance (closest point by the root find in contact_query).
  const ObjectModel ball = ObjectModel::Ellipsoid(kRugby, kRugbyMass);
  const auto& ellipsoid = static_cast<const btConvexShape&>(ball.bullet_shape());
  const double radius = 0.012;
  btSphereShape sphere(radius);
  std::mt19937 rng(13);
  double worst = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d n = RandomUnit(&rng);
    const Eigen::Vector3d p = kRugby.cwiseProduct(n);  // a point outside after scaling
    const Eigen::Vector3d centre = p * 1.3;
    const Eigen::Vector3d closest = ClosestPointOnEllipsoid(kRugby, centre);
    const double exact = (centre - closest).norm() - radius;
    ASSERT_GT(exact, 0.001);
    btVoronoiSimplexSolver simplex;
    btGjkEpaPenetrationDepthSolver epa;
    btGjkPairDetector gjk(&ellipsoid, &sphere, &simplex, &epa);
    btGjkPairDetector::ClosestPointInput input;
    input.m_transformA.setIdentity();
    input.m_transformB.setIdentity();
    input.m_transformB.setOrigin(ToBt(centre));
    btPointCollector result;
    gjk.getClosestPoints(input, result, nullptr);
    ASSERT_TRUE(result.m_hasResult);
    worst = std::max(worst, std::abs(result.m_distance - exact));
  }
  std::printf("[ measured ] Bullet GJK ellipsoid-sphere distance error: %.3g m\n", worst);
  // Bullet's GJK converges slowly on smooth supports (measured ~1.2e-4 m,
  // independent of the margin); what the validator needs is that Bullet and
  // the contact query agree within the contact tolerance, 0.5 mm.
  EXPECT_LT(worst, ContactQueryOptions().contact_tolerance_m);
}

// One collision pass in `sim` of a fingertip sphere centred at p_WC against `object`, the two
// added in the given order (the exact algorithm must not depend on it), both removed again.
// Bullet must report one manifold with one point; its point on the object, the object's
// outward normal there (n_B points from B to A) and the signed distance are returned.
struct TipContact {
  std::string failure;  // empty when Bullet gave exactly one point
  Eigen::Vector3d p_W_on_object = Eigen::Vector3d::Zero();
  Eigen::Vector3d nout_W = Eigen::Vector3d::Zero();
  double distance = 0.0;
};

TipContact CollideTip(SimulationWorld& sim, btRigidBody& object, btSphereShape& sphere,
                      const Eigen::Vector3d& p_WC, bool object_first) {
  btCollisionObject tip;
  tip.setCollisionShape(&sphere);
  btTransform X_WTip;
  X_WTip.setIdentity();
  X_WTip.setOrigin(ToBt(p_WC));
  tip.setWorldTransform(X_WTip);
  if (object_first) {
    sim.world().addRigidBody(&object);
    sim.world().addCollisionObject(&tip);
  } else {
    sim.world().addCollisionObject(&tip);
    sim.world().addRigidBody(&object);
  }
  sim.world().performDiscreteCollisionDetection();
  TipContact out;
  btDispatcher* dispatcher = sim.world().getDispatcher();
  if (dispatcher->getNumManifolds() != 1) {
    out.failure = std::to_string(dispatcher->getNumManifolds()) + " manifolds, expected 1";
  } else if (dispatcher->getManifoldByIndexInternal(0)->getNumContacts() != 1) {
    out.failure = std::to_string(dispatcher->getManifoldByIndexInternal(0)->getNumContacts()) +
                  " contact points, expected 1";
  } else {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(0);
    const btManifoldPoint& pt = manifold->getContactPoint(0);
    const bool object_is_a = manifold->getBody0() == &object;
    out.p_W_on_object = ToEigen(object_is_a ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
    out.nout_W = (object_is_a ? -1.0 : 1.0) * ToEigen(pt.m_normalWorldOnB);
    out.distance = pt.getDistance();
  }
  sim.world().removeCollisionObject(&tip);
  sim.world().removeRigidBody(&object);
  return out;
}

TEST(EllipsoidShapeTest, SimulationWorldContactIsTheExactClosestPoint) {
  // SimulationWorld dispatches sphere-vs-EllipsoidShape to SphereEllipsoidCreateFunc: its
  // manifold point must be the exact closest point, not GJK's (above: ~1e-4 m off). Seeded
  // random poses and gaps in [-0.5, 0.2] mm (inside Bullet's 0.24 mm breaking threshold for a
  // 12 mm sphere); both insertion orders, so that the sphere is body A in some pairs and body B
  // in others. Tolerance 1e-12 m / 1e-12: the root find is accurate to a few ulps of the
  // semi-axes (~1e-17 m) and the pose algebra adds ~10 ulps of 0.2 m (~3e-16 m); 1e-12 is far
  // below the 1e-4 m it replaces.
  const ObjectModel ball = ObjectModel::Ellipsoid(kRugby, kRugbyMass);
  const double radius = 0.012;
  btSphereShape sphere(radius);
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> gap_m(-0.5e-3, 0.2e-3);
  double worst_point = 0.0, worst_normal = 0.0, worst_distance = 0.0;
  int checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    SimulationWorld sim;
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    X_WO.linear() = Eigen::AngleAxisd(0.7 * trial, RandomUnit(&rng)).toRotationMatrix();
    X_WO.translation() = Eigen::Vector3d(0.01, -0.02, 0.03);
    std::unique_ptr<btRigidBody> object = ball.MakeRigidBody(X_WO, 1.0);
    // Exact closest point and normal for a sphere centre `gap` outside the surface along the
    // outward normal at a random surface point.
    const Eigen::Vector3d p_OS = ClosestPointOnEllipsoid(kRugby, 0.2 * RandomUnit(&rng));
    const Eigen::Vector3d nout_O = EllipsoidOutwardNormal(kRugby, p_OS);
    const double gap = gap_m(rng);
    const Eigen::Vector3d p_WC = X_WO * (p_OS + (radius + gap) * nout_O);
    const TipContact c = CollideTip(sim, *object, sphere, p_WC, trial % 2 == 0);
    ASSERT_TRUE(c.failure.empty()) << c.failure << " (trial " << trial << ")";
    worst_point = std::max(worst_point, (c.p_W_on_object - X_WO * p_OS).norm());
    worst_normal = std::max(worst_normal, (c.nout_W - X_WO.linear() * nout_O).norm());
    worst_distance = std::max(worst_distance, std::abs(c.distance - gap));
    ++checked;
  }
  std::printf(
      "[ measured ] exact sphere-ellipsoid contact: point %.3g m, normal %.3g, "
      "distance %.3g m over %d poses\n",
      worst_point, worst_normal, worst_distance, checked);
  EXPECT_LT(worst_point, 1e-12);
  EXPECT_LT(worst_normal, 1e-12);
  EXPECT_LT(worst_distance, 1e-12);
}

TEST(EllipsoidShapeTest, RestsOnAPlaneAtItsSemiAxis) {
  // A Bullet world: the ellipsoid dropped on the ground comes to rest with its
  // centre one semi-axis above the plane. Bullet leaves a resting penetration
  // of about the solver's slop; 1 mm bounds it (measured value printed).
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher(&config);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &config);
  world.setGravity(btVector3(0, 0, -9.81));
  btStaticPlaneShape plane_shape(btVector3(0, 0, 1), 0);
  btRigidBody ground(btRigidBody::btRigidBodyConstructionInfo(0.0, nullptr, &plane_shape));
  world.addRigidBody(&ground);
  const ObjectModel ball = ObjectModel::Ellipsoid(kRugby, kRugbyMass);
  for (const bool upright : {false, true}) {
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    if (upright)
      X_WO.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
    X_WO.translation() = Eigen::Vector3d(0, 0, (upright ? kRugby.x() : kRugby.z()) + 0.002);
    std::unique_ptr<btRigidBody> body = ball.MakeRigidBody(X_WO, 0.5);
    world.addRigidBody(body.get());
    // Upright is unstable; hold it by locking rotation for this check.
    body->setAngularFactor(0.0);
    for (int i = 0; i < 600; ++i) world.stepSimulation(1.0 / 240, 0);
    const double z = body->getWorldTransform().getOrigin().z();
    const double expected = upright ? kRugby.x() : kRugby.z();
    std::printf("[ measured ] resting height error (%s): %.3g m\n", upright ? "upright" : "lying",
                z - expected);
    EXPECT_NEAR(z, expected, 1e-3);
    world.removeRigidBody(body.get());
  }
  world.removeRigidBody(&ground);
}

TEST(ObjectModelTest, MeshObjectFramesAndInertia) {
  // A box rotated and translated in its file frame O: CoM = translation,
  // inertia = R diag R', and the body frame B diagonalises it.
  const Eigen::Vector3d h(0.045, 0.075, 0.125);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(0.01, -0.02, 0.13);
  TriangleMesh box = MakeBoxMesh(h);
  for (Eigen::Vector3d& v : box.vertices) v = R * v + t;
  const double mass = 2.923 / 9.81;
  const ObjectModel model = ObjectModel::FromMesh(box, mass, "box");
  EXPECT_EQ(model.shape(), ObjectModel::Shape::kMesh);
  EXPECT_LT((model.p_OCom() - t).norm(), 1e-15);
  const Eigen::Vector3d sq = (2 * h).cwiseProduct(2 * h);
  const Eigen::Vector3d moments =
      mass / 12.0 * Eigen::Vector3d(sq.y() + sq.z(), sq.x() + sq.z(), sq.x() + sq.y());
  const Eigen::Matrix3d I_expected = R * moments.asDiagonal() * R.transpose();
  // Sums of O(1e-3) terms with double rounding: 1e-12 relative.
  EXPECT_LT((model.I_Com_O() - I_expected).norm(), 1e-12 * I_expected.norm());
  const Eigen::Matrix3d R_OB = model.X_OB().linear();
  EXPECT_NEAR(R_OB.determinant(), 1.0, 1e-14);
  const Eigen::Matrix3d I_B = R_OB.transpose() * model.I_Com_O() * R_OB;
  EXPECT_LT((I_B - Eigen::Matrix3d(model.principal_moments().asDiagonal())).norm(),
            1e-12 * I_expected.norm());
  std::vector<double> got(model.principal_moments().data(), model.principal_moments().data() + 3);
  std::vector<double> want(moments.data(), moments.data() + 3);
  std::sort(got.begin(), got.end());
  std::sort(want.begin(), want.end());
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], want[i], 1e-12 * want[2]);
  EXPECT_TRUE(model.X_OB().translation().isApprox(t, 1e-14));

  // Pose conversions round-trip; the body sits at the CoM.
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WO.translation() = Eigen::Vector3d(0.3, 0.1, 0.5);
  const Eigen::Isometry3d X_WB = model.BodyPoseFromObjectPose(X_WO);
  EXPECT_LT((X_WB.translation() - X_WO * t).norm(), 1e-15);
  EXPECT_LT((model.ObjectPoseFromBodyPose(X_WB).matrix() - X_WO.matrix()).norm(), 1e-14);
  std::unique_ptr<btRigidBody> body = model.MakeRigidBody(X_WO, 0.6);
  EXPECT_NEAR(body->getInvMass(), 1.0 / mass, 1e-12);
  EXPECT_TRUE(ToEigen(body->getLocalInertia()).isApprox(model.principal_moments(), 1e-15));
  EXPECT_LT((ToEigen(body->getWorldTransform().getOrigin()) - X_WB.translation()).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(body->getFriction(), 0.6);
  EXPECT_THROW(model.MakeRigidBody(X_WO, -0.1), std::invalid_argument);

  // Bullet hull = box shrunk by the margin, + margin: along each face normal
  // the support reaches the face. Bullet's hull computer works on a grid of
  // extent / 10216 per axis (extent of the rotated box's bounding box): the
  // vertices and the face shift are each off by < one cell per axis, so the
  // reach is off by at most 2 cell diagonals.
  Eigen::Vector3d lo = box.vertices[0], hi = lo;
  for (const Eigen::Vector3d& v : box.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double reach_bound = 2.0 * (hi - lo).norm() / 10216.0;
  const auto& hull_shape = static_cast<const btConvexShape&>(model.bullet_shape());
  EXPECT_DOUBLE_EQ(hull_shape.getMargin(), ObjectModel::kBulletMarginM);
  EXPECT_EQ(model.bullet_surface_offset_m(), 0.0);
  double worst_reach = 0.0;
  for (int i = 0; i < 3; ++i) {
    for (double sign : {-1.0, 1.0}) {
      const Eigen::Vector3d n_O = sign * R.col(i);
      const Eigen::Vector3d n_B = R_OB.transpose() * n_O;
      const Eigen::Vector3d s_B = ToEigen(hull_shape.localGetSupportingVertex(ToBt(n_B)));
      const double reach = n_B.dot(s_B) + n_O.dot(t - model.p_OCom());
      EXPECT_NEAR(reach, h[i], reach_bound) << "face " << i << " sign " << sign;
      worst_reach = std::max(worst_reach, std::abs(reach - h[i]));
    }
  }
  std::printf("[ measured ] Bullet hull face reach error %.3g m (grid bound %.3g m)\n", worst_reach,
              reach_bound);
  EXPECT_EQ(model.hull().num_vertices(), 8);
  EXPECT_THROW(model.semi_axes_m(), std::logic_error);
}

// The real bottle from the assets engineer (skipped until it is checked in).
TEST(ObjectModelTest, SimulationWorldMeshContactIsTheContactQueryAnswer) {
  // SimulationWorld dispatches sphere-vs-MeshHullShape to SphereMeshCreateFunc: the manifold
  // point and normal must be what the grasp planner's ContactQuery gives for the same sphere
  // (an independent call on an independently built query), not GJK on the hull. Seeded
  // random surface points of the bottle, gaps in [-0.5, 0.2] mm, both insertion orders.
  // Tolerance 1e-12 m / 1e-12: the same projection on the same mesh; only the pose algebra
  // (a few ulps of 0.25 m, ~1e-16 m) differs.
  const std::string path = BottlePath();
  ASSERT_TRUE(std::ifstream(path).good()) << path << " is missing";
  const ObjectModel bottle = ObjectModel::FromMeshFile(path, 2.923 / 9.81);
  const ContactQuery query(bottle);
  ASSERT_NE(dynamic_cast<const MeshHullShape*>(&bottle.bullet_shape()), nullptr);
  const double radius = 0.012;
  btSphereShape sphere(radius);
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> gap_m(-0.5e-3, 0.2e-3);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  double worst_point = 0.0, worst_normal = 0.0, worst_distance = 0.0;
  for (int trial = 0; trial < 30; ++trial) {
    SimulationWorld sim;
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    X_WO.linear() = Eigen::AngleAxisd(0.5 * trial, RandomUnit(&rng)).toRotationMatrix();
    X_WO.translation() = Eigen::Vector3d(-0.02, 0.01, 0.05);
    std::unique_ptr<btRigidBody> object = bottle.MakeRigidBody(X_WO, 1.0);
    // A body-side surface point (elevation within +-30 deg of the CoM: the barrel), the sphere
    // centre off it along the planner's outward normal.
    const Eigen::Vector3d p_OS = query.SurfacePoint(angle(rng), angle(rng) / 6.0);
    const SurfaceProjection at = query.ProjectToSurface(p_OS);
    const Eigen::Vector3d p_WCentre = X_WO * (p_OS + (radius + gap_m(rng)) * at.nhat_O_out);
    const SphereContact expected = query.Query(X_WO, p_WCentre, radius);
    const TipContact c = CollideTip(sim, *object, sphere, p_WCentre, trial % 2 == 0);
    ASSERT_TRUE(c.failure.empty()) << c.failure << " (trial " << trial << ")";
    // The planner's nhat_W is the inward normal.
    worst_point = std::max(worst_point, (c.p_W_on_object - expected.p_WC).norm());
    worst_normal = std::max(worst_normal, (-c.nout_W - expected.nhat_W).norm());
    worst_distance = std::max(worst_distance, std::abs(c.distance - expected.signed_distance_m));
  }
  std::printf(
      "[ measured ] exact sphere-mesh contact vs ContactQuery: point %.3g m, normal %.3g, "
      "distance %.3g m\n",
      worst_point, worst_normal, worst_distance);
  EXPECT_LT(worst_point, 1e-12);
  EXPECT_LT(worst_normal, 1e-12);
  EXPECT_LT(worst_distance, 1e-12);
}

// GJK distance (m) between two convex shapes with their margins (btPointCollector's distance).
double GjkDistance(const btConvexShape& a, const btTransform& X_WA, const btConvexShape& b,
                   const btTransform& X_WB) {
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  btGjkPairDetector gjk(&a, &b, &simplex, &epa);
  btGjkPairDetector::ClosestPointInput input;
  input.m_transformA = X_WA;
  input.m_transformB = X_WB;
  btPointCollector result;
  gjk.getClosestPoints(input, result, nullptr);
  return result.m_hasResult ? result.m_distance : -1.0;
}

TEST(MeshHullShapeTest, DistanceBoundsNeverExceedTheTrueDistance) {
  // The narrow-phase skips (ConvexMeshHullCreateFunc, SphereMeshCreateFunc) are exact only if
  // MeshHullShape's bounds are lower bounds. Seeded random hand-link-sized boxes and cylinders
  // (with the URDF loader's kind of margin) around the bottle, 0-40 mm from its hull at random
  // orientations, against Bullet's GJK distance with margins; sphere centres against the exact
  // mesh distance of ContactQuery. GJK's distance is that of a point of the Minkowski
  // difference, never below the true distance beyond rounding (~1e-15 m here): a bound above
  // it by more than 1e-9 m would be a bug, not rounding.
  const std::string path = BottlePath();
  ASSERT_TRUE(std::ifstream(path).good()) << path << " is missing";
  const ObjectModel bottle = ObjectModel::FromMeshFile(path, 2.923 / 9.81);
  const auto* hull = dynamic_cast<const MeshHullShape*>(&bottle.bullet_shape());
  ASSERT_NE(hull, nullptr);
  const ContactQuery query(bottle);
  btBoxShape box(btVector3(0.010, 0.008, 0.020));
  box.setMargin(0.5e-3);
  btCylinderShapeZ cylinder(btVector3(0.009, 0.009, 0.020));
  cylinder.setMargin(0.5e-3);
  const btConvexShape* others[2] = {&box, &cylinder};
  std::mt19937 rng(57);
  std::uniform_real_distribution<double> gap_m(0.0, 0.04);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  btTransform X_WB;
  X_WB.setIdentity();  // the hull in its own frame B
  double worst_excess = -1.0, worst_far_gap = 0.0, worst_sphere_excess = -1.0;
  int far = 0, far_skipped = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const btConvexShape& other = *others[trial % 2];
    // Start on the surface along a random direction from the CoM (B's origin), move out.
    const Eigen::Vector3d p_OS = query.SurfacePoint(angle(rng), angle(rng) / 2.0);
    const Eigen::Vector3d nout_O = query.ProjectToSurface(p_OS).nhat_O_out;
    const Eigen::Vector3d p_B = bottle.X_OB().inverse() * (p_OS + (0.02 + gap_m(rng)) * nout_O);
    btTransform X_BC;
    X_BC.setIdentity();
    X_BC.setOrigin(ToBt(p_B));
    const Eigen::Quaterniond q(Eigen::AngleAxisd(angle(rng), RandomUnit(&rng)));
    X_BC.setRotation(btQuaternion(q.x(), q.y(), q.z(), q.w()));
    const double gjk = GjkDistance(*hull, X_WB, other, X_BC);
    const double bound = hull->SeparationLowerBound(other, X_BC);
    if (gjk > 0.0) {
      worst_excess = std::max(worst_excess, bound - gjk);
      if (gjk > 0.005) {
        ++far;
        if (bound > 0.0) ++far_skipped;
        worst_far_gap = std::max(worst_far_gap, gjk - bound);
      }
    } else {
      EXPECT_LE(bound, 1e-9) << "touching pair with a positive bound (trial " << trial << ")";
    }
    // A sphere centre at the same place: distance to the MESH surface.
    const double exact = query.ProjectToSurface(bottle.X_OB() * p_B).signed_distance_m;
    if (exact > 0.0) {
      worst_sphere_excess =
          std::max(worst_sphere_excess, hull->MeshDistanceLowerBound(ToBt(p_B)) - exact);
    }
  }
  std::printf(
      "[ measured ] hull bound - GJK distance: max %.3g m; pairs > 5 mm apart: %d, of which %d "
      "provably separated, largest shortfall %.3g m; sphere bound - mesh distance: max %.3g m\n",
      worst_excess, far, far_skipped, worst_far_gap, worst_sphere_excess);
  EXPECT_LE(worst_excess, 1e-9);
  EXPECT_LE(worst_sphere_excess, 1e-9);
  // The bounds must also be useful: every pair more than 5 mm apart is proven separated.
  EXPECT_GT(far, 50);
  EXPECT_EQ(far_skipped, far);
}

TEST(MeshHullShapeTest, EdgeWalkSupportIsTheFullScan) {
  // The support function walks the hull's edges uphill; on a convex polytope it must stop at the
  // vertex of the largest dot product, the one btConvexHullShape's scan of every point returns
  // (its first maximum). Seeded directions: uniform on the sphere, and within 1e-6 or less of
  // the z and x axes and of the x-y plane, where faces of the bottle's prism-like hull are
  // almost orthogonal to the direction and the maxima nearly tie.
  const std::string path = BottlePath();
  ASSERT_TRUE(std::ifstream(path).good()) << path << " is missing";
  const ObjectModel bottle = ObjectModel::FromMeshFile(path, 2.923 / 9.81);
  const auto* hull = dynamic_cast<const MeshHullShape*>(&bottle.bullet_shape());
  ASSERT_NE(hull, nullptr);
  ASSERT_GT(hull->getNumPoints(), 1000);
  // Bullet's narrow phase calls the virtual function for this shape type only.
  EXPECT_EQ(hull->getShapeType(), CUSTOM_POLYHEDRAL_SHAPE_TYPE);
  const btVector3* points = hull->getUnscaledPoints();
  auto scan = [&](const btVector3& d, double* best) {
    int arg = 0;
    *best = -1e300;
    for (int i = 0; i < hull->getNumPoints(); ++i) {
      if (points[i].dot(d) > *best) {
        *best = points[i].dot(d);
        arg = i;
      }
    }
    return arg;
  };
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  int same_point = 0, tied = 0;
  constexpr int kTrials = 20000;
  for (int trial = 0; trial < kTrials; ++trial) {
    btVector3 d(gauss(rng), gauss(rng), gauss(rng));
    if (trial % 4 == 1) d = btVector3(1e-9 * gauss(rng), 1e-9 * gauss(rng), 1.0 + gauss(rng));
    if (trial % 4 == 2) d = btVector3(1.0, 1e-6 * gauss(rng), 1e-6 * gauss(rng));
    if (trial % 4 == 3) d = btVector3(gauss(rng), gauss(rng), 1e-12 * gauss(rng));
    double best = 0.0;
    const int arg = scan(d, &best);
    const btVector3 walk = hull->localGetSupportingVertexWithoutMargin(d);
    // The walk's vertex must be a maximum: its dot product equals the scan's exactly.
    ASSERT_EQ(walk.dot(d), best) << "trial " << trial;
    if (walk == points[arg]) {
      ++same_point;
    } else {
      ++tied;
    }
    // With the margin, Bullet's rule: the core point plus the margin along the unit direction.
    const btVector3 with_margin = hull->localGetSupportingVertex(d);
    EXPECT_EQ(with_margin, walk + hull->getMargin() * d.normalized());
  }
  std::printf(
      "[ measured ] %d directions: same point as the scan %d, another point of the same "
      "maximum %d\n",
      kTrials, same_point, tied);
  // Ties aside, the same point.
  EXPECT_GT(same_point, kTrials * 9 / 10);
}

TEST(ObjectModelTest, DetergentBottleLoadsWithPlausibleMassProperties) {
  const std::string path = BottlePath();
  ASSERT_TRUE(std::ifstream(path).good()) << path << " is missing";
  const ObjectModel bottle = ObjectModel::FromMeshFile(path, 2.923 / 9.81);
  const TriangleMesh& mesh = bottle.mesh();
  CheckClosedManifold(mesh, path);
  Eigen::Vector3d lo = mesh.vertices[0], hi = lo;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Eigen::Vector3d size = hi - lo;
  std::printf(
      "[ measured ] bottle: %d vertices, %d triangles, size %.1f x %.1f x %.1f mm, volume %.4g "
      "m^3, "
      "hull %d vertices, CoM (%.1f, %.1f, %.1f) mm\n",
      mesh.num_vertices(), mesh.num_triangles(), size.x() * 1e3, size.y() * 1e3, size.z() * 1e3,
      bottle.volume_m3(), bottle.hull().num_vertices(), bottle.p_OCom().x() * 1e3,
      bottle.p_OCom().y() * 1e3, bottle.p_OCom().z() * 1e3);
  // About 90 x 150 x 250 mm, so a volume between a third and all of
  // its bounding box, and the CoM inside the box.
  EXPECT_GT(size.maxCoeff(), 0.2);
  EXPECT_LT(size.maxCoeff(), 0.3);
  EXPECT_GT(bottle.volume_m3(), size.prod() / 3.0);
  EXPECT_LT(bottle.volume_m3(), size.prod());
  EXPECT_TRUE((bottle.p_OCom().array() > lo.array()).all() &&
              (bottle.p_OCom().array() < hi.array()).all());
  EXPECT_GE(bottle.hull().num_vertices(), 8);
  EXPECT_LE(bottle.hull().num_vertices(), mesh.num_vertices());
  // The hull encloses the mesh: at least its volume.
  EXPECT_GE(ComputeMassProperties(bottle.hull()).volume_m3, bottle.volume_m3() * (1 - 1e-9));
  EXPECT_TRUE((bottle.principal_moments().array() > 0).all());
}

}  // namespace
}  // namespace bigrasp::physics
