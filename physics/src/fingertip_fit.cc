#include "bigrasp/physics/fingertip_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>

#include "bigrasp/gfo/internal/fail.h"
#include "bigrasp/physics/internal/urdf_parse.h"
#include "bigrasp/physics/triangle_mesh.h"
#include "bigrasp/physics/urdf_loader.h"

namespace bigrasp::physics {

using bigrasp::internal::Fail;

namespace {

namespace fs = std::filesystem;

// The sphere through `points` in the algebraic least-squares sense: |v|^2 = 2 v.c + k with
// k = r^2 - |c|^2, linear in (c, k). Points are taken relative to their mean for conditioning.
// Returns false when the points do not determine a sphere (coplanar, collinear).
bool AlgebraicSphere(const std::vector<Eigen::Vector3d>& points, Eigen::Vector3d* center,
                     double* radius) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::MatrixXd A(points.size(), 4);
  Eigen::VectorXd b(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d q = points[i] - mean;
    A.row(i) << 2.0 * q.transpose(), 1.0;
    b(i) = q.squaredNorm();
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  qr.setThreshold(1e-9);
  if (qr.rank() < 4) return false;
  const Eigen::Vector4d x = qr.solve(b);
  const double r2 = x(3) + x.head<3>().squaredNorm();
  if (!(r2 > 0.0)) return false;
  *center = mean + x.head<3>();
  *radius = std::sqrt(r2);
  return true;
}

// Gauss-Newton on the geometric residuals |v - c| - r from (c, r).
bool GeometricSphere(const std::vector<Eigen::Vector3d>& points, Eigen::Vector3d* center,
                     double* radius) {
  for (int iteration = 0; iteration < 50; ++iteration) {
    Eigen::MatrixXd J(points.size(), 4);
    Eigen::VectorXd e(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d d = points[i] - *center;
      const double n = d.norm();
      if (!(n > 0.0)) return false;
      J.row(i) << -(d / n).transpose(), -1.0;
      e(i) = n - *radius;
    }
    const Eigen::Vector4d step = J.colPivHouseholderQr().solve(-e);
    if (!step.allFinite()) return false;
    *center += step.head<3>();
    *radius += step(3);
    if (step.norm() < 1e-13) return true;
  }
  return false;
}

std::string Mm(double m) {
  std::ostringstream out;
  out.precision(3);
  out << std::fixed << 1000.0 * m << " mm";
  return out.str();
}

std::vector<urdf::CollisionSharedPtr> Collisions(const urdf::Link& link) {
  if (!link.collision_array.empty()) return link.collision_array;
  if (link.collision) return {link.collision};
  return {};
}

// The vertices, in the link frame, of a link's collision meshes (none for primitives only).
// Throws UrdfError (`where`) for a sphere collider.
std::vector<Eigen::Vector3d> TipVertices_L(const urdf::Link& link, const std::string& where,
                                           const std::string& urdf_path,
                                           const std::map<std::string, std::string>& packages) {
  std::vector<Eigen::Vector3d> vertices_L;
  for (const urdf::CollisionSharedPtr& c : Collisions(link)) {
    if (!c->geometry) continue;
    if (c->geometry->type == urdf::Geometry::SPHERE) {
      throw UrdfError(where +
                      ": its collider is a sphere: a sphere tip needs no fit (leave fingertips "
                      "out, or name the link with tip_radius_m)");
    }
    if (c->geometry->type != urdf::Geometry::MESH) continue;
    const auto& m = static_cast<const urdf::Mesh&>(*c->geometry);
    const std::string file = ResolveUrdfUri(m.filename, urdf_path, packages);
    if (!fs::is_regular_file(file)) {
      throw UrdfError(where + ": mesh file not found: " + file + " (from '" + m.filename + "')");
    }
    MeshLoadOptions load;
    load.require_closed = false;
    TriangleMesh mesh;
    try {
      mesh = LoadTriangleMesh(file, load);
    } catch (const std::exception& e) {
      throw UrdfError(where + ": cannot load mesh " + file + ": " + e.what());
    }
    const Eigen::Vector3d scale(m.scale.x, m.scale.y, m.scale.z);
    const Eigen::Isometry3d X_LG = internal::ToIsometry(c->origin);
    for (const Eigen::Vector3d& v_G : mesh.vertices)
      vertices_L.push_back(X_LG * scale.cwiseProduct(v_G));
  }
  return vertices_L;
}

}  // namespace

bool PadFitOptions::IsValid(std::string* why) const {
  if (!(std::isfinite(pad_depth_m) && pad_depth_m > 0.0))
    return Fail(why, "pad_depth_m must be > 0");
  if (min_pad_vertices < 4) return Fail(why, "min_pad_vertices must be >= 4");
  if (!(std::isfinite(max_radius_m) && max_radius_m > 0.0)) {
    return Fail(why, "max_radius_m must be > 0");
  }
  return true;
}

Eigen::Vector3d DistalDirection(const std::vector<Eigen::Vector3d>& vertices_L) {
  if (vertices_L.empty()) throw std::invalid_argument("no vertices");
  Eigen::Vector3d lo = vertices_L.front(), hi = vertices_L.front();
  for (const Eigen::Vector3d& v : vertices_L) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  if (!(centre.norm() > 1e-4)) {
    throw std::invalid_argument("the mesh is centred on the link origin (bounding-box centre " +
                                Mm(centre.norm()) + " from it): no distal direction");
  }
  return centre.normalized();
}

PadSphere FitPadSphere(const std::vector<Eigen::Vector3d>& vertices_L,
                       const PadFitOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("PadFitOptions: " + why);
  PadSphere out;
  out.distal_L = DistalDirection(vertices_L);
  double distal_most = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& v : vertices_L)
    distal_most = std::max(distal_most, v.dot(out.distal_L));
  // The pad; vertices shared by several triangles of an STL appear once.
  std::set<std::tuple<double, double, double>> seen;
  std::vector<Eigen::Vector3d> pad;
  for (const Eigen::Vector3d& v : vertices_L) {
    if (v.dot(out.distal_L) < distal_most - options.pad_depth_m) continue;
    if (seen.insert({v.x(), v.y(), v.z()}).second) pad.push_back(v);
  }
  out.num_pad_vertices = static_cast<int>(pad.size());
  if (out.num_pad_vertices < options.min_pad_vertices) {
    throw std::invalid_argument("the pad (vertices within " + Mm(options.pad_depth_m) +
                                " of the distal end) has " + std::to_string(pad.size()) +
                                " vertices, fewer than " +
                                std::to_string(options.min_pad_vertices));
  }
  Eigen::Vector3d c;
  double r = 0.0;
  if (!AlgebraicSphere(pad, &c, &r) || r > options.max_radius_m || !GeometricSphere(pad, &c, &r) ||
      !(r > 0.0) || r > options.max_radius_m) {
    throw std::invalid_argument("the pad is flat (no sphere of radius up to " +
                                Mm(options.max_radius_m) + " fits it)");
  }
  double sum2 = 0.0, covering = 0.0;
  for (const Eigen::Vector3d& v : pad) {
    const double d = (v - c).norm();
    sum2 += (d - r) * (d - r);
    covering = std::max(covering, d);
  }
  out.p_LS = c;
  out.fit_radius_m = r;
  out.radius_m = covering;
  out.rms_residual_m = std::sqrt(sum2 / static_cast<double>(pad.size()));
  return out;
}

