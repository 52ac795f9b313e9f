#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <BulletCollision/CollisionDispatch/btCollisionConfiguration.h>
#include <BulletCollision/CollisionDispatch/btCollisionCreateFunc.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btConvexInternalShape.h>

#include "bigrasp/physics/convex_decomposition.h"
#include "bigrasp/physics/triangle_mesh.h"

class btCollisionShape;
class btRigidBody;

namespace bigrasp::physics {

/// Bullet convex shape with the EXACT support function of a solid ellipsoid
/// x' A^-2 x <= 1, A = diag(a, b, c): s(d) = A^2 d / |A d| (not a sampled hull).
///
/// Margin handling: Bullet's GJK/EPA works on a "core" shape and rounds it by
/// the collision margin m. The core here is the ellipsoid with semi-axes
/// (a - m, b - m, c - m), so core + m reproduces the requested ellipsoid
/// exactly at the six axis vertices and to within a few micrometres elsewhere
/// (the offset of an ellipsoid is not an ellipsoid; the test measures the
/// deviation). localGetSupportingVertex() includes the margin,
/// localGetSupportingVertexWithoutMargin() is the core. The AABB is exact
/// (half-extent along world axis i: sqrt(sum_j (R_ij a_j)^2)), the inertia is
/// the solid ellipsoid's about its centre. Local scaling multiplies the
/// semi-axes. Shape type CUSTOM_CONVEX_SHAPE_TYPE.
class EllipsoidShape : public btConvexInternalShape {
 public:
  BT_DECLARE_ALIGNED_ALLOCATOR();

  /// semi_axes_m: (a, b, c) in m, each > margin_m; margin_m >= 0 (m).
  /// Throws std::invalid_argument otherwise.
  EllipsoidShape(const Eigen::Vector3d& semi_axes_m, double margin_m);

  /// Full semi-axes (core + margin), m.
  Eigen::Vector3d semi_axes_m() const;
  /// Core semi-axes (full - margin), m.
  Eigen::Vector3d core_semi_axes_m() const;

  btVector3 localGetSupportingVertexWithoutMargin(const btVector3& vec) const override;
  void batchedUnitVectorGetSupportingVertexWithoutMargin(const btVector3* vectors,
                                                         btVector3* supportVerticesOut,
                                                         int numVectors) const override;
  void getAabb(const btTransform& t, btVector3& aabbMin, btVector3& aabbMax) const override;
  void calculateLocalInertia(btScalar mass, btVector3& inertia) const override;
  void setLocalScaling(const btVector3& scaling) override;
  /// Changing the margin keeps the full semi-axes and moves the core.
  void setMargin(btScalar margin) override;
  const char* getName() const override { return "BigraspEllipsoid"; }

 private:
  btVector3 full_semi_axes_;  // unscaled full semi-axes, m
};

class ContactQuery;

/// The Bullet shape of a mesh object: the btConvexHullShape of its hull (for every collider that
/// is not a fingertip sphere) that also carries the exact query of the mesh itself (FCL BVH,
/// contact_query.h), which SphereMeshCreateFunc uses for fingertip spheres. The hull's points
/// are in the body frame B; X_OB maps B to the mesh frame O of the query.
///
/// It also keeps support planes of the hull and of the mesh in fixed directions (a k-DOP), from
/// which a conservative lower bound of the distance to another collider is a few hundred flops
/// instead of GJK's repeated passes over every hull point: pairs provably farther apart than
/// their manifold's contact breaking threshold skip the narrow phase (ConvexMeshHullCreateFunc,
/// SphereMeshCreateFunc), which would have added no contact point for them.
class MeshHullShape : public btConvexHullShape {
 public:
  BT_DECLARE_ALIGNED_ALLOCATOR();
  MeshHullShape(std::shared_ptr<const ContactQuery> query, const Eigen::Isometry3d& X_OB);
  const ContactQuery& query() const { return *query_; }
  const Eigen::Isometry3d& X_OB() const { return X_OB_; }

