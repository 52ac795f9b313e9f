#include "bigrasp/physics/fingertip_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bigrasp/physics/urdf_loader.h"
#include "multibody_test_urdfs.h"

namespace bigrasp::physics {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string DataDir() { return testing::SourceFile("tests/physics/data"); }

// A fingertip as the vertices of its mesh in the link frame: a phalanx (a grid of points on a
// box from the joint, z in [0, 0.038]) and a spherical cap of radius R centred at c, around +z,
// reaching `polar_deg` from it. The cap is the distal end.
std::vector<Eigen::Vector3d> CappedPhalanx(const Eigen::Vector3d& c, double R, double polar_deg) {
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i <= 4; ++i) {
    for (int j = 0; j <= 4; ++j) {
      for (int k = 0; k <= 8; ++k) {
        v.emplace_back(c.x() - 0.008 + 0.004 * i, c.y() - 0.008 + 0.004 * j, 0.038 * k / 8.0);
      }
    }
  }
  v.push_back(c + Eigen::Vector3d(0, 0, R));
  for (int ring = 1; ring <= 12; ++ring) {
    const double t = polar_deg * kPi / 180.0 * ring / 12.0;
    for (int s = 0; s < 24; ++s) {
      const double a = 2.0 * kPi * s / 24.0;
      v.push_back(c + R * Eigen::Vector3d(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a),
                                          std::cos(t)));
    }
  }
  return v;
}

// The pad of an exact cap offset from the link origin is fitted exactly: its centre and radius
// to 1e-9 m (the vertices are on the sphere to double rounding; Gauss-Newton stops at steps of
// 1e-13 m), far below the 1 mm a wrong pad or a fit at the link origin would be off.
TEST(FitPadSphere, AnExactCapOffTheLinkOriginGivesItsCentreAndRadius) {
  const Eigen::Vector3d c(0.003, -0.004, 0.040);
  const double R = 0.009;
  const PadSphere pad = FitPadSphere(CappedPhalanx(c, R, 75.0));
  EXPECT_LT((pad.p_LS - c).norm(), 1e-9) << pad.p_LS.transpose();
  EXPECT_NEAR(pad.radius_m, R, 1e-9);
  EXPECT_NEAR(pad.fit_radius_m, R, 1e-9);
  EXPECT_LT(pad.rms_residual_m, 1e-9);
  EXPECT_GE(pad.num_pad_vertices, PadFitOptions().min_pad_vertices);
  // The distal direction points from the joint to the middle of the mesh's bounding box.
  EXPECT_NEAR(pad.distal_L.norm(), 1.0, 1e-12);
  EXPECT_GT(pad.distal_L.z(), 0.9);
}

// A deeper pad reaches the phalanx box: then the fit is no longer the cap's. The depth is what
// selects the pad (a test that the depth is applied).
TEST(FitPadSphere, APadDeeperThanTheCapIsNotASphere) {
  const Eigen::Vector3d c(0.003, -0.004, 0.040);
  PadFitOptions deep;
  deep.pad_depth_m = 0.02;
  const PadSphere pad = FitPadSphere(CappedPhalanx(c, 0.009, 75.0), deep);
  EXPECT_GT(pad.rms_residual_m, 1e-4);
}

// Radial noise of +-50 um (alternating, deterministic): the centre stays within the noise and
// the covering radius is the largest pad distance, at least the least-squares one.
TEST(FitPadSphere, NoisyCapFitsWithinTheNoiseAndTheRadiusCoversThePad) {
  const Eigen::Vector3d c(-0.002, 0.001, 0.035);
  const double R = 0.011;
  std::vector<Eigen::Vector3d> v = CappedPhalanx(c, R, 80.0);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector3d d = v[i] - c;
    if (std::abs(d.norm() - R) < 1e-12) v[i] = c + d * (1.0 + (i % 2 ? 5e-5 : -5e-5) / R);
  }
  const PadSphere pad = FitPadSphere(v);
  EXPECT_LT((pad.p_LS - c).norm(), 5e-5);
  EXPECT_NEAR(pad.fit_radius_m, R, 5e-5);
  EXPECT_GE(pad.radius_m, pad.fit_radius_m);
  EXPECT_LE(pad.radius_m - pad.fit_radius_m, 1.5e-4);
  EXPECT_GT(pad.rms_residual_m, 1e-5);
}

