#include "bigrasp/physics/object_model.h"

#include <BulletCollision/BroadphaseCollision/btDispatcher.h>
#include <BulletCollision/CollisionDispatch/btActivatingCollisionAlgorithm.h>
#include <BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <BulletCollision/CollisionDispatch/btEmptyCollisionAlgorithm.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "bigrasp/physics/contact_query.h"
#include "bigrasp/physics/internal/bullet_eigen_conversions.h"
#include "bigrasp/physics/internal/forwarding_algorithm.h"

namespace bigrasp::physics {
namespace {

using internal::ToBullet;
using internal::ToEigen;

void CheckMass(double mass_kg, const std::string& source) {
  if (!(std::isfinite(mass_kg) && mass_kg > 0.0)) {
    throw std::invalid_argument(source + ": mass_kg must be finite and > 0, got " +
                                std::to_string(mass_kg));
  }
}

}  // namespace

// ---------------------------------------------------------------- EllipsoidShape

EllipsoidShape::EllipsoidShape(const Eigen::Vector3d& semi_axes_m, double margin_m) {
  if (!(std::isfinite(margin_m) && margin_m >= 0.0)) {
    throw std::invalid_argument("EllipsoidShape: margin must be finite and >= 0");
  }
  if (!(semi_axes_m.allFinite() && semi_axes_m.minCoeff() > margin_m)) {
    throw std::invalid_argument("EllipsoidShape: every semi-axis must be finite and > the margin");
  }
  m_shapeType = CUSTOM_CONVEX_SHAPE_TYPE;
  full_semi_axes_ = ToBullet(semi_axes_m);
  m_collisionMargin = margin_m;
  m_implicitShapeDimensions = full_semi_axes_ - btVector3(margin_m, margin_m, margin_m);
}

Eigen::Vector3d EllipsoidShape::semi_axes_m() const {
  const btVector3 full = full_semi_axes_ * m_localScaling;
  return {full.x(), full.y(), full.z()};
}

Eigen::Vector3d EllipsoidShape::core_semi_axes_m() const {
  return {m_implicitShapeDimensions.x(), m_implicitShapeDimensions.y(),
          m_implicitShapeDimensions.z()};
}

btVector3 EllipsoidShape::localGetSupportingVertexWithoutMargin(const btVector3& d) const {
  // Support of {x : x' A^-2 x <= 1}: maximise d.x  =>  x = A^2 d / |A d|.
  const btVector3& a = m_implicitShapeDimensions;
  const btVector3 ad = a * d;
  const btScalar norm = ad.length();
  if (!(norm > btScalar(0))) return btVector3(a.x(), 0, 0);  // any boundary point for d = 0
  return a * ad / norm;
}

void EllipsoidShape::batchedUnitVectorGetSupportingVertexWithoutMargin(const btVector3* vectors,
                                                                       btVector3* out,
                                                                       int num_vectors) const {
  for (int i = 0; i < num_vectors; ++i) out[i] = localGetSupportingVertexWithoutMargin(vectors[i]);
}

void EllipsoidShape::getAabb(const btTransform& t, btVector3& aabb_min, btVector3& aabb_max) const {
  // Extent of R * core along world axis i is |row_i(R) A| (the support value of
  // +e_i), exact; the margin then rounds it by m.
  const btMatrix3x3& R = t.getBasis();
  const btVector3& a = m_implicitShapeDimensions;
  btVector3 half;
  for (int i = 0; i < 3; ++i) half[i] = (R[i] * a).length() + m_collisionMargin;
  aabb_min = t.getOrigin() - half;
  aabb_max = t.getOrigin() + half;
}

void EllipsoidShape::calculateLocalInertia(btScalar mass, btVector3& inertia) const {
  const Eigen::Matrix3d I = SolidEllipsoidInertia(semi_axes_m(), mass);
  inertia.setValue(I(0, 0), I(1, 1), I(2, 2));
}

void EllipsoidShape::setLocalScaling(const btVector3& scaling) {
  const btVector3 s = scaling.absolute();
  const btVector3 full = full_semi_axes_ * s;
  if (!(full.x() > m_collisionMargin && full.y() > m_collisionMargin &&
        full.z() > m_collisionMargin)) {
    throw std::invalid_argument("EllipsoidShape: scaled semi-axes must exceed the margin");
  }
  m_localScaling = s;
  m_implicitShapeDimensions =
      full - btVector3(m_collisionMargin, m_collisionMargin, m_collisionMargin);
}

void EllipsoidShape::setMargin(btScalar margin) {
  const btVector3 full = full_semi_axes_ * m_localScaling;
  if (!(margin >= 0 && margin < full.x() && margin < full.y() && margin < full.z())) {
    throw std::invalid_argument("EllipsoidShape: margin must be in [0, min semi-axis)");
  }
  m_collisionMargin = margin;
  m_implicitShapeDimensions = full - btVector3(margin, margin, margin);
}

// ---------------------------------------------------------------- SphereEllipsoidCreateFunc

namespace {

// The surface point of an object shape closest to a fingertip sphere's centre p_BC, in the
// shape's frame B: the point, the outward normal there, and the signed distance of the centre
// from the surface (< 0 inside). Exact, as the planner's contact query is.
struct SurfacePoint {
  Eigen::Vector3d p_BS;
  Eigen::Vector3d nout_B;
  double centre_distance = 0.0;
};

SurfacePoint ClosestSurfacePoint(const EllipsoidShape& ellipsoid, const Eigen::Vector3d& p_BC,
                                 MeshProjectionCache*) {
  const Eigen::Vector3d semi_axes = ellipsoid.semi_axes_m();
  SurfacePoint sp;
  sp.p_BS = ClosestPointOnEllipsoid(semi_axes, p_BC);
  sp.nout_B = EllipsoidOutwardNormal(semi_axes, sp.p_BS);
  const double d = (p_BC - sp.p_BS).norm();
  sp.centre_distance = (p_BC - sp.p_BS).dot(sp.nout_B) >= 0.0 ? d : -d;
  return sp;
}

SurfacePoint ClosestSurfacePoint(const MeshHullShape& mesh, const Eigen::Vector3d& p_BC,
                                 MeshProjectionCache* cache) {
  const SurfaceProjection proj = mesh.query().ProjectToSurface(mesh.X_OB() * p_BC, cache);
  SurfacePoint sp;
  const Eigen::Matrix3d R_BO = mesh.X_OB().linear().transpose();
  sp.nout_B = R_BO * proj.nhat_O_out;
  sp.p_BS = mesh.X_OB().inverse() * proj.p_OS;
  sp.centre_distance = proj.signed_distance_m;
  return sp;
}

// Pairs are skipped only when their distance bound exceeds the threshold by this much (m):
// far above the rounding of the bounds and of GJK (~1e-15 m at these sizes), far below any
// distance that matters for a contact.
constexpr double kSkipSlackM = 1e-6;

// Lower bounds of the distance from a sphere centre to the surface (m): none for the
// ellipsoid, whose exact query is already cheap; the mesh's support planes otherwise.
double CentreDistanceLowerBound(const EllipsoidShape&, const btVector3&) {
  return -std::numeric_limits<double>::infinity();
}
double CentreDistanceLowerBound(const MeshHullShape& mesh, const btVector3& p_BC) {
  return mesh.MeshDistanceLowerBound(p_BC);
}

/// One persistent manifold between a sphere and a Shape (EllipsoidShape or MeshHullShape),
/// refreshed every step with the exact closest point of ClosestSurfacePoint.
template <class Shape>
class SphereSurfaceAlgorithm : public btActivatingCollisionAlgorithm {
 public:
  SphereSurfaceAlgorithm(const btCollisionAlgorithmConstructionInfo& info,
                         const btCollisionObjectWrapper* body0,
                         const btCollisionObjectWrapper* body1)
      : btActivatingCollisionAlgorithm(info, body0, body1) {
    manifold_ =
        m_dispatcher->getNewManifold(body0->getCollisionObject(), body1->getCollisionObject());
  }
  ~SphereSurfaceAlgorithm() override {
    if (manifold_ != nullptr) m_dispatcher->releaseManifold(manifold_);
  }