  /// Computes the support planes from the hull's current points and margin and from the mesh
  /// vertices p_O (mesh frame O). Call after the last addPoint / setMargin; until then the
  /// bounds below are -inf (nothing is skipped).
  void UpdateSupportPlanes(const std::vector<Eigen::Vector3d>& mesh_vertices_O);

  /// Gives the support function the hull's edges, from its triangles (indices into the points,
  /// in the order they were added). Without them it scans every point, as btConvexHullShape
  /// does; with them it walks the edges uphill from the best of the support planes' vertices.
  /// Both give the point of the largest dot product: on a convex polytope a vertex none of whose
  /// neighbours is higher is a global maximum. Throws std::invalid_argument for an index out of
  /// range.
  void SetHullTriangles(const std::vector<Eigen::Vector3i>& triangles);

  /// The hull point farthest along `direction` (B), without the margin; the edge walk once
  /// SetHullTriangles was called. Shape type CUSTOM_POLYHEDRAL_SHAPE_TYPE, so that Bullet's GJK
  /// calls this instead of its inline scan of a btConvexHullShape's points.
  btVector3 localGetSupportingVertexWithoutMargin(const btVector3& direction) const override;

  /// A lower bound (m) of the distance between this shape (the hull core with its margin) and
  /// `other` (with its margin) whose frame C is at X_BC in this shape's frame B; <= 0 when they
  /// may touch. Exact arithmetic would give the width of a separating slab along one of the
  /// fixed directions; rounding is far below ObjectModel's margins.
  /// `direction`, when given, receives the index of the fixed direction that gave the bound.
  double SeparationLowerBound(const btConvexShape& other, const btTransform& X_BC,
                              int* direction = nullptr) const;
  /// The same lower bound from one fixed direction (an index SeparationLowerBound gave): the
  /// width of the slab between this shape and `other` along it, or less than 0.
  double SlabSeparation(int direction, const btConvexShape& other, const btTransform& X_BC) const;

  /// With a convex decomposition (MeshPieceShape children beside this hull in one compound), the
  /// hull only carries the exact mesh query for spheres and collides with nothing else
  /// (ConvexMeshHullCreateFunc gives other pairs no contact).
  void set_spheres_only(bool spheres_only) { spheres_only_ = spheres_only; }
  bool spheres_only() const { return spheres_only_; }

  /// A lower bound (m) of the distance from the point p_B (frame B) to the MESH surface when
  /// p_B is outside the mesh, from the mesh's own support planes (the Bullet hull may lie up to
  /// a grid cell inside the mesh, see ConvexHull); <= 0 when p_B may be inside or on it.
  double MeshDistanceLowerBound(const btVector3& p_B) const;

 private:
  std::shared_ptr<const ContactQuery> query_;
  Eigen::Isometry3d X_OB_;
  btAlignedObjectArray<btVector3> directions_B_;  // unit, fixed
  std::vector<double> hull_support_;  // max over hull points of p.u + margin, per direction
  std::vector<double> mesh_support_;  // max over mesh vertices of p_B.u, per direction
  std::vector<int> support_vertex_;   // the hull point of hull_support_, per direction
  // The hull's vertex graph (compressed rows): the neighbours of point i are
  // neighbours_[neighbour_begin_[i] .. neighbour_begin_[i + 1]).
  std::vector<int> neighbour_begin_;
  std::vector<int> neighbours_;
  bool spheres_only_ = false;
};

/// One convex piece of a decomposed mesh object (ConvexDecomposition), in the body frame B. It
/// collides with every collider except spheres: those touch the exact mesh through the object's
/// spheres-only MeshHullShape (SphereMeshCreateFunc gives a sphere-piece pair no contact), so
/// that a fingertip has one contact, on the mesh, whatever the pieces near it.
class MeshPieceShape : public btConvexHullShape {
 public:
  BT_DECLARE_ALIGNED_ALLOCATOR();
};

/// Bullet collision-algorithm factory for a convex collider that is not a sphere (a box or
/// cylinder of a hand link) against a MeshHullShape, in either order: Bullet's own algorithm for
/// the pair (from `configuration`), except that after its first call it is skipped while
/// MeshHullShape::SeparationLowerBound exceeds the manifold's contact breaking threshold, when it
/// could not add a contact point (btManifoldResult::addContactPoint refuses deeper points than
/// that threshold, and GJK's distance is never below the true one); then only the manifold's
/// existing points are refreshed, as Bullet does. Same manifolds, same points, bit for bit.
/// Why: the hand links inside the bottle's bounding box would run GJK against its hull (about
/// 1.5k points) in every step, though most are millimetres away.
/// Register for (t, CUSTOM_POLYHEDRAL_SHAPE_TYPE) and the reverse, for convex types t other than
/// the sphere; `configuration` must outlive this object.
class ConvexMeshHullCreateFunc : public btCollisionAlgorithmCreateFunc {
 public:
  explicit ConvexMeshHullCreateFunc(btCollisionConfiguration* configuration);
  btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& info,
                                                 const btCollisionObjectWrapper* body0,
                                                 const btCollisionObjectWrapper* body1) override;

