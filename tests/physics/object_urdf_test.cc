#include "bigrasp/physics/object_urdf.h"

#include <gtest/gtest.h>

#include <BulletDynamics/Dynamics/btRigidBody.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/urdf_loader.h"

namespace bigrasp::physics {
namespace {

namespace fs = std::filesystem;

// A box object written the way datasets write them, with every value known in closed form:
// the visual box (100 x 60 x 40 mm) in millimetres with scale 0.001, placed by an <origin> that
// turns it 90 deg about z and moves it 10 mm along x; an <inertial> whose origin is off the box
// centre and turned 0.3 rad about z, with a diagonal tensor in that frame; collision elements: a
// box primitive and an OBJ of two `o` pieces; <contact><lateral_friction value="0.7"/>.
constexpr double kMassKg = 0.5;
const Eigen::Vector3d kHalfExtentsM(0.05, 0.03, 0.02);  // of the visual box, in its own frame
const Eigen::Vector3d kVisualXyz(0.01, 0.0, 0.0);
const Eigen::Vector3d kComXyz(0.012, -0.003, 0.004);
constexpr double kInertialYaw = 0.3;
const Eigen::Vector3d kInertiaDiag(2e-4, 5e-4, 6e-4);  // kg m^2 in the inertial frame

struct BoxOptions {
  bool inertial = true;
  std::string friction = "0.7";
  bool two_visuals = false;
};

// One directory per test: CTest runs the tests of this file as parallel processes, and files
// of the same name written by two of them at once would race.
std::string Dir() {
  const std::string dir = ::testing::TempDir() + "bigrasp_object_urdf_test_" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name() + "/";
  fs::create_directories(dir + "meshes");
  return dir;
}

std::string WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

std::string BoxObjMillimetres() {
  TriangleMesh box = MakeBoxMesh(kHalfExtentsM);
  for (Eigen::Vector3d& v : box.vertices) v *= 1000.0;
  return ToObjText(box);
}

// Two unit-free cubes as `o` groups: [0, 10]^3 mm and [20, 30] x [0, 10] x [0, 10] mm.
std::string TwoPieceObj() {
  std::ostringstream out;
  for (int piece = 0; piece < 2; ++piece) {
    out << "o piece_" << piece << "\n";
    TriangleMesh cube = MakeBoxMesh(Eigen::Vector3d(5, 5, 5));
    for (const Eigen::Vector3d& v : cube.vertices) {
      out << "v " << v.x() + 5 + 20 * piece << " " << v.y() + 5 << " " << v.z() + 5 << "\n";
    }
    for (const Eigen::Vector3i& t : cube.triangles) {
      out << "f " << t[0] + 1 + 8 * piece << " " << t[1] + 1 + 8 * piece << " "
          << t[2] + 1 + 8 * piece << "\n";
    }
  }
  return out.str();
}

std::string WriteBoxUrdf(const std::string& name, const BoxOptions& o = {}) {
  const std::string dir = Dir();
  WriteFile(dir + "meshes/box_mm.obj", BoxObjMillimetres());
  WriteFile(dir + "meshes/two_pieces.obj", TwoPieceObj());
  std::ostringstream u;
  u.precision(17);
  const std::string visual =
      "<visual><origin xyz=\"0.01 0 0\" rpy=\"0 0 1.5707963267948966\"/><geometry><mesh "
      "filename=\"package://objects/meshes/box_mm.obj\" scale=\"0.001 0.001 0.001\"/>"
      "</geometry></visual>";
  u << "<robot name=\"box\"><link name=\"box\">";
  if (!o.friction.empty()) {
    u << "<contact><lateral_friction value=\"" << o.friction << "\"/></contact>";
  }
  if (o.inertial) {
    u << "<inertial><origin xyz=\"" << kComXyz.x() << " " << kComXyz.y() << " " << kComXyz.z()
      << "\" rpy=\"0 0 " << kInertialYaw << "\"/><mass value=\"" << kMassKg << "\"/><inertia ixx=\""
      << kInertiaDiag.x() << "\" iyy=\"" << kInertiaDiag.y() << "\" izz=\"" << kInertiaDiag.z()
      << "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>";
  }
  u << visual << (o.two_visuals ? visual : "");
  u << "<collision><origin xyz=\"0.01 0 0\" rpy=\"0 0 1.5707963267948966\"/><geometry><box "
       "size=\"0.1 0.06 0.04\"/></geometry></collision>"
    << "<collision><origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/><geometry><mesh "
       "filename=\"meshes/two_pieces.obj\" scale=\"0.001 0.001 0.001\"/></geometry></collision>"
    << "</link></robot>\n";
  return WriteFile(dir + name, u.str());
}

Eigen::Matrix3d Rz(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Rounding of a few products of doubles of order 1e-3 .. 1e-1.
constexpr double kTight = 1e-12;

TEST(ObjectUrdfTest, ReadsInertialVisualCollisionsAndFriction) {
  const std::string path = WriteBoxUrdf("box.urdf");
  const ObjectUrdf urdf = ParseObjectUrdf(path, {{"objects", Dir()}});
  EXPECT_EQ(urdf.link, "box");
  ASSERT_TRUE(urdf.inertial.has_value());
  EXPECT_DOUBLE_EQ(urdf.inertial->mass_kg, kMassKg);
  EXPECT_TRUE(urdf.inertial->p_OCom.isApprox(kComXyz, kTight));
  const Eigen::Matrix3d I_expected =
      Rz(kInertialYaw) * kInertiaDiag.asDiagonal() * Rz(kInertialYaw).transpose();
  EXPECT_LT((urdf.inertial->I_Com_O - I_expected).cwiseAbs().maxCoeff(), 1e-18);
  EXPECT_GT(std::abs(urdf.inertial->I_Com_O(0, 1)), 1e-5);  // not diagonal in O
  ASSERT_TRUE(urdf.lateral_friction.has_value());
  EXPECT_DOUBLE_EQ(*urdf.lateral_friction, 0.7);
  EXPECT_EQ(urdf.visual.kind, ObjectUrdfGeometry::Kind::kMesh);
  EXPECT_EQ(urdf.visual.scale, Eigen::Vector3d::Constant(0.001));
  ASSERT_EQ(urdf.collisions.size(), 2u);
  EXPECT_EQ(urdf.collisions[0].kind, ObjectUrdfGeometry::Kind::kBox);
}

TEST(ObjectUrdfTest, VisualSurfaceHasScaleAndOriginApplied) {
  const ObjectUrdf urdf = ParseObjectUrdf(WriteBoxUrdf("box.urdf"), {{"objects", Dir()}});
  const TriangleMesh mesh = LoadVisualSurface(urdf);
  // Turned 90 deg about z: the 100 mm side along y, the 60 mm side along x, centred at x = 10 mm.
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : mesh.vertices) box.extend(v);
  EXPECT_TRUE(box.min().isApprox(Eigen::Vector3d(0.01 - 0.03, -0.05, -0.02), kTight));
  EXPECT_TRUE(box.max().isApprox(Eigen::Vector3d(0.01 + 0.03, 0.05, 0.02), kTight));
  EXPECT_NEAR(ComputeMassProperties(mesh).volume_m3, 0.1 * 0.06 * 0.04, 1e-15);
}

TEST(ObjectUrdfTest, CollisionPiecesFromPrimitivesAndObjGroups) {
  const ObjectUrdf urdf = ParseObjectUrdf(WriteBoxUrdf("box.urdf"), {{"objects", Dir()}});
  const std::vector<TriangleMesh> pieces = LoadCollisionPieces(urdf);
  ASSERT_EQ(pieces.size(), 3u);  // the box primitive, then the OBJ's two `o` groups
  Eigen::AlignedBox3d first, second, third;
  for (const Eigen::Vector3d& v : pieces[0].vertices) first.extend(v);
  for (const Eigen::Vector3d& v : pieces[1].vertices) second.extend(v);
  for (const Eigen::Vector3d& v : pieces[2].vertices) third.extend(v);
  EXPECT_EQ(pieces[0].num_vertices(), 8);
  EXPECT_TRUE(first.min().isApprox(Eigen::Vector3d(-0.02, -0.05, -0.02), kTight));
  EXPECT_TRUE(first.max().isApprox(Eigen::Vector3d(0.04, 0.05, 0.02), kTight));
  // Millimetres scaled to metres, moved 0.1 m up by the element's <origin>.
  EXPECT_TRUE(second.min().isApprox(Eigen::Vector3d(0, 0, 0.1), kTight));
  EXPECT_TRUE(second.max().isApprox(Eigen::Vector3d(0.01, 0.01, 0.11), kTight));
  EXPECT_TRUE(third.min().isApprox(Eigen::Vector3d(0.02, 0, 0.1), kTight));
  EXPECT_TRUE(third.max().isApprox(Eigen::Vector3d(0.03, 0.01, 0.11), kTight));
}

ObjectSpec BoxSpec(const std::string& urdf, double mass_kg, bool mass_from_urdf) {
  ObjectSpec spec;
  spec.shape = ObjectShape::kMesh;
  spec.urdf = urdf;
  spec.package_paths = {{"objects", Dir()}};
  spec.mass_kg = mass_kg;
  spec.mass_from_urdf = mass_from_urdf;
  return spec;
}

TEST(ObjectUrdfTest, ObjectModelUsesTheInertialAsGiven) {
  const ObjectModel model = MakeObjectModel(BoxSpec(WriteBoxUrdf("box.urdf"), kMassKg, true));
  EXPECT_DOUBLE_EQ(model.mass_kg(), kMassKg);
  EXPECT_TRUE(model.p_OCom().isApprox(kComXyz, kTight)) << model.p_OCom().transpose();
  const Eigen::Matrix3d I_expected =
      Rz(kInertialYaw) * kInertiaDiag.asDiagonal() * Rz(kInertialYaw).transpose();
  EXPECT_LT((model.I_Com_O() - I_expected).cwiseAbs().maxCoeff(), 1e-18);
  EXPECT_EQ(model.mass_source(), PropertySource::kUrdf);
  EXPECT_EQ(model.com_source(), PropertySource::kUrdf);
  EXPECT_EQ(model.inertia_source(), PropertySource::kUrdf);
  // Bullet's frame B: origin at the URDF's centre of mass, axes the tensor's principal axes,
  // moments the diagonal entries given in the inertial frame (ascending).
  EXPECT_TRUE(model.X_OB().translation().isApprox(kComXyz, kTight));
  EXPECT_TRUE(model.principal_moments().isApprox(kInertiaDiag, 1e-12));
  const Eigen::Matrix3d R_OB = model.X_OB().linear();
  EXPECT_LT((R_OB * model.principal_moments().asDiagonal() * R_OB.transpose() - I_expected)
                .cwiseAbs()
                .maxCoeff(),
            1e-17);
  EXPECT_NEAR(R_OB.determinant(), 1.0, 1e-12);
  // The rigid body sits at the centre of mass with the principal moments.
  const std::unique_ptr<btRigidBody> body = model.MakeRigidBody(Eigen::Isometry3d::Identity(), 1);
  const btVector3 origin = body->getWorldTransform().getOrigin();
  EXPECT_NEAR(origin.x(), kComXyz.x(), kTight);
  EXPECT_NEAR(origin.y(), kComXyz.y(), kTight);
  EXPECT_NEAR(origin.z(), kComXyz.z(), kTight);
  EXPECT_NEAR(body->getInvInertiaDiagLocal().x(), 1.0 / kInertiaDiag.x(), 1e-6);
  EXPECT_NEAR(body->getInvInertiaDiagLocal().z(), 1.0 / kInertiaDiag.z(), 1e-6);
  // The Bullet shape: the spheres-only hull and the three given pieces.
  EXPECT_EQ(model.pieces().size(), 3u);
  EXPECT_EQ(model.collision_source(), Dir() + "box.urdf");
  ASSERT_TRUE(model.lateral_friction().has_value());
  EXPECT_DOUBLE_EQ(*model.lateral_friction(), 0.7);
}

TEST(ObjectUrdfTest, ScenarioMassScalesTheInertia) {
  const ObjectModel model = MakeObjectModel(BoxSpec(WriteBoxUrdf("box.urdf"), 1.5, false));
  EXPECT_DOUBLE_EQ(model.mass_kg(), 1.5);
  EXPECT_EQ(model.mass_source(), PropertySource::kScenario);
  EXPECT_EQ(model.inertia_source(), PropertySource::kUrdf);
  EXPECT_TRUE(model.p_OCom().isApprox(kComXyz, kTight));
  EXPECT_TRUE(model.principal_moments().isApprox(3.0 * kInertiaDiag, 1e-12));
}

TEST(ObjectUrdfTest, WithoutInertialTheSurfaceGivesCentreAndInertia) {
  BoxOptions options;
  options.inertial = false;
  const ObjectModel model =
      MakeObjectModel(BoxSpec(WriteBoxUrdf("box_no_inertial.urdf", options), 0.24, false));
  EXPECT_EQ(model.com_source(), PropertySource::kSurface);
  EXPECT_EQ(model.inertia_source(), PropertySource::kSurface);
  // A solid box: centre at its centre, I = m/12 diag(b^2 + c^2, ...) with the sides along O:
  // 60 mm in x, 100 mm in y, 40 mm in z.
  EXPECT_TRUE(model.p_OCom().isApprox(kVisualXyz, 1e-12));
  const double m = 0.24, a = 0.06, b = 0.1, c = 0.04;
  const Eigen::Vector3d expected(m / 12 * (b * b + c * c), m / 12 * (a * a + c * c),
                                 m / 12 * (a * a + b * b));
  EXPECT_LT((model.I_Com_O().diagonal() - expected).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(ObjectUrdfTest, ScenarioCentreAndInertiaOverrideTheUrdf) {
  ObjectSpec spec = BoxSpec(WriteBoxUrdf("box.urdf"), kMassKg, true);
  spec.center_of_mass_m = Eigen::Vector3d(0.0, 0.001, 0.0);
  spec.inertia_kg_m2 = Eigen::Vector3d(3e-4, 4e-4, 5e-4).asDiagonal();
  const ObjectModel model = MakeObjectModel(spec);
  EXPECT_EQ(model.com_source(), PropertySource::kScenario);
  EXPECT_EQ(model.inertia_source(), PropertySource::kScenario);
  EXPECT_TRUE(model.p_OCom().isApprox(Eigen::Vector3d(0.0, 0.001, 0.0), kTight));
  EXPECT_TRUE(model.principal_moments().isApprox(Eigen::Vector3d(3e-4, 4e-4, 5e-4), 1e-12));
}

// The smallest distance from `centre` to a face plane of a convex, outward-wound piece.
double InnerRadius(const TriangleMesh& piece, const Eigen::Vector3d& centre) {
  double inner = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3i& t : piece.triangles) {
    const Eigen::Vector3d& a = piece.vertices[t[0]];
    const Eigen::Vector3d n =
        (piece.vertices[t[1]] - a).cross(piece.vertices[t[2]] - a).normalized();
    inner = std::min(inner, n.dot(a - centre));
  }
  return inner;
}

TEST(ObjectUrdfTest, SphereAndCylinderCollisionsAreInscribedPolytopes) {
  const std::string dir = Dir();
  WriteFile(dir + "meshes/box_mm.obj", BoxObjMillimetres());
  const std::string path =
      WriteFile(dir + "primitives.urdf",
                "<robot name=\"p\"><link name=\"p\"><visual><geometry><mesh "
                "filename=\"meshes/box_mm.obj\" scale=\"0.001 0.001 0.001\"/></geometry></visual>"
                "<collision><origin xyz=\"0 0 0.2\"/><geometry><sphere radius=\"0.03\"/></geometry>"
                "</collision><collision><origin xyz=\"0.1 0 0\" rpy=\"1.5707963267948966 0 0\"/>"
                "<geometry><cylinder radius=\"0.02\" length=\"0.08\"/></geometry></collision>"
                "</link></robot>");
  const std::vector<TriangleMesh> pieces = LoadCollisionPieces(ParseObjectUrdf(path));
  ASSERT_EQ(pieces.size(), 2u);
  // Every vertex on the primitive, every face within 0.5 % of the radius of it.
  const Eigen::Vector3d sphere_centre(0, 0, 0.2);
  for (const Eigen::Vector3d& v : pieces[0].vertices) {
    EXPECT_NEAR((v - sphere_centre).norm(), 0.03, 1e-15);
  }
  EXPECT_GT(InnerRadius(pieces[0], sphere_centre), 0.995 * 0.03);
  // The cylinder's axis (z of its element) turned onto -y: its vertices 0.04 m off along y at
  // most, 0.02 m from the axis.
  const Eigen::Vector3d axis_centre(0.1, 0, 0);
  for (const Eigen::Vector3d& v : pieces[1].vertices) {
    const Eigen::Vector3d d = v - axis_centre;
    EXPECT_NEAR(std::abs(d.y()), 0.04, 1e-15);
    EXPECT_NEAR(std::hypot(d.x(), d.z()), 0.02, 1e-15);
  }
  EXPECT_GT(InnerRadius(pieces[1], axis_centre), 0.995 * 0.02);
}

std::string ParseError(const std::string& path) {
  try {
    ParseObjectUrdf(path, {{"objects", Dir()}});
  } catch (const UrdfError& e) {
    return e.what();
  }
  return "";
}

TEST(ObjectUrdfTest, BadUrdfsNameTheFileAndTheElement) {
  BoxOptions bad_friction;
  bad_friction.friction = "slippery";
  std::string e = ParseError(WriteBoxUrdf("bad_friction.urdf", bad_friction));
  EXPECT_NE(e.find("bad_friction.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("lateral_friction"), std::string::npos) << e;
  BoxOptions two;
  two.two_visuals = true;
  e = ParseError(WriteBoxUrdf("two_visuals.urdf", two));
  EXPECT_NE(e.find("two_visuals.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("<visual>: expected exactly one"), std::string::npos) << e;
  const std::string dir = Dir();
  e = ParseError(WriteFile(dir + "two_links.urdf",
                           "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint "
                           "name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/>"
                           "</joint></robot>"));
  EXPECT_NE(e.find("two_links.urdf: an object URDF has one link"), std::string::npos) << e;
  e = ParseError(WriteFile(dir + "bad_inertia.urdf",
                           "<robot name=\"r\"><link name=\"a\"><inertial><mass value=\"1\"/>"
                           "<inertia ixx=\"1\" iyy=\"1\" izz=\"3\" ixy=\"0\" ixz=\"0\" "
                           "iyz=\"0\"/></inertial></link></robot>"));
  EXPECT_NE(e.find("bad_inertia.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("triangle inequality"), std::string::npos) << e;
}

TEST(ObjectUrdfTest, CheckInertia) {
  EXPECT_EQ(CheckInertia(Eigen::Vector3d(1, 2, 3).asDiagonal()), "");
  EXPECT_NE(CheckInertia(Eigen::Vector3d(1, 1, 2.5).asDiagonal()), "");  // 2.5 > 1 + 1
  EXPECT_NE(CheckInertia(Eigen::Vector3d(1, 0, 1).asDiagonal()), "");    // not positive
  Eigen::Matrix3d asymmetric = Eigen::Matrix3d::Identity();
  asymmetric(0, 1) = 0.1;
  EXPECT_NE(CheckInertia(asymmetric), "");
}

}  // namespace
}  // namespace bigrasp::physics
