#include "bigrasp/physics/contact_query.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "tessellated_ellipsoid.h"

namespace bigrasp::physics {
namespace {

const Eigen::Vector3d kRugby(0.14, 0.09, 0.09);
constexpr double kTipRadius = 0.012;  // Allegro-sized fingertip sphere (m)

Eigen::Vector3d RandomUnit(std::mt19937* rng) {
  std::normal_distribution<double> g;
  return Eigen::Vector3d(g(*rng), g(*rng), g(*rng)).normalized();
}

Eigen::Isometry3d RandomPose(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() =
      Eigen::Quaterniond(u(*rng), u(*rng), u(*rng), u(*rng)).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(u(*rng), u(*rng), u(*rng));
  return X;
}

// Error budget of the exact ellipsoid path: the root find ends at adjacent
// doubles, so the closest point carries a few ulps of 0.14 m (~1e-16 m) and the
// normal a few ulps of 1; a world pose adds ~1e-16 relative. 1e-12 (m, and
// rad for normals) leaves four orders of headroom yet catches any real error
// (a wrong root or a wrong normal formula is off by > 1e-6).
constexpr double kExactTol = 1e-12;

TEST(EllipsoidGeometryTest, ClosestPointAlongTheNormalLine) {
  // A point at P + t n (n the analytic normal at surface point P) has P as its
  // closest surface point for every t > -rho_min, rho_min = c^2 / a = 57.9 mm
  // the smallest radius of curvature; t in [-20, 50] mm.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), t_dist(-0.02, 0.05);
  double worst = 0.0;
  for (const Eigen::Vector3d& axes :
       {kRugby, Eigen::Vector3d(0.05, 0.12, 0.08), Eigen::Vector3d(0.1, 0.1, 0.1)}) {
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d P = EllipsoidSurfacePoint(axes, angle(rng), 0.5 * angle(rng));
      const Eigen::Vector3d n = EllipsoidOutwardNormal(axes, P);
      const double rho_min = axes.minCoeff() * axes.minCoeff() / axes.maxCoeff();
      const double t = std::max(t_dist(rng), -0.5 * rho_min);
      const Eigen::Vector3d x = ClosestPointOnEllipsoid(axes, P + t * n);
      worst = std::max(worst, (x - P).norm());
      EXPECT_NEAR(x.cwiseQuotient(axes).squaredNorm(), 1.0, 1e-14);
    }
  }
  std::printf("[ measured ] closest point on ellipsoid, max error: %.3g m\n", worst);
  EXPECT_LT(worst, kExactTol);
  // Degenerate inputs: on an axis, at the centre.
  EXPECT_TRUE(ClosestPointOnEllipsoid(kRugby, Eigen::Vector3d(0.5, 0, 0))
                  .isApprox(Eigen::Vector3d(0.14, 0, 0)));
  EXPECT_TRUE(ClosestPointOnEllipsoid(kRugby, Eigen::Vector3d(0, 0, -0.3))
                  .isApprox(Eigen::Vector3d(0, 0, -0.09)));
  EXPECT_NEAR(ClosestPointOnEllipsoid(kRugby, Eigen::Vector3d::Zero()).norm(), 0.09, 1e-15);
}

TEST(ContactQueryTest, EllipsoidNormalMatchesTheAnalyticGradient) {
  const ObjectModel ball = ObjectModel::Ellipsoid(kRugby, 0.218);
  const ContactQuery query(ball);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), gap(-0.008, 0.03);
  double worst_normal = 0.0, worst_distance = 0.0, worst_point = 0.0;
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Isometry3d X_WO = RandomPose(&rng);
    const Eigen::Vector3d P_O = EllipsoidSurfacePoint(kRugby, angle(rng), 0.5 * angle(rng));
    // Analytic gradient of x' A^-2 x at P, outward.
    const Eigen::Vector3d grad_O = 2.0 * P_O.cwiseQuotient(kRugby.cwiseProduct(kRugby));
    const Eigen::Vector3d n_O = grad_O.normalized();
    const double d = gap(rng);  // signed sphere-surface distance, > -radius
    const Eigen::Vector3d centre_W = X_WO * (P_O + (kTipRadius + d) * n_O);
    const SphereContact c = query.Query(X_WO, centre_W, kTipRadius);
    const Eigen::Vector3d nhat_expected_W = -(X_WO.linear() * n_O);
    worst_normal = std::max(worst_normal, (c.nhat_W - nhat_expected_W).norm());
    worst_distance = std::max(worst_distance, std::abs(c.signed_distance_m - d));
    worst_point = std::max(worst_point, (c.p_WC - X_WO * P_O).norm());
    EXPECT_NEAR(c.nhat_W.norm(), 1.0, 1e-15);
    EXPECT_LT((c.p_WS_nearest - (centre_W + kTipRadius * c.nhat_W)).norm(), 1e-16 + 1e-15);
    EXPECT_EQ(c.in_contact, d <= ContactQueryOptions().contact_tolerance_m);
  }
  std::printf(
      "[ measured ] ellipsoid exact path over 5000 random cases: normal error %.3g, distance error "
      "%.3g m, "
      "contact point error %.3g m\n",
      worst_normal, worst_distance, worst_point);
  EXPECT_LT(worst_normal, kExactTol);
  EXPECT_LT(worst_distance, kExactTol);
  EXPECT_LT(worst_point, kExactTol);
}