  void processCollision(const btCollisionObjectWrapper* body0,
                        const btCollisionObjectWrapper* body1, const btDispatcherInfo&,
                        btManifoldResult* result) override {
    if (manifold_ == nullptr) return;
    result->setPersistentManifold(manifold_);
    // The compound algorithm may hand over child wrappers; the types decide the roles.
    const bool sphere_is_0 = body0->getCollisionShape()->getShapeType() == SPHERE_SHAPE_PROXYTYPE;
    const btCollisionObjectWrapper* sphere_wrap = sphere_is_0 ? body0 : body1;
    const btCollisionObjectWrapper* surface_wrap = sphere_is_0 ? body1 : body0;
    const auto* sphere = static_cast<const btSphereShape*>(sphere_wrap->getCollisionShape());
    const auto* surface = static_cast<const Shape*>(surface_wrap->getCollisionShape());
    const btTransform& X_WB = surface_wrap->getWorldTransform();
    const btVector3 p_BC = X_WB.invXform(sphere_wrap->getWorldTransform().getOrigin());
    // A sphere provably beyond the breaking threshold gets what the exact query would give it
    // there: no new point, the old ones refreshed.
    if (CentreDistanceLowerBound(*surface, p_BC) - sphere->getRadius() >
        manifold_->getContactBreakingThreshold() + kSkipSlackM) {
      result->refreshContactPoints();
      return;
    }
    const SurfacePoint sp = ClosestSurfacePoint(*surface, ToEigen(p_BC), &cache_);
    const double distance = sp.centre_distance - sphere->getRadius();
    if (distance > manifold_->getContactBreakingThreshold()) {
      result->refreshContactPoints();
      return;
    }
    const btVector3 nout_W =
        X_WB.getBasis() * btVector3(sp.nout_B.x(), sp.nout_B.y(), sp.nout_B.z());
    const btVector3 p_WS = X_WB * btVector3(sp.p_BS.x(), sp.p_BS.y(), sp.p_BS.z());
    // addContactPoint takes the normal on B (from B towards A) and the point on B.
    if (sphere_is_0) {
      result->addContactPoint(nout_W, p_WS, distance);
    } else {
      result->addContactPoint(-nout_W, p_WS + nout_W * distance, distance);
    }
    result->refreshContactPoints();
  }

