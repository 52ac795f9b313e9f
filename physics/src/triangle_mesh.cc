#include "bigrasp/physics/triangle_mesh.h"

#include <LinearMath/btConvexHullComputer.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_map>
#include <utility>

namespace bigrasp::physics {
namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

void ValidateOptionsOrThrow(const MeshLoadOptions& options, const std::string& source) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(source + ": MeshLoadOptions: " + why);
}

// Parses a whole token as a double; false if it is not one.
bool ParseDouble(const std::string& token, double* value) {
  if (token.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size();
}

std::string HugeMessage(long long count, int max_triangles) {
  return "huge mesh: " + std::to_string(count) +
         " triangles exceed max_triangles = " + std::to_string(max_triangles);
}

// Merges vertices with identical coordinates (STL soups; OBJ exporters that
// split vertices at texture seams) so that edges can be matched by index.
void WeldIdenticalVertices(TriangleMesh* mesh) {
  std::map<std::array<double, 3>, int> index_of;
  std::vector<int> remap(mesh->vertices.size());
  std::vector<Eigen::Vector3d> welded;
  for (size_t i = 0; i < mesh->vertices.size(); ++i) {
    const Eigen::Vector3d& v = mesh->vertices[i];
    const std::array<double, 3> key{v.x(), v.y(), v.z()};
    auto [it, inserted] = index_of.emplace(key, static_cast<int>(welded.size()));
    if (inserted) welded.push_back(v);
    remap[i] = it->second;
  }
  for (Eigen::Vector3i& t : mesh->triangles) {
    for (int k = 0; k < 3; ++k) t[k] = remap[t[k]];
  }
  mesh->vertices = std::move(welded);
}

double SignedVolume(const TriangleMesh& mesh) {
  double six_v = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    six_v += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  }
  return six_v / 6.0;
}

// Shared tail of every loader: scale, limits, closedness, orientation.
TriangleMesh Finish(TriangleMesh mesh, const std::string& source, const MeshLoadOptions& options) {
  if (mesh.triangles.empty()) throw MeshError(source, "no triangles");
  for (Eigen::Vector3d& v : mesh.vertices) {
    v *= options.scale;
    if (!v.allFinite()) throw MeshError(source, "coordinate overflows after scale");
  }
  WeldIdenticalVertices(&mesh);
  if (options.require_closed) {
    CheckClosedManifold(mesh, source);
    if (SignedVolume(mesh) < 0.0) {
      for (Eigen::Vector3i& t : mesh.triangles) std::swap(t[1], t[2]);
    }
  }
  return mesh;
}

// Resolves one OBJ face reference ("7", "7/2", "7//3", "-1/2/3") to a 0-based
// index, or throws naming the line.
int ObjIndex(const std::string& ref, int num_vertices_so_far, const std::string& where) {
  const std::string head = ref.substr(0, ref.find('/'));
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(head.c_str(), &end, 10);
  if (head.empty() || end != head.c_str() + head.size() || errno == ERANGE) {
    throw MeshError(where, "bad face vertex reference '" + ref + "'");
  }
  if (value == 0) throw MeshError(where, "face index 0 (OBJ indices start at 1)");
  if (value < 0) {
    const long resolved = num_vertices_so_far + value;
    if (resolved < 0) {
      throw MeshError(where, "face index " + std::to_string(value) + " out of range (" +
                                 std::to_string(num_vertices_so_far) + " vertices so far)");
    }
    return static_cast<int>(resolved);
  }
  if (value > std::numeric_limits<int>::max()) {
    throw MeshError(where, "face index " + std::to_string(value) + " out of range");
  }
  return static_cast<int>(value - 1);
}

}  // namespace

bool MeshLoadOptions::IsValid(std::string* why) const {
  std::string message;
  if (max_triangles < 1)
    message = "max_triangles must be >= 1, got " + std::to_string(max_triangles);
  if (!(std::isfinite(scale) && scale > 0.0)) message = "scale must be finite and > 0";
  if (!message.empty() && why != nullptr) *why = message;
  return message.empty();
}

