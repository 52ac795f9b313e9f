#include "bigrasp/physics/contact_query.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/ellipsoid.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "bigrasp/physics/internal/closest_on_triangle.h"

namespace bigrasp::physics {
namespace {

using internal::ClosestOnTriangle;
using internal::TriangleFeature;

// ------------------------------------------------- Eberly's point-to-ellipsoid
// Distance from a point to an ellipse/ellipsoid (D. Eberly, Geometric Tools,
// 2013): for y in the first octant and e0 >= e1 (>= e2), the closest point is
// x_i = r_i y_i / (s + r_i) with r_i = (e_i / e_min)^2, where s is the unique
// root of F(s) = sum (r_i z_i / (s + r_i))^2 - 1, z_i = y_i / e_i, bracketed and
// found by bisection to the last bit. Written here from the published maths.

double RobustLength(double v0, double v1) {
  const double m = std::max(std::abs(v0), std::abs(v1));
  if (m == 0.0) return 0.0;
  return m * std::sqrt((v0 / m) * (v0 / m) + (v1 / m) * (v1 / m));
}

double RobustLength(double v0, double v1, double v2) {
  const double m = std::max({std::abs(v0), std::abs(v1), std::abs(v2)});
  if (m == 0.0) return 0.0;
  return m * std::sqrt((v0 / m) * (v0 / m) + (v1 / m) * (v1 / m) + (v2 / m) * (v2 / m));
}

// Bisection on [s0, s1] for the root of F; stops when the midpoint equals an
// end (adjacent doubles) or F is exactly zero. At most ~2100 halvings.
template <typename F>
double BisectRoot(double s0, double s1, F f) {
  for (int i = 0; i < 4096; ++i) {
    const double s = 0.5 * (s0 + s1);
    if (s == s0 || s == s1) return s;
    const double g = f(s);
    if (g > 0.0) {
      s0 = s;
    } else if (g < 0.0) {
      s1 = s;
    } else {
      return s;
    }
  }
  return 0.5 * (s0 + s1);
}

// Ellipse e0 >= e1 > 0, y0, y1 >= 0.
void ClosestOnEllipse(double e0, double e1, double y0, double y1, double* x0, double* x1) {
  if (y1 > 0.0) {
    if (y0 > 0.0) {
      const double z0 = y0 / e0, z1 = y1 / e1;
      const double g = z0 * z0 + z1 * z1 - 1.0;
      if (g != 0.0) {
        const double r0 = (e0 / e1) * (e0 / e1);
        const double n0 = r0 * z0;
        const double s0 = z1 - 1.0;
        const double s1 = g < 0.0 ? 0.0 : RobustLength(n0, z1) - 1.0;
        const double s = BisectRoot(s0, s1, [&](double t) {
          const double a = n0 / (t + r0), b = z1 / (t + 1.0);
          return a * a + b * b - 1.0;
        });
        *x0 = r0 * y0 / (s + r0);
        *x1 = y1 / (s + 1.0);
      } else {
        *x0 = y0;
        *x1 = y1;
      }
    } else {
      *x0 = 0.0;
      *x1 = e1;
    }
  } else {
    const double numer0 = e0 * y0, denom0 = e0 * e0 - e1 * e1;
    if (numer0 < denom0) {
      const double xde0 = numer0 / denom0;
      *x0 = e0 * xde0;
      *x1 = e1 * std::sqrt(std::max(0.0, 1.0 - xde0 * xde0));
    } else {
      *x0 = e0;
      *x1 = 0.0;
    }
  }
}

// Ellipsoid e0 >= e1 >= e2 > 0, y >= 0 componentwise.
Eigen::Vector3d ClosestOnSortedEllipsoid(const Eigen::Vector3d& e, const Eigen::Vector3d& y) {
  Eigen::Vector3d x;
  if (y[2] > 0.0) {
    if (y[1] > 0.0) {
      if (y[0] > 0.0) {
        const Eigen::Vector3d z = y.cwiseQuotient(e);
        const double g = z.squaredNorm() - 1.0;
        if (g != 0.0) {
          const Eigen::Vector3d r((e[0] / e[2]) * (e[0] / e[2]), (e[1] / e[2]) * (e[1] / e[2]),
                                  1.0);
          const Eigen::Vector3d n = r.cwiseProduct(z);
          const double s0 = z[2] - 1.0;
          const double s1 = g < 0.0 ? 0.0 : RobustLength(n[0], n[1], z[2]) - 1.0;
          const double s = BisectRoot(s0, s1, [&](double t) {
            const double a = n[0] / (t + r[0]), b = n[1] / (t + r[1]), c = z[2] / (t + 1.0);
            return a * a + b * b + c * c - 1.0;
          });
          for (int i = 0; i < 3; ++i) x[i] = r[i] * y[i] / (s + r[i]);
        } else {
          x = y;
        }
      } else {
        x[0] = 0.0;
        ClosestOnEllipse(e[1], e[2], y[1], y[2], &x[1], &x[2]);
      }
    } else {
      x[1] = 0.0;
      if (y[0] > 0.0) {
        ClosestOnEllipse(e[0], e[2], y[0], y[2], &x[0], &x[2]);
      } else {
        x[0] = 0.0;
        x[2] = e[2];
      }
    }
  } else {
    const double denom0 = e[0] * e[0] - e[2] * e[2], denom1 = e[1] * e[1] - e[2] * e[2];
    const double numer0 = e[0] * y[0], numer1 = e[1] * y[1];
    bool computed = false;
    if (numer0 < denom0 && numer1 < denom1) {
      const double xde0 = numer0 / denom0, xde1 = numer1 / denom1;
      const double discr = 1.0 - xde0 * xde0 - xde1 * xde1;
      if (discr > 0.0) {
        x = Eigen::Vector3d(e[0] * xde0, e[1] * xde1, e[2] * std::sqrt(discr));
        computed = true;
      }
    }
    if (!computed) {
      x[2] = 0.0;
      ClosestOnEllipse(e[0], e[1], y[0], y[1], &x[0], &x[1]);
    }
  }
  return x;
}

void CheckFinite(const Eigen::Isometry3d& X, const Eigen::Vector3d& p, const char* what) {
  if (!X.matrix().allFinite() || !p.allFinite()) {
    throw std::invalid_argument(std::string("ContactQuery::") + what +
                                ": non-finite pose or point");
  }
}

}  // namespace

Eigen::Vector3d ClosestPointOnEllipsoid(const Eigen::Vector3d& semi_axes_m,
                                        const Eigen::Vector3d& p) {
  if (!(semi_axes_m.allFinite() && semi_axes_m.minCoeff() > 0.0) || !p.allFinite()) {
    throw std::invalid_argument(
        "ClosestPointOnEllipsoid: semi-axes must be finite and > 0, p finite");
  }
  // Sort the axes descending, solve in the first octant, undo both.
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(),
            [&](int i, int j) { return semi_axes_m[i] > semi_axes_m[j]; });
  Eigen::Vector3d e, y;
  for (int k = 0; k < 3; ++k) {
    e[k] = semi_axes_m[order[k]];
    y[k] = std::abs(p[order[k]]);
  }
  const Eigen::Vector3d x_sorted = ClosestOnSortedEllipsoid(e, y);
  Eigen::Vector3d x;
  for (int k = 0; k < 3; ++k) x[order[k]] = std::copysign(x_sorted[k], p[order[k]]);
  return x;
}