  btScalar calculateTimeOfImpact(btCollisionObject*, btCollisionObject*, const btDispatcherInfo&,
                                 btManifoldResult*) override {
    return btScalar(1);  // no continuous collision detection
  }

  void getAllContactManifolds(btManifoldArray& manifolds) override {
    if (manifold_ != nullptr) manifolds.push_back(manifold_);
  }

 private:
  btPersistentManifold* manifold_ = nullptr;
  MeshProjectionCache cache_;  // this pair's sphere centre moves little from step to step
};

// The exact algorithm for a sphere against a Shape, Bullet's usual one for any other pair.
template <class Shape>
btCollisionAlgorithm* CreateSphereSurfaceAlgorithm(btCollisionAlgorithmCreateFunc& fallback,
                                                   btCollisionAlgorithmConstructionInfo& info,
                                                   const btCollisionObjectWrapper* body0,
                                                   const btCollisionObjectWrapper* body1) {
  const btCollisionShape* a = body0->getCollisionShape();
  const btCollisionShape* b = body1->getCollisionShape();
  const bool pair =
      (a->getShapeType() == SPHERE_SHAPE_PROXYTYPE && dynamic_cast<const Shape*>(b) != nullptr) ||
      (b->getShapeType() == SPHERE_SHAPE_PROXYTYPE && dynamic_cast<const Shape*>(a) != nullptr);
  if (!pair) {
    // A sphere touches a decomposed mesh object through its spheres-only hull, never its pieces.
    const bool sphere_piece =
        (a->getShapeType() == SPHERE_SHAPE_PROXYTYPE && dynamic_cast<const MeshPieceShape*>(b)) ||
        (b->getShapeType() == SPHERE_SHAPE_PROXYTYPE && dynamic_cast<const MeshPieceShape*>(a));
    if (sphere_piece) {
      void* memory = info.m_dispatcher1->allocateCollisionAlgorithm(sizeof(btEmptyAlgorithm));
      return new (memory) btEmptyAlgorithm(info);
    }
    return fallback.CreateCollisionAlgorithm(info, body0, body1);
  }
  using Algorithm = SphereSurfaceAlgorithm<Shape>;
  void* memory = info.m_dispatcher1->allocateCollisionAlgorithm(sizeof(Algorithm));
  return new (memory) Algorithm(info, body0, body1);
}

/// Bullet's algorithm for a convex collider against a MeshHullShape (ConvexMeshHullCreateFunc),
/// skipped while the pair is provably beyond its manifold's contact breaking threshold.
class ConvexMeshHullAlgorithm : public internal::ForwardingAlgorithm {
 public:
  using ForwardingAlgorithm::ForwardingAlgorithm;