MeshError::MeshError(const std::string& source, const std::string& message)
    : std::runtime_error(source + ": " + message), source_(source) {}

TriangleMesh ParseObj(const std::string& text, const std::string& source,
                      const MeshLoadOptions& options) {
  ValidateOptionsOrThrow(options, source);
  TriangleMesh mesh;
  // Positive indices may refer forward in the file; check them at the end.
  std::vector<std::pair<int, int>> positive_refs;  // (vertex index, line)
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string where = source + ":" + std::to_string(line_number);
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream tokens(line);
    std::string keyword;
    if (!(tokens >> keyword)) continue;
    if (keyword == "v") {
      Eigen::Vector3d v;
      for (int k = 0; k < 3; ++k) {
        std::string token;
        if (!(tokens >> token)) throw MeshError(where, "vertex needs 3 coordinates");
        if (!ParseDouble(token, &v[k]))
          throw MeshError(where, "bad vertex coordinate '" + token + "'");
        if (!std::isfinite(v[k]))
          throw MeshError(where, "non-finite vertex coordinate '" + token + "'");
      }
      mesh.vertices.push_back(v);
    } else if (keyword == "f") {
      std::vector<int> polygon;
      std::string ref;
      while (tokens >> ref) {
        const int index = ObjIndex(ref, mesh.num_vertices(), where);
        if (ref[0] != '-') positive_refs.emplace_back(index, line_number);
        polygon.push_back(index);
      }
      if (polygon.size() < 3) {
        throw MeshError(where,
                        "face needs at least 3 vertices, got " + std::to_string(polygon.size()));
      }
      const long long total = static_cast<long long>(mesh.triangles.size()) + polygon.size() - 2;
      if (total > options.max_triangles)
        throw MeshError(where, HugeMessage(total, options.max_triangles));
      for (size_t k = 1; k + 1 < polygon.size(); ++k) {
        mesh.triangles.emplace_back(polygon[0], polygon[k], polygon[k + 1]);
      }
    }
    // vn, vt, o, g, s, usemtl, mtllib, l, p, ...: not geometry of a solid.
  }
  for (const auto& [index, at_line] : positive_refs) {
    if (index >= mesh.num_vertices()) {
      throw MeshError(source + ":" + std::to_string(at_line),
                      "face index " + std::to_string(index + 1) + " out of range (" +
                          std::to_string(mesh.num_vertices()) + " vertices)");
    }
  }
  return Finish(std::move(mesh), source, options);
}

