#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "bigrasp/physics/mesh_creases.h"
#include "bigrasp/physics/object_model.h"

namespace bigrasp::physics {

/// Options of ContactQuery::Query.
struct ContactQueryOptions {
  /// A fingertip sphere whose signed distance to the object is <= this counts as
  /// in contact (m). 0.5 mm: five times the 0.1 mm to which auto-close bisects
  /// the contact, so a bisected contact is always found; far above the query's
  /// own error (< 1e-9 m ellipsoid, < 1e-9 m mesh); equal to the Bullet margin
  /// kBulletMarginM; and small against the 9-14 cm object, so a gap this size
  /// moves a contact's moment arm by < 0.6 %. Must be finite and >= 0.
  double contact_tolerance_m = 0.5e-3;

  /// Which engine computes the answer.
  enum class Method {
    /// Default. Ellipsoid: closest point by the exact 1-D root find on the
    /// ellipsoid (Eberly), normal from the analytic gradient of x'A^-2x.
    /// Mesh: FCL BVH (OBBRSS) closest point to the sphere centre, inside/outside
    /// by the angle-weighted pseudo-normal of the closest feature.
    kExact,
    /// FCL sphere-vs-shape distance (enable_nearest_points,
    /// enable_signed_distance, FCL's own GJK solver GST_INDEP) and, on
    /// penetration, fcl::collide with enable_contact. For cross-checks: on the
    /// ellipsoid FCL's GJK/EPA is far from exact (contact_query_test prints
    /// the measured errors); on a mesh it cannot see a sphere wholly inside.
    kFclShapes,
  };
  Method method = Method::kExact;

  bool IsValid(std::string* why) const;
};

/// A fingertip sphere against the object, world frame W.
struct SphereContact {
  /// Distance between the sphere and the object surface (m); negative when they
  /// overlap (minus the penetration depth).
  double signed_distance_m = 0.0;
  /// Contact point C: the point of the object surface closest to the sphere
  /// centre (m, world).
  Eigen::Vector3d p_WC = Eigen::Vector3d::Zero();
  /// Unit normal at C pointing INTO the object: the direction the finger may
  /// push (docs/maths.md). Ellipsoid: -grad(x'A^-2x)/|grad| at C, exact. Mesh: the
  /// direction from the sphere centre to C (outside), or the inward face /
  /// pseudo-normal when the centre is on the surface or that direction is
  /// ill-defined (|centre - C| < 1e-12 m).
  Eigen::Vector3d nhat_W = Eigen::Vector3d::UnitZ();
  /// Point of the sphere nearest the object (deepest inside it on overlap):
  /// p_WSphere + radius * nhat_W (m, world).
  Eigen::Vector3d p_WS_nearest = Eigen::Vector3d::Zero();
  /// signed_distance_m <= options.contact_tolerance_m.
  bool in_contact = false;
};

/// Closest point of the object surface to a point, object frame O.
struct SurfaceProjection {
  Eigen::Vector3d p_OS = Eigen::Vector3d::Zero();  ///< surface point S closest to the query (m)
  Eigen::Vector3d nhat_O_out = Eigen::Vector3d::UnitZ();  ///< OUTWARD unit normal at S
  double signed_distance_m = 0.0;  ///< query point's distance to the surface, < 0 inside (m)
};

/// The triangles of a mesh that can hold the closest surface point of any point within
/// radius_m of p_O_center (ContactQuery::ProjectToSurface with a cache): for a point that moves
/// little between queries, such as a fingertip centre in a hold. Empty (valid = false) until the
/// first query; one per moving point.
struct MeshProjectionCache {
  /// The ball a cache serves (m): the fingertips of a hold move micrometres, the pose case of
  /// the robustness suite about half a millimetre.
  static constexpr double kRadiusM = 1e-3;
  bool valid = false;
  Eigen::Vector3d p_O_center = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
  std::vector<int> triangles;  ///< every triangle within d(p_O_center) + 2 radius_m of it
};

/// Fingertip-sphere contact queries against one object. Builds the FCL
/// geometry once (fcl::Ellipsoidd, or fcl::BVHModel<OBBRSSd> of the mesh);
/// copies what it needs, so it does not borrow the ObjectModel. Thread-safe
/// for concurrent const calls.
class ContactQuery {
 public:
  explicit ContactQuery(const ObjectModel& object);
  ~ContactQuery();
  ContactQuery(ContactQuery&&) noexcept;
  ContactQuery& operator=(ContactQuery&&) noexcept;

