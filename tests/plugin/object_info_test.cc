#include "bigrasp/plugin/object_info.h"

#include <gtest/gtest.h>

#include <BulletDynamics/Dynamics/btRigidBody.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/object_urdf.h"
#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin {
namespace {

const std::string kSource = BIGRASP_SOURCE_DIR;
const std::string kBottle = kSource + "/tests/scenario/data/scanned_bottle/";

// The object block of a scenario (hands are not read beyond parsing).
std::string ScenarioText(const std::string& object) {
  return "mu: 0.4\nobject:\n" + object +
         "hands:\n"
         "  - name: right\n"
         "    urdf: assets/hands/right_hand.urdf\n"
         "    base_pose: {xyz: [0.1, -0.125, 0], rpy: [0, 0, 0]}\n"
         "    grasp: {mode: contact_targets, targets: {index: {angles_deg: [-110, -30]}}}\n";
}

physics::ObjectSpec ParseObject(const std::string& object) {
  return ParseScenario(ScenarioText(object), "object_info_test.yaml", kSource).scene.object;
}

TEST(ObjectInfoTest, UrdfObjectTakesItsMassFromTheInertial) {
  const physics::ObjectSpec spec =
      ParseObject("  urdf: tests/scenario/data/scanned_bottle/model.urdf\n");
  EXPECT_EQ(spec.shape, physics::ObjectShape::kMesh);
  EXPECT_TRUE(spec.mass_from_urdf);
  const physics::ObjectUrdf urdf = physics::ParseObjectUrdf(kBottle + "model.urdf");
  ASSERT_TRUE(urdf.inertial.has_value());
  EXPECT_EQ(spec.mass_kg, urdf.inertial->mass_kg);
  // The scenario's mass overrides it.
  const physics::ObjectSpec heavier =
      ParseObject("  urdf: tests/scenario/data/scanned_bottle/model.urdf\n  mass_kg: 0.62\n");
  EXPECT_FALSE(heavier.mass_from_urdf);
  EXPECT_EQ(heavier.mass_kg, 0.62);
}

TEST(ObjectInfoTest, ScenarioCentreOfMassAndInertia) {
  const physics::ObjectSpec spec = ParseObject(
      "  shape: mesh\n"
      "  mesh_file: tests/scenario/data/scanned_bottle/meshes/visual.obj\n"
      "  collision_mesh_file: tests/scenario/data/scanned_bottle/meshes/collision.obj\n"
      "  center_of_mass: [0.001, -0.002, 0.003]\n"
      "  inertia: {ixx: 0.002, iyy: 0.003, izz: 0.004, ixy: 0.0001}\n"
      "  mass_kg: 0.3\n");
  ASSERT_TRUE(spec.center_of_mass_m && spec.inertia_kg_m2);
  EXPECT_EQ(*spec.center_of_mass_m, Eigen::Vector3d(0.001, -0.002, 0.003));
  Eigen::Matrix3d expected;
  expected << 0.002, 0.0001, 0, 0.0001, 0.003, 0, 0, 0, 0.004;  // unset products are 0
  EXPECT_EQ(*spec.inertia_kg_m2, expected);
  EXPECT_EQ(spec.collision_mesh_file, kBottle + "meshes/collision.obj");
}

TEST(ObjectInfoTest, ReportsWhatWasUsedAndWhereItCameFrom) {
  physics::ObjectSpec spec = ParseObject("  urdf: tests/scenario/data/scanned_bottle/model.urdf\n");
  const physics::ObjectModel model = physics::MakeObjectModel(spec);
  const nlohmann::json info = nlohmann::json::parse(ObjectInfoJson(model, 0.4));
  const physics::ObjectUrdf urdf = physics::ParseObjectUrdf(kBottle + "model.urdf");
  EXPECT_EQ(info["mass_kg"], urdf.inertial->mass_kg);
  EXPECT_EQ(info["mass_source"], "urdf");
  EXPECT_EQ(info["center_of_mass_source"], "urdf");
  EXPECT_EQ(info["inertia_source"], "urdf");
  for (int i = 0; i < 3; ++i) EXPECT_EQ(info["center_of_mass"][i], urdf.inertial->p_OCom[i]);
  EXPECT_EQ(info["inertia"]["ixy"], urdf.inertial->I_Com_O(0, 1));
  EXPECT_EQ(info["inertia"]["iyz"], urdf.inertial->I_Com_O(1, 2));
  EXPECT_EQ(info["friction"]["mu"], 0.4);
  EXPECT_EQ(info["friction"]["mu_source"], "scenario");
  EXPECT_EQ(info["friction"]["lateral_friction"], 0.6);
  EXPECT_EQ(info["friction"]["lateral_friction_source"], "urdf");
  EXPECT_EQ(info["bullet_shape"]["kind"], "pieces");
  EXPECT_EQ(info["bullet_shape"]["pieces"], 144);
  EXPECT_EQ(info["source"], kBottle + "meshes/visual.obj");
  // The centre of mass is not the surface's centroid (the fixture moves it by 7 mm).
  const physics::MassProperties surface =
      physics::ComputeMassProperties(physics::LoadVisualSurface(urdf));
  EXPECT_GT((model.p_OCom() - surface.p_OCom).norm(), 0.005);

  // Without a URDF and without mass-property keys: the surface gives them.
  physics::ObjectSpec plain;
  plain.shape = physics::ObjectShape::kMesh;
  plain.mesh_file = kSource + "/assets/objects/detergent_bottle.obj";
  plain.mass_kg = 0.3;
  const nlohmann::json uniform =
      nlohmann::json::parse(ObjectInfoJson(physics::MakeObjectModel(plain), 0.5));
  EXPECT_EQ(uniform["mass_source"], "scenario");
  EXPECT_EQ(uniform["center_of_mass_source"], "surface");
  EXPECT_EQ(uniform["inertia_source"], "surface");
  EXPECT_TRUE(uniform["friction"]["lateral_friction"].is_null());
  EXPECT_EQ(uniform["bullet_shape"]["kind"], "convex_hull");
  EXPECT_EQ(uniform["bullet_shape"]["pieces"], 0);
}

TEST(ObjectInfoTest, SummaryLineNamesTheSources) {
  physics::ObjectSpec spec = ParseObject("  urdf: tests/scenario/data/scanned_bottle/model.urdf\n");
  const std::string line = ObjectInfoSummary(physics::MakeObjectModel(spec), 0.4);
  EXPECT_NE(line.find("mass 0.31 kg (urdf)"), std::string::npos) << line;
  EXPECT_NE(line.find("lateral_friction 0.6 (urdf, not used)"), std::string::npos) << line;
  EXPECT_EQ(line.back(), '\n');
  EXPECT_EQ(line.find('\n'), line.size() - 1);
}

// The GFO problem's reference point and the Bullet body's frame are the URDF's centre of mass,
// and the mesh-file scenario that gives the same values as keys in the meshes' frame M puts them
// at the same place in W.
TEST(ObjectInfoTest, CentreOfMassIsTheReferencePointAndTheBodyOrigin) {
  const physics::ObjectUrdf urdf = physics::ParseObjectUrdf(kBottle + "model.urdf");
  Eigen::Vector3d p_WRef[2];
  const char* files[] = {"scanned_bottle_urdf.yaml", "scanned_bottle_pieces.yaml"};
  for (int k = 0; k < 2; ++k) {
    const Scenario scenario = LoadScenario(kSource + "/tests/scenario/" + files[k]);
    const std::unique_ptr<physics::GraspScene> scene = physics::BuildGraspScene(scenario.scene);
    const gfo::GraspProblem problem = physics::ToGraspProblem(*scene);
    p_WRef[k] = problem.p_WRef;
    EXPECT_DOUBLE_EQ(problem.w_e[2], -urdf.inertial->mass_kg * physics::kStandardGravity);
    const btVector3 origin = scene->object_body().getWorldTransform().getOrigin();
    EXPECT_LT((Eigen::Vector3d(origin.x(), origin.y(), origin.z()) - p_WRef[k]).norm(), 1e-12);
  }
  // The URDF scenario's object frame is W (no pose).
  EXPECT_LT((p_WRef[0] - urdf.inertial->p_OCom).norm(), 1e-15);
  EXPECT_LT((p_WRef[1] - p_WRef[0]).norm(), 1e-12);
}

}  // namespace
}  // namespace bigrasp::plugin
