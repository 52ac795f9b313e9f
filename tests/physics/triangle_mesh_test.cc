#include "bigrasp/physics/triangle_mesh.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>

namespace bigrasp::physics {
namespace {

std::string WriteTempFile(const std::string& name, const std::string& contents) {
  const std::string path = ::testing::TempDir() + "bigrasp_mesh_test_" + name;
  std::ofstream out(path, std::ios::binary);
  out << contents;
  return path;
}

// Corner tetrahedron (0, a e_x, b e_y, c e_z), outward winding.
TriangleMesh CornerTetrahedron(double a, double b, double c) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {a, 0, 0}, {0, b, 0}, {0, 0, c}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

std::string BinaryStl(const TriangleMesh& m) {
  std::string bytes(80, ' ');
  const uint32_t n = static_cast<uint32_t>(m.triangles.size());
  bytes.append(reinterpret_cast<const char*>(&n), 4);
  for (const Eigen::Vector3i& t : m.triangles) {
    float record[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < 3; ++i) record[3 + 3 * k + i] = static_cast<float>(m.vertices[t[k]][i]);
    }
    bytes.append(reinterpret_cast<const char*>(record), 48);
    bytes.append(2, '\0');
  }
  return bytes;
}

std::string AsciiStl(const TriangleMesh& m) {
  std::string s = "solid test\n";
  for (const Eigen::Vector3i& t : m.triangles) {
    s += "  facet normal 0 0 0\n    outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& v = m.vertices[t[k]];
      s += "      vertex " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " +
           std::to_string(v.z()) + "\n";
    }
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid test\n";
}

// Mass properties are sums of a few hundred products of O(L^5) terms; double
// rounding leaves ~1e-15 relative per term, so 1e-12 relative is a safe bound
// that still catches any formula error (which would be O(1)).
constexpr double kRel = 1e-12;

TEST(TriangleMeshMassTest, CornerTetrahedronMatchesClosedForm) {
  const double a = 0.3, b = 0.2, c = 0.5;
  const MassProperties p = ComputeMassProperties(CornerTetrahedron(a, b, c));
  EXPECT_NEAR(p.volume_m3, a * b * c / 6.0, kRel * a * b * c);
  EXPECT_TRUE(p.p_OCom.isApprox(Eigen::Vector3d(a, b, c) / 4.0, kRel));
  // Closed form per unit mass: I_xx = 3 (b^2 + c^2) / 80, I_xy = +a b / 80.
  Eigen::Matrix3d expected;
  expected << 3 * (b * b + c * c) / 80, a * b / 80, a * c / 80,  //
      a * b / 80, 3 * (a * a + c * c) / 80, b * c / 80,          //
      a * c / 80, b * c / 80, 3 * (a * a + b * b) / 80;
  EXPECT_LT((p.unit_inertia_Com - expected).norm(), kRel * expected.norm()) << p.unit_inertia_Com;
  EXPECT_TRUE(p.InertiaAboutCom(2.0).isApprox(2.0 * expected, kRel));
}

TEST(TriangleMeshMassTest, CubeAndBoxMatchClosedForm) {
  const Eigen::Vector3d h(0.045, 0.075, 0.125);  // the bottle's bounding box, half extents
  const MassProperties p = ComputeMassProperties(MakeBoxMesh(h));
  const Eigen::Vector3d full = 2.0 * h;
  EXPECT_NEAR(p.volume_m3, full.prod(), kRel * full.prod());
  EXPECT_LT(p.p_OCom.norm(), kRel * h.norm());
  const Eigen::Vector3d sq = full.cwiseProduct(full);
  const Eigen::Matrix3d expected =
      (Eigen::Vector3d(sq.y() + sq.z(), sq.x() + sq.z(), sq.x() + sq.y()) / 12.0).asDiagonal();
  EXPECT_LT((p.unit_inertia_Com - expected).norm(), kRel * expected.norm()) << p.unit_inertia_Com;

  const MassProperties cube = ComputeMassProperties(MakeBoxMesh(Eigen::Vector3d::Constant(0.5)));
  EXPECT_NEAR(cube.volume_m3, 1.0, kRel);
  EXPECT_LT((cube.unit_inertia_Com - Eigen::Matrix3d::Identity() / 6.0).norm(), kRel);
}

TEST(TriangleMeshMassTest, RotatedTranslatedBoxFarFromOrigin) {
  // Seeded random poses; a box 1 km from its origin checks the centring that
  // keeps the sums from cancelling (without it the inertia loses ~1e-4).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d h(0.02, 0.05, 0.11);
  const Eigen::Vector3d sq = (2.0 * h).cwiseProduct(2.0 * h);
  const Eigen::Matrix3d I_box =
      (Eigen::Vector3d(sq.y() + sq.z(), sq.x() + sq.z(), sq.x() + sq.y()) / 12.0).asDiagonal();
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d R =
        Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    const Eigen::Vector3d t = 1000.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    TriangleMesh box = MakeBoxMesh(h);
    for (Eigen::Vector3d& v : box.vertices) v = R * v + t;
    const MassProperties p = ComputeMassProperties(box);
    // Coordinates of 1e3 m carry 1e-13 m rounding; relative to 0.1 m sizes
    // that is ~1e-12, so the bounds here are 1e-10 (volume, inertia) and 1e-12 m.
    EXPECT_NEAR(p.volume_m3, (2.0 * h).prod(), 1e-10 * (2.0 * h).prod());
    EXPECT_LT((p.p_OCom - t).norm(), 1e-11);
    EXPECT_LT((p.unit_inertia_Com - R * I_box * R.transpose()).norm(), 1e-10 * I_box.norm());
  }
}