 private:
  btCollisionConfiguration* configuration_;
};

/// Bullet collision-algorithm factory for a btSphereShape (a fingertip) against a `Surface`, an
/// EllipsoidShape or a MeshHullShape, in either order: one contact point from the exact closest
/// point of the surface (the ellipsoid, or the MESH, not its hull) to the sphere centre, with
/// the normal the grasp planner uses (ClosestPointOnEllipsoid's analytic normal,
/// ContactQuery::ProjectToSurface), so that Bullet pushes where and along what the GFO problem
/// assumed. Why: Bullet's GJK stops early on the smooth ellipsoid and approximates the mesh by
/// its shrunk hull, which moves contacts and turns normals by more than the friction reserve a
/// Phi_0-optimal plan has (docs/measurements.md). Other pairs go to `fallback`
/// (Bullet's convex-convex algorithm), which must outlive this object. Register for
/// (SPHERE_SHAPE_PROXYTYPE, CUSTOM_CONVEX_SHAPE_TYPE) (ellipsoid) or (SPHERE_SHAPE_PROXYTYPE,
/// CUSTOM_POLYHEDRAL_SHAPE_TYPE) (mesh; and CONVEX_HULL_SHAPE_PROXYTYPE, the pieces of a
/// decomposed mesh, which spheres do not touch) and the reverse with
/// btCollisionDispatcher::registerCollisionCreateFunc (SimulationWorld does both).
template <class Surface>
class SphereSurfaceCreateFunc : public btCollisionAlgorithmCreateFunc {
 public:
  explicit SphereSurfaceCreateFunc(btCollisionAlgorithmCreateFunc* fallback);
  btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& info,
                                                 const btCollisionObjectWrapper* body0,
                                                 const btCollisionObjectWrapper* body1) override;

 private:
  btCollisionAlgorithmCreateFunc* fallback_;
};
using SphereEllipsoidCreateFunc = SphereSurfaceCreateFunc<EllipsoidShape>;
using SphereMeshCreateFunc = SphereSurfaceCreateFunc<MeshHullShape>;
// Defined for these two surfaces in object_model.cc.
extern template class SphereSurfaceCreateFunc<EllipsoidShape>;
extern template class SphereSurfaceCreateFunc<MeshHullShape>;

/// Where a mass property of the object came from: the object's URDF (its <inertial>), the
/// scenario's keys, or the exact surface at uniform density (the ellipsoid's formula for it).
enum class PropertySource { kSurface, kUrdf, kScenario };
const char* ToString(PropertySource source);  ///< "surface" | "urdf" | "scenario"

