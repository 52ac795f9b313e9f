#include "bigrasp/physics/object_urdf.h"

#include <tinyxml.h>
#include <urdf_model/model.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <utility>

#include "bigrasp/physics/internal/urdf_parse.h"
#include "bigrasp/physics/mesh_pieces.h"
#include "bigrasp/physics/urdf_loader.h"

namespace bigrasp::physics {
namespace {

using internal::ToIsometry;

std::string Where(const ObjectUrdf& urdf, const std::string& element) {
  return urdf.path + ": link '" + urdf.link + "': " + element;
}

ObjectUrdfGeometry ReadGeometry(const urdf::Geometry* geometry, const urdf::Pose& origin,
                                const std::string& where, const std::string& urdf_path,
                                const std::map<std::string, std::string>& package_paths) {
  if (geometry == nullptr) throw UrdfError(where + ": no <geometry>");
  ObjectUrdfGeometry g;
  g.X_OG = ToIsometry(origin);
  switch (geometry->type) {
    case urdf::Geometry::MESH: {
      const auto& mesh = static_cast<const urdf::Mesh&>(*geometry);
      g.kind = ObjectUrdfGeometry::Kind::kMesh;
      g.mesh_file = ResolveUrdfUri(mesh.filename, urdf_path, package_paths);
      if (!std::filesystem::is_regular_file(g.mesh_file)) {
        throw UrdfError(where + ": mesh file not found: " + g.mesh_file + " (from '" +
                        mesh.filename + "')");
      }
      g.scale = Eigen::Vector3d(mesh.scale.x, mesh.scale.y, mesh.scale.z);
      if (!(g.scale.allFinite() && g.scale.minCoeff() > 0.0)) {
        throw UrdfError(where + ": mesh scale must be finite and > 0");
      }
      break;
    }
    case urdf::Geometry::BOX: {
      const urdf::Vector3& d = static_cast<const urdf::Box&>(*geometry).dim;
      g.kind = ObjectUrdfGeometry::Kind::kBox;
      g.box_size_m = Eigen::Vector3d(d.x, d.y, d.z);
      if (!(g.box_size_m.allFinite() && g.box_size_m.minCoeff() > 0.0)) {
        throw UrdfError(where + ": box size must be > 0");
      }
      break;
    }
    case urdf::Geometry::SPHERE:
      g.kind = ObjectUrdfGeometry::Kind::kSphere;
      g.radius_m = static_cast<const urdf::Sphere&>(*geometry).radius;
      if (!(std::isfinite(g.radius_m) && g.radius_m > 0.0)) {
        throw UrdfError(where + ": sphere radius must be > 0");
      }
      break;
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(*geometry);
      g.kind = ObjectUrdfGeometry::Kind::kCylinder;
      g.radius_m = c.radius;
      g.length_m = c.length;
      if (!(std::isfinite(c.radius) && c.radius > 0.0 && std::isfinite(c.length) &&
            c.length > 0.0)) {
        throw UrdfError(where + ": cylinder radius and length must be > 0");
      }
      break;
    }
    default:
      throw UrdfError(where + ": unsupported geometry");
  }
  return g;
}

ObjectUrdfInertial ReadInertial(const urdf::Inertial& in, const std::string& where) {
  if (!(std::isfinite(in.mass) && in.mass > 0.0)) {
    throw UrdfError(where + ": <mass value> must be finite and > 0");
  }
  Eigen::Matrix3d I_I;  // about the CoM, axes of the <inertial><origin> frame I
  I_I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  const std::string why = CheckInertia(I_I);
  if (!why.empty()) throw UrdfError(where + ": <inertia>: " + why);
  const Eigen::Isometry3d X_OI = ToIsometry(in.origin);
  ObjectUrdfInertial out;
  out.mass_kg = in.mass;
  out.p_OCom = X_OI.translation();
  out.I_Com_O = X_OI.linear() * I_I * X_OI.linear().transpose();
  return out;
}

// <robot><link><contact><lateral_friction value="..."/>: urdfdom does not read <contact>.
std::optional<double> ReadLateralFriction(const std::string& path, const std::string& where) {
  TiXmlDocument doc;
  if (!doc.LoadFile(path.c_str())) return std::nullopt;
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  const TiXmlElement* link = robot ? robot->FirstChildElement("link") : nullptr;
  const TiXmlElement* contact = link ? link->FirstChildElement("contact") : nullptr;
  const TiXmlElement* friction = contact ? contact->FirstChildElement("lateral_friction") : nullptr;
  if (friction == nullptr) return std::nullopt;
  const char* text = friction->Attribute("value");
  double value = 0.0;
  std::istringstream in(text ? text : "");
  if (!(in >> value) || !(in >> std::ws).eof() || !std::isfinite(value) || value < 0.0) {
    throw UrdfError(where + ": <lateral_friction value>: expected a number >= 0, got '" +
                    std::string(text ? text : "") + "'");
  }
  return value;
}

// A closed mesh whose vertices are `points` (ConvexHull reads only the vertices its triangles
// use, so a fan through all of them will do).
TriangleMesh PointsAsMesh(std::vector<Eigen::Vector3d> points) {
  TriangleMesh mesh;
  mesh.vertices = std::move(points);
  for (int i = 1; i + 1 < mesh.num_vertices(); ++i) mesh.triangles.emplace_back(0, i, i + 1);
  return mesh;
}

std::vector<Eigen::Vector3d> PrimitivePoints(const ObjectUrdfGeometry& g) {
  std::vector<Eigen::Vector3d> points;
  constexpr int kSegments = 48;
  constexpr int kLatitudes = 24;
  switch (g.kind) {
    case ObjectUrdfGeometry::Kind::kBox:
      for (int i = 0; i < 8; ++i) {
        const Eigen::Vector3d sign((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
        points.push_back(0.5 * g.box_size_m.cwiseProduct(sign));
      }
      break;
    case ObjectUrdfGeometry::Kind::kCylinder:
      for (int k = 0; k < kSegments; ++k) {
        const double a = 2.0 * M_PI * k / kSegments;
        for (const double z : {-0.5 * g.length_m, 0.5 * g.length_m}) {
          points.emplace_back(g.radius_m * std::cos(a), g.radius_m * std::sin(a), z);
        }
      }
      break;
    case ObjectUrdfGeometry::Kind::kSphere:
      points.emplace_back(0, 0, g.radius_m);
      points.emplace_back(0, 0, -g.radius_m);
      for (int i = 1; i < kLatitudes; ++i) {
        const double theta = M_PI * i / kLatitudes;
        for (int k = 0; k < kSegments; ++k) {
          const double phi = 2.0 * M_PI * k / kSegments;
          points.push_back(g.radius_m * Eigen::Vector3d(std::sin(theta) * std::cos(phi),
                                                        std::sin(theta) * std::sin(phi),
                                                        std::cos(theta)));
        }
      }
      break;
    case ObjectUrdfGeometry::Kind::kMesh:
      break;
  }
  return points;
}

void Transform(const Eigen::Isometry3d& X, TriangleMesh* mesh) {
  for (Eigen::Vector3d& v : mesh->vertices) v = X * v;
}

}  // namespace

std::string CheckInertia(const Eigen::Matrix3d& I) {
  if (!I.allFinite()) return "not finite";
  const double scale = I.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return "all zero";
  if ((I - I.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) return "not symmetric";
  const Eigen::Vector3d d = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
  std::ostringstream moments;
  moments << "(principal moments " << d[0] << ", " << d[1] << ", " << d[2] << " kg m^2)";
  if (!(d.minCoeff() > 0.0)) return "not positive definite " + moments.str();
  // Ascending: the largest moment is the one that may break the triangle inequality.
  if (d[2] > (d[0] + d[1]) * (1.0 + 1e-9)) {
    return "breaks the triangle inequality (the largest principal moment exceeds the sum of "
           "the other two) " +
           moments.str();
  }
  return {};
}

ObjectUrdf ParseObjectUrdf(const std::string& path,
                           const std::map<std::string, std::string>& package_paths) {
  const urdf::ModelInterfaceSharedPtr model = internal::ParseUrdfOrThrow(path);
  ObjectUrdf out;
  out.path = path;
  if (model->links_.size() != 1 || !model->joints_.empty()) {
    throw UrdfError(path + ": an object URDF has one link and no joint, got " +
                    std::to_string(model->links_.size()) + " links and " +
                    std::to_string(model->joints_.size()) + " joints");
  }
  const urdf::Link& link = *model->links_.begin()->second;
  out.link = link.name;
  if (link.inertial) out.inertial = ReadInertial(*link.inertial, Where(out, "<inertial>"));
  std::vector<urdf::VisualSharedPtr> visuals = link.visual_array;
  if (visuals.empty() && link.visual) visuals.push_back(link.visual);
  if (visuals.size() != 1) {
    throw UrdfError(Where(out, "<visual>") + ": expected exactly one (the exact surface), got " +
                    std::to_string(visuals.size()));
  }
  out.visual = ReadGeometry(visuals[0]->geometry.get(), visuals[0]->origin, Where(out, "<visual>"),
                            path, package_paths);
  if (out.visual.kind != ObjectUrdfGeometry::Kind::kMesh) {
    throw UrdfError(Where(out, "<visual>") + ": must be a mesh (the exact surface)");
  }
  std::vector<urdf::CollisionSharedPtr> collisions = link.collision_array;
  if (collisions.empty() && link.collision) collisions.push_back(link.collision);
  for (size_t i = 0; i < collisions.size(); ++i) {
    out.collisions.push_back(ReadGeometry(collisions[i]->geometry.get(), collisions[i]->origin,
                                          Where(out, "<collision> " + std::to_string(i)), path,
                                          package_paths));
  }
  out.lateral_friction = ReadLateralFriction(path, Where(out, "<contact>"));
  return out;
}

TriangleMesh LoadVisualSurface(const ObjectUrdf& urdf, const MeshLoadOptions& options) {
  const ObjectUrdfGeometry& v = urdf.visual;
  MeshLoadOptions open = options;
  open.require_closed = false;
  TriangleMesh mesh = LoadTriangleMesh(v.mesh_file, open);
  for (Eigen::Vector3d& p : mesh.vertices) p = v.X_OG * p.cwiseProduct(v.scale);
  if (options.require_closed) {
    CheckClosedManifold(mesh, v.mesh_file);
    // A mirroring scale or an inside-out file: wind outward.
    double six_volume = 0.0;
    for (const Eigen::Vector3i& t : mesh.triangles) {
      six_volume += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
    }
    if (six_volume < 0.0) {
      for (Eigen::Vector3i& t : mesh.triangles) std::swap(t[1], t[2]);
    }
  }
  return mesh;
}

std::vector<TriangleMesh> LoadCollisionPieces(const ObjectUrdf& urdf) {
  std::vector<TriangleMesh> pieces;
  for (size_t i = 0; i < urdf.collisions.size(); ++i) {
    const ObjectUrdfGeometry& g = urdf.collisions[i];
    if (g.kind != ObjectUrdfGeometry::Kind::kMesh) {
      TriangleMesh hull = ConvexHull(PointsAsMesh(PrimitivePoints(g)));
      Transform(g.X_OG, &hull);
      pieces.push_back(std::move(hull));
      continue;
    }
    std::vector<TriangleMesh> from_file;
    try {
      from_file = LoadConvexPieces(g.mesh_file);
    } catch (const MeshError& e) {
      throw UrdfError(Where(urdf, "<collision> " + std::to_string(i)) + ": " + e.what());
    }
    for (TriangleMesh& piece : from_file) {
      // Scaling and moving a convex hull keeps it the hull of its moved points.
      for (Eigen::Vector3d& p : piece.vertices) p = g.X_OG * p.cwiseProduct(g.scale);
      pieces.push_back(std::move(piece));
    }
  }
  return pieces;
}

}  // namespace bigrasp::physics