TEST(ContactQueryTest, EllipsoidVertexAndSideDistancesAndPenetrationSign) {
  const ObjectModel ball = ObjectModel::Ellipsoid(kRugby, 0.218);
  const ContactQuery query(ball);
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  X_WO.translation() = Eigen::Vector3d(0.2, -0.1, 0.3);
  const double r = kTipRadius;
  struct Case {
    Eigen::Vector3d dir_O;  // axis direction
    double semi_axis;
  };
  for (const Case& k : {Case{Eigen::Vector3d::UnitX(), 0.14}, Case{-Eigen::Vector3d::UnitY(), 0.09},
                        Case{Eigen::Vector3d::UnitZ(), 0.09}}) {
    for (const double d : {0.05, 0.004, 0.0, -0.003, -0.011, -0.03}) {
      // Centre inside the ball (d < -r) still projects to the vertex while
      // |centre depth| < rho at the vertex (b^2/a = 57.9 mm at the tip).
      const Eigen::Vector3d centre_W = X_WO * ((k.semi_axis + r + d) * k.dir_O);
      const SphereContact c = query.Query(X_WO, centre_W, r);
      EXPECT_NEAR(c.signed_distance_m, d, kExactTol) << k.dir_O.transpose() << " d " << d;
      EXPECT_LT((c.nhat_W + X_WO.linear() * k.dir_O).norm(), kExactTol);
      EXPECT_LT((c.p_WC - X_WO * (k.semi_axis * k.dir_O)).norm(), kExactTol);
      EXPECT_EQ(c.in_contact, d <= 0.5e-3);
    }
  }
  // Tolerance semantics: 0.4 mm counts, 0.6 mm does not; a custom tolerance.
  const Eigen::Vector3d tip_W = X_WO * Eigen::Vector3d(0.14, 0, 0);
  const Eigen::Vector3d out_W = X_WO.linear() * Eigen::Vector3d::UnitX();
  EXPECT_TRUE(query.Query(X_WO, tip_W + (r + 0.4e-3) * out_W, r).in_contact);
  EXPECT_FALSE(query.Query(X_WO, tip_W + (r + 0.6e-3) * out_W, r).in_contact);
  ContactQueryOptions loose;
  loose.contact_tolerance_m = 1e-3;
  EXPECT_TRUE(query.Query(X_WO, tip_W + (r + 0.6e-3) * out_W, r, loose).in_contact);
}

