#include "bigrasp/physics/urdf_loader.h"

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btEmptyShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "bigrasp/gfo/internal/fail.h"
#include "bigrasp/physics/internal/bullet_eigen_conversions.h"
#include "bigrasp/physics/internal/urdf_parse.h"
#include "bigrasp/physics/triangle_mesh.h"

namespace bigrasp::physics {

using bigrasp::internal::Fail;

namespace {

namespace fs = std::filesystem;
using internal::JointFileOrder;
using internal::ParseUrdfOrThrow;
using internal::ToBullet;
using internal::ToBulletQuaternion;
using internal::ToIsometry;

// --- small geometry helpers -----------------------------------------------------------------

/// Mass, centre of mass and inertia about the CoM, all in the link frame L.
struct MassInertia {
  double mass = 0.0;
  Eigen::Vector3d p_LCom = Eigen::Vector3d::Zero();
  Eigen::Matrix3d I_Com_L = Eigen::Matrix3d::Zero();  // about the CoM, axes of L
};

// Sum of rigidly attached mass distributions (parallel-axis theorem).
MassInertia Combine(const std::vector<MassInertia>& parts) {
  MassInertia total;
  for (const MassInertia& p : parts) total.mass += p.mass;
  if (total.mass <= 0.0) return total;
  for (const MassInertia& p : parts) total.p_LCom += p.mass * p.p_LCom;
  total.p_LCom /= total.mass;
  for (const MassInertia& p : parts) {
    const Eigen::Vector3d d = p.p_LCom - total.p_LCom;
    total.I_Com_L +=
        p.I_Com_L + p.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  return total;
}

std::string LinkWhere(const std::string& path, const std::string& link) {
  return path + ": link '" + link + "'";
}

// --- collision geometry ---------------------------------------------------------------------

struct BuiltGeometry {
  std::unique_ptr<btCollisionShape> shape;  // in the geometry frame G
  LinkGeometry description;
  MassInertia unit_density;  // mass properties at density 1 kg/m^3, in the link frame
  bool open_mesh = false;    // an open mesh: unit_density is its convex hull's
  TriangleMesh hull;         // a mesh collider's convex hull
};

std::unique_ptr<btConvexHullShape> HullShape(const std::vector<Eigen::Vector3d>& points,
                                             double margin) {
  auto shape = std::make_unique<btConvexHullShape>();
  for (const Eigen::Vector3d& v : points) shape->addPoint(ToBullet(v), false);
  shape->recalcLocalAabb();
  shape->setMargin(margin);
  return shape;
}

// True when `mesh` (scaled, as read) is a closed oriented 2-manifold; a closed mesh wound
// inside-out (or turned so by a mirroring scale) is flipped to outward winding.
bool IsClosedSolid(TriangleMesh* mesh, const std::string& source) {
  try {
    CheckClosedManifold(*mesh, source);
  } catch (const MeshError&) {
    return false;
  }
  double six_volume = 0.0;
  for (const Eigen::Vector3i& t : mesh->triangles) {
    six_volume += mesh->vertices[t[0]].dot(mesh->vertices[t[1]].cross(mesh->vertices[t[2]]));
  }
  if (six_volume < 0.0) {
    for (Eigen::Vector3i& t : mesh->triangles) std::swap(t[1], t[2]);
  }
  return true;
}

MassInertia SolidInLinkFrame(double volume, const Eigen::Matrix3d& unit_I_G,
                             const Eigen::Vector3d& p_GCom, const Eigen::Isometry3d& X_LG) {
  // unit_I_G: inertia per unit mass about the solid's CoM in G axes (m^2).
  MassInertia m;
  m.mass = volume;
  m.p_LCom = X_LG * p_GCom;
  m.I_Com_L = volume * X_LG.linear() * unit_I_G * X_LG.linear().transpose();
  return m;
}

BuiltGeometry BuildGeometry(const urdf::Collision& collision, const std::string& link_name,
                            int link_index, const std::string& urdf_path,
                            const UrdfLoadOptions& options) {
  if (!collision.geometry) {
    throw UrdfError(LinkWhere(urdf_path, link_name) + ": <collision> without <geometry>");
  }
  BuiltGeometry out;
  LinkGeometry& g = out.description;
  g.link = link_name;
  g.link_index = link_index;
  g.X_LG = ToIsometry(collision.origin);
  const double margin = options.collision_margin_m;
  const urdf::Geometry& geometry = *collision.geometry;
  switch (geometry.type) {
    case urdf::Geometry::SPHERE: {
      const double r = static_cast<const urdf::Sphere&>(geometry).radius;
      if (!(r > 0.0)) throw UrdfError(LinkWhere(urdf_path, link_name) + ": sphere radius <= 0");
      g.shape = LinkGeometry::Shape::kSphere;
      g.radius_m = r;
      // A btSphereShape is all margin: its surface is exact.
      out.shape = std::make_unique<btSphereShape>(r);
      const double V = 4.0 / 3.0 * M_PI * r * r * r;
      out.unit_density = SolidInLinkFrame(V, 0.4 * r * r * Eigen::Matrix3d::Identity(),
                                          Eigen::Vector3d::Zero(), g.X_LG);
      break;
    }
    case urdf::Geometry::BOX: {
      const urdf::Vector3& d = static_cast<const urdf::Box&>(geometry).dim;
      const Eigen::Vector3d size(d.x, d.y, d.z);
      if (!(size.minCoeff() > 0.0)) {
        throw UrdfError(LinkWhere(urdf_path, link_name) + ": box size must be > 0");
      }
      g.shape = LinkGeometry::Shape::kBox;
      g.box_size_m = size;
      auto box = std::make_unique<btBoxShape>(ToBullet(Eigen::Vector3d(0.5 * size)));
      // btBoxShape::setMargin keeps the outer half-extents and shrinks the core; the margin
      // must stay below the smallest half-extent.
      box->setMargin(std::min(margin, 0.25 * size.minCoeff()));
      out.shape = std::move(box);
      const Eigen::Vector3d s2 = size.cwiseProduct(size);
      const Eigen::Vector3d unit_I(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y());
      out.unit_density = SolidInLinkFrame(size.prod(), (unit_I / 12.0).asDiagonal().toDenseMatrix(),
                                          Eigen::Vector3d::Zero(), g.X_LG);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(geometry);
      if (!(c.radius > 0.0 && c.length > 0.0)) {
        throw UrdfError(LinkWhere(urdf_path, link_name) +
                        ": cylinder radius and length must be > 0");
      }
      g.shape = LinkGeometry::Shape::kCylinder;
      g.radius_m = c.radius;
      g.length_m = c.length;
      // URDF cylinders are along z. Like boxes, Bullet keeps the outer size under setMargin.
      auto cyl = std::make_unique<btCylinderShapeZ>(btVector3(c.radius, c.radius, 0.5 * c.length));
      cyl->setMargin(std::min(margin, 0.25 * std::min(c.radius, 0.5 * c.length)));
      out.shape = std::move(cyl);
      const double r2 = c.radius * c.radius, h2 = c.length * c.length;
      const Eigen::Vector3d unit_I((3 * r2 + h2) / 12.0, (3 * r2 + h2) / 12.0, r2 / 2.0);
      out.unit_density = SolidInLinkFrame(M_PI * r2 * c.length, unit_I.asDiagonal().toDenseMatrix(),
                                          Eigen::Vector3d::Zero(), g.X_LG);
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(geometry);
      const std::string file = ResolveUrdfUri(m.filename, urdf_path, options.package_paths);
      if (!fs::is_regular_file(file)) {
        throw UrdfError(LinkWhere(urdf_path, link_name) + ": mesh file not found: " + file +
                        " (from '" + m.filename + "')");
      }
      MeshLoadOptions mesh_options;
      mesh_options.require_closed = false;  // collision meshes in the wild are often open
      TriangleMesh mesh;
      try {
        mesh = LoadTriangleMesh(file, mesh_options);
      } catch (const std::exception& e) {
        throw UrdfError(LinkWhere(urdf_path, link_name) + ": cannot load mesh " + file + ": " +
                        e.what());
      }
      const Eigen::Vector3d scale(m.scale.x, m.scale.y, m.scale.z);
      if (!(scale.allFinite() && scale.cwiseAbs().minCoeff() > 0.0)) {
        throw UrdfError(LinkWhere(urdf_path, link_name) + ": mesh " + file + ": bad scale");
      }
      for (Eigen::Vector3d& v : mesh.vertices) v = v.cwiseProduct(scale);
      // The collider is the convex hull of the vertices (a btConvexHullShape on the hull's
      // vertices only). Its margin inflates it by collision_margin_m.
      TriangleMesh hull;
      try {
        hull = ConvexHull(mesh);
      } catch (const std::exception& e) {
        throw UrdfError(LinkWhere(urdf_path, link_name) + ": mesh " + file +
                        ": no convex hull: " + e.what());
      }
      g.mesh_file = file;
      Eigen::Vector3d lo = hull.vertices.front(), hi = hull.vertices.front();
      for (const Eigen::Vector3d& v : hull.vertices) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      const Eigen::Vector3d centre = 0.5 * (lo + hi);
      double r_min = std::numeric_limits<double>::infinity(), r_max = 0.0;
      for (const Eigen::Vector3d& v : hull.vertices) {
        r_min = std::min(r_min, (v - centre).norm());
        r_max = std::max(r_max, (v - centre).norm());
      }
      if (options.sphere_mesh_tolerance > 0.0 && hull.vertices.size() >= 12 && r_max > 0.0 &&
          r_max - r_min <= options.sphere_mesh_tolerance * r_max) {
        g.shape = LinkGeometry::Shape::kSphere;
        g.radius_m = r_max;
        g.X_LG = g.X_LG * Eigen::Translation3d(centre);
        out.shape = std::make_unique<btSphereShape>(r_max);
        const double V = 4.0 / 3.0 * M_PI * r_max * r_max * r_max;
        out.unit_density = SolidInLinkFrame(V, 0.4 * r_max * r_max * Eigen::Matrix3d::Identity(),
                                            Eigen::Vector3d::Zero(), g.X_LG);
        break;
      }
      g.shape = LinkGeometry::Shape::kConvexMesh;
      g.vertices_G = hull.vertices;
      out.shape = HullShape(hull.vertices, margin);
      out.hull = hull;
      // Mass properties, used only when inertia is derived: the mesh's own (divergence theorem,
      // exact for the polyhedron) when it is closed, its hull's when it is open (an open
      // surface encloses no volume).
      MassProperties mp;
      if (IsClosedSolid(&mesh, file)) {
        mp = ComputeMassProperties(mesh);
      } else {
        mp = ComputeMassProperties(hull);
        out.open_mesh = true;
      }
      out.unit_density = SolidInLinkFrame(mp.volume_m3, mp.unit_inertia_Com, mp.p_OCom, g.X_LG);
      break;
    }
    default:
      throw UrdfError(LinkWhere(urdf_path, link_name) + ": unsupported collision geometry");
  }
  return out;
}

std::vector<urdf::CollisionSharedPtr> Collisions(const urdf::Link& link) {
  if (!link.collision_array.empty()) return link.collision_array;
  if (link.collision) return {link.collision};
  return {};
}

// --- mass properties ------------------------------------------------------------------------

MassInertia UrdfInertial(const urdf::Inertial& in, const std::string& where) {
  if (!(std::isfinite(in.mass) && in.mass >= 0.0)) throw UrdfError(where + ": mass must be >= 0");
  Eigen::Matrix3d I_I;  // about the CoM, in the <inertial><origin> frame I
  I_I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!I_I.allFinite()) throw UrdfError(where + ": non-finite inertia");
  const Eigen::Isometry3d X_LI = ToIsometry(in.origin);
  MassInertia m;
  m.mass = in.mass;
  m.p_LCom = X_LI.translation();
  m.I_Com_L = X_LI.linear() * I_I * X_LI.linear().transpose();
  return m;
}

// Principal frame of a symmetric inertia tensor: R_LC (columns = principal axes, a proper
// rotation) and the principal moments, I_L = R_LC diag(moments) R_LC^T.
void Diagonalise(const Eigen::Matrix3d& I_L, const std::string& where, Eigen::Matrix3d* R_LC,
                 Eigen::Vector3d* moments) {
  const Eigen::Matrix3d sym = 0.5 * (I_L + I_L.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(sym);
  if (eig.info() != Eigen::Success) throw UrdfError(where + ": cannot diagonalise the inertia");
  Eigen::Matrix3d V = eig.eigenvectors();           // ascending eigenvalues, orthonormal columns
  if (V.determinant() < 0.0) V.col(2) = -V.col(2);  // proper rotation (same eigenvalues)
  Eigen::Vector3d d = eig.eigenvalues();
  const double scale = std::max(d.cwiseAbs().maxCoeff(), 1e-300);
  // Rounding can leave a zero moment slightly negative; a clearly negative one is an error.
  if (d.minCoeff() < -1e-9 * scale) {
    std::ostringstream msg;
    msg << where << ": inertia is not positive semi-definite (principal moments " << d.transpose()
        << ")";
    throw UrdfError(msg.str());
  }
  *R_LC = V;
  *moments = d.cwiseMax(0.0);
}

}  // namespace

bool UrdfLoadOptions::IsValid(std::string* why) const {
  if (!X_WR.matrix().allFinite()) return Fail(why, "X_WR must be finite");
  if ((X_WR.linear().transpose() * X_WR.linear() - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
      X_WR.linear().determinant() < 0.0) {
    return Fail(why, "X_WR must be a rigid transform (orthonormal rotation)");
  }
  if (derive_inertia_density_kg_m3 &&
      !(std::isfinite(*derive_inertia_density_kg_m3) && *derive_inertia_density_kg_m3 > 0.0)) {
    return Fail(why, "derive_inertia_density_kg_m3 must be > 0");
  }
  if (derive_total_mass_kg &&
      !(std::isfinite(*derive_total_mass_kg) && *derive_total_mass_kg > 0.0)) {
    return Fail(why, "derive_total_mass_kg must be > 0");
  }
  if (derive_total_mass_kg && derive_inertia_density_kg_m3) {
    return Fail(why, "derive_total_mass_kg and derive_inertia_density_kg_m3 exclude each other");
  }
  if (default_effort_limit &&
      !(std::isfinite(*default_effort_limit) && *default_effort_limit > 0.0)) {
    return Fail(why, "default_effort_limit must be > 0");
  }
  for (const auto& [joint, limit] : effort_limits) {
    if (!(std::isfinite(limit) && limit > 0.0)) {
      return Fail(why, "effort_limits." + joint + " must be > 0");
    }
  }
  std::set<std::string> fingers;
  for (const FingertipOverride& f : fingertips) {
    if (f.finger.empty()) return Fail(why, "fingertips: empty finger name");
    if (!fingers.insert(f.finger).second) return Fail(why, "fingertips." + f.finger + ": repeated");
    if (f.link.empty()) return Fail(why, "fingertips." + f.finger + ".link: empty");
    if (!(std::isfinite(f.radius_m) && f.radius_m > 0.0)) {
      return Fail(why, "fingertips." + f.finger + ".tip_radius_m must be > 0");
    }
    if (f.p_LS && !f.p_LS->allFinite()) {
      return Fail(why, "fingertips." + f.finger + ".center_m must be finite");
    }
  }
  if (!(std::isfinite(collision_margin_m) && collision_margin_m >= 0.0 &&
        collision_margin_m <= 0.01)) {
    return Fail(why, "collision_margin_m must be in [0, 0.01] m");
  }
  if (!(linear_damping >= 0.0 && angular_damping >= 0.0)) return Fail(why, "damping must be >= 0");
  if (!(max_coordinate_velocity > 0.0)) return Fail(why, "max_coordinate_velocity must be > 0");
  if (!(limit_max_impulse > 0.0)) return Fail(why, "limit_max_impulse must be > 0");
  if (!(sphere_mesh_tolerance >= 0.0 && sphere_mesh_tolerance < 1.0)) {
    return Fail(why, "sphere_mesh_tolerance must be in [0, 1)");
  }
  if (!(std::isfinite(friction) && friction >= 0.0)) return Fail(why, "friction must be >= 0");
  for (const auto& [name, dir] : package_paths) {
    if (name.empty()) return Fail(why, "package_paths: empty package name");
    if (dir.empty()) return Fail(why, "package_paths: empty directory for package '" + name + "'");
  }
  return true;
}

std::string ResolveUrdfUri(const std::string& uri, const std::string& urdf_path,
                           const std::map<std::string, std::string>& package_paths) {
  const std::string kPackage = "package://";
  const std::string kFile = "file://";
  if (uri.compare(0, kPackage.size(), kPackage) == 0) {
    const std::string rest = uri.substr(kPackage.size());
    const std::size_t slash = rest.find('/');
    const std::string package = rest.substr(0, slash);
    const auto it = package_paths.find(package);
    if (it == package_paths.end()) {
      std::string known;
      for (const auto& [name, dir] : package_paths) known += (known.empty() ? "" : ", ") + name;
      throw UrdfError(urdf_path + ": mesh '" + uri + "': unknown package '" + package +
                      "' (package_paths has: " + (known.empty() ? "none" : known) + ")");
    }
    const std::string relative = slash == std::string::npos ? "" : rest.substr(slash + 1);
    return (fs::path(it->second) / relative).lexically_normal().string();
  }
  std::string file = uri;
  if (file.compare(0, kFile.size(), kFile) == 0) file = file.substr(kFile.size());
  fs::path p(file);
  if (p.is_relative()) p = fs::path(urdf_path).parent_path() / p;
  return p.lexically_normal().string();
}

std::unique_ptr<ArticulatedBody> LoadUrdf(const std::string& urdf_path,
                                          const UrdfLoadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("UrdfLoadOptions: " + why);
  const urdf::ModelInterfaceSharedPtr model = ParseUrdfOrThrow(urdf_path);
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) throw UrdfError(urdf_path + ": URDF has no root link");
  const std::map<std::string, int> file_order = JointFileOrder(urdf_path);

  // Depth-first order over the tree (children in file order): Bullet needs parents first.
  std::vector<urdf::LinkConstSharedPtr> order;
  {
    std::vector<urdf::LinkConstSharedPtr> stack{root};
    while (!stack.empty()) {
      urdf::LinkConstSharedPtr link = stack.back();
      stack.pop_back();
      order.push_back(link);
      std::vector<urdf::LinkConstSharedPtr> children;
      for (const urdf::LinkSharedPtr& c : link->child_links) children.push_back(c);
      auto rank = [&file_order](const urdf::LinkConstSharedPtr& l) {
        const auto it = file_order.find(l->parent_joint->name);
        return it == file_order.end() ? 1 << 30 : it->second;
      };
      std::stable_sort(children.begin(), children.end(),
                       [&](const auto& a, const auto& b) { return rank(a) < rank(b); });
      for (auto it = children.rbegin(); it != children.rend(); ++it) stack.push_back(*it);
    }
  }
  const int num_links = static_cast<int>(order.size()) - 1;
  std::map<std::string, int> index_of;
  for (int k = 0; k <= num_links; ++k) index_of[order[k]->name] = k - 1;

  // Joints first: unsupported types are reported before anything else is built.
  std::vector<JointInfo> joints(num_links);
  int num_dofs = 0;
  for (int i = 0; i < num_links; ++i) {
    const urdf::Link& link = *order[i + 1];
    const urdf::Joint& uj = *link.parent_joint;
    JointInfo& j = joints[i];
    const std::string where = urdf_path + ": joint '" + uj.name + "'";
    j.name = uj.name;
    j.parent_link = uj.parent_link_name;
    j.child_link = uj.child_link_name;
    j.link_index = i;
    switch (uj.type) {
      case urdf::Joint::REVOLUTE:
        j.type = JointType::kRevolute;
        break;
      case urdf::Joint::CONTINUOUS:
        j.type = JointType::kContinuous;
        break;
      case urdf::Joint::PRISMATIC:
        j.type = JointType::kPrismatic;
        break;
      case urdf::Joint::FIXED:
        j.type = JointType::kFixed;
        break;
      case urdf::Joint::PLANAR:
        throw UrdfError(where + ": unsupported joint type 'planar'");
      case urdf::Joint::FLOATING:
        throw UrdfError(where + ": unsupported joint type 'floating'");
      default:
        throw UrdfError(where + ": unknown joint type");
    }
    if (j.type != JointType::kFixed) {
      const Eigen::Vector3d axis(uj.axis.x, uj.axis.y, uj.axis.z);
      if (!axis.allFinite() || axis.norm() < 1e-12) {
        throw UrdfError(where + ": joint axis must be a non-zero vector");
      }
      j.axis_J = axis.normalized();
      j.dof_index = num_dofs++;
    }
    if (uj.limits) {
      j.effort = uj.limits->effort;
      j.urdf_effort = uj.limits->effort;
      j.velocity = uj.limits->velocity;
      if (j.type == JointType::kRevolute || j.type == JointType::kPrismatic) {
        if (uj.limits->lower > uj.limits->upper) {
          throw UrdfError(where + ": lower limit exceeds upper limit");
        }
        // lower == upper (urdfdom's default when the attributes are absent) means no limit.
        j.has_position_limits = uj.limits->lower < uj.limits->upper;
        j.lower = uj.limits->lower;
        j.upper = uj.limits->upper;
      }
    }
    if (uj.dynamics) {
      j.damping = uj.dynamics->damping;
      j.friction = uj.dynamics->friction;
    }
    const auto supplied = options.effort_limits.find(j.name);
    if (supplied != options.effort_limits.end()) {
      if (j.type == JointType::kFixed) {
        throw UrdfError(where + ": effort_limits_nm names a fixed joint");
      }
      if (j.urdf_effort > 0.0) {
        std::ostringstream msg;
        msg << where << ": effort_limits_nm names a joint whose URDF effort is " << j.urdf_effort
            << " (it fills only an effort of 0 or none)";
        throw UrdfError(msg.str());
      }
      j.effort = supplied->second;
      j.effort_supplied = true;
    } else if (j.type != JointType::kFixed && !(j.urdf_effort > 0.0) &&
               options.default_effort_limit) {
      j.effort = *options.default_effort_limit;
      j.effort_supplied = true;
    }
  }
  for (const auto& [name, limit] : options.effort_limits) {
    bool known = false;
    for (const JointInfo& j : joints) known = known || j.name == name;
    if (!known) throw UrdfError(urdf_path + ": effort_limits_nm: no joint named '" + name + "'");
  }

  // Collision geometry and mass properties per link.
  std::vector<std::vector<BuiltGeometry>> geometry(num_links + 1);
  std::vector<LinkInfo> links(num_links + 1);
  for (int k = 0; k <= num_links; ++k) {
    const urdf::Link& link = *order[k];
    const int index = k - 1;
    for (const urdf::CollisionSharedPtr& c : Collisions(link)) {
      if (c) geometry[k].push_back(BuildGeometry(*c, link.name, index, urdf_path, options));
    }
    for (const BuiltGeometry& g : geometry[k]) {
      links[k].collision_volume_m3 += g.unit_density.mass;
      if (g.open_mesh) links[k].open_meshes.push_back(g.description.mesh_file);
    }
  }
  // The density given to links without <inertial>: as set, or from the total mass.
  std::optional<DerivedInertia> derived;
  if (options.derive_inertia_density_kg_m3) {
    derived = DerivedInertia{*options.derive_inertia_density_kg_m3, false, 0.0};
  } else if (options.derive_total_mass_kg) {
    double urdf_mass = 0.0, derived_volume = 0.0;
    for (int k = 0; k <= num_links; ++k) {
      if (order[k]->inertial) {
        urdf_mass += UrdfInertial(*order[k]->inertial, LinkWhere(urdf_path, order[k]->name)).mass;
      } else {
        derived_volume += links[k].collision_volume_m3;
      }
    }
    const double rest = *options.derive_total_mass_kg - urdf_mass;
    if (!(rest > 0.0 && derived_volume > 0.0)) {
      std::ostringstream msg;
      msg << urdf_path << ": mass_kg " << *options.derive_total_mass_kg
          << " leaves no mass for the links without <inertial> (their <inertial> links weigh "
          << urdf_mass << " kg, their collision volume is " << derived_volume << " m^3)";
      throw UrdfError(msg.str());
    }
    derived = DerivedInertia{rest / derived_volume, true, *options.derive_total_mass_kg};
  }
  for (int k = 0; k <= num_links; ++k) {
    const urdf::Link& link = *order[k];
    const int index = k - 1;
    const std::string where = LinkWhere(urdf_path, link.name);
    MassInertia mi;
    if (link.inertial) {
      mi = UrdfInertial(*link.inertial, where);
    } else if (derived) {
      // Uniform density over the collision solids (overlapping solids count twice).
      std::vector<MassInertia> parts;
      for (const BuiltGeometry& g : geometry[k]) {
        MassInertia p = g.unit_density;
        p.mass *= derived->density_kg_m3;
        p.I_Com_L *= derived->density_kg_m3;
        parts.push_back(p);
      }
      mi = Combine(parts);
      links[k].inertia_derived = true;
    } else {
      throw UrdfError(where +
                      ": no <inertial> (give it mass and inertia, or derive them from the "
                      "collision geometry: inertia_density_kg_m3 or mass_kg)");
    }
    LinkInfo& info = links[k];
    info.name = link.name;
    info.index = index;
    info.parent_index = index == -1 ? -1 : index_of.at(link.getParent()->name);
    info.mass_kg = mi.mass;
    Eigen::Matrix3d R_LC = Eigen::Matrix3d::Identity();
    Diagonalise(mi.I_Com_L, where, &R_LC, &info.principal_inertia);
    info.X_LC = Eigen::Isometry3d::Identity();
    info.X_LC.linear() = R_LC;
    info.X_LC.translation() = mi.p_LCom;
    const bool movable = index >= 0 && joints[index].type != JointType::kFixed;
    if (movable && !(info.mass_kg > 0.0 && info.principal_inertia.minCoeff() > 0.0)) {
      throw UrdfError(where + ": the child of movable joint '" + joints[index].name +
                      "' needs positive mass and principal moments of inertia");
    }
  }
  for (int k = 1; k <= num_links; ++k) {
    links[links[k].parent_index + 1].children.push_back(links[k].index);
  }
  // The user's fingertips: each link's largest sphere collider, or a sphere added at p_LS (the
  // link origin by default; after the mass properties, so that it adds no mass).
  std::vector<DeclaredFingertip> declared;
  for (const FingertipOverride& f : options.fingertips) {
    const std::string at = urdf_path + ": fingertips." + f.finger;
    const auto found = index_of.find(f.link);
    if (found == index_of.end()) throw UrdfError(at + ".link: no link named '" + f.link + "'");
    if (found->second < 0) throw UrdfError(at + ".link: '" + f.link + "' is the root link");
    for (const DeclaredFingertip& other : declared) {
      if (other.link == f.link) {
        throw UrdfError(at + ".link: '" + f.link + "' is also finger '" + other.finger + "'");
      }
    }
    const int k = found->second + 1;
    const BuiltGeometry* sphere = nullptr;
    for (const BuiltGeometry& g : geometry[k]) {
      if (g.description.shape == LinkGeometry::Shape::kSphere &&
          (sphere == nullptr || g.description.radius_m > sphere->description.radius_m)) {
        sphere = &g;
      }
    }
    DeclaredFingertip tip{f.finger, f.link, found->second, f.radius_m, sphere == nullptr};
    if (sphere != nullptr && std::abs(sphere->description.radius_m - f.radius_m) > 1e-6) {
      std::ostringstream msg;
      msg << at << ".tip_radius_m: " << f.radius_m << " m, but link '" << f.link
          << "' has a sphere collider of radius " << sphere->description.radius_m << " m";
      throw UrdfError(msg.str());
    }
    if (sphere != nullptr && f.p_LS &&
        (sphere->description.X_LG.translation() - *f.p_LS).norm() > 1e-6) {
      const Eigen::IOFormat list(Eigen::StreamPrecision, Eigen::DontAlignCols, ", ", ", ");
      std::ostringstream msg;
      msg << at << ".center_m: [" << f.p_LS->transpose().format(list) << "] m, but link '" << f.link
          << "' has a sphere collider centred at ["
          << sphere->description.X_LG.translation().transpose().format(list) << "] m";
      throw UrdfError(msg.str());
    }
    if (sphere == nullptr) {
      // A mesh tip's pad lies on the added sphere: its hulls get a core shrunk by the margin,
      // so that in Bullet they reach no further than the mesh and the sphere is the pad.
      for (BuiltGeometry& g : geometry[k]) {
        if (g.description.shape != LinkGeometry::Shape::kConvexMesh) continue;
        g.shape = HullShape(ConvexHull(g.hull, options.collision_margin_m).vertices,
                            options.collision_margin_m);
      }
      BuiltGeometry g;
      g.description.link = f.link;
      g.description.link_index = found->second;
      g.description.shape = LinkGeometry::Shape::kSphere;
      g.description.radius_m = f.radius_m;
      if (f.p_LS) g.description.X_LG.translation() = *f.p_LS;
      g.shape = std::make_unique<btSphereShape>(f.radius_m);
      geometry[k].push_back(std::move(g));
    }
    declared.push_back(tip);
  }
  std::sort(declared.begin(), declared.end(),
            [](const DeclaredFingertip& a, const DeclaredFingertip& b) {
              return a.link_index < b.link_index;
            });

  // The multibody. Bullet's base and link frames are the CoM (principal) frames C.
  const LinkInfo& root_info = links[0];
  auto mb = std::make_unique<btMultiBody>(num_links, root_info.mass_kg,
                                          ToBullet(root_info.principal_inertia), options.fixed_base,
                                          /*canSleep=*/false);
  mb->setBaseWorldTransform(ToBullet(Eigen::Isometry3d(options.X_WR * root_info.X_LC)));
  for (int i = 0; i < num_links; ++i) {
    const LinkInfo& info = links[i + 1];
    const LinkInfo& parent = links[info.parent_index + 1];
    const JointInfo& j = joints[i];
    const urdf::Joint& uj = *order[i + 1]->parent_joint;
    // X_PJ: joint frame in the parent link frame; at q = 0 the child link frame L is J.
    const Eigen::Isometry3d X_PJ = ToIsometry(uj.parent_to_joint_origin_transform);
    const Eigen::Isometry3d X_CpJ = parent.X_LC.inverse() * X_PJ;  // joint in parent CoM frame
    const Eigen::Isometry3d X_CL = info.X_LC.inverse();            // link frame in CoM frame
    const Eigen::Matrix3d R_CCp = X_CL.linear() * X_CpJ.linear().transpose();
    // Bullet: rotParentToThis maps parent-frame vectors to this frame (R_CCp); the pivot offset
    // from the parent CoM is in the parent CoM frame; the pivot-to-CoM offset in this CoM frame.
    const btQuaternion rot_parent_to_this = ToBulletQuaternion(R_CCp);
    const btVector3 parent_com_to_pivot = ToBullet(Eigen::Vector3d(X_CpJ.translation()));
    const btVector3 pivot_to_com = ToBullet(Eigen::Vector3d(-X_CL.translation()));
    const btVector3 axis_C = ToBullet(Eigen::Vector3d(X_CL.linear() * j.axis_J));
    const btVector3 inertia = ToBullet(info.principal_inertia);
    switch (j.type) {
      case JointType::kRevolute:
      case JointType::kContinuous:
        mb->setupRevolute(i, info.mass_kg, inertia, info.parent_index, rot_parent_to_this, axis_C,
                          parent_com_to_pivot, pivot_to_com, /*disableParentCollision=*/true);
        break;
      case JointType::kPrismatic:
        mb->setupPrismatic(i, info.mass_kg, inertia, info.parent_index, rot_parent_to_this, axis_C,
                           parent_com_to_pivot, pivot_to_com,
                           /*disableParentCollision=*/true);
        break;
      case JointType::kFixed:
        mb->setupFixed(i, info.mass_kg, inertia, info.parent_index, rot_parent_to_this,
                       parent_com_to_pivot, pivot_to_com);
        break;
    }
    // Self-collision only between links that are not ancestor and descendant (different
    // fingers): a link never collides with any link on its path to the root.
    mb->getLink(i).m_flags |= BT_MULTIBODYLINKFLAGS_DISABLE_ALL_PARENT_COLLISION;
  }
  mb->finalizeMultiDof();
  // Bullet's defaults (damping 0.04, ...) are never relied upon.
  mb->setLinearDamping(options.linear_damping);
  mb->setAngularDamping(options.angular_damping);
  mb->setMaxCoordinateVelocity(options.max_coordinate_velocity);
  mb->setUseGyroTerm(options.use_gyro_term);
  mb->setHasSelfCollision(options.self_collision);
  mb->setFixedBase(options.fixed_base);
  mb->setCanSleep(false);
  mb->setCanWakeup(true);
  mb->setBaseVel(btVector3(0, 0, 0));
  mb->setBaseOmega(btVector3(0, 0, 0));
  for (int i = 0; i < num_links; ++i) {
    for (int d = 0; d < mb->getLink(i).m_dofCount; ++d) {
      mb->getJointPosMultiDof(i)[d] = 0.0;
      mb->getJointVelMultiDof(i)[d] = 0.0;
    }
    mb->getLink(i).updateCacheMultiDof();
  }
  btMultiBody* raw = mb.get();
  auto body = std::make_unique<ArticulatedBody>(std::move(mb), std::move(links), joints, urdf_path);

  // Colliders: one btMultiBodyLinkCollider per link with geometry, holding a compound of the
  // link's shapes placed relative to the CoM frame C (the collider's world transform).
  for (int k = 0; k <= num_links; ++k) {
    const int index = k - 1;
    if (geometry[k].empty()) {
      if (index == -1) continue;
      // Placeholder (see ArticulatedBody::Collider): without a collider, Bullet never solves
      // this link's joint-limit or motor constraints.
      std::vector<std::unique_ptr<btCollisionShape>> shapes;
      shapes.push_back(std::make_unique<btEmptyShape>());
      auto collider = std::make_unique<btMultiBodyLinkCollider>(raw, index);
      collider->setCollisionShape(shapes.back().get());
      collider->setActivationState(DISABLE_DEACTIVATION);
      body->AddCollider(index, std::move(collider), std::move(shapes), {}, /*placeholder=*/true);
      continue;
    }
    const Eigen::Isometry3d X_CL = body->link(index).X_LC.inverse();
    std::vector<std::unique_ptr<btCollisionShape>> shapes;
    std::vector<LinkGeometry> descriptions;
    auto compound = std::make_unique<btCompoundShape>(/*enableDynamicAabbTree=*/false,
                                                      static_cast<int>(geometry[k].size()));
    for (BuiltGeometry& g : geometry[k]) {
      compound->addChildShape(ToBullet(Eigen::Isometry3d(X_CL * g.description.X_LG)),
                              g.shape.get());
      shapes.push_back(std::move(g.shape));
      descriptions.push_back(std::move(g.description));
    }
    auto collider = std::make_unique<btMultiBodyLinkCollider>(raw, index);
    collider->setCollisionShape(compound.get());
    collider->setFriction(options.friction);
    collider->setRestitution(0.0);
    collider->setRollingFriction(0.0);
    collider->setSpinningFriction(0.0);
    if (index == -1 && options.fixed_base) {
      collider->setCollisionFlags(collider->getCollisionFlags() |
                                  btCollisionObject::CF_STATIC_OBJECT);
    }
    collider->setActivationState(DISABLE_DEACTIVATION);
    shapes.push_back(std::move(compound));
    body->AddCollider(index, std::move(collider), std::move(shapes), std::move(descriptions));
  }
  // Joint limits.
  for (const JointInfo& j : joints) {
    if (!j.has_position_limits) continue;
    auto limit =
        std::make_unique<btMultiBodyJointLimitConstraint>(raw, j.link_index, j.lower, j.upper);
    limit->setMaxAppliedImpulse(options.limit_max_impulse);
    body->AddLimitConstraint(std::move(limit));
  }
  if (derived) body->SetDerivedInertia(*derived);
  body->SetDeclaredFingertips(std::move(declared));
  body->UpdateKinematics();
  return body;
}

}  // namespace bigrasp::physics