std::vector<FittedFingertip> FitFingertipPads(
    const std::string& urdf_path, const std::map<std::string, std::string>& package_paths,
    const PadFitOptions& options) {
  const urdf::ModelInterfaceSharedPtr model = internal::ParseUrdfOrThrow(urdf_path);
  std::vector<urdf::LinkSharedPtr> links;
  model->getLinks(links);
  std::set<std::string> tips;
  for (const urdf::LinkSharedPtr& leaf : links) {
    if (!leaf->child_links.empty() || leaf == model->getRoot()) continue;
    urdf::LinkSharedPtr link = leaf;
    // A leaf without <collision> (a tip frame): the nearest link above it through fixed joints.
    while (Collisions(*link).empty() && link->parent_joint &&
           link->parent_joint->type == urdf::Joint::FIXED && link->getParent()) {
      link = link->getParent();
    }
    if (!Collisions(*link).empty() && link != model->getRoot()) tips.insert(link->name);
  }
  std::vector<FittedFingertip> out;
  for (const std::string& name : tips) {
    const std::string where = urdf_path + ": link '" + name + "'";
    const std::vector<Eigen::Vector3d> vertices_L =
        TipVertices_L(*model->getLink(name), where, urdf_path, package_paths);
    if (vertices_L.empty()) continue;  // boxes, cylinders: not a fingertip
    try {
      out.push_back({name, FitPadSphere(vertices_L, options)});
    } catch (const std::invalid_argument& e) {
      throw UrdfError(where + ": no fingertip sphere fits its collision mesh: " + e.what());
    }
  }
  if (out.empty()) {
    throw UrdfError(urdf_path +
                    ": fingertips: no leaf link has a collision mesh to fit a fingertip to");
  }
  return out;
}

}  // namespace bigrasp::physics