Eigen::Vector3d EllipsoidOutwardNormal(const Eigen::Vector3d& semi_axes_m,
                                       const Eigen::Vector3d& p) {
  // Gradient of x' A^-2 x is 2 A^-2 x.
  const Eigen::Vector3d g = p.cwiseQuotient(semi_axes_m.cwiseProduct(semi_axes_m));
  const double norm = g.norm();
  if (!(norm > 0.0))
    throw std::invalid_argument("EllipsoidOutwardNormal: p at the centre has no normal");
  return g / norm;
}

Eigen::Vector3d EllipsoidSurfacePoint(const Eigen::Vector3d& s, double azimuth_rad,
                                      double elevation_rad) {
  return {s.x() * std::cos(elevation_rad) * std::cos(azimuth_rad),
          s.y() * std::cos(elevation_rad) * std::sin(azimuth_rad), s.z() * std::sin(elevation_rad)};
}

bool ContactQueryOptions::IsValid(std::string* why) const {
  std::string message;
  if (!(std::isfinite(contact_tolerance_m) && contact_tolerance_m >= 0.0)) {
    message = "contact_tolerance_m must be finite and >= 0";
  } else if (method != Method::kExact && method != Method::kFclShapes) {
    message = "method: unknown value";
  }
  if (!message.empty() && why != nullptr) *why = message;
  return message.empty();
}