TEST(TriangleMeshLoadTest, ObjFormsPolygonsAndNegativeIndices) {
  // A unit cube written with quads, v/vt/vn and v//vn forms, negative indices,
  // comments and ignored statements.
  const std::string obj =
      "# cube\nmtllib x.mtl\no cube\n"
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
      "vt 0 0\nvn 0 0 1\ns off\nusemtl m\n"
      "f 1/1/1 4/1/1 3/1/1 2/1/1\n"  // z = 0, outward -z
      "f 5//1 6//1 7//1 8//1\n"      // z = 1
      "f -8 -7 -3 -4\n"              // y = 0: 1 2 6 5
      "f 2/1 3/1 7/1 6/1\n"          // x = 1
      "f 3 4 8 7\n"                  // y = 1
      "f 4 1 5 8 # x = 0\n";
  const TriangleMesh m = ParseObj(obj, "cube.obj");
  EXPECT_EQ(m.num_triangles(), 12);
  EXPECT_EQ(m.num_vertices(), 8);
  EXPECT_NEAR(ComputeMassProperties(m).volume_m3, 1.0, kRel);
}

TEST(TriangleMeshLoadTest, FanTriangulatesAHexagonalPrism) {
  std::string obj;
  for (int z = 0; z < 2; ++z) {
    for (int k = 0; k < 6; ++k) {
      obj += "v " + std::to_string(std::cos(k * M_PI / 3)) + " " +
             std::to_string(std::sin(k * M_PI / 3)) + " " + std::to_string(z) + "\n";
    }
  }
  obj += "f 6 5 4 3 2 1\nf 7 8 9 10 11 12\n";
  for (int k = 0; k < 6; ++k) {
    const int a = k + 1, b = (k + 1) % 6 + 1;
    obj += "f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(b + 6) + " " +
           std::to_string(a + 6) + "\n";
  }
  const TriangleMesh m = ParseObj(obj, "prism.obj");
  EXPECT_EQ(m.num_triangles(), 2 * 4 + 6 * 2);
  // Printed with 6 decimals: the hexagon's area 3 sqrt(3)/2 up to ~1e-6.
  EXPECT_NEAR(ComputeMassProperties(m).volume_m3, 1.5 * std::sqrt(3.0), 1e-5);
}

TEST(TriangleMeshLoadTest, BinaryAndAsciiStlMatchTheMesh) {
  // Coordinates exactly representable in float, so binary STL is exact.
  const TriangleMesh tet = CornerTetrahedron(0.25, 0.5, 0.125);
  const double volume = 0.25 * 0.5 * 0.125 / 6.0;
  const TriangleMesh binary = LoadTriangleMesh(WriteTempFile("tet_bin.stl", BinaryStl(tet)));
  EXPECT_EQ(binary.num_vertices(), 4);  // welded from 12 soup vertices
  EXPECT_EQ(binary.num_triangles(), 4);
  EXPECT_NEAR(ComputeMassProperties(binary).volume_m3, volume, kRel * volume);
  const TriangleMesh ascii = LoadTriangleMesh(WriteTempFile("tet_ascii.STL", AsciiStl(tet)));
  EXPECT_EQ(ascii.num_vertices(), 4);
  EXPECT_NEAR(ComputeMassProperties(ascii).volume_m3, volume, kRel * volume);
}