  /// The sphere of radius_m (> 0) centred at p_WSphere against the object at
  /// pose X_WO. Throws std::invalid_argument for a bad radius / non-finite input
  /// or invalid options.
  SphereContact Query(const Eigen::Isometry3d& X_WO, const Eigen::Vector3d& p_WSphere,
                      double radius_m, const ContactQueryOptions& options = {}) const;

  /// Closest surface point to p_O (object frame), with the outward normal and
  /// the signed distance (< 0 inside). Exact method (see ContactQueryOptions).
  SurfaceProjection ProjectToSurface(const Eigen::Vector3d& p_O) const;
  /// The same from the triangles of `cache` (a mesh; rebuilt by one pass over the mesh when p_O
  /// has left its ball), without FCL's tree: the same closest point, bar the choice between
  /// triangles at the same distance (they share the point; its rounding may differ). An
  /// ellipsoid ignores the cache. The cache is the caller's (not shared between threads).
  SurfaceProjection ProjectToSurface(const Eigen::Vector3d& p_O, MeshProjectionCache* cache) const;

  /// The contact point for a target at the surface point p_OS under the crease rule
  /// (MeshCreases::Place). At a crease it goes onto the face whose normal is closest to the
  /// direction of p_OS from the centre of mass (the ray along which SurfacePoint places
  /// angle targets): the face the object presents to that ray. An ellipsoid has no creases:
  /// p_OS itself, shift 0.
  CreasePlacement PlaceOffCreases(const Eigen::Vector3d& p_OS, const CreaseClearance& rule) const;

  /// Signed distance of p_O to the surface (m, < 0 inside).
  double SurfaceDistance(const Eigen::Vector3d& p_O) const;

  /// A surface point in O given by two angles (rad), for contact targets.
  /// Ellipsoid: the parametric point (a cos(el) cos(az), b cos(el) sin(az),
  /// c sin(el)). Mesh: where the ray from p_OCom in direction (cos(el) cos(az),
  /// cos(el) sin(az), sin(el)) last leaves the surface. Throws std::runtime_error
  /// if the ray misses (cannot happen for a closed mesh around its CoM).
  Eigen::Vector3d SurfacePoint(double azimuth_rad, double elevation_rad) const;

  ObjectModel::Shape shape() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Closest point on the ellipsoid surface x'A^-2x = 1 (A = diag(semi_axes_m)) to
/// p (any point, inside or outside), by the robust bisection root find of
/// Eberly ("Distance from a point to an ellipse, an ellipsoid, or a
/// hyperellipsoid"), accurate to a few ulps of the semi-axes.
Eigen::Vector3d ClosestPointOnEllipsoid(const Eigen::Vector3d& semi_axes_m,
                                        const Eigen::Vector3d& p);

/// Outward unit normal of the ellipsoid at (or, for off-surface p, of the level
/// set through) p: A^-2 p / |A^-2 p|.
Eigen::Vector3d EllipsoidOutwardNormal(const Eigen::Vector3d& semi_axes_m,
                                       const Eigen::Vector3d& p);

/// The parametric ellipsoid point (a cos(el) cos(az), b cos(el) sin(az), c sin(el)).
Eigen::Vector3d EllipsoidSurfacePoint(const Eigen::Vector3d& semi_axes_m, double azimuth_rad,
                                      double elevation_rad);

}  // namespace bigrasp::physics
