#include "bigrasp/physics/mesh_pieces.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "bigrasp/physics/convex_decomposition.h"

namespace bigrasp::physics {
namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// The sub-mesh of `mesh` made of the triangles [begin, end), re-indexed.
TriangleMesh SubMesh(const TriangleMesh& mesh, int begin, int end) {
  TriangleMesh out;
  std::map<int, int> index;
  for (int t = begin; t < end; ++t) {
    Eigen::Vector3i local;
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.triangles[t][k];
      auto [it, fresh] = index.emplace(v, out.num_vertices());
      if (fresh) out.vertices.push_back(mesh.vertices[v]);
      local[k] = it->second;
    }
    out.triangles.push_back(local);
  }
  return out;
}

// One OBJ group: its name and the number of triangles its faces make (fan triangulation, as
// ParseObj counts them).
struct ObjGroup {
  std::string name;
  int triangles = 0;
};

// The `o` / `g` groups of OBJ text in file order; empty when the file has none.
std::vector<ObjGroup> ObjGroups(const std::string& text) {
  std::vector<ObjGroup> groups(1);  // faces before the first group statement
  bool any_statement = false;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream tokens(line);
    std::string keyword;
    if (!(tokens >> keyword)) continue;
    if (keyword == "o" || keyword == "g") {
      any_statement = true;
      std::string name;
      std::getline(tokens, name);
      name.erase(0, name.find_first_not_of(" \t"));
      if (groups.back().triangles > 0) groups.emplace_back();
      groups.back().name = name;
    } else if (keyword == "f") {
      int refs = 0;
      std::string ref;
      while (tokens >> ref) ++refs;
      groups.back().triangles += std::max(0, refs - 2);
    }
  }
  if (!any_statement) return {};
  if (groups.back().triangles == 0) groups.pop_back();
  return groups;
}

std::vector<ObjGroup> ObjGroupsOfFile(const std::string& path) {
  const std::string lower = Lower(path);
  if (lower.size() < 4 || lower.compare(lower.size() - 4, 4, ".obj") != 0) return {};
  std::ifstream file(path, std::ios::binary);
  if (!file) throw MeshError(path, "cannot open file (missing or unreadable)");
  std::ostringstream text;
  text << file.rdbuf();
  return ObjGroups(text.str());
}

TriangleMesh HullOfPiece(const TriangleMesh& piece, const std::string& path,
                         const std::string& what) {
  try {
    return ConvexHull(piece);
  } catch (const MeshError& e) {
    throw MeshError(path, what + ": no convex hull (" + std::string(e.what()).substr(6) + ")");
  }
}

// Solid angle of triangle (a, b, c) seen from the origin (Van Oosterom and Strackee), signed by
// the winding.
double SolidAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double numerator = a.dot(b.cross(c));
  const double denominator = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
  return 2.0 * std::atan2(numerator, denominator);
}

double WindingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double sum = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    sum += SolidAngle(mesh.vertices[t[0]] - p, mesh.vertices[t[1]] - p, mesh.vertices[t[2]] - p);
  }
  return sum / (4.0 * M_PI);
}

double SignedVolume(const TriangleMesh& mesh) {
  double six_v = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    six_v += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  }
  return six_v / 6.0;
}

std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> Bvh(const TriangleMesh& mesh) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  model->beginModel();
  model->addSubModel(mesh.vertices, triangles);
  model->endModel();
  return model;
}

struct Component {
  TriangleMesh mesh;
  Eigen::AlignedBox3d box;
  double volume_m3 = 0.0;
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> bvh;  // made when a pair needs it
};

bool SurfacesMeet(Component& a, Component& b) {
  if (!a.bvh) a.bvh = Bvh(a.mesh);
  if (!b.bvh) b.bvh = Bvh(b.mesh);
  const fcl::CollisionObjectd oa(a.bvh, fcl::Transform3d::Identity());
  const fcl::CollisionObjectd ob(b.bvh, fcl::Transform3d::Identity());
  fcl::CollisionRequestd request(/*num_max_contacts=*/1, /*enable_contact=*/false);
  fcl::CollisionResultd result;
  fcl::collide(&oa, &ob, request, result);
  return result.isCollision();
}

// `inner` (a solid) lies inside `outer` (a solid, wound outward).
bool Inside(const Component& inner, const Component& outer) {
  return outer.volume_m3 > 0.0 && inner.volume_m3 > 0.0 && outer.box.contains(inner.box) &&
         WindingNumber(outer.mesh, inner.mesh.vertices.front()) > 0.5;
}

}  // namespace

std::vector<TriangleMesh> LoadConvexPieces(const std::string& path,
                                           const MeshLoadOptions& options) {
  MeshLoadOptions open = options;
  open.require_closed = false;
  const TriangleMesh mesh = LoadTriangleMesh(path, open);
  const std::vector<ObjGroup> groups = ObjGroupsOfFile(path);
  std::vector<TriangleMesh> pieces;
  if (groups.empty()) {
    const std::vector<TriangleMesh> components = ConnectedComponents(mesh);
    for (size_t i = 0; i < components.size(); ++i) {
      pieces.push_back(HullOfPiece(components[i], path, "piece " + std::to_string(i)));
    }
    return pieces;
  }
  int begin = 0;
  for (size_t i = 0; i < groups.size(); ++i) {
    const int end = begin + groups[i].triangles;
    if (end > mesh.num_triangles()) throw MeshError(path, "face count of the groups mismatch");
    const std::string what = "piece " + std::to_string(i) +
                             (groups[i].name.empty() ? "" : " ('" + groups[i].name + "')");
    pieces.push_back(HullOfPiece(SubMesh(mesh, begin, end), path, what));
    begin = end;
  }
  return pieces;
}

int NumObjGroups(const std::string& path) { return static_cast<int>(ObjGroupsOfFile(path).size()); }

int NumConnectedComponents(const TriangleMesh& mesh) {
  return static_cast<int>(ConnectedComponents(mesh).size());
}

std::string FindOverlappingPieces(const TriangleMesh& mesh) {
  std::vector<Component> components;
  for (TriangleMesh& c : ConnectedComponents(mesh)) {
    Component& added = components.emplace_back();
    added.mesh = std::move(c);
    for (const Eigen::Vector3d& v : added.mesh.vertices) added.box.extend(v);
    added.volume_m3 = SignedVolume(added.mesh);
  }
  const int n = static_cast<int>(components.size());
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      Component& a = components[i];
      Component& b = components[j];
      if (!a.box.intersects(b.box)) continue;
      const bool overlap = SurfacesMeet(a, b) || Inside(a, b) || Inside(b, a);
      if (overlap) {
        return "pieces " + std::to_string(i) + " and " + std::to_string(j) + " of " +
               std::to_string(n) + " overlap";
      }
    }
  }
  return {};
}

}  // namespace bigrasp::physics