  void processCollision(const btCollisionObjectWrapper* body0,
                        const btCollisionObjectWrapper* body1, const btDispatcherInfo& info,
                        btManifoldResult* result) override {
    // Bullet's algorithm makes its manifold in its first call: always make that call, so that
    // manifolds are created in the same order as without the skip.
    if (called_) {
      manifolds_.resize(0);
      bullet().getAllContactManifolds(manifolds_);
      if (manifolds_.size() == 1 && Separated(body0, body1, *manifolds_[0])) {
        // What Bullet's convex-convex algorithm does when GJK finds the pair farther apart
        // than the threshold: no point added, the manifold's own points refreshed.
        result->setPersistentManifold(manifolds_[0]);
        result->refreshContactPoints();
        return;
      }
    }
    called_ = true;
    bullet().processCollision(body0, body1, info, result);
  }

 private:
  // Any fixed direction's slab is a lower bound: the one that proved the pair apart in the last
  // step is tried first, as the pair moves little from step to step.
  bool Separated(const btCollisionObjectWrapper* body0, const btCollisionObjectWrapper* body1,
                 const btPersistentManifold& manifold) {
    const auto* hull0 = dynamic_cast<const MeshHullShape*>(body0->getCollisionShape());
    const btCollisionObjectWrapper* hull_wrap = hull0 != nullptr ? body0 : body1;
    const btCollisionObjectWrapper* other_wrap = hull0 != nullptr ? body1 : body0;
    const auto* hull = static_cast<const MeshHullShape*>(hull_wrap->getCollisionShape());
    const auto* other = static_cast<const btConvexShape*>(other_wrap->getCollisionShape());
    const btTransform X_BC =
        hull_wrap->getWorldTransform().inverseTimes(other_wrap->getWorldTransform());
    const double apart = manifold.getContactBreakingThreshold() + kSkipSlackM;
    if (last_direction_ >= 0 && hull->SlabSeparation(last_direction_, *other, X_BC) > apart) {
      return true;
    }
    return hull->SeparationLowerBound(*other, X_BC, &last_direction_) > apart;
  }

  bool called_ = false;
  btManifoldArray manifolds_;  // reused
  int last_direction_ = -1;    // MeshHullShape's direction of the last bound
};

// Fixed unit directions of the support planes: the six axes and a Fibonacci sphere of 128
// (spacing about 18 deg), so that some direction is within ~9 deg of any separating axis.
btAlignedObjectArray<btVector3> SupportDirections() {
  btAlignedObjectArray<btVector3> u;
  for (int axis = 0; axis < 3; ++axis) {
    btVector3 e(0, 0, 0);
    e[axis] = 1;
    u.push_back(e);
    u.push_back(-e);
  }
  constexpr int kCount = 128;
  const double golden_angle = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < kCount; ++k) {
    const double z = 1.0 - (2.0 * k + 1.0) / kCount;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    u.push_back(btVector3(r * std::cos(k * golden_angle), r * std::sin(k * golden_angle), z));
  }
  return u;
}

}  // namespace

void MeshHullShape::UpdateSupportPlanes(const std::vector<Eigen::Vector3d>& mesh_vertices_O) {
  directions_B_ = SupportDirections();
  const int n = directions_B_.size();
  hull_support_.assign(n, -std::numeric_limits<double>::infinity());
  mesh_support_.assign(n, -std::numeric_limits<double>::infinity());
  support_vertex_.assign(n, 0);
  const Eigen::Isometry3d X_BO = X_OB_.inverse();
  for (int j = 0; j < n; ++j) {
    const btVector3& u = directions_B_[j];
    for (int i = 0; i < getNumPoints(); ++i) {
      const double h = getScaledPoint(i).dot(u);
      if (h > hull_support_[j]) {
        hull_support_[j] = h;
        support_vertex_[j] = i;
      }
    }
    hull_support_[j] += getMargin();
    for (const Eigen::Vector3d& p_O : mesh_vertices_O) {
      mesh_support_[j] = std::max(mesh_support_[j], ToBullet(X_BO * p_O).dot(u));
    }
  }
}

