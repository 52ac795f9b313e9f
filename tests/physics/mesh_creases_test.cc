#include "bigrasp/physics/mesh_creases.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "bigrasp/physics/contact_query.h"
#include "bigrasp/physics/object_model.h"
#include "bigrasp/physics/triangle_mesh.h"

namespace bigrasp::physics {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The box [-a, a] x [-b, b] x [-c, c] (m).
TriangleMesh Box(double a, double b, double c) { return MakeBoxMesh(Eigen::Vector3d(a, b, c)); }

std::string MugPath() { return std::string(BIGRASP_SOURCE_DIR) + "/assets/objects/mug.obj"; }
std::string BottlePath() {
  return std::string(BIGRASP_SOURCE_DIR) + "/assets/objects/detergent_bottle.obj";
}

TEST(MeshCreasesTest, ABoxHasItsTwelveEdgesAsConvexCreasesAndNotItsDiagonals) {
  const MeshCreases creases(Box(0.01, 0.02, 0.03));
  EXPECT_EQ(creases.NumConvexCreases(2.0 * kPi / 180.0), 12);
  // Just below 90 deg every edge is one; at 90 deg (the test is "more than") none is.
  EXPECT_EQ(creases.NumConvexCreases(0.5 * kPi - 1e-9), 12);
  EXPECT_EQ(creases.NumConvexCreases(0.5 * kPi + 1e-9), 0);
  // The centre of the +x face lies b = 20 mm from its edges at y = +-b and c = 30 mm from
  // those at z = +-c.
  EXPECT_NEAR(creases.Clearance(Eigen::Vector3d(0.01, 0, 0), 0.01), 0.02, 1e-15);
}

TEST(MeshCreasesTest, APointClearOfTheCreasesStaysBitForBit) {
  const MeshCreases creases(Box(0.01, 0.01, 0.01));
  const Eigen::Vector3d p_OS(0.01, 0.002, -0.003);  // on +x, 7 mm from the nearest edge
  const CreasePlacement placed = creases.Place(p_OS, Eigen::Vector3d::UnitX(), CreaseClearance{});
  EXPECT_EQ(placed.p_OS, p_OS);
  EXPECT_EQ(placed.shift_m, 0.0);
  EXPECT_NEAR(placed.clearance_m, 0.007, 1e-15);
}

TEST(MeshCreasesTest, TheRuleOffLeavesAPointOnAnEdgeWhereItIs) {
  const MeshCreases creases(Box(0.01, 0.01, 0.01));
  CreaseClearance off;
  off.clearance_m = 0.0;
  const Eigen::Vector3d p_OS(0.01, 0.0, 0.01);
  const CreasePlacement placed = creases.Place(p_OS, Eigen::Vector3d(1, 0, 1), off);
  EXPECT_EQ(placed.p_OS, p_OS);
  EXPECT_EQ(placed.shift_m, 0.0);
}

// A target above the edge x = z = a of a cube lands on the face it faces more, exactly
// clearance from the edge up to the grid step (clearance / 8), straight down from the edge.
TEST(MeshCreasesTest, APointOnAnEdgeMovesOntoTheFaceTheHintFaces) {
  const double a = 0.01;
  const MeshCreases creases(Box(a, a, a));
  const CreaseClearance rule;  // 1.5 mm
  const double delta = rule.clearance_m, step = delta / 8.0;
  const Eigen::Vector3d p_OS(a, 0.0, a);

  const CreasePlacement on_x = creases.Place(p_OS, Eigen::Vector3d(1, 0, 0.5).normalized(), rule);
  EXPECT_NEAR(on_x.p_OS.x(), a, 1e-15);  // on the +x face
  EXPECT_LE(on_x.p_OS.z(), a - delta);   // keeps the clearance to the top edge
  EXPECT_GE(on_x.p_OS.z(), a - delta - step);
  EXPECT_LE(std::abs(on_x.p_OS.y()), step);
  EXPECT_GE(on_x.clearance_m, delta);

  const CreasePlacement on_z = creases.Place(p_OS, Eigen::Vector3d(0.5, 0, 1).normalized(), rule);
  EXPECT_NEAR(on_z.p_OS.z(), a, 1e-15);  // on the +z face
  EXPECT_LE(on_z.p_OS.x(), a - delta);
  EXPECT_GE(on_z.p_OS.x(), a - delta - step);
  EXPECT_GE(on_z.clearance_m, delta);
}

// The +x face of a box 2 mm thick in z is a strip 2 mm wide: no point of it keeps 1.5 mm, and
// the farthest from its two long edges is its centre line, 1 mm from each (to the grid step).
TEST(MeshCreasesTest, OnAStripNarrowerThanTwiceTheClearanceThePointGoesToItsMiddle) {
  const double a = 0.01, c = 0.001;
  const MeshCreases creases(Box(a, a, c));
  const CreaseClearance rule;
  const double step = rule.clearance_m / 8.0;
  const CreasePlacement placed =
      creases.Place(Eigen::Vector3d(a, 0.0, c), Eigen::Vector3d(1, 0, 0.2).normalized(), rule);
  EXPECT_NEAR(placed.p_OS.x(), a, 1e-15);
  EXPECT_LE(std::abs(placed.p_OS.z()), step);
  EXPECT_LE(std::abs(placed.p_OS.y()), step);
  EXPECT_GE(placed.clearance_m, c - step);
  EXPECT_LT(placed.clearance_m, rule.clearance_m);
}

// The mug's 48-gon walls: outside, each vertical edge is a convex crease of 7.5 deg, so a
// point on one moves onto a facet; inside the cavity the same edges are concave and a point
// on one stays.
TEST(MeshCreasesTest, ConcaveEdgesOfACavityAreNoCreases) {
  const ObjectModel mug = ObjectModel::FromMeshFile(MugPath(), 0.3);
  const MeshCreases creases(mug.mesh());
  const CreaseClearance rule;
  const Eigen::Vector3d inner(0.034, 0.0, 0.05);  // a vertex column of the inner wall
  const CreasePlacement stays = creases.Place(inner, -Eigen::Vector3d::UnitX(), rule);
  EXPECT_EQ(stays.p_OS, inner);
  EXPECT_EQ(stays.shift_m, 0.0);

  const Eigen::Vector3d outer(0.040, 0.0, 0.05);  // the same column of the outer wall
  EXPECT_LT(creases.Clearance(outer, rule.min_angle_rad), 1e-12);
  const CreasePlacement moves = creases.Place(outer, Eigen::Vector3d::UnitX(), rule);
  EXPECT_GE(moves.clearance_m, rule.clearance_m);
  // Half a facet is 40 mm x sin(3.75 deg) = 2.6 mm wide: the point moves along the wall by
  // the clearance, to the grid step.
  EXPECT_GE(moves.shift_m, rule.clearance_m - 1e-9);
  EXPECT_LE(moves.shift_m, rule.clearance_m + rule.clearance_m / 8.0);
  EXPECT_NEAR(moves.p_OS.z(), 0.05, rule.clearance_m / 8.0);
}

// The detergent bottle's thumb target of the paper's grasp projects onto an edge of the
// faceted bottom fillet; the rule puts it on the face of a facet, clear of both its edges.
TEST(MeshCreasesTest, TheBottleThumbTargetMovesOffTheFilletEdge) {
  const ObjectModel bottle = ObjectModel::FromMeshFile(BottlePath(), 0.3);
  const ContactQuery query(bottle);
  const MeshCreases creases(bottle.mesh());
  const CreaseClearance rule;
  const SurfaceProjection target = query.ProjectToSurface(Eigen::Vector3d(0.05, -0.02, -0.13));
  EXPECT_LT(creases.Clearance(target.p_OS, rule.min_angle_rad), 1e-9);  // on the edge
  const CreasePlacement placed = query.PlaceOffCreases(target.p_OS, rule);
  EXPECT_GE(placed.clearance_m, rule.clearance_m);
  EXPECT_GT(placed.shift_m, 0.0);
  EXPECT_LE(placed.shift_m, 3.0 * rule.clearance_m);
  // Within a tenth of a millimetre around it no crease turns the normal: the patch's triangles
  // meet at less than the crease angle (measured here: 0.057 deg), where across the fillet's
  // edges the normal turns by 22.5 deg.
  const Eigen::Vector3d n = query.ProjectToSurface(placed.p_OS).nhat_O_out;
  for (const Eigen::Vector3d& d :
       {Eigen::Vector3d(1e-4, 0, 0), Eigen::Vector3d(0, 1e-4, 0), Eigen::Vector3d(0, 0, 1e-4)}) {
    const SurfaceProjection near = query.ProjectToSurface(placed.p_OS + d);
    EXPECT_LT(std::acos(std::min(1.0, near.nhat_O_out.dot(n))), rule.min_angle_rad);
  }
  // The face the object presents to the ray from its centre of mass: the fillet's lower facet,
  // 33.75 deg from the vertical (its upper one is at 56.25 deg).
  EXPECT_NEAR(std::acos(-n.z()) * 180.0 / kPi, 33.75, 0.1);
}

TEST(MeshCreasesTest, InvalidRulesAndPointsOffTheSurfaceAreRefused) {
  const MeshCreases creases(Box(0.01, 0.01, 0.01));
  CreaseClearance rule;
  std::string why;
  rule.clearance_m = -1e-3;
  EXPECT_FALSE(rule.IsValid(&why));
  EXPECT_NE(why.find("clearance_m"), std::string::npos);
  rule = CreaseClearance{};
  rule.min_angle_rad = 0.0;
  EXPECT_FALSE(rule.IsValid(&why));
  EXPECT_NE(why.find("min_angle_rad"), std::string::npos);
  EXPECT_THROW(creases.Place(Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d::UnitX(), rule),
               std::invalid_argument);
  EXPECT_THROW(
      creases.Place(Eigen::Vector3d(0.02, 0, 0), Eigen::Vector3d::UnitX(), CreaseClearance{}),
      std::invalid_argument);
}

}  // namespace
}  // namespace bigrasp::physics