TEST(ContactQueryTest, FclShapesCrossCheckAndConventions) {
  // FCL 0.7's own answer (its GJK/EPA, GST_INDEP) against the exact path:
  // this checks that DistanceResult::nearest_points are in the
  // world frame and that the collide normal points from o1 (object) to o2
  // (sphere), which ContactQuery flips to the inward normal.
  const ObjectModel ball = ObjectModel::Ellipsoid(kRugby, 0.218);
  const ContactQuery query(ball);
  ContactQueryOptions fcl_options;
  fcl_options.method = ContactQueryOptions::Method::kFclShapes;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  double worst_distance_out = 0.0, worst_normal_out = 0.0, worst_depth = 0.0, worst_normal_in = 0.0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Isometry3d X_WO = RandomPose(&rng);
    const Eigen::Vector3d P_O = EllipsoidSurfacePoint(kRugby, angle(rng), 0.5 * angle(rng));
    const Eigen::Vector3d n_O = EllipsoidOutwardNormal(kRugby, P_O);
    for (const double d : {0.01, -0.002}) {
      const Eigen::Vector3d centre_W = X_WO * (P_O + (kTipRadius + d) * n_O);
      const SphereContact exact = query.Query(X_WO, centre_W, kTipRadius);
      const SphereContact fcl = query.Query(X_WO, centre_W, kTipRadius, fcl_options);
      // The sign of the FCL normal is the convention under test: it must not
      // be flipped (a flip gives an error of 2).
      const double normal_error = (fcl.nhat_W - exact.nhat_W).norm();
      if (d > 0) {
        worst_distance_out =
            std::max(worst_distance_out, std::abs(fcl.signed_distance_m - exact.signed_distance_m));
        worst_normal_out = std::max(worst_normal_out, normal_error);
      } else {
        worst_depth =
            std::max(worst_depth, std::abs(fcl.signed_distance_m - exact.signed_distance_m));
        worst_normal_in = std::max(worst_normal_in, normal_error);
      }
    }
  }
  std::printf(
      "[ measured ] FCL (GST_INDEP) vs exact, ellipsoid: distance %.3g m, normal %.3g (separated); "
      "depth %.3g m, normal %.3g (penetrating)\n",
      worst_distance_out, worst_normal_out, worst_depth, worst_normal_in);
  // What this test checks is FCL's conventions: a flipped normal or a
  // local-frame nearest point would give errors of order 1 (normals) or 0.1 m
  // (distances). FCL's accuracy on the curved ellipsoid is its GJK's, not
  // exact (values printed above), which is why kExact is the default; the
  // bound on distances is the contact tolerance, the agreement the validator
  // needs; separated normals must agree to 0.1 (6 deg).
  EXPECT_LT(worst_distance_out, ContactQueryOptions().contact_tolerance_m);
  EXPECT_LT(worst_depth, ContactQueryOptions().contact_tolerance_m);
  EXPECT_LT(worst_normal_out, 0.1);
  // libccd's EPA approximates the curved surface by a polytope (measured
  // ~0.38, 22 deg); 1.0 (60 deg) still tells the convention from a flip (2).
  EXPECT_LT(worst_normal_in, 1.0);
}

// Signed distance of p to the box [-h, h] (closed form).
double BoxSdf(const Eigen::Vector3d& h, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = p.cwiseAbs() - h;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

TEST(ContactQueryTest, BoxMeshMatchesTheClosedFormSignedDistance) {
  const Eigen::Vector3d h(0.045, 0.075, 0.125);
  const ObjectModel box = ObjectModel::FromMesh(MakeBoxMesh(h), 0.3, "box");
  const ContactQuery query(box);
  EXPECT_EQ(query.shape(), ObjectModel::Shape::kMesh);
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-1.6, 1.6);
  double worst = 0.0;
  int inside = 0, edge_or_corner = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d p = Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(h);
    const SurfaceProjection s = query.ProjectToSurface(p);
    const double expected = BoxSdf(h, p);
    worst = std::max(worst, std::abs(s.signed_distance_m - expected));
    inside += expected < 0;
    edge_or_corner += ((p.cwiseAbs() - h).array() > 0).count() >= 2;
    // S is on the surface and |p - S| = |sdf|.
    EXPECT_NEAR(std::abs(BoxSdf(h, s.p_OS)), 0.0, 1e-15);
    EXPECT_NEAR(s.nhat_O_out.norm(), 1.0, 1e-15);
    // Off the surface by > 0.1 mm, the direction p - S carries rounding of
    // ~1e-17 m / 1e-4 m = 1e-13; closer, the face normal is the better answer.
    if (expected > 1e-4) {
      EXPECT_LT((s.nhat_O_out - (p - s.p_OS).normalized()).norm(), 1e-12);
    }
  }
  std::printf(
      "[ measured ] box mesh signed distance vs closed form, 20000 points (%d inside, %d "
      "edge/corner "
      "regions): max error %.3g m\n",
      inside, edge_or_corner, worst);
  // Closest point on a triangle: ~10 flops on 0.1 m values, error ~1e-17 m.
  EXPECT_LT(worst, kExactTol);
  EXPECT_GT(inside, 1000);
  EXPECT_GT(edge_or_corner, 1000);
}

