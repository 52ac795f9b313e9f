// The mesh objects of ObjectModel: their mass properties (the surface's at uniform density, or
// given) and their Bullet shape (the hull, or a compound of convex pieces).

#include <BulletCollision/CollisionShapes/btCompoundShape.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "bigrasp/gfo/internal/fail.h"
#include "bigrasp/physics/contact_query.h"
#include "bigrasp/physics/convex_decomposition.h"
#include "bigrasp/physics/internal/bullet_eigen_conversions.h"
#include "bigrasp/physics/object_model.h"
#include "bigrasp/physics/object_urdf.h"

namespace bigrasp::physics {
namespace {

using bigrasp::internal::Fail;
using internal::ToBullet;

void ThrowIfInvalid(const ObjectModel::MeshOptions& options, const std::string& source) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(source + ": " + why);
}

}  // namespace

const char* ToString(PropertySource source) {
  switch (source) {
    case PropertySource::kSurface:
      return "surface";
    case PropertySource::kUrdf:
      return "urdf";
    case PropertySource::kScenario:
      return "scenario";
  }
  return "unknown";
}

bool ObjectModel::MeshOptions::IsValid(std::string* why) const {
  if (!(std::isfinite(mass_kg) && mass_kg > 0.0)) {
    return Fail(why, "mass_kg must be finite and > 0, got " + std::to_string(mass_kg));
  }
  if (p_OCom && !p_OCom->allFinite()) return Fail(why, "center_of_mass: not finite");
  if (I_Com_O) {
    const std::string problem = CheckInertia(*I_Com_O);
    if (!problem.empty()) return Fail(why, "inertia: " + problem);
  }
  if (lateral_friction && !(std::isfinite(*lateral_friction) && *lateral_friction >= 0.0)) {
    return Fail(why, "lateral_friction: must be finite and >= 0");
  }
  return true;
}

ObjectModel ObjectModel::FromMeshFile(const std::string& path, double mass_kg,
                                      const MeshLoadOptions& options) {
  if (!options.require_closed) {
    throw std::invalid_argument(path + ": an object mesh must be closed (require_closed = true)");
  }
  MeshOptions mesh_options;
  mesh_options.mass_kg = mass_kg;
  ThrowIfInvalid(mesh_options, path);
  return FromMesh(LoadTriangleMesh(path, options), path, mesh_options);
}

ObjectModel ObjectModel::FromMeshFile(const std::string& path, double mass_kg,
                                      MeshCollision collision) {
  MeshOptions mesh_options;
  mesh_options.mass_kg = mass_kg;
  mesh_options.collision = collision;
  ThrowIfInvalid(mesh_options, path);
  return FromMesh(LoadTriangleMesh(path, MeshLoadOptions()), path, mesh_options);
}

ObjectModel ObjectModel::FromMesh(TriangleMesh mesh, double mass_kg, const std::string& source,
                                  MeshCollision collision) {
  MeshOptions options;
  options.mass_kg = mass_kg;
  options.collision = collision;
  return FromMesh(std::move(mesh), source, options);
}

ObjectModel ObjectModel::FromMesh(TriangleMesh mesh, double mass_kg, const std::string& source) {
  MeshOptions options;
  options.mass_kg = mass_kg;
  return FromMesh(std::move(mesh), source, options);
}

void ObjectModel::Decompose() const {
  if (pending_decomposition_ == nullptr) return;
  std::lock_guard<std::mutex> lock(pending_decomposition_->mutex);
  if (pending_decomposition_->done) return;
  try {
    UsePieces(DecomposeConvex(*mesh_, pending_decomposition_->options).pieces);
  } catch (const MeshError& e) {
    std::string what = e.what();
    const std::string own = e.source() + ": ";
    if (what.compare(0, own.size(), own) == 0) what.erase(0, own.size());
    throw MeshError(source_, what);
  }
  pending_decomposition_->done = true;
}

void ObjectModel::UsePieces(std::vector<TriangleMesh> pieces) const {
  pieces_ = std::move(pieces);
  // The compound, in B: the hull (spheres only, with the exact mesh query) and the pieces,
  // each shrunk by the margin like the hull so that Bullet's rounded surface lies on its faces.
  auto compound = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/true,
                                                    static_cast<int>(pieces_.size()) + 1);
  auto* hull = static_cast<MeshHullShape*>(bullet_shape_.get());
  hull->set_spheres_only(true);
  compound->addChildShape(btTransform::getIdentity(), hull);
  bullet_children_.push_back(std::move(bullet_shape_));
  const Eigen::Isometry3d X_BO = X_OB_.inverse();
  for (const TriangleMesh& piece : pieces_) {
    auto shape = std::make_unique<MeshPieceShape>();
    const TriangleMesh core = ConvexHull(piece, kBulletMarginM);
    for (const Eigen::Vector3d& p_O : core.vertices) shape->addPoint(ToBullet(X_BO * p_O), false);
    shape->recalcLocalAabb();
    shape->setMargin(kBulletMarginM);
    shape->initializePolyhedralFeatures();
    compound->addChildShape(btTransform::getIdentity(), shape.get());
    bullet_children_.push_back(std::move(shape));
  }
  bullet_shape_ = std::move(compound);
}

