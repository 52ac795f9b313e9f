#pragma once
// Meshes made of separate pieces: the convex pieces of a decomposition file (one per OBJ `o` or
// `g` group, as V-HACD and CoACD write them), and the test that tells such a file from the one
// closed surface of an object.

#include <string>
#include <vector>

#include "bigrasp/physics/triangle_mesh.h"

namespace bigrasp::physics {

/// Loads the convex pieces of a multi-piece mesh file, each the convex hull (ConvexHull) of its
/// vertices scaled by options.scale. OBJ: one piece per `o` or `g` group that has faces (faces
/// before the first group form a piece of their own); an OBJ without groups, and an STL, give
/// one piece per connected component. Pieces need not be closed (only their vertices count).
/// options.require_closed is ignored. Throws MeshError naming the file (and the group) for a bad
/// file, or a piece with fewer than 4 points or all of them coplanar.
std::vector<TriangleMesh> LoadConvexPieces(const std::string& path,
                                           const MeshLoadOptions& options = {});

/// Tells whether `mesh`, meant as one object's exact surface, is rather a set of pieces (a
/// convex decomposition): two of its connected components whose surfaces cross or touch (FCL
/// triangle tests), or one solid component inside another (the winding number of the outer one
/// at a vertex of the inner one is about 1; a cavity wound inward does not count). Returns an
/// empty string when no two components overlap, else what was found ("pieces 3 and 7 of 12
/// overlap"). Separate shells that do not touch, such as a mug's body and its handle, are one
/// object. Linear in the triangles for one component; pairs are tested only where their bounding
/// boxes overlap.
std::string FindOverlappingPieces(const TriangleMesh& mesh);

/// The number of `o` / `g` groups with faces in an OBJ file (as LoadConvexPieces counts them); 0
/// for a file without groups or that is not an OBJ. Throws MeshError for a file it cannot read.
int NumObjGroups(const std::string& path);

/// The number of connected components (triangles sharing vertex indices) of `mesh`.
int NumConnectedComponents(const TriangleMesh& mesh);

}  // namespace bigrasp::physics
