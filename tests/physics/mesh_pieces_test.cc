#include "bigrasp/physics/mesh_pieces.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "bigrasp/physics/grasp_scene.h"

namespace bigrasp::physics {
namespace {

const std::string kData = std::string(BIGRASP_SOURCE_DIR) + "/tests/scenario/data/scanned_bottle/";

// `b` appended to `a` as a second component, moved by `offset`, wound inward when `inward`.
TriangleMesh Join(TriangleMesh a, TriangleMesh b, const Eigen::Vector3d& offset, bool inward) {
  const int base = a.num_vertices();
  for (const Eigen::Vector3d& v : b.vertices) a.vertices.push_back(v + offset);
  for (Eigen::Vector3i t : b.triangles) {
    if (inward) std::swap(t[1], t[2]);
    a.triangles.push_back(t + Eigen::Vector3i::Constant(base));
  }
  return a;
}

TEST(MeshPiecesTest, OverlappingCubesAreFound) {
  const TriangleMesh cube = MakeBoxMesh(Eigen::Vector3d(0.01, 0.01, 0.01));
  // Surfaces that cross: the second cube moved by half its size.
  const std::string crossing =
      FindOverlappingPieces(Join(cube, cube, Eigen::Vector3d(0.01, 0.0, 0.0), false));
  EXPECT_NE(crossing.find("pieces 0 and 1 of 2 overlap"), std::string::npos) << crossing;
  // Touching along a face, as the pieces of a decomposition do.
  EXPECT_NE(FindOverlappingPieces(Join(cube, cube, Eigen::Vector3d(0.02, 0.0, 0.0), false)), "");
  // One solid inside the other, both wound outward.
  EXPECT_NE(FindOverlappingPieces(Join(cube, MakeBoxMesh(Eigen::Vector3d::Constant(0.004)),
                                       Eigen::Vector3d::Zero(), false)),
            "");
}

TEST(MeshPiecesTest, SeparateShellsAndCavitiesAreOneObject) {
  const TriangleMesh cube = MakeBoxMesh(Eigen::Vector3d(0.01, 0.01, 0.01));
  EXPECT_EQ(FindOverlappingPieces(cube), "");
  EXPECT_EQ(FindOverlappingPieces(Join(cube, cube, Eigen::Vector3d(0.03, 0.0, 0.0), false)), "");
  // A hollow cube: the inner shell wound inward is the cavity's wall.
  EXPECT_EQ(FindOverlappingPieces(Join(cube, MakeBoxMesh(Eigen::Vector3d::Constant(0.004)),
                                       Eigen::Vector3d::Zero(), true)),
            "");
  // The mug: a body and a handle 1 mm clear of it.
  const TriangleMesh mug =
      LoadTriangleMesh(std::string(BIGRASP_SOURCE_DIR) + "/assets/objects/mug.obj");
  EXPECT_EQ(NumConnectedComponents(mug), 2);
  EXPECT_EQ(FindOverlappingPieces(mug), "");
}

TEST(MeshPiecesTest, LoadsOnePiecePerObjGroup) {
  const std::vector<TriangleMesh> pieces = LoadConvexPieces(kData + "meshes/collision.obj");
  ASSERT_EQ(pieces.size(), 144u);
  for (const TriangleMesh& piece : pieces) {
    // Each is a closed convex hull: every vertex on or behind every face plane.
    ASSERT_NO_THROW(CheckClosedManifold(piece, "piece"));
    EXPECT_GT(ComputeMassProperties(piece).volume_m3, 0.0);
  }
}

TEST(MeshPiecesTest, GroupsWithoutNamesAndFacesBeforeTheFirstGroup) {
  const std::string path = ::testing::TempDir() + "bigrasp_mesh_pieces_groups.obj";
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                         "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
                         "g\nv 5 0 0\nv 6 0 0\nv 5 1 0\nv 5 0 1\n"
                         "f 5 7 6\nf 5 6 8\nf 5 8 7\nf 6 7 8\n";
  const std::vector<TriangleMesh> pieces = LoadConvexPieces(path);
  ASSERT_EQ(pieces.size(), 2u);
  EXPECT_NEAR(ComputeMassProperties(pieces[1]).volume_m3, 1.0 / 6.0, 1e-12);
}

TEST(MeshPiecesTest, FlatPieceNamesTheFileAndThePiece) {
  const std::string path = ::testing::TempDir() + "bigrasp_mesh_pieces_flat.obj";
  std::ofstream(path) << "o flat_one\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n";
  try {
    LoadConvexPieces(path);
    FAIL() << "a flat piece was accepted";
  } catch (const MeshError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("flat_one"), std::string::npos) << what;
  }
}

std::string ObjectError(const ObjectSpec& spec) {
  try {
    MakeObjectModel(spec);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(MeshPiecesTest, DecompositionAsTheExactSurfaceIsRefused) {
  ObjectSpec spec;
  spec.shape = ObjectShape::kMesh;
  spec.mesh_file = kData + "meshes/collision.obj";
  spec.mass_kg = 0.3;
  const std::string e = ObjectError(spec);
  EXPECT_EQ(e.rfind("object.mesh_file: " + spec.mesh_file + ": ", 0), 0u) << e;
  EXPECT_NE(e.find("object.collision_mesh_file"), std::string::npos) << e;
  // The same pieces as the collision mesh, beside the exact surface, are what it should be.
  spec.collision_mesh_file = spec.mesh_file;
  spec.mesh_file = kData + "meshes/visual.obj";
  const ObjectModel model = MakeObjectModel(spec);
  EXPECT_EQ(model.pieces().size(), 144u);
  EXPECT_EQ(model.collision_source(), spec.collision_mesh_file);
  EXPECT_EQ(model.mesh().num_triangles(), 15616);
}

}  // namespace
}  // namespace bigrasp::physics