void MeshHullShape::SetHullTriangles(const std::vector<Eigen::Vector3i>& triangles) {
  const int n = getNumPoints();
  std::vector<std::vector<int>> adjacent(n);
  for (const Eigen::Vector3i& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k];
      const int b = t[(k + 1) % 3];
      if (a < 0 || a >= n || b < 0 || b >= n) {
        throw std::invalid_argument("MeshHullShape: a hull triangle indexes a point out of range");
      }
      adjacent[a].push_back(b);
      adjacent[b].push_back(a);
    }
  }
  neighbour_begin_.assign(1, 0);
  neighbours_.clear();
  for (int i = 0; i < n; ++i) {
    std::vector<int>& a = adjacent[i];
    if (a.empty()) {
      throw std::invalid_argument("MeshHullShape: hull point " + std::to_string(i) +
                                  " is on no triangle");
    }
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
    neighbours_.insert(neighbours_.end(), a.begin(), a.end());
    neighbour_begin_.push_back(static_cast<int>(neighbours_.size()));
  }
}

btVector3 MeshHullShape::localGetSupportingVertexWithoutMargin(const btVector3& direction) const {
  if (neighbours_.empty() || support_vertex_.empty()) {
    return btConvexHullShape::localGetSupportingVertexWithoutMargin(direction);
  }
  const btVector3 d = direction * getLocalScalingNV();
  // Start at the support vertex of the fixed direction closest to d, then climb.
  int seed = 0;
  double seed_score = -std::numeric_limits<double>::infinity();
  for (int j = 0; j < directions_B_.size(); ++j) {
    const double score = directions_B_[j].dot(d);
    if (score > seed_score) {
      seed_score = score;
      seed = j;
    }
  }
  const btVector3* points = getUnscaledPoints();
  int v = support_vertex_[seed];
  double h = points[v].dot(d);
  for (;;) {
    int next = -1;
    for (int k = neighbour_begin_[v]; k < neighbour_begin_[v + 1]; ++k) {
      const double hk = points[neighbours_[k]].dot(d);
      if (hk > h) {
        h = hk;
        next = neighbours_[k];
      }
    }
    if (next < 0) break;
    v = next;
  }
  return points[v] * getLocalScalingNV();
}

double MeshHullShape::SlabSeparation(int direction, const btConvexShape& other,
                                     const btTransform& X_BC) const {
  if (direction < 0 || direction >= directions_B_.size()) {
    throw std::out_of_range("MeshHullShape::SlabSeparation: no such direction");
  }
  // The other shape with its margin lies inside its core grown by a ball of the margin, or for
  // a box (whose stored extents include the margin) inside its core grown by the margin per
  // axis; sqrt(3) margin bounds both.
  const double other_margin = std::sqrt(3.0) * other.getMargin();
  const btVector3& u_B = directions_B_[direction];
  const btVector3 u_C = X_BC.getBasis().transpose() * u_B;
  const btVector3 p_C = other.localGetSupportVertexWithoutMarginNonVirtual(-u_C);
  return (X_BC * p_C).dot(u_B) - other_margin - hull_support_[direction];
}