TriangleMesh ParseStl(const std::string& bytes, const std::string& source,
                      const MeshLoadOptions& options) {
  ValidateOptionsOrThrow(options, source);
  TriangleMesh mesh;
  auto add_vertex = [&](const Eigen::Vector3d& v, const std::string& where) {
    if (!v.allFinite()) throw MeshError(where, "non-finite vertex coordinate");
    mesh.vertices.push_back(v);
  };
  // Binary STL: 80-byte header, uint32 count, 50 bytes per triangle. An ASCII
  // file begins with "solid" but so do some binary ones; the exact size decides.
  bool binary = false;
  uint32_t count = 0;
  if (bytes.size() >= 84) {
    std::memcpy(&count, bytes.data() + 80, 4);
    binary = bytes.size() == 84 + 50ull * count;
  }
  const bool starts_solid = Lower(bytes.substr(0, 5)) == "solid";
  if (binary) {
    if (count > static_cast<uint32_t>(options.max_triangles)) {
      throw MeshError(source, "triangle count field: " + HugeMessage(count, options.max_triangles));
    }
    for (uint32_t i = 0; i < count; ++i) {
      const char* record = bytes.data() + 84 + 50ull * i;
      for (int k = 0; k < 3; ++k) {
        float xyz[3];
        std::memcpy(xyz, record + 12 + 12 * k, 12);
        add_vertex(Eigen::Vector3d(xyz[0], xyz[1], xyz[2]),
                   source + ": triangle " + std::to_string(i) + " vertex " + std::to_string(k));
      }
      mesh.triangles.emplace_back(3 * i, 3 * i + 1, 3 * i + 2);
    }
  } else if (starts_solid) {
    std::istringstream in(bytes);
    std::string line;
    int line_number = 0;
    int in_facet = 0;  // vertices seen in the current facet
    while (std::getline(in, line)) {
      ++line_number;
      const std::string where = source + ":" + std::to_string(line_number);
      std::istringstream tokens(line);
      std::string keyword;
      if (!(tokens >> keyword)) continue;
      keyword = Lower(keyword);
      if (keyword == "vertex") {
        Eigen::Vector3d v;
        for (int k = 0; k < 3; ++k) {
          std::string token;
          if (!(tokens >> token) || !ParseDouble(token, &v[k]))
            throw MeshError(where, "bad vertex line");
        }
        add_vertex(v, where);
        ++in_facet;
      } else if (keyword == "endloop") {
        if (in_facet != 3) {
          throw MeshError(where, "facet has " + std::to_string(in_facet) + " vertices, expected 3");
        }
        const int n = mesh.num_vertices();
        if (mesh.num_triangles() + 1 > options.max_triangles) {
          throw MeshError(where, HugeMessage(mesh.num_triangles() + 1, options.max_triangles));
        }
        mesh.triangles.emplace_back(n - 3, n - 2, n - 1);
        in_facet = 0;
      }
    }
    if (in_facet != 0) throw MeshError(source, "truncated: facet without endloop");
  } else if (bytes.size() >= 84) {
    throw MeshError(source, "binary STL size " + std::to_string(bytes.size()) +
                                " bytes does not match " + "its triangle count field " +
                                std::to_string(count) + " (expected " +
                                std::to_string(84 + 50ull * count) + ")");
  } else {
    throw MeshError(source, "not an STL file (too short for binary, no 'solid' header)");
  }
  return Finish(std::move(mesh), source, options);
}

TriangleMesh LoadTriangleMesh(const std::string& path, const MeshLoadOptions& options) {
  ValidateOptionsOrThrow(options, path);
  const std::string lower = Lower(path);
  const bool obj = EndsWith(lower, ".obj");
  const bool stl = EndsWith(lower, ".stl");
  if (!obj && !stl) throw MeshError(path, "unknown mesh format (expected .obj or .stl)");
  std::ifstream file(path, std::ios::binary);
  if (!file) throw MeshError(path, "cannot open file (missing or unreadable)");
  std::ostringstream contents;
  contents << file.rdbuf();
  if (file.bad()) throw MeshError(path, "read error");
  return obj ? ParseObj(contents.str(), path, options) : ParseStl(contents.str(), path, options);
}

void CheckClosedManifold(const TriangleMesh& mesh, const std::string& source) {
  if (mesh.triangles.empty()) throw MeshError(source, "no triangles");
  const int n = mesh.num_vertices();
  auto key = [n](int u, int v) { return static_cast<int64_t>(u) * n + v; };
  std::unordered_map<int64_t, int> triangle_of_directed_edge;
  triangle_of_directed_edge.reserve(3 * mesh.triangles.size());
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (tri[k] < 0 || tri[k] >= n) {
        throw MeshError(source, "triangle " + std::to_string(t) + " index " +
                                    std::to_string(tri[k]) + " out of range (" + std::to_string(n) +
                                    " vertices)");
      }
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0]) {
      throw MeshError(source, "non-manifold: triangle " + std::to_string(t) + " repeats a vertex");
    }
    for (int k = 0; k < 3; ++k) {
      const int u = tri[k], v = tri[(k + 1) % 3];
      auto [it, inserted] = triangle_of_directed_edge.emplace(key(u, v), t);
      if (!inserted) {
        throw MeshError(source, "non-manifold: edge (" + std::to_string(u) + ", " +
                                    std::to_string(v) +
                                    ") is traversed in the same direction by triangles " +
                                    std::to_string(it->second) + " and " + std::to_string(t) +
                                    " (more than two faces, or inconsistent orientation)");
      }
    }
  }
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const int u = tri[k], v = tri[(k + 1) % 3];
      if (triangle_of_directed_edge.count(key(v, u)) == 0) {
        throw MeshError(source, "open (non-manifold): edge (" + std::to_string(u) + ", " +
                                    std::to_string(v) + ") of triangle " + std::to_string(t) +
                                    " has no opposite neighbour (boundary edge)");
      }
    }
  }
  // Zero volume relative to the bounding box: flat or folded-onto-itself sheets.
  Eigen::Vector3d lo = mesh.vertices[mesh.triangles[0][0]], hi = lo;
  for (const Eigen::Vector3i& tri : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(mesh.vertices[tri[k]]);
      hi = hi.cwiseMax(mesh.vertices[tri[k]]);
    }
  }
  const double extent = (hi - lo).maxCoeff();
  // 1e-9 of the box cube: far above rounding (~1e-16 relative per term), far
  // below any real solid (a 1 m x 1 m x 1 um sheet is 1e-6).
  if (!(std::abs(SignedVolume(mesh)) > 1e-9 * extent * extent * extent)) {
    throw MeshError(source, "degenerate: enclosed volume is zero (flat or self-cancelling mesh)");
  }
}

