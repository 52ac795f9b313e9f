#include "bigrasp/physics/internal/vertex_clustering.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace bigrasp::physics::internal {
namespace {

std::string BottlePath() {
  return std::string(BIGRASP_SOURCE_DIR) + "/tests/scenario/data/scanned_bottle/meshes/visual.obj";
}

TEST(VertexClusteringTest, FineCellsKeepTheMeshCoarseCellsMergeIt) {
  const TriangleMesh box = MakeBoxMesh(Eigen::Vector3d(0.01, 0.02, 0.03));
  const ClusteredMesh same = ClusterVertices(box, 1e-4);
  EXPECT_EQ(same.mesh.num_vertices(), box.num_vertices());
  EXPECT_EQ(same.mesh.num_triangles(), box.num_triangles());
  ASSERT_EQ(same.cell_of_vertex.size(), box.vertices.size());
  for (size_t i = 0; i < box.vertices.size(); ++i) {
    EXPECT_TRUE(same.mesh.vertices[same.cell_of_vertex[i]].isApprox(box.vertices[i]));
  }
  // One cell holds the whole box: every triangle collapses.
  const ClusteredMesh one = ClusterVertices(box, 1.0);
  EXPECT_EQ(one.mesh.num_vertices(), 1);
  EXPECT_EQ(one.mesh.num_triangles(), 0);
  EXPECT_THROW(ClusterVertices(box, 0.0), std::invalid_argument);
}

TEST(VertexClusteringTest, ScanIsSimplifiedToTheTargetAndNoFurther) {
  const TriangleMesh bottle = LoadTriangleMesh(BottlePath());
  for (const int target : {1000, 3000}) {
    const ClusteredMesh simple = SimplifyToTriangles(bottle, target);
    EXPECT_LE(simple.mesh.num_triangles(), target);
    EXPECT_GE(simple.mesh.num_triangles(), target / 2) << target;
    ASSERT_EQ(simple.cell_of_vertex.size(), bottle.vertices.size());
    for (const Eigen::Vector3i& t : simple.mesh.triangles) {
      EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
    }
  }
  // A target above the mesh's size keeps every triangle.
  EXPECT_EQ(SimplifyToTriangles(bottle, 100000).mesh.num_triangles(), bottle.num_triangles());
}

}  // namespace
}  // namespace bigrasp::physics::internal