/// The grasped object: its shape (an ellipsoid or a closed triangle mesh), mass
/// and inertia, and its Bullet collision shape.
///
/// Frames: O is the object's own frame (the mesh file's frame, or the
/// ellipsoid's centre and axes). The reference point of the grasp is the centre
/// of mass Com, p_OCom in O (zero for the ellipsoid). Bullet rigid bodies and
/// multibody bases live in a centre-of-mass, principal-axis frame B: X_OB has
/// origin p_OCom and the eigenvectors of I_Com_O as axes (identity for the
/// ellipsoid). bullet_shape() is expressed in B.
class ObjectModel {
 public:
  enum class Shape { kEllipsoid, kMesh };
  /// The Bullet shape of a mesh object: its convex hull (concavities filled), or a compound of
  /// the convex pieces of DecomposeConvex (other colliders) and the spheres-only hull (fingertip
  /// spheres, on the exact mesh). FCL queries (ContactQuery) always use the exact mesh.
  enum class MeshCollision { kConvexHull, kConvexDecomposition };

  /// A mesh object's mass properties and Bullet shape, where the uniform density of its exact
  /// surface is not what the object is (FromMesh(mesh, source, options)).
  struct MeshOptions {
    double mass_kg = 0.0;  ///< > 0 (kg)
    PropertySource mass_source = PropertySource::kScenario;
    /// The centre of mass in O (m); unset: the surface's centroid at uniform density.
    std::optional<Eigen::Vector3d> p_OCom;
    PropertySource com_source = PropertySource::kScenario;  ///< of a set p_OCom
    /// The inertia about the centre of mass, axes of O (kg m^2), for mass_kg; unset: the
    /// surface's at uniform density (about its centroid, moved with the centre of mass).
    std::optional<Eigen::Matrix3d> I_Com_O;
    PropertySource inertia_source = PropertySource::kScenario;  ///< of a set I_Com_O
    /// Bullet's shape when no pieces are given.
    MeshCollision collision = MeshCollision::kConvexHull;
    /// The limits of the decomposition with kConvexDecomposition. It is computed (or read from
    /// the cache) on the first call of bullet_shape() or pieces(), not by FromMesh.
    ConvexDecompositionOptions decomposition;
    /// Convex pieces in O for Bullet (each is replaced by its convex hull): when non-empty, the
    /// compound of them and the spheres-only hull, as for kConvexDecomposition, and `collision`
    /// is not used. A piece of fewer than 4 points or a flat one is a MeshError.
    std::vector<TriangleMesh> collision_pieces;
    /// Where the pieces came from (a file), for reports.
    std::string collision_source;
    /// The friction coefficient the object's description gives (a URDF's lateral_friction);
    /// reported, not used by the plan or by Bullet.
    std::optional<double> lateral_friction;

    bool IsValid(std::string* why) const;
  };

  /// Bullet collision margin used by every object shape (m). Small and known,
  /// and folded into the core so Bullet's rounded surface matches the object:
  /// the ellipsoid's core has semi-axes reduced by it; the mesh hull's faces
  /// are moved inward by it (ConvexHull(mesh, margin)), so the Bullet surface
  /// lies on the hull's faces and rounds its edges and corners with this radius.
  static constexpr double kBulletMarginM = 0.5e-3;
  /// Mesh hulls with more vertices than this are not shrunk by the margin (and
  /// get no polyhedral contact features): Bullet's shrinking is too slow for
  /// them. See bullet_surface_offset_m().
  static constexpr int kMaxShrunkHullVertices = 2000;

  /// A solid ellipsoid with semi-axes (a, b, c) in m along O's x, y, z (the
  /// rugby ball: a prolate spheroid (0.14, 0.09, 0.09)). Throws
  /// std::invalid_argument unless every semi-axis is finite and > 2 *
  /// kBulletMarginM and mass_kg is finite and > 0.
  static ObjectModel Ellipsoid(const Eigen::Vector3d& semi_axes_m, double mass_kg);

  /// A closed triangle mesh from an OBJ or STL file (LoadTriangleMesh; the
  /// options' require_closed must stay true). Throws MeshError for bad files
  /// and std::invalid_argument for a bad mass.
  static ObjectModel FromMeshFile(const std::string& path, double mass_kg,
                                  const MeshLoadOptions& options = {});

