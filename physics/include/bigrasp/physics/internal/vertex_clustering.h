#pragma once

#include <vector>

#include "bigrasp/physics/triangle_mesh.h"

namespace bigrasp::physics::internal {

// A mesh simplified by vertex clustering: the vertices of each cell of a uniform grid become one
// vertex (their mean), and triangles whose corners fall in fewer than three cells are dropped
// (duplicates too). `cell_of_vertex[i]` is the simplified vertex of input vertex i.
struct ClusteredMesh {
  TriangleMesh mesh;
  std::vector<int> cell_of_vertex;
};

// Clusters `mesh` on a grid of cubic cells of edge `cell_m` (m, > 0) aligned with the bounding
// box's lower corner. The result need not be a 2-manifold.
ClusteredMesh ClusterVertices(const TriangleMesh& mesh, double cell_m);

// Clusters `mesh` on the largest grid (a cell of the bounding-box diagonal / 8, halved and then
// bisected) that keeps at most `max_triangles` (>= 1) triangles, aiming at three quarters of
// them or more; the mesh's own triangles when it has no more than that.
ClusteredMesh SimplifyToTriangles(const TriangleMesh& mesh, int max_triangles);

}  // namespace bigrasp::physics::internal