TEST(TriangleMeshLoadTest, ScaleAndInsideOutFlip) {
  TriangleMesh box = MakeBoxMesh(Eigen::Vector3d(10, 20, 30));     // "mm"
  for (Eigen::Vector3i& t : box.triangles) std::swap(t[1], t[2]);  // inside-out
  MeshLoadOptions options;
  options.scale = 1e-3;
  const TriangleMesh m = ParseObj(ToObjText(box), "box_mm.obj", options);
  EXPECT_NEAR(ComputeMassProperties(m).volume_m3, 0.02 * 0.04 * 0.06, kRel * 4.8e-5);
}

// Expects a MeshError whose message starts with `source` and contains `needle`.
void ExpectMeshError(const std::function<void()>& load, const std::string& source,
                     const std::string& needle) {
  try {
    load();
    ADD_FAILURE() << "no MeshError; expected one containing '" << needle << "'";
  } catch (const MeshError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(source, 0), 0u) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
}

TEST(TriangleMeshErrorTest, EveryBadInputNamesTheFile) {
  const std::string missing = ::testing::TempDir() + "no_such_mesh.obj";
  ExpectMeshError([&] { LoadTriangleMesh(missing); }, missing, "cannot open");

  const std::string empty = WriteTempFile("empty.obj", "# nothing\nv 0 0 0\n");
  ExpectMeshError([&] { LoadTriangleMesh(empty); }, empty, "no triangles");

  const std::string range = WriteTempFile("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  ExpectMeshError([&] { LoadTriangleMesh(range); }, range + ":4", "index 9 out of range");
  const std::string negative =
      WriteTempFile("negative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n");
  ExpectMeshError([&] { LoadTriangleMesh(negative); }, negative + ":4", "out of range");
  const std::string zero = WriteTempFile("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  ExpectMeshError([&] { LoadTriangleMesh(zero); }, zero + ":4", "index 0");

  const std::string nan = WriteTempFile("nan.obj", "v 0 0 0\nv nan 0 0\n");
  ExpectMeshError([&] { LoadTriangleMesh(nan); }, nan + ":2", "non-finite");
  const std::string inf = WriteTempFile("inf.obj", "v 0 0 0\nv 1 inf 0\n");
  ExpectMeshError([&] { LoadTriangleMesh(inf); }, inf + ":2", "non-finite");
  const std::string junk = WriteTempFile("junk.obj", "v 0 0\n");
  ExpectMeshError([&] { LoadTriangleMesh(junk); }, junk + ":1", "3 coordinates");

  TriangleMesh open_box = MakeBoxMesh(Eigen::Vector3d::Ones());
  open_box.triangles.pop_back();
  const std::string open = WriteTempFile("open.obj", ToObjText(open_box));
  ExpectMeshError([&] { LoadTriangleMesh(open); }, open, "open (non-manifold): edge (");

  TriangleMesh flipped = MakeBoxMesh(Eigen::Vector3d::Ones());
  std::swap(flipped.triangles[3][1], flipped.triangles[3][2]);
  const std::string inconsistent = WriteTempFile("flipped.obj", ToObjText(flipped));
  ExpectMeshError([&] { LoadTriangleMesh(inconsistent); }, inconsistent, "same direction");

  // Three triangles on one edge: a fin glued to a closed box.
  TriangleMesh fin = MakeBoxMesh(Eigen::Vector3d::Ones());
  fin.vertices.emplace_back(3, 0, 0);
  const Eigen::Vector3i first = fin.triangles[0];
  fin.triangles.emplace_back(first[0], first[1], 8);
  const std::string fin_path = WriteTempFile("fin.obj", ToObjText(fin));
  ExpectMeshError([&] { LoadTriangleMesh(fin_path); }, fin_path, "non-manifold");

  // A two-sided flat sheet is edge-manifold but encloses nothing.
  const std::string sheet =
      WriteTempFile("sheet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 3 2\n");
  ExpectMeshError([&] { LoadTriangleMesh(sheet); }, sheet, "degenerate");

  MeshLoadOptions small;
  small.max_triangles = 11;
  const std::string box12 =
      WriteTempFile("box12.obj", ToObjText(MakeBoxMesh(Eigen::Vector3d::Ones())));
  ExpectMeshError([&] { LoadTriangleMesh(box12, small); }, box12, "huge mesh");
  const std::string bin =
      WriteTempFile("box12.stl", BinaryStl(MakeBoxMesh(Eigen::Vector3d::Ones())));
  ExpectMeshError([&] { LoadTriangleMesh(bin, small); }, bin, "huge mesh");
  // A binary STL whose count field promises more than the file holds.
  std::string truncated = BinaryStl(MakeBoxMesh(Eigen::Vector3d::Ones()));
  truncated.resize(truncated.size() - 10);
  const std::string trunc_path = WriteTempFile("truncated.stl", truncated);
  ExpectMeshError([&] { LoadTriangleMesh(trunc_path); }, trunc_path, "does not match");

  const std::string ply = WriteTempFile("mesh.ply", "ply\n");
  ExpectMeshError([&] { LoadTriangleMesh(ply); }, ply, "unknown mesh format");

  MeshLoadOptions bad;
  bad.scale = -1.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("scale"), std::string::npos);
  EXPECT_THROW(LoadTriangleMesh(box12, bad), std::invalid_argument);
}

TEST(TriangleMeshErrorTest, OpenMeshLoadsWhenClosednessIsNotRequired) {
  TriangleMesh open_box = MakeBoxMesh(Eigen::Vector3d::Ones());
  open_box.triangles.pop_back();
  MeshLoadOptions options;
  options.require_closed = false;
  EXPECT_EQ(ParseObj(ToObjText(open_box), "open.obj", options).num_triangles(), 11);
}

TEST(ConvexHullTest, HullOfBoxWithInteriorPointsAndConcavity) {
  // A box with a dent: one extra vertex pushed inward on the +z face, faces
  // re-fanned around it. Its hull is the box.
  const Eigen::Vector3d h(0.05, 0.07, 0.1);
  TriangleMesh box = MakeBoxMesh(h);
  const TriangleMesh hull = ConvexHull(box);
  EXPECT_EQ(hull.num_vertices(), 8);
  CheckClosedManifold(hull, "hull");
  // btConvexHullComputer quantises to 64-bit integers internally; its output
  // deviates from the input by < 1e-12 m here (measured ~1e-17), far inside 1e-12 relative.
  EXPECT_NEAR(ComputeMassProperties(hull).volume_m3, (2 * h).prod(), 1e-9 * (2 * h).prod());

  TriangleMesh dented = box;
  dented.vertices.emplace_back(0.0, 0.0, 0.5 * h.z());
  const int apex = dented.num_vertices() - 1;
  // Replace the two +z triangles (indices 10, 11 in MakeBoxMesh) with a fan to the dent.
  const Eigen::Vector3i t10 = dented.triangles[10], t11 = dented.triangles[11];
  const int quad[4] = {t10[0], t10[1], t10[2], t11[2]};
  dented.triangles.resize(10);
  for (int k = 0; k < 4; ++k) dented.triangles.emplace_back(quad[k], quad[(k + 1) % 4], apex);
  CheckClosedManifold(dented, "dented");
  const double dent_volume = 4.0 * h.x() * h.y() * (0.5 * h.z()) / 3.0;  // pyramid removed
  EXPECT_NEAR(ComputeMassProperties(dented).volume_m3, (2 * h).prod() - dent_volume, kRel);
  const TriangleMesh dented_hull = ConvexHull(dented);
  EXPECT_EQ(dented_hull.num_vertices(), 8);
  EXPECT_NEAR(ComputeMassProperties(dented_hull).volume_m3, (2 * h).prod(), 1e-9 * (2 * h).prod());

  // Shrinking moves every face inward by the amount: a smaller box. Bullet
  // does it on its integer grid (cell_i = extent_i / 10216), so each face may
  // be off by one cell along its axis: volume error <= sum_i 2 A_i cell_i,
  // A_i the area of the faces normal to axis i.
  const double m = 0.5e-3;
  const TriangleMesh shrunk = ConvexHull(box, m);
  const Eigen::Vector3d cell = 2.0 * h / 10216.0;
  const Eigen::Vector3d face_area(4 * h.y() * h.z(), 4 * h.x() * h.z(), 4 * h.x() * h.y());
  const double shrunk_error =
      ComputeMassProperties(shrunk).volume_m3 - (2 * (h.array() - m)).prod();
  std::printf("[ measured ] shrunk box volume error %.3g m^3 (bound %.3g)\n", shrunk_error,
              2 * face_area.dot(cell));
  EXPECT_LE(std::abs(shrunk_error), 2 * face_area.dot(cell));

  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  flat.triangles = {{0, 1, 2}, {1, 3, 2}};
  EXPECT_THROW(ConvexHull(flat), MeshError);
}

TEST(ConvexHullTest, RandomPointCloudHullContainsEveryPoint) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 0.05);
  TriangleMesh cloud;
  for (int i = 0; i < 300; ++i) cloud.vertices.emplace_back(g(rng), g(rng), g(rng));
  for (int i = 0; i + 2 < 300; i += 3) cloud.triangles.emplace_back(i, i + 1, i + 2);
  const TriangleMesh hull = ConvexHull(cloud);
  CheckClosedManifold(hull, "hull");
  // Every input point is inside every face plane or within one cell diagonal
  // of Bullet's integer grid (|extent| / 10216), which decides the hull.
  Eigen::Vector3d lo = cloud.vertices[0], hi = lo;
  for (const Eigen::Vector3d& p : cloud.vertices) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double cell_diagonal = (hi - lo).norm() / 10216.0;
  double worst = 0.0;
  for (const Eigen::Vector3i& t : hull.triangles) {
    const Eigen::Vector3d a = hull.vertices[t[0]];
    const Eigen::Vector3d n = (hull.vertices[t[1]] - a).cross(hull.vertices[t[2]] - a).normalized();
    for (const Eigen::Vector3d& p : cloud.vertices) worst = std::max(worst, n.dot(p - a));
  }
  std::printf(
      "[ measured ] hull excludes input points by at most %.3g m (grid cell diagonal %.3g m)\n",
      worst, cell_diagonal);
  EXPECT_LE(worst, cell_diagonal);
  // Hull vertices are exact input points (snapped back from the grid).
  for (const Eigen::Vector3d& v : hull.vertices) {
    bool found = false;
    for (const Eigen::Vector3d& p : cloud.vertices) found = found || p == v;
    EXPECT_TRUE(found) << v.transpose();
  }
}

}  // namespace
}  // namespace bigrasp::physics