  /// A closed triangle mesh already in memory; `source` names it in errors.
  static ObjectModel FromMesh(TriangleMesh mesh, double mass_kg, const std::string& source);

  /// The same with the choice of Bullet shape (MeshCollision).
  static ObjectModel FromMesh(TriangleMesh mesh, double mass_kg, const std::string& source,
                              MeshCollision collision);
  static ObjectModel FromMeshFile(const std::string& path, double mass_kg, MeshCollision collision);

  /// A closed triangle mesh in O with the mass properties and Bullet shape of `options`
  /// (MeshOptions). The Bullet body frame B has its origin at the centre of mass and the
  /// principal axes of the inertia, whichever gave them. Throws MeshError (a mesh that is not
  /// closed, a bad piece) and std::invalid_argument (options that are not valid, naming the
  /// field).
  static ObjectModel FromMesh(TriangleMesh mesh, const std::string& source,
                              const MeshOptions& options);

  /// The Bullet shape kind of a mesh object (kConvexHull for an ellipsoid).
  MeshCollision mesh_collision() const { return mesh_collision_; }
  /// The convex pieces (in O) of a decomposed mesh object; empty otherwise. Computes a
  /// pending decomposition (see bullet_shape()).
  const std::vector<TriangleMesh>& pieces() const;

  ObjectModel(ObjectModel&&) noexcept;
  ObjectModel& operator=(ObjectModel&&) noexcept;
  ~ObjectModel();

  Shape shape() const { return shape_; }
  /// "ellipsoid" or the mesh file path / source name.
  const std::string& source() const { return source_; }
  /// Semi-axes (m); only for Shape::kEllipsoid (throws std::logic_error otherwise).
  const Eigen::Vector3d& semi_axes_m() const;
  /// The mesh in O; only for Shape::kMesh (throws std::logic_error otherwise).
  const TriangleMesh& mesh() const;
  /// Convex hull of the mesh in O; only for Shape::kMesh.
  const TriangleMesh& hull() const;

  /// Where mass_kg(), p_OCom() and I_Com_O() came from.
  PropertySource mass_source() const { return mass_source_; }
  PropertySource com_source() const { return com_source_; }
  PropertySource inertia_source() const { return inertia_source_; }
  /// The file the Bullet pieces came from; empty when they were computed (or for a hull).
  const std::string& collision_source() const { return collision_source_; }
  /// The friction coefficient the object's description gives (MeshOptions::lateral_friction).
  const std::optional<double>& lateral_friction() const { return lateral_friction_; }

  double mass_kg() const { return mass_kg_; }
  double volume_m3() const { return volume_m3_; }
  /// Centre of mass in O (m).
  const Eigen::Vector3d& p_OCom() const { return p_OCom_; }
  /// Inertia about the CoM expressed in O (kg m^2). Ellipsoid: diag(m/5 (b^2 +
  /// c^2), m/5 (a^2 + c^2), m/5 (a^2 + b^2)); mesh: ComputeMassProperties.
  const Eigen::Matrix3d& I_Com_O() const { return I_Com_O_; }

  /// Pose of the Bullet body frame B (CoM, principal axes, right-handed) in O.
  const Eigen::Isometry3d& X_OB() const { return X_OB_; }
  /// Principal moments (kg m^2): the diagonal inertia in B that Bullet takes.
  const Eigen::Vector3d& principal_moments() const { return principal_moments_; }
  /// X_WB = X_WO * X_OB: the transform to give Bullet for an object pose X_WO.
  Eigen::Isometry3d BodyPoseFromObjectPose(const Eigen::Isometry3d& X_WO) const;
  /// X_WO = X_WB * X_OB^-1: the object pose from a Bullet body transform.
  Eigen::Isometry3d ObjectPoseFromBodyPose(const Eigen::Isometry3d& X_WB) const;