MassProperties ComputeMassProperties(const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) throw MeshError("mesh", "no triangles");
  // Shift to the vertex mean so the products below do not cancel for meshes
  // far from their origin.
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : mesh.vertices) shift += v;
  shift /= static_cast<double>(mesh.vertices.size());

  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();   // integral of x dV
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // integral of x x' dV
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]] - shift;
    const Eigen::Vector3d b = mesh.vertices[t[1]] - shift;
    const Eigen::Vector3d c = mesh.vertices[t[2]] - shift;
    // Tetrahedron (0, a, b, c): det = 6 V_t; integral of x = V_t (a+b+c)/4;
    // integral of x x' = V_t/20 (a a' + b b' + c c' + s s'), s = a + b + c.
    const double det = a.dot(b.cross(c));
    const Eigen::Vector3d s = a + b + c;
    volume += det / 6.0;
    first += det / 24.0 * s;
    second += det / 120.0 *
              (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  if (!(volume > 0.0)) {
    throw MeshError(
        "mesh", "mass properties need a closed outward mesh; volume = " + std::to_string(volume));
  }
  MassProperties props;
  props.volume_m3 = volume;
  const Eigen::Vector3d com = first / volume;
  const Eigen::Matrix3d second_com = second - volume * com * com.transpose();
  props.p_OCom = com + shift;
  props.unit_inertia_Com = (second_com.trace() * Eigen::Matrix3d::Identity() - second_com) / volume;
  props.unit_inertia_Com = 0.5 * (props.unit_inertia_Com + props.unit_inertia_Com.transpose());
  return props;
}