TEST(FitPadSphere, FlatPadsFewVerticesAndCentredMeshesAreRefused) {
  // A box: its distal face is flat.
  std::vector<Eigen::Vector3d> box;
  for (int i = 0; i < 8; ++i) {
    box.emplace_back(i & 1 ? 0.01 : -0.01, i & 2 ? 0.01 : -0.01, i & 4 ? 0.04 : 0.0);
  }
  try {
    FitPadSphere(box);
    ADD_FAILURE() << "a box was fitted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("4 vertices, fewer than 8"), std::string::npos)
        << e.what();
  }
  PadFitOptions four;
  four.min_pad_vertices = 4;
  try {
    FitPadSphere(box, four);
    ADD_FAILURE() << "a flat pad was fitted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("flat"), std::string::npos) << e.what();
  }
  // A sphere centred on the link origin has no distal end.
  const std::vector<Eigen::Vector3d> centred = CappedPhalanx(Eigen::Vector3d::Zero(), 0.01, 180.0);
  std::vector<Eigen::Vector3d> sphere(centred.end() - 12 * 24 - 1, centred.end());
  EXPECT_THROW(FitPadSphere(sphere), std::invalid_argument);
  PadFitOptions bad;
  bad.pad_depth_m = 0.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("pad_depth_m"), std::string::npos);
}

// The mesh-fingertip fixture: every fingertip link is found and its pad fitted to the sphere its
// generator built (expected_pads.json); STL stores float32 coordinates, hence 1e-6 m.
TEST(FitFingertipPads, TheMeshTipFixtureGivesTheGeneratorsPads) {
  ASSERT_FALSE(DataDir().empty()) << "tests/physics/data is missing";
  const std::string root = DataDir() + "/leap_style_description";
  std::ifstream in(root + "/expected_pads.json");
  const nlohmann::json pads = nlohmann::json::parse(in);
  const std::vector<FittedFingertip> tips = FitFingertipPads(root + "/robot.urdf", {});
  ASSERT_EQ(tips.size(), 4u);
  for (const FittedFingertip& tip : tips) {
    ASSERT_TRUE(pads.contains(tip.link)) << tip.link;
    const std::vector<double> c = pads[tip.link]["center_m"].get<std::vector<double>>();
    EXPECT_LT((tip.pad.p_LS - Eigen::Vector3d(c[0], c[1], c[2])).norm(), 1e-6) << tip.link;
    EXPECT_NEAR(tip.pad.radius_m, pads[tip.link]["radius_m"].get<double>(), 1e-6) << tip.link;
    EXPECT_GT(tip.pad.p_LS.norm(), 0.02) << tip.link;  // the pad is off the link origin
  }
}

TEST(FitFingertipPads, SphereTipsAndHandsWithoutMeshesAreUrdfErrors) {
  ASSERT_FALSE(DataDir().empty()) << "tests/physics/data is missing";
  const std::string spheres =
      DataDir() + "/allegro_style_description/urdf/allegro_style_public_right.urdf";
  try {
    FitFingertipPads(spheres, {});
    ADD_FAILURE() << "sphere tips were fitted";
  } catch (const UrdfError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(spheres + ": link 'link_11.0_tip'"), std::string::npos) << what;
    EXPECT_NE(what.find("sphere"), std::string::npos) << what;
  }
  const std::string boxes = DataDir() + "/urdf/prismatic_slider.urdf";
  try {
    FitFingertipPads(boxes, {});
    ADD_FAILURE() << "a hand without meshes was fitted";
  } catch (const UrdfError& e) {
    EXPECT_NE(std::string(e.what()).find(boxes + ": fingertips: no leaf link has a collision mesh"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace bigrasp::physics