struct ContactQuery::Impl {
  ObjectModel::Shape shape = ObjectModel::Shape::kEllipsoid;
  Eigen::Vector3d semi_axes = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_OCom = Eigen::Vector3d::Zero();
  TriangleMesh mesh;
  std::vector<Eigen::Vector3d> face_normals;                  // outward unit
  std::vector<Eigen::Vector3d> vertex_normals;                // angle-weighted pseudo-normals
  std::unordered_map<int64_t, Eigen::Vector3d> edge_normals;  // key min*n+max
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  // The mesh at the identity pose for ProjectMesh, built once: constructing an FCL collision
  // object recomputes the model's AABB over every vertex (measured: a fifth of a detergent hold).
  std::unique_ptr<fcl::CollisionObjectd> mesh_object;
  std::unique_ptr<MeshCreases> creases;

  int64_t EdgeKey(int u, int v) const {
    return static_cast<int64_t>(std::min(u, v)) * mesh.num_vertices() + std::max(u, v);
  }

  void BuildMesh(const TriangleMesh& m) {
    mesh = m;
    const int nv = mesh.num_vertices();
    face_normals.resize(mesh.triangles.size());
    vertex_normals.assign(nv, Eigen::Vector3d::Zero());
    for (int t = 0; t < mesh.num_triangles(); ++t) {
      const Eigen::Vector3i& tri = mesh.triangles[t];
      const Eigen::Vector3d n = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]])
                                    .cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
      // A zero-area triangle has no normal and no interior; it contributes nothing.
      face_normals[t] = n.norm() > 0.0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d e1 = mesh.vertices[tri[(k + 1) % 3]] - mesh.vertices[tri[k]];
        const Eigen::Vector3d e2 = mesh.vertices[tri[(k + 2) % 3]] - mesh.vertices[tri[k]];
        const double angle = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
        vertex_normals[tri[k]] += angle * face_normals[t];
        // Eigen does not zero-initialise: insert an explicit zero first.
        edge_normals.try_emplace(EdgeKey(tri[k], tri[(k + 1) % 3]), Eigen::Vector3d::Zero())
            .first->second += face_normals[t];
      }
    }
    auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    std::vector<fcl::Triangle> triangles;
    triangles.reserve(mesh.triangles.size());
    for (const Eigen::Vector3i& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
    model->beginModel(mesh.num_triangles(), nv);
    model->addSubModel(mesh.vertices, triangles);
    model->endModel();
    model->computeLocalAABB();
    geometry = model;
    mesh_object = std::make_unique<fcl::CollisionObjectd>(geometry, fcl::Transform3d::Identity());
    creases = std::make_unique<MeshCreases>(mesh);
  }

  // Closest surface point of the mesh to p_O via FCL's BVH (a zero-radius
  // sphere), then the closest feature of FCL's triangle recomputed here.
  SurfaceProjection ProjectMesh(const Eigen::Vector3d& p_O) const {
    auto point = std::make_shared<fcl::Sphered>(0.0);
    fcl::Transform3d X_OP = fcl::Transform3d::Identity();
    X_OP.translation() = p_O;
    fcl::CollisionObjectd point_object(point, X_OP);
    fcl::DistanceRequestd request(/*enable_nearest_points=*/true, /*enable_signed_distance=*/false);
    fcl::DistanceResultd result;
    fcl::distance(mesh_object.get(), &point_object, request, result);
    const intptr_t t = result.b1;
    if (t < 0 || t >= mesh.num_triangles()) {
      throw std::runtime_error("ContactQuery: FCL returned no triangle for a mesh distance query");
    }
    return FromTriangle(p_O, static_cast<int>(t));
  }

  double TriangleDistance(const Eigen::Vector3d& p_O, int t) const {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    TriangleFeature feature;
    return (p_O - ClosestOnTriangle(p_O, mesh.vertices[tri[0]], mesh.vertices[tri[1]],
                                    mesh.vertices[tri[2]], &feature))
        .norm();
  }

  // ProjectMesh among the cache's triangles, rebuilt (by one pass over every triangle) when p_O
  // has left its ball. Exact: with d0 the distance from the ball's centre c0 to the mesh, the
  // cache keeps every triangle within d0 + 2r of c0; for |p - c0| <= r the closest distance is
  // <= d0 + r, and any other triangle is farther than d0 + 2r - r from p.
  SurfaceProjection ProjectMeshNear(const Eigen::Vector3d& p_O, MeshProjectionCache* cache) const {
    if (!cache->valid || (p_O - cache->p_O_center).norm() > cache->radius_m) {
      const double r = MeshProjectionCache::kRadiusM;
      std::vector<double> distance(mesh.triangles.size());
      double d0 = std::numeric_limits<double>::infinity();
      for (int t = 0; t < mesh.num_triangles(); ++t) {
        distance[t] = TriangleDistance(p_O, t);
        d0 = std::min(d0, distance[t]);
      }
      // 1 nm above the bound: far above the rounding of the distances (~1e-17 m).
      const double keep = d0 + 2.0 * r + 1e-9;
      cache->triangles.clear();
      for (int t = 0; t < mesh.num_triangles(); ++t)
        if (distance[t] <= keep) cache->triangles.push_back(t);
      cache->p_O_center = p_O;
      cache->radius_m = r;
      cache->valid = true;
    }
    int best = -1;
    double best_distance = std::numeric_limits<double>::infinity();
    for (const int t : cache->triangles) {
      const double d = TriangleDistance(p_O, t);
      if (d < best_distance) {  // ties: the lowest triangle index
        best_distance = d;
        best = t;
      }
    }
    if (best < 0) throw std::logic_error("ContactQuery: an empty projection cache");
    return FromTriangle(p_O, best);
  }

  // The closest point of triangle t to p_O, with the pseudo-normal of its closest feature.
  SurfaceProjection FromTriangle(const Eigen::Vector3d& p_O, int t) const {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    TriangleFeature feature;
    SurfaceProjection out;
    out.p_OS = ClosestOnTriangle(p_O, mesh.vertices[tri[0]], mesh.vertices[tri[1]],
                                 mesh.vertices[tri[2]], &feature);
    // Angle-weighted pseudo-normal of the closest feature (Baerentzen & Aanaes
    // 2005): (p - S).n >= 0 exactly when p is outside a closed mesh.
    Eigen::Vector3d pseudo = Eigen::Vector3d::Zero();
    switch (feature.kind) {
      case TriangleFeature::kFace:
        pseudo = face_normals[t];
        break;
      case TriangleFeature::kEdge:
        pseudo = edge_normals.at(EdgeKey(tri[feature.k], tri[(feature.k + 1) % 3]));
        break;
      case TriangleFeature::kVertex:
        pseudo = vertex_normals[tri[feature.k]];
        break;
    }
    pseudo.normalize();
    const Eigen::Vector3d d = p_O - out.p_OS;
    const double distance = d.norm();
    const bool outside = d.dot(pseudo) >= 0.0;
    out.signed_distance_m = outside ? distance : -distance;
    // Outward normal: along p - S when that is well defined and not a face
    // interior (where the face normal is the same direction, without rounding).
    if (feature.kind == TriangleFeature::kFace || distance < 1e-12) {
      out.nhat_O_out = pseudo;
    } else {
      out.nhat_O_out = (outside ? d : Eigen::Vector3d(-d)) / distance;
    }
    return out;
  }

  SurfaceProjection ProjectEllipsoid(const Eigen::Vector3d& p_O) const {
    SurfaceProjection out;
    out.p_OS = ClosestPointOnEllipsoid(semi_axes, p_O);
    out.nhat_O_out = EllipsoidOutwardNormal(semi_axes, out.p_OS);
    const double level = p_O.cwiseQuotient(semi_axes).squaredNorm();
    const double distance = (p_O - out.p_OS).norm();
    out.signed_distance_m = level >= 1.0 ? distance : -distance;
    return out;
  }

  SurfaceProjection Project(const Eigen::Vector3d& p_O) const {
    return shape == ObjectModel::Shape::kEllipsoid ? ProjectEllipsoid(p_O) : ProjectMesh(p_O);
  }

  // FCL path, world frame. Conventions measured in contact_query_test (see
  // the comments below); the libccd collide normal points from o1 (the
  // object) to o2 (the sphere), i.e. outward, as FCL documents.
  SphereContact QueryFcl(const Eigen::Isometry3d& X_WO, const Eigen::Vector3d& p_WS,
                         double radius) const {
    fcl::Transform3d X_WS = fcl::Transform3d::Identity();
    X_WS.translation() = p_WS;
    fcl::CollisionObjectd object(geometry, fcl::Transform3d(X_WO.matrix()));
    fcl::CollisionObjectd sphere(std::make_shared<fcl::Sphered>(radius), X_WS);
    // FCL's own GJK (GST_INDEP): measured 3.5e-6 m on the rugby ball, against
    // 1.2e-4 m (and worse at some poses) for the default libccd solver.
    // Signed distance stays off: for a non-libccd solver FCL 0.7 then runs
    // collide() itself and indexes its first contact without checking there is
    // one. Penetration is handled below.
    fcl::DistanceRequestd request(/*enable_nearest_points=*/true, /*enable_signed_distance=*/false,
                                  /*rel_err=*/0.0, /*abs_err=*/0.0, /*distance_tolerance=*/1e-6,
                                  fcl::GST_INDEP);
    fcl::DistanceResultd result;
    fcl::distance(&object, &sphere, request, result);
    // Measured (contact_query_test): FCL 0.7 returns nearest points in the
    // world frame for shape-vs-shape, but in the mesh's LOCAL frame for a
    // BVHModel<OBBRSS> against a shape.
    const Eigen::Vector3d p_WC_fcl = shape == ObjectModel::Shape::kMesh
                                         ? Eigen::Vector3d(X_WO * result.nearest_points[0])
                                         : Eigen::Vector3d(result.nearest_points[0]);
    SphereContact c;
    if (result.min_distance > 0.0) {
      c.signed_distance_m = result.min_distance;
      c.p_WC = p_WC_fcl;
      c.nhat_W = (p_WC_fcl - p_WS).normalized();
      return c;
    }
    // libccd (the default) for penetration: measured, GST_INDEP's EPA returns
    // this normal flipped (from o2 to o1) for the ellipsoid and its depth off
    // by millimetres; libccd keeps the documented o1 -> o2 direction.
    fcl::CollisionRequestd collision_request(/*num_max_contacts=*/1, /*enable_contact=*/true);
    fcl::CollisionResultd collision_result;
    fcl::collide(&object, &sphere, collision_request, collision_result);
    if (collision_result.numContacts() == 0) {
      // Touching exactly, or (mesh) the sphere lies wholly inside the surface
      // soup, which FCL cannot see.
      c.signed_distance_m = std::max(result.min_distance, 0.0);
      c.p_WC = p_WC_fcl;
      c.nhat_W = (p_WC_fcl - p_WS).normalized();
      return c;
    }
    const fcl::Contactd& contact = collision_result.getContact(0);
    c.signed_distance_m = -contact.penetration_depth;
    c.nhat_W = -contact.normal.normalized();
    c.p_WC = p_WS + (radius - contact.penetration_depth) * c.nhat_W;
    return c;
  }
};