TEST(ContactQueryTest, BoxMeshFingertipContacts) {
  const Eigen::Vector3d h(0.045, 0.075, 0.125);
  const ObjectModel box = ObjectModel::FromMesh(MakeBoxMesh(h), 0.3, "box");
  const ContactQuery query(box);
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, -1, 2).normalized()).toRotationMatrix();
  X_WO.translation() = Eigen::Vector3d(0.4, 0.0, 0.2);
  const Eigen::Matrix3d R = X_WO.linear();
  const double r = kTipRadius;
  // On the +y face, off-centre: normal -y exactly (the face normal).
  for (const double d : {0.02, 0.0003, -0.004, -0.02}) {
    const Eigen::Vector3d centre_O(0.01, h.y() + r + d, -0.03);
    const SphereContact c = query.Query(X_WO, X_WO * centre_O, r);
    EXPECT_NEAR(c.signed_distance_m, d, kExactTol);
    EXPECT_LT((c.nhat_W - R * -Eigen::Vector3d::UnitY()).norm(), kExactTol);
    EXPECT_LT((c.p_WC - X_WO * Eigen::Vector3d(0.01, h.y(), -0.03)).norm(), kExactTol);
    EXPECT_EQ(c.in_contact, d <= 0.5e-3);
  }
  // Beyond the +x/+z edge: closest point on the edge, normal along the diagonal.
  const Eigen::Vector3d edge_O(h.x(), 0.02, h.z());
  const Eigen::Vector3d diag = Eigen::Vector3d(1, 0, 1).normalized();
  const SphereContact edge = query.Query(X_WO, X_WO * (edge_O + (r + 0.001) * diag), r);
  EXPECT_NEAR(edge.signed_distance_m, 0.001, kExactTol);
  EXPECT_LT((edge.nhat_W + R * diag).norm(), kExactTol);
  EXPECT_LT((edge.p_WC - X_WO * edge_O).norm(), kExactTol);
  // Beyond a corner.
  const Eigen::Vector3d corner_dir = h.normalized();
  const SphereContact corner = query.Query(X_WO, X_WO * (h + (r + 0.002) * corner_dir), r);
  EXPECT_NEAR(corner.signed_distance_m, 0.002, kExactTol);
  EXPECT_LT((corner.nhat_W + R * corner_dir).norm(), kExactTol);
  // A sphere wholly inside (centre 10 mm below the -z face): depth 10 mm + r.
  const SphereContact deep = query.Query(X_WO, X_WO * Eigen::Vector3d(0, 0, -h.z() + 0.01), 0.005);
  EXPECT_NEAR(deep.signed_distance_m, -0.015, kExactTol);
  EXPECT_LT((deep.nhat_W - R * Eigen::Vector3d::UnitZ()).norm(), kExactTol);

  // FCL's own sphere-vs-BVH distance agrees for a separated sphere (exact
  // sphere-triangle routine: 1e-12), and nearest points are world frame.
  ContactQueryOptions fcl_options;
  fcl_options.method = ContactQueryOptions::Method::kFclShapes;
  const Eigen::Vector3d centre_W = X_WO * (edge_O + (r + 0.003) * diag);
  const SphereContact fcl = query.Query(X_WO, centre_W, r, fcl_options);
  const SphereContact exact = query.Query(X_WO, centre_W, r);
  EXPECT_NEAR(fcl.signed_distance_m, exact.signed_distance_m, kExactTol);
  EXPECT_LT((fcl.p_WC - exact.p_WC).norm(), kExactTol);
  EXPECT_LT((fcl.nhat_W - exact.nhat_W).norm(), kExactTol);
}

