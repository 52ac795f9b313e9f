#pragma once

#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

namespace bigrasp::physics {

/// An indexed triangle mesh. Vertices in metres in the mesh's own frame (for an
/// object, its frame O); triangles index `vertices` (0-based) and wind
/// counter-clockwise seen from outside (outward normal by the right-hand rule).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;

  int num_vertices() const { return static_cast<int>(vertices.size()); }
  int num_triangles() const { return static_cast<int>(triangles.size()); }
};

/// Options for LoadTriangleMesh / ParseObj / ParseStl.
struct MeshLoadOptions {
  /// Refuse meshes with more triangles than this ("huge mesh"), so a bad or
  /// hostile file cannot exhaust memory or time. Must be >= 1.
  int max_triangles = 1000000;
  /// Multiplies every coordinate: file units to metres (1.0 = the file is in m,
  /// 0.001 = the file is in mm). Must be finite and > 0.
  double scale = 1.0;
  /// Require a closed, consistently oriented 2-manifold with non-zero volume
  /// (CheckClosedManifold). Objects need it for mass properties; turn off only
  /// to inspect a broken file.
  bool require_closed = true;

  bool IsValid(std::string* why) const;
};

/// Bad mesh input. what() always starts with the file (or source) name and
/// names the line or field, e.g. "bottle.obj:12: face index 9 out of range
/// (8 vertices)".
class MeshError : public std::runtime_error {
 public:
  MeshError(const std::string& source, const std::string& message);
  /// The file (or source name) the error is about.
  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

/// Loads an OBJ (by extension .obj) or STL (.stl, binary or ASCII) file.
/// OBJ: `v x y z` and `f` lines; polygons are fan-triangulated; indices may be
/// negative (relative) and in the forms v, v/vt, v//vn, v/vt/vn; other
/// statements (vn, vt, o, g, usemtl, s, ...) are ignored. STL vertices are
/// merged when bit-identical. With options.require_closed the mesh is checked
/// by CheckClosedManifold; a closed mesh wound inside-out (negative volume) is
/// flipped to outward winding. Throws MeshError (missing/unreadable file, no
/// triangles, index out of range, non-finite coordinate, huge mesh,
/// non-manifold/open, degenerate) and std::invalid_argument for bad options.
TriangleMesh LoadTriangleMesh(const std::string& path, const MeshLoadOptions& options = {});

/// Parses OBJ text; `source` names it in error messages. Same rules as
/// LoadTriangleMesh.
TriangleMesh ParseObj(const std::string& text, const std::string& source,
                      const MeshLoadOptions& options = {});

/// Parses STL bytes (binary or ASCII); `source` names it in error messages.
TriangleMesh ParseStl(const std::string& bytes, const std::string& source,
                      const MeshLoadOptions& options = {});

/// Throws MeshError naming `source` and the first bad edge (its two vertex
/// indices and the triangles) unless every undirected edge is shared by exactly
/// two triangles that traverse it in opposite directions, and the enclosed
/// volume is non-zero (relative to the bounding box). Also rejects triangles
/// that repeat a vertex index.
void CheckClosedManifold(const TriangleMesh& mesh, const std::string& source);

/// Mass properties of the solid bounded by a closed, outward-wound mesh of
/// uniform density, by the divergence theorem (sum of signed tetrahedra from
/// the origin to each triangle; exact for the polyhedron up to rounding).
struct MassProperties {
  double volume_m3 = 0.0;  ///< enclosed volume (m^3), > 0 for outward winding
  Eigen::Vector3d p_OCom = Eigen::Vector3d::Zero();  ///< centre of mass in the mesh frame (m)
  /// Inertia about the CoM per unit mass (m^2), expressed in the mesh frame;
  /// multiply by the mass in kg for kg m^2.
  Eigen::Matrix3d unit_inertia_Com = Eigen::Matrix3d::Zero();

  /// Inertia tensor about the CoM (kg m^2) for a body of `mass_kg`.
  Eigen::Matrix3d InertiaAboutCom(double mass_kg) const { return mass_kg * unit_inertia_Com; }
};

/// Mass properties of a closed mesh (see MassProperties). Throws MeshError
/// (source "mesh") if the volume is not positive.
MassProperties ComputeMassProperties(const TriangleMesh& mesh);

/// Convex hull of the mesh's vertices as a closed, outward-wound triangle mesh
/// (hull faces fan-triangulated), computed with Bullet's btConvexHullComputer.
/// That algorithm decides the hull on an integer grid of (bounding-box extent)
/// / 10216 per axis; the returned vertices are snapped back to the exact input
/// points, so every input point lies inside the hull or within about one grid
/// cell (extent * 1.7e-4; 40 um for a 250 mm object) of it. Throws MeshError
/// (source "mesh") if the points are coplanar.
TriangleMesh ConvexHull(const TriangleMesh& mesh);

/// Convex hull with every face moved inward by shrink_m (m, >= 0; clamped by
/// Bullet to half the hull's inner radius): the core of a Bullet hull shape
/// whose margin equals shrink_m, so that core + margin coincides with the hull
/// on its faces and rounds its edges and vertices. For shrink_m > 0 the
/// vertices stay on Bullet's grid (see above): faces are off by up to one grid
/// cell.
TriangleMesh ConvexHull(const TriangleMesh& mesh, double shrink_m);

/// Axis-aligned box [-h, h] as a closed outward mesh (12 triangles); for tests
/// and primitive geometry.
TriangleMesh MakeBoxMesh(const Eigen::Vector3d& half_extents_m);

/// Writes the mesh as OBJ text (1-based `v`/`f` lines, full double precision).
std::string ToObjText(const TriangleMesh& mesh);

}  // namespace bigrasp::physics