ContactQuery::ContactQuery(const ObjectModel& object) : impl_(std::make_unique<Impl>()) {
  impl_->shape = object.shape();
  impl_->p_OCom = object.p_OCom();
  if (object.shape() == ObjectModel::Shape::kEllipsoid) {
    impl_->semi_axes = object.semi_axes_m();
    impl_->geometry = std::make_shared<fcl::Ellipsoidd>(impl_->semi_axes);
  } else {
    impl_->BuildMesh(object.mesh());
  }
}

ContactQuery::~ContactQuery() = default;
ContactQuery::ContactQuery(ContactQuery&&) noexcept = default;
ContactQuery& ContactQuery::operator=(ContactQuery&&) noexcept = default;

ObjectModel::Shape ContactQuery::shape() const { return impl_->shape; }

SphereContact ContactQuery::Query(const Eigen::Isometry3d& X_WO, const Eigen::Vector3d& p_WSphere,
                                  double radius_m, const ContactQueryOptions& options) const {
  CheckFinite(X_WO, p_WSphere, "Query");
  if (!(std::isfinite(radius_m) && radius_m > 0.0)) {
    throw std::invalid_argument("ContactQuery::Query: radius_m must be finite and > 0");
  }
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("ContactQueryOptions: " + why);

  SphereContact c;
  if (options.method == ContactQueryOptions::Method::kFclShapes) {
    c = impl_->QueryFcl(X_WO, p_WSphere, radius_m);
  } else {
    const Eigen::Vector3d p_OS = X_WO.inverse() * p_WSphere;
    const SurfaceProjection proj = impl_->Project(p_OS);
    c.signed_distance_m = proj.signed_distance_m - radius_m;
    c.p_WC = X_WO * proj.p_OS;
    c.nhat_W = -(X_WO.linear() * proj.nhat_O_out);
  }
  c.p_WS_nearest = p_WSphere + radius_m * c.nhat_W;
  c.in_contact = c.signed_distance_m <= options.contact_tolerance_m;
  return c;
}