namespace bigrasp::physics {
namespace {

// Fixtures written by tests/physics/data/generate_fixtures.py (assets engineer).
std::string Fixture(const std::string& name) {
  return std::string(BIGRASP_SOURCE_DIR) + "/tests/physics/data/meshes/" + name;
}

TEST(TriangleMeshFixtureTest, TetrahedronInAllThreeFormats) {
  // Corner tetrahedron with legs L = 0.1 m: volume L^3/6, centroid L/4, unit
  // inertia about the centroid 3 L^2/40 on the diagonal, +L^2/80 off it.
  const double L = 0.1;
  Eigen::Matrix3d expected = Eigen::Matrix3d::Constant(L * L / 80);
  expected.diagonal().setConstant(3 * L * L / 40);
  for (const std::string name : {"tetrahedron.obj", "tetrahedron.stl", "tetrahedron_ascii.stl"}) {
    const TriangleMesh m = LoadTriangleMesh(Fixture(name));
    EXPECT_EQ(m.num_triangles(), 4) << name;
    EXPECT_EQ(m.num_vertices(), 4) << name;
    const MassProperties p = ComputeMassProperties(m);
    // Binary STL stores float32: 0.1f is off by 1.49e-8 relative, so volume
    // (L^3) by 4.5e-8, inertia (L^2) by 3e-8, centroid (L) by 1.5e-8: 1e-7
    // relative covers every format (the OBJ and ASCII files are exact to 1e-15).
    EXPECT_NEAR(p.volume_m3, L * L * L / 6, 1e-7 * L * L * L / 6) << name;
    EXPECT_LT((p.p_OCom - Eigen::Vector3d::Constant(L / 4)).norm(), 1e-7 * L) << name;
    EXPECT_LT((p.unit_inertia_Com - expected).norm(), 1e-7 * expected.norm()) << name;
  }
}

TEST(TriangleMeshFixtureTest, UserStyleCubeAndBadFiles) {
  const TriangleMesh cube = LoadTriangleMesh(Fixture("cube_quads.obj"));
  EXPECT_EQ(cube.num_triangles(), 12);
  const MassProperties p = ComputeMassProperties(cube);
  EXPECT_NEAR(p.volume_m3, 6.4e-5, 1e-12 * 6.4e-5);
  EXPECT_LT((p.p_OCom - Eigen::Vector3d(0.1, 0, 0)).norm(), 1e-13);
  ExpectMeshError([] { LoadTriangleMesh(Fixture("empty.obj")); }, Fixture("empty.obj"),
                  "no triangles");
  ExpectMeshError([] { LoadTriangleMesh(Fixture("non_manifold.obj")); },
                  Fixture("non_manifold.obj"), "non-manifold: edge (1, 0)");
  ExpectMeshError([] { LoadTriangleMesh(Fixture("open_box.obj")); }, Fixture("open_box.obj"),
                  "open");
}

}  // namespace
}  // namespace bigrasp::physics