TriangleMesh ConvexHull(const TriangleMesh& mesh, double shrink_m) {
  if (!(std::isfinite(shrink_m) && shrink_m >= 0.0)) {
    throw std::invalid_argument("ConvexHull: shrink_m must be finite and >= 0");
  }
  // Only vertices that some triangle uses.
  std::vector<char> used(mesh.vertices.size(), 0);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) used.at(t[k]) = 1;
  }
  std::vector<double> coords;
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!used[i]) continue;
    coords.insert(coords.end(), {mesh.vertices[i].x(), mesh.vertices[i].y(), mesh.vertices[i].z()});
  }
  if (coords.size() < 12) throw MeshError("mesh", "convex hull needs at least 4 points");
  btConvexHullComputer computer;
  // shrinkClamp 0.5: never move a face more than half the inner radius.
  const btScalar result = computer.compute(coords.data(), static_cast<int>(3 * sizeof(double)),
                                           static_cast<int>(coords.size() / 3), shrink_m, 0.5);
  if (result < 0 || computer.faces.size() < 4) {
    throw MeshError("mesh", "convex hull failed (points coplanar or degenerate)");
  }
  TriangleMesh hull;
  for (int i = 0; i < computer.vertices.size(); ++i) {
    const btVector3& v = computer.vertices[i];
    hull.vertices.emplace_back(v.x(), v.y(), v.z());
  }
  if (shrink_m == 0.0) {
    // btConvexHullComputer rounds the points to an integer grid of
    // extent / 10216 per axis (for its exact predicates) and returns grid
    // coordinates. Snap each hull vertex back to the input point it stands for
    // (the nearest one, within one grid-cell diagonal), so the hull's vertices
    // are exact input points.
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (size_t i = 0; i < coords.size(); i += 3) {
      const Eigen::Vector3d p(coords[i], coords[i + 1], coords[i + 2]);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const double cell_diagonal = (hi - lo).norm() / 10216.0;
    // Bucket the input points on a grid of cell_diagonal; a hull vertex's
    // source point is then in its own or a neighbouring bucket.
    auto bucket_of = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector3d q = (p - lo) / cell_diagonal;
      return Eigen::Vector3i(static_cast<int>(std::floor(q.x())),
                             static_cast<int>(std::floor(q.y())),
                             static_cast<int>(std::floor(q.z())));
    };
    auto key_of = [](const Eigen::Vector3i& b) {
      return (static_cast<int64_t>(b.x()) * 1000003 + b.y()) * 1000003 + b.z();
    };
    std::unordered_map<int64_t, std::vector<size_t>> buckets;
    for (size_t i = 0; i < coords.size(); i += 3) {
      buckets[key_of(bucket_of(Eigen::Vector3d(coords[i], coords[i + 1], coords[i + 2])))]
          .push_back(i / 3);
    }
    std::vector<char> taken(coords.size() / 3, 0);
    for (Eigen::Vector3d& v : hull.vertices) {
      double best = std::numeric_limits<double>::infinity();
      size_t best_index = 0;
      const Eigen::Vector3i b = bucket_of(v);
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it = buckets.find(key_of(b + Eigen::Vector3i(dx, dy, dz)));
            if (it == buckets.end()) continue;
            for (const size_t i : it->second) {
              const double d =
                  (Eigen::Vector3d(coords[3 * i], coords[3 * i + 1], coords[3 * i + 2]) - v)
                      .squaredNorm();
              if (d < best) {
                best = d;
                best_index = i;
              }
            }
          }
        }
      }
      if (std::sqrt(best) <= cell_diagonal && !taken[best_index]) {
        taken[best_index] = 1;
        v = Eigen::Vector3d(coords[3 * best_index], coords[3 * best_index + 1],
                            coords[3 * best_index + 2]);
      }
    }
  }
  for (int f = 0; f < computer.faces.size(); ++f) {
    const btConvexHullComputer::Edge* first = &computer.edges[computer.faces[f]];
    const btConvexHullComputer::Edge* edge = first->getNextEdgeOfFace();
    const int apex = first->getSourceVertex();
    // Faces are counter-clockwise seen from outside; fan from the first vertex.
    while (edge->getTargetVertex() != apex) {
      hull.triangles.emplace_back(apex, edge->getSourceVertex(), edge->getTargetVertex());
      edge = edge->getNextEdgeOfFace();
    }
  }
  if (!(SignedVolume(hull) > 0.0)) {
    for (Eigen::Vector3i& t : hull.triangles) std::swap(t[1], t[2]);
  }
  if (!(SignedVolume(hull) > 0.0))
    throw MeshError("mesh", "convex hull has zero volume (coplanar points)");
  return hull;
}

TriangleMesh ConvexHull(const TriangleMesh& mesh) { return ConvexHull(mesh, 0.0); }

TriangleMesh MakeBoxMesh(const Eigen::Vector3d& h) {
  TriangleMesh box;
  for (int i = 0; i < 8; ++i) {
    box.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                              (i & 4) ? h.z() : -h.z());
  }
  // Each face as a quad wound counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    box.triangles.emplace_back(q[0], q[1], q[2]);
    box.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return box;
}

std::string ToObjText(const TriangleMesh& mesh) {
  std::ostringstream out;
  out.precision(17);
  for (const Eigen::Vector3d& v : mesh.vertices)
    out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const Eigen::Vector3i& t : mesh.triangles) {
    out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  }
  return out.str();
}

}  // namespace bigrasp::physics
