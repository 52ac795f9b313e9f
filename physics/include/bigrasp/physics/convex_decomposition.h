#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bigrasp/physics/triangle_mesh.h"

namespace bigrasp::physics {

/// Options of DecomposeConvex.
struct ConvexDecompositionOptions {
  /// Largest concavity a piece may keep, as a fraction of the component's bounding-box diagonal
  /// (HACD's concavity on its normalised scale of 1000). 0.01 of a 0.14 m mug is 1.4 mm.
  double concavity_fraction = 0.01;
  /// The same in metres when > 0 (then concavity_fraction is not used); 0: unset.
  double max_concavity_m = 0.0;
  /// A connected component whose convex hull exceeds its own volume by at most this fraction
  /// is convex already: it is one piece, its hull.
  double convex_volume_tolerance = 1e-3;
  /// Most pieces one component may need (>= 1); more is a MeshError. HACD merges clusters while
  /// the concavity allows, so only a degenerate input or a small concavity reaches it.
  int max_pieces_per_component = 64;
  /// The name that error gives max_pieces_per_component (the key a user sets it with).
  std::string max_pieces_name = "max_pieces_per_component";
  /// A component of more triangles than this (>= 4) is first simplified by vertex clustering
  /// to at most this many; HACD's time grows faster than linearly with the triangles. Each
  /// piece is then the hull of the original vertices of its cluster, so every vertex of the
  /// mesh stays inside a piece.
  int max_hacd_triangles = 3000;
  /// Read and write the on-disk cache (DecomposeConvex).
  bool use_disk_cache = true;
  /// Report progress on stderr when a decomposition takes longer than a second.
  bool report_progress = true;

  bool IsValid(std::string* why) const;
};

/// Where DecomposeConvex found a decomposition.
enum class DecompositionSource { kComputed, kMemoryCache, kDiskCache };

/// A convex decomposition: closed, outward-wound convex pieces whose union covers the mesh.
struct ConvexDecomposition {
  std::vector<TriangleMesh> pieces;  ///< in the mesh's frame
  std::uint64_t content_hash = 0;    ///< of the mesh and options (the cache key)
  bool from_cache = false;           ///< not computed by this call
  DecompositionSource source = DecompositionSource::kComputed;
};

/// Convex decomposition of a closed triangle mesh for collision (Bullet's HACD, Khaled Mamou's
/// hierarchical approximate convex decomposition, shipped in Bullet's Extras). Each connected
/// component is decomposed on its own; a convex component is one piece. Every piece is the
/// convex hull (ConvexHull) of its cluster's mesh vertices, so each mesh triangle lies in a piece
/// (a flat cluster is thickened inward by the concavity bound);
/// a piece may stick out of the mesh by up to the concavity bound where it bridges a concave
/// region. Results are cached by a hash of the mesh's vertices, triangles and the options that
/// change the pieces: in memory, and on disk in $BIGRASP_CACHE_DIR, else
/// $XDG_CACHE_HOME/bigrasp, else ~/.cache/bigrasp (an entry that is not whole and valid is
/// recomputed; a cache that cannot be written is a warning on stderr). Thread-safe, and
/// processes may share the cache. Throws MeshError
/// (source "mesh") when the mesh has no triangles, a piece is flat or a component needs more
/// than max_pieces_per_component pieces (named max_pieces_name), std::invalid_argument for bad
/// options.
ConvexDecomposition DecomposeConvex(const TriangleMesh& mesh,
                                    const ConvexDecompositionOptions& options = {});

/// The connected components of a mesh (triangles sharing vertex indices), each re-indexed.
std::vector<TriangleMesh> ConnectedComponents(const TriangleMesh& mesh);

}  // namespace bigrasp::physics