SurfaceProjection ContactQuery::ProjectToSurface(const Eigen::Vector3d& p_O) const {
  CheckFinite(Eigen::Isometry3d::Identity(), p_O, "ProjectToSurface");
  return impl_->Project(p_O);
}

SurfaceProjection ContactQuery::ProjectToSurface(const Eigen::Vector3d& p_O,
                                                 MeshProjectionCache* cache) const {
  CheckFinite(Eigen::Isometry3d::Identity(), p_O, "ProjectToSurface");
  if (cache == nullptr || impl_->shape != ObjectModel::Shape::kMesh) return impl_->Project(p_O);
  return impl_->ProjectMeshNear(p_O, cache);
}

CreasePlacement ContactQuery::PlaceOffCreases(const Eigen::Vector3d& p_OS,
                                              const CreaseClearance& rule) const {
  if (impl_->shape == ObjectModel::Shape::kMesh) {
    return impl_->creases->Place(p_OS, p_OS - impl_->p_OCom, rule);
  }
  std::string why;
  if (!rule.IsValid(&why)) throw std::invalid_argument("ContactQuery::PlaceOffCreases: " + why);
  CreasePlacement placement;
  placement.p_OS = p_OS;
  placement.clearance_m = std::numeric_limits<double>::infinity();
  return placement;
}