TEST(ContactQueryTest, TessellatedEllipsoidMeshAgreesWithTheAnalyticEllipsoid) {
  // Cross-check of the two paths: a fine inscribed tessellation (vertices on
  // the surface). The ellipsoid's curvature is at most 1/rho_min (rho_min =
  // c^2/a = 57.9 mm), so by Blaschke's rolling theorem the surface over a
  // facet of circumradius R stays within the cap height rho - sqrt(rho^2 -
  // R^2) of its plane: that bounds the distance difference. Normals (facet,
  // edge or vertex directions vs the true normal) differ by at most the angle
  // 2 R / rho_min swept by the surface normal across a facet.
  const TriangleMesh m = testing::TessellatedEllipsoid(kRugby, 48, 96);
  const double rho_min = 0.09 * 0.09 / 0.14;
  const double R = testing::MaxCircumradius(m);
  const double distance_bound = rho_min - std::sqrt(rho_min * rho_min - R * R);
  const double normal_bound = 2.0 * R / rho_min;
  const ObjectModel mesh_model = ObjectModel::FromMesh(m, 0.218, "tessellated");
  // 4500 hull vertices: over kMaxShrunkHullVertices, so Bullet's hull is not
  // shrunk and sits one margin outside.
  EXPECT_GT(mesh_model.hull().num_vertices(), ObjectModel::kMaxShrunkHullVertices);
  EXPECT_EQ(mesh_model.bullet_surface_offset_m(), ObjectModel::kBulletMarginM);
  const ContactQuery mesh_query(mesh_model);
  const ContactQuery exact_query(ObjectModel::Ellipsoid(kRugby, 0.218));
  std::mt19937 rng(8);
  double worst_distance = 0.0, worst_normal = 0.0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Isometry3d X_WO = RandomPose(&rng);
    const Eigen::Vector3d p_W =
        X_WO * (kRugby.cwiseProduct(RandomUnit(&rng)) * (1.0 + 0.3 * (i % 3 - 1) * 0.1));
    const SphereContact a = mesh_query.Query(X_WO, p_W, kTipRadius);
    const SphereContact b = exact_query.Query(X_WO, p_W, kTipRadius);
    worst_distance = std::max(worst_distance, std::abs(a.signed_distance_m - b.signed_distance_m));
    worst_normal = std::max(worst_normal, (a.nhat_W - b.nhat_W).norm());
  }
  std::printf(
      "[ measured ] tessellated (48x96) vs analytic ellipsoid: distance %.3g m, normal %.3g\n",
      worst_distance, worst_normal);
  std::printf("[ measured ] bounds: distance %.3g m, normal %.3g (max circumradius %.3g m)\n",
              distance_bound, normal_bound, R);
  EXPECT_LT(worst_distance, distance_bound);
  EXPECT_LT(worst_normal, normal_bound);
}

TEST(ContactQueryTest, CachedMeshProjectionIsTheExactOne) {
  // ProjectToSurface with a MeshProjectionCache against FCL's tree search, for fingertip-like
  // points (a tip radius off the surface, inside too) that random-walk far enough (steps of up
  // to 0.3 mm) to leave the cache's 1 mm ball many times: the same signed distance and point,
  // to the rounding of a point-triangle distance (~1e-17 m; 1e-13 m allows ties between
  // triangles that share the closest point, whose rounding differs).
  const TriangleMesh m = testing::TessellatedEllipsoid(kRugby, 48, 96);
  const ContactQuery query(ObjectModel::FromMesh(m, 0.218, "tessellated"));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> step(-3e-4, 3e-4);
  double worst_distance = 0.0, worst_point = 0.0;
  int rebuilds = 0;
  for (int walk = 0; walk < 8; ++walk) {
    MeshProjectionCache cache;
    Eigen::Vector3d p_O =
        kRugby.cwiseProduct(RandomUnit(&rng)) * (1.0 + (walk % 2 == 0 ? 0.08 : -0.05));
    Eigen::Vector3d center = Eigen::Vector3d::Constant(1e9);
    for (int i = 0; i < 300; ++i) {
      p_O += Eigen::Vector3d(step(rng), step(rng), step(rng));
      const SurfaceProjection exact = query.ProjectToSurface(p_O);
      const SurfaceProjection cached = query.ProjectToSurface(p_O, &cache);
      ASSERT_TRUE(cache.valid);
      if (cache.p_O_center != center) ++rebuilds;
      center = cache.p_O_center;
      worst_distance =
          std::max(worst_distance, std::abs(exact.signed_distance_m - cached.signed_distance_m));
      worst_point = std::max(worst_point, (exact.p_OS - cached.p_OS).norm());
    }
  }
  std::printf("[ measured ] cached vs FCL projection: distance %.3g m, point %.3g m, %d rebuilds\n",
              worst_distance, worst_point, rebuilds);
  EXPECT_GT(rebuilds, 8 * 5);  // the walks left their balls: the rebuild path is exercised
  EXPECT_LT(worst_distance, 1e-13);
  EXPECT_LT(worst_point, 1e-13);
  // An ellipsoid ignores the cache.
  const ContactQuery ellipsoid(ObjectModel::Ellipsoid(kRugby, 0.218));
  MeshProjectionCache unused;
  const Eigen::Vector3d p = 1.1 * kRugby.cwiseProduct(Eigen::Vector3d(0.6, 0.0, 0.8));
  EXPECT_EQ(ellipsoid.ProjectToSurface(p, &unused).signed_distance_m,
            ellipsoid.ProjectToSurface(p).signed_distance_m);
  EXPECT_FALSE(unused.valid);
}