double MeshHullShape::SeparationLowerBound(const btConvexShape& other, const btTransform& X_BC,
                                           int* direction) const {
  if (direction != nullptr) *direction = -1;
  const int n = directions_B_.size();
  if (n == 0) return -std::numeric_limits<double>::infinity();
  // Rank the directions by the separation of the other shape's bounding-box centre, then
  // evaluate the exact slab width for the best few: min over the other shape of x.u (its
  // support point in -u, less its margin) minus the hull's support plane.
  btVector3 aabb_min, aabb_max;
  btTransform identity;
  identity.setIdentity();
  other.getAabb(identity, aabb_min, aabb_max);
  const btVector3 p_BCentre = X_BC * (0.5 * (aabb_min + aabb_max));
  constexpr int kExact = 4;
  int best[kExact];
  double best_score[kExact];
  for (int k = 0; k < kExact; ++k) {
    best[k] = -1;
    best_score[k] = -std::numeric_limits<double>::infinity();
  }
  for (int j = 0; j < n; ++j) {
    const double score = p_BCentre.dot(directions_B_[j]) - hull_support_[j];
    for (int k = 0; k < kExact; ++k) {
      if (score > best_score[k]) {
        for (int m = kExact - 1; m > k; --m) {
          best[m] = best[m - 1];
          best_score[m] = best_score[m - 1];
        }
        best[k] = j;
        best_score[k] = score;
        break;
      }
    }
  }
  double bound = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < kExact && best[k] >= 0; ++k) {
    const double slab = SlabSeparation(best[k], other, X_BC);
    if (slab > bound) {
      bound = slab;
      if (direction != nullptr) *direction = best[k];
    }
  }
  return bound;
}

double MeshHullShape::MeshDistanceLowerBound(const btVector3& p_B) const {
  double bound = -std::numeric_limits<double>::infinity();
  for (int j = 0; j < directions_B_.size(); ++j) {
    bound = std::max(bound, p_B.dot(directions_B_[j]) - mesh_support_[j]);
  }
  return bound;
}

ConvexMeshHullCreateFunc::ConvexMeshHullCreateFunc(btCollisionConfiguration* configuration)
    : configuration_(configuration) {
  if (configuration_ == nullptr) {
    throw std::invalid_argument("ConvexMeshHullCreateFunc: no collision configuration");
  }
}

btCollisionAlgorithm* ConvexMeshHullCreateFunc::CreateCollisionAlgorithm(
    btCollisionAlgorithmConstructionInfo& info, const btCollisionObjectWrapper* body0,
    const btCollisionObjectWrapper* body1) {
  const btCollisionShape* a = body0->getCollisionShape();
  const btCollisionShape* b = body1->getCollisionShape();
  // The spheres-only hull of a decomposed object: its pieces collide instead.
  const auto* hull_a = dynamic_cast<const MeshHullShape*>(a);
  const auto* hull_b = dynamic_cast<const MeshHullShape*>(b);
  if ((hull_a != nullptr && hull_a->spheres_only()) ||
      (hull_b != nullptr && hull_b->spheres_only())) {
    void* memory = info.m_dispatcher1->allocateCollisionAlgorithm(sizeof(btEmptyAlgorithm));
    return new (memory) btEmptyAlgorithm(info);
  }
  btCollisionAlgorithmCreateFunc* bullet =
      configuration_->getCollisionAlgorithmCreateFunc(a->getShapeType(), b->getShapeType());
  btCollisionAlgorithm* algorithm = bullet->CreateCollisionAlgorithm(info, body0, body1);
  const bool pair = a->isConvex() && b->isConvex() &&
                    (dynamic_cast<const MeshHullShape*>(a) != nullptr ||
                     dynamic_cast<const MeshHullShape*>(b) != nullptr);
  if (!pair || algorithm == nullptr) return algorithm;
  void* memory = info.m_dispatcher1->allocateCollisionAlgorithm(sizeof(ConvexMeshHullAlgorithm));
  return new (memory) ConvexMeshHullAlgorithm(info, algorithm);
}

MeshHullShape::MeshHullShape(std::shared_ptr<const ContactQuery> query,
                             const Eigen::Isometry3d& X_OB)
    : query_(std::move(query)), X_OB_(X_OB) {
  if (query_ == nullptr) throw std::invalid_argument("MeshHullShape: no query");
  m_shapeType = CUSTOM_POLYHEDRAL_SHAPE_TYPE;
}

template <class Surface>
SphereSurfaceCreateFunc<Surface>::SphereSurfaceCreateFunc(btCollisionAlgorithmCreateFunc* fallback)
    : fallback_(fallback) {
  if (fallback_ == nullptr) throw std::invalid_argument("SphereSurfaceCreateFunc: no fallback");
}