  /// The Bullet collision shape, expressed in B, owned by this model (it must
  /// outlive every body using it). Ellipsoid: EllipsoidShape. Mesh: a
  /// btConvexHullShape of the mesh's convex hull shrunk by kBulletMarginM, with
  /// that margin and polyhedral features initialised (CONVEX: concavities of
  /// the mesh are filled in Bullet; no convex decomposition is done). Hulls of
  /// more than kMaxShrunkHullVertices vertices are not shrunk. With kConvexDecomposition the
  /// first call computes the decomposition (DecomposeConvex, or its cache) and builds the
  /// compound; it throws MeshError (naming source()) when the decomposition fails or exceeds
  /// its limits. Thread-safe.
  btCollisionShape& bullet_shape() const;

  /// How far Bullet's collision surface lies outside the true surface (m),
  /// beyond the known deviations: 0 for the ellipsoid (within 12 um, see
  /// EllipsoidShape) and for shrunk mesh hulls (within Bullet's hull grid,
  /// extent / 10216); kBulletMarginM for hulls over kMaxShrunkHullVertices.
  double bullet_surface_offset_m() const { return bullet_surface_offset_m_; }

  /// A dynamic rigid body (mass, principal moments, bullet_shape()) at object
  /// pose X_WO, with the given friction coefficient (>= 0; Bullet multiplies
  /// the two bodies' coefficients unless a combine callback is set), zero
  /// restitution, zero damping, deactivation disabled. The caller adds it to a
  /// world and must remove it before freeing it. Its motion state is null; use
  /// getWorldTransform() and ObjectPoseFromBodyPose().
  std::unique_ptr<btRigidBody> MakeRigidBody(const Eigen::Isometry3d& X_WO, double friction) const;

 private:
  ObjectModel();
  // Makes the Bullet shape the compound of the spheres-only hull and `pieces` (in O, convex).
  void UsePieces(std::vector<TriangleMesh> pieces) const;
  // Computes the decomposition that FromMesh left pending, once.
  void Decompose() const;

  // A decomposition to compute on first use, and the lock of that computation.
  struct PendingDecomposition {
    ConvexDecompositionOptions options;
    std::mutex mutex;
    bool done = false;
  };

  Shape shape_ = Shape::kEllipsoid;
  std::string source_;
  Eigen::Vector3d semi_axes_m_ = Eigen::Vector3d::Zero();
  std::unique_ptr<TriangleMesh> mesh_;
  std::unique_ptr<TriangleMesh> hull_;
  double mass_kg_ = 0.0;
  double volume_m3_ = 0.0;
  Eigen::Vector3d p_OCom_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_Com_O_ = Eigen::Matrix3d::Zero();
  Eigen::Isometry3d X_OB_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d principal_moments_ = Eigen::Vector3d::Zero();
  // Set once by Decompose (under its lock) for a pending decomposition.
  mutable std::unique_ptr<btCollisionShape> bullet_shape_;
  // With a decomposition: the compound's children (the spheres-only hull, the pieces).
  mutable std::vector<std::unique_ptr<btCollisionShape>> bullet_children_;
  MeshCollision mesh_collision_ = MeshCollision::kConvexHull;
  mutable std::vector<TriangleMesh> pieces_;
  std::unique_ptr<PendingDecomposition> pending_decomposition_;
  double bullet_surface_offset_m_ = 0.0;
  PropertySource mass_source_ = PropertySource::kScenario;
  PropertySource com_source_ = PropertySource::kSurface;
  PropertySource inertia_source_ = PropertySource::kSurface;
  std::string collision_source_;
  std::optional<double> lateral_friction_;
};

/// Inertia about the centre of a solid ellipsoid with semi-axes (a, b, c) m and
/// mass_kg: diag(m/5 (b^2 + c^2), m/5 (a^2 + c^2), m/5 (a^2 + b^2)) (kg m^2).
Eigen::Matrix3d SolidEllipsoidInertia(const Eigen::Vector3d& semi_axes_m, double mass_kg);

}  // namespace bigrasp::physics