double ContactQuery::SurfaceDistance(const Eigen::Vector3d& p_O) const {
  return ProjectToSurface(p_O).signed_distance_m;
}

Eigen::Vector3d ContactQuery::SurfacePoint(double azimuth_rad, double elevation_rad) const {
  if (!std::isfinite(azimuth_rad) || !std::isfinite(elevation_rad)) {
    throw std::invalid_argument("ContactQuery::SurfacePoint: non-finite angle");
  }
  if (impl_->shape == ObjectModel::Shape::kEllipsoid) {
    return EllipsoidSurfacePoint(impl_->semi_axes, azimuth_rad, elevation_rad);
  }
  const Eigen::Vector3d u(std::cos(elevation_rad) * std::cos(azimuth_rad),
                          std::cos(elevation_rad) * std::sin(azimuth_rad), std::sin(elevation_rad));
  const Eigen::Vector3d& o = impl_->p_OCom;
  // Ray-triangle intersection (Moller-Trumbore) over every triangle; keep the
  // farthest hit, where the ray last leaves the solid.
  double best = -1.0;
  for (const Eigen::Vector3i& t : impl_->mesh.triangles) {
    const Eigen::Vector3d& a = impl_->mesh.vertices[t[0]];
    const Eigen::Vector3d e1 = impl_->mesh.vertices[t[1]] - a, e2 = impl_->mesh.vertices[t[2]] - a;
    const Eigen::Vector3d pv = u.cross(e2);
    const double det = e1.dot(pv);
    if (std::abs(det) < 1e-300) continue;
    const Eigen::Vector3d tv = o - a;
    const double bu = tv.dot(pv) / det;
    if (bu < 0.0 || bu > 1.0) continue;
    const Eigen::Vector3d qv = tv.cross(e1);
    const double bv = u.dot(qv) / det;
    if (bv < 0.0 || bu + bv > 1.0) continue;
    const double dist = e2.dot(qv) / det;
    if (dist > best) best = dist;
  }
  if (!(best > 0.0))
    throw std::runtime_error("ContactQuery::SurfacePoint: ray from the CoM misses the mesh");
  return o + best * u;
}

}  // namespace bigrasp::physics