template <class Surface>
btCollisionAlgorithm* SphereSurfaceCreateFunc<Surface>::CreateCollisionAlgorithm(
    btCollisionAlgorithmConstructionInfo& info, const btCollisionObjectWrapper* body0,
    const btCollisionObjectWrapper* body1) {
  return CreateSphereSurfaceAlgorithm<Surface>(*fallback_, info, body0, body1);
}

template class SphereSurfaceCreateFunc<EllipsoidShape>;
template class SphereSurfaceCreateFunc<MeshHullShape>;

// ---------------------------------------------------------------- ObjectModel

Eigen::Matrix3d SolidEllipsoidInertia(const Eigen::Vector3d& s, double mass_kg) {
  const Eigen::Vector3d sq = s.cwiseProduct(s);
  return (mass_kg / 5.0 * Eigen::Vector3d(sq.y() + sq.z(), sq.x() + sq.z(), sq.x() + sq.y()))
      .asDiagonal();
}

ObjectModel::ObjectModel() = default;
ObjectModel::ObjectModel(ObjectModel&&) noexcept = default;
ObjectModel& ObjectModel::operator=(ObjectModel&&) noexcept = default;
ObjectModel::~ObjectModel() = default;

ObjectModel ObjectModel::Ellipsoid(const Eigen::Vector3d& semi_axes_m, double mass_kg) {
  if (!(semi_axes_m.allFinite() && semi_axes_m.minCoeff() > 2.0 * kBulletMarginM)) {
    throw std::invalid_argument("ellipsoid: semi_axes must be finite and > 1 mm");
  }
  CheckMass(mass_kg, "ellipsoid");
  ObjectModel model;
  model.shape_ = Shape::kEllipsoid;
  model.source_ = "ellipsoid";
  model.semi_axes_m_ = semi_axes_m;
  model.mass_kg_ = mass_kg;
  model.volume_m3_ = 4.0 / 3.0 * M_PI * semi_axes_m.prod();
  model.I_Com_O_ = SolidEllipsoidInertia(semi_axes_m, mass_kg);
  model.principal_moments_ = model.I_Com_O_.diagonal();
  model.bullet_shape_ = std::make_unique<EllipsoidShape>(semi_axes_m, kBulletMarginM);
  return model;
}

const Eigen::Vector3d& ObjectModel::semi_axes_m() const {
  if (shape_ != Shape::kEllipsoid)
    throw std::logic_error(source_ + ": semi_axes_m() of a mesh object");
  return semi_axes_m_;
}

const TriangleMesh& ObjectModel::mesh() const {
  if (shape_ != Shape::kMesh) throw std::logic_error("mesh() of an ellipsoid object");
  return *mesh_;
}

const TriangleMesh& ObjectModel::hull() const {
  if (shape_ != Shape::kMesh) throw std::logic_error("hull() of an ellipsoid object");
  return *hull_;
}

Eigen::Isometry3d ObjectModel::BodyPoseFromObjectPose(const Eigen::Isometry3d& X_WO) const {
  return X_WO * X_OB_;
}

Eigen::Isometry3d ObjectModel::ObjectPoseFromBodyPose(const Eigen::Isometry3d& X_WB) const {
  return X_WB * X_OB_.inverse();
}

btCollisionShape& ObjectModel::bullet_shape() const {
  Decompose();
  return *bullet_shape_;
}

const std::vector<TriangleMesh>& ObjectModel::pieces() const {
  Decompose();
  return pieces_;
}

std::unique_ptr<btRigidBody> ObjectModel::MakeRigidBody(const Eigen::Isometry3d& X_WO,
                                                        double friction) const {
  if (!(std::isfinite(friction) && friction >= 0.0)) {
    throw std::invalid_argument(source_ + ": friction must be finite and >= 0");
  }
  btRigidBody::btRigidBodyConstructionInfo info(mass_kg_, nullptr, &bullet_shape(),
                                                ToBullet(principal_moments_));
  info.m_startWorldTransform = ToBullet(BodyPoseFromObjectPose(X_WO));
  info.m_friction = friction;
  info.m_restitution = 0.0;
  info.m_linearDamping = 0.0;
  info.m_angularDamping = 0.0;
  auto body = std::make_unique<btRigidBody>(info);
  body->setActivationState(DISABLE_DEACTIVATION);
  return body;
}

}  // namespace bigrasp::physics
