#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bigrasp/physics/triangle_mesh.h"

namespace bigrasp::physics {

/// Options of DecomposeConvex.
struct ConvexDecompositionOptions {
  /// Largest concavity a piece may keep, as a fraction of the mesh's bounding-box diagonal
  /// (HACD's concavity on its normalised scale of 1000). 0.01 of a 0.14 m mug is 1.4 mm.
  double concavity_fraction = 0.01;
  /// A connected component whose convex hull exceeds its own volume by at most this fraction
  /// is convex already: it is one piece, its hull.
  double convex_volume_tolerance = 1e-3;
  /// Most pieces one component may need (>= 1); more is a MeshError. HACD merges clusters while
  /// the concavity allows, so only a degenerate input reaches it.
  int max_pieces_per_component = 64;

  bool IsValid(std::string* why) const;
};

/// A convex decomposition: closed, outward-wound convex pieces whose union covers the mesh.
struct ConvexDecomposition {
  std::vector<TriangleMesh> pieces;  ///< in the mesh's frame
  std::uint64_t content_hash = 0;    ///< of the mesh and options (the cache key)
  bool from_cache = false;           ///< computed earlier in this process
};

/// Convex decomposition of a closed triangle mesh for collision (Bullet's HACD, Khaled Mamou's
/// hierarchical approximate convex decomposition, shipped in Bullet's Extras). Each connected
/// component is decomposed on its own; a convex component is one piece. Every piece is the
/// convex hull (ConvexHull) of its cluster's mesh vertices, so each mesh triangle lies in a piece
/// (a flat cluster is thickened inward by the concavity bound);
/// a piece may stick out of the mesh by up to the concavity bound where it bridges a concave
/// region. Results are cached in memory by a hash of the mesh's vertices, triangles and the
/// options, so that loading the same object again costs a lookup. Thread-safe. Throws MeshError
/// (source "mesh") when the mesh has no triangles or a piece is flat, std::invalid_argument for
/// bad options.
ConvexDecomposition DecomposeConvex(const TriangleMesh& mesh,
                                    const ConvexDecompositionOptions& options = {});

/// The connected components of a mesh (triangles sharing vertex indices), each re-indexed.
std::vector<TriangleMesh> ConnectedComponents(const TriangleMesh& mesh);

}  // namespace bigrasp::physics