ObjectModel ObjectModel::FromMesh(TriangleMesh mesh, const std::string& source,
                                  const MeshOptions& options) {
  ThrowIfInvalid(options, source);
  CheckClosedManifold(mesh, source);
  MassProperties props;
  try {
    props = ComputeMassProperties(mesh);
  } catch (const MeshError& e) {
    throw MeshError(source, e.what());
  }
  ObjectModel model;
  model.shape_ = Shape::kMesh;
  model.source_ = source;
  model.mass_kg_ = options.mass_kg;
  model.mass_source_ = options.mass_source;
  model.volume_m3_ = props.volume_m3;
  model.p_OCom_ = options.p_OCom.value_or(props.p_OCom);
  model.com_source_ = options.p_OCom ? options.com_source : PropertySource::kSurface;
  model.I_Com_O_ = options.I_Com_O.value_or(props.InertiaAboutCom(options.mass_kg));
  model.inertia_source_ = options.I_Com_O ? options.inertia_source : PropertySource::kSurface;
  model.lateral_friction_ = options.lateral_friction;

  // Bullet needs a diagonal inertia: B's axes are the principal axes.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(model.I_Com_O_);
  Eigen::Matrix3d R_OB = eig.eigenvectors();
  if (R_OB.determinant() < 0.0) R_OB.col(2) = -R_OB.col(2);
  model.principal_moments_ = eig.eigenvalues();
  model.X_OB_.linear() = R_OB;
  model.X_OB_.translation() = model.p_OCom_;

  model.mesh_ = std::make_unique<TriangleMesh>(std::move(mesh));
  try {
    model.hull_ = std::make_unique<TriangleMesh>(ConvexHull(*model.mesh_));
    // Bullet's face shrinking and polyhedral feature extraction grow
    // super-linearly with the hull (measured: 20 s and 2.5 min for a
    // 29k-vertex hull); above kMaxShrunkHullVertices the exact hull is the core
    // and Bullet's surface lies kBulletMarginM outside it.
    const bool shrink = model.hull_->num_vertices() <= kMaxShrunkHullVertices;
    const TriangleMesh core = shrink ? ConvexHull(*model.mesh_, kBulletMarginM) : *model.hull_;
    model.bullet_surface_offset_m_ = shrink ? 0.0 : kBulletMarginM;
    // The query reads the shape, the centre of mass and the mesh, all set by now.
    auto shape =
        std::make_unique<MeshHullShape>(std::make_shared<const ContactQuery>(model), model.X_OB_);
    const Eigen::Isometry3d X_BO = model.X_OB_.inverse();
    for (const Eigen::Vector3d& p_O : core.vertices) shape->addPoint(ToBullet(X_BO * p_O), false);
    shape->recalcLocalAabb();
    shape->setMargin(kBulletMarginM);
    if (shrink) shape->initializePolyhedralFeatures();
    shape->UpdateSupportPlanes(model.mesh_->vertices);
    shape->SetHullTriangles(core.triangles);
    model.bullet_shape_ = std::move(shape);
  } catch (const MeshError& e) {
    throw MeshError(source, e.what());
  }
  if (!options.collision_pieces.empty()) {
    std::vector<TriangleMesh> hulls;
    for (size_t i = 0; i < options.collision_pieces.size(); ++i) {
      try {
        hulls.push_back(ConvexHull(options.collision_pieces[i]));
      } catch (const MeshError& e) {
        throw MeshError(options.collision_source.empty() ? source : options.collision_source,
                        "collision piece " + std::to_string(i) + ": " + e.what());
      }
    }
    model.collision_source_ = options.collision_source;
    model.mesh_collision_ = MeshCollision::kConvexDecomposition;
    model.UsePieces(std::move(hulls));
  } else if (options.collision == MeshCollision::kConvexDecomposition) {
    std::string why;
    if (!options.decomposition.IsValid(&why)) {
      throw std::invalid_argument(source + ": decomposition: " + why);
    }
    model.mesh_collision_ = MeshCollision::kConvexDecomposition;
    model.pending_decomposition_ = std::make_unique<PendingDecomposition>();
    model.pending_decomposition_->options = options.decomposition;
  }
  return model;
}

}  // namespace bigrasp::physics