TEST(ContactQueryTest, SurfacePointsAndProjection) {
  const ContactQuery ball(ObjectModel::Ellipsoid(kRugby, 0.218));
  const Eigen::Vector3d p = ball.SurfacePoint(0.3, -0.4);
  EXPECT_NEAR(p.cwiseQuotient(kRugby).squaredNorm(), 1.0, 1e-15);
  EXPECT_NEAR(ball.SurfaceDistance(p), 0.0, kExactTol);
  EXPECT_NEAR(ball.SurfaceDistance(Eigen::Vector3d(0.2, 0, 0)), 0.06, kExactTol);
  EXPECT_NEAR(ball.SurfaceDistance(Eigen::Vector3d(0, 0, 0.05)), -0.04, kExactTol);
  const SurfaceProjection s = ball.ProjectToSurface(Eigen::Vector3d(0, 0.3, 0));
  EXPECT_TRUE(s.p_OS.isApprox(Eigen::Vector3d(0, 0.09, 0)));
  EXPECT_TRUE(s.nhat_O_out.isApprox(Eigen::Vector3d::UnitY()));

  // Mesh: the ray from the CoM leaves the box where t = min_i h_i / |u_i|.
  const Eigen::Vector3d h(0.045, 0.075, 0.125);
  TriangleMesh mesh = MakeBoxMesh(h);
  const Eigen::Vector3d shift(0.01, 0.02, 0.03);
  for (Eigen::Vector3d& v : mesh.vertices) v += shift;
  const ContactQuery box(ObjectModel::FromMesh(mesh, 0.3, "box"));
  std::mt19937 rng(10);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (int i = 0; i < 200; ++i) {
    const double az = angle(rng), el = 0.5 * angle(rng);
    const Eigen::Vector3d u(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const double t = h.cwiseQuotient(u.cwiseAbs()).minCoeff();
    EXPECT_LT((box.SurfacePoint(az, el) - (shift + t * u)).norm(), kExactTol);
  }
}

TEST(ContactQueryTest, BadInputThrows) {
  const ContactQuery ball(ObjectModel::Ellipsoid(kRugby, 0.218));
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  EXPECT_THROW(ball.Query(I, Eigen::Vector3d(1, 0, 0), 0.0), std::invalid_argument);
  EXPECT_THROW(ball.Query(I, Eigen::Vector3d(1, 0, 0), -0.01), std::invalid_argument);
  EXPECT_THROW(ball.Query(I, Eigen::Vector3d(NAN, 0, 0), 0.01), std::invalid_argument);
  ContactQueryOptions bad;
  bad.contact_tolerance_m = -1.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("contact_tolerance_m"), std::string::npos);
  EXPECT_THROW(ball.Query(I, Eigen::Vector3d(1, 0, 0), 0.01, bad), std::invalid_argument);
}

TEST(ContactQueryTest, DetergentBottleContacts) {
  const std::string path = std::string(BIGRASP_SOURCE_DIR) + "/assets/objects/detergent_bottle.obj";
  ASSERT_TRUE(std::ifstream(path).good()) << path << " is missing";
  const ObjectModel bottle = ObjectModel::FromMeshFile(path, 2.923 / 9.81);
  const ContactQuery query(bottle);
  // Points pushed out along the surface normal from surface points found by
  // rays: distance = push - r, and the normal is the inward one at that point.
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  int checked = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d s_O = query.SurfacePoint(angle(rng), 0.5 * angle(rng));
    const SurfaceProjection on = query.ProjectToSurface(s_O);
    EXPECT_NEAR(on.signed_distance_m, 0.0, 1e-12);
    const Eigen::Vector3d centre = s_O + (kTipRadius + 0.002) * on.nhat_O_out;
    const SphereContact c = query.Query(Eigen::Isometry3d::Identity(), centre, kTipRadius);
    // A concave neighbourhood can hold a closer point; otherwise exact.
    if ((c.p_WC - s_O).norm() < 1e-9) {
      EXPECT_NEAR(c.signed_distance_m, 0.002, 1e-12);
      ++checked;
    }
    EXPECT_LE(c.signed_distance_m, 0.002 + 1e-12);
  }
  std::printf(
      "[ measured ] bottle: %d of 200 normal-offset probes had the surface point as nearest\n",
      checked);
  EXPECT_GT(checked, 100);
}

}  // namespace
}  // namespace bigrasp::physics
