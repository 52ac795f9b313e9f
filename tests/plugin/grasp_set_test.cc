#include "bigrasp/plugin/grasp_set.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "bigrasp/plugin/grasp_batch.h"
#include "bigrasp/plugin/grasp_set_generator.h"
#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin {
namespace {

const std::string kSource = BIGRASP_SOURCE_DIR;

Scenario Rugby() { return LoadScenario(kSource + "/configs/rugby_symmetric.yaml"); }

std::string MessageOf(const std::string& text) {
  try {
    ParseGraspSet(text, "g.jsonl", Rugby());
  } catch (const GraspSetError& e) {
    return e.what();
  }
  return "";
}

TEST(GraspSet, BadLinesNameFileLineAndField) {
  EXPECT_EQ(MessageOf("{\"id\": \"a\"}\n\n{\"id\": \"b\", \"mass_kg\": 0}\n"),
            "g.jsonl:3: mass_kg: must be > 0 kg");
  EXPECT_EQ(
      MessageOf("{\"id\": \"a\", \"hands\": {\"middle\": {}}}"),
      "g.jsonl:1: hands.middle: no such hand in " + kSource + "/configs/rugby_symmetric.yaml");
  EXPECT_EQ(MessageOf("{\"id\": 1}\n{\"id\": \"1\"}"), "g.jsonl:2: id: duplicate id '1'");
  EXPECT_EQ(MessageOf("{\"id\": \"a\", \"hands\": {\"right\": {\"targets\": {\"index\": "
                      "{\"angles_deg\": [1]}}}}}"),
            "g.jsonl:1: hands.right.targets.index.angles_deg: expected 2 numbers");
  EXPECT_EQ(MessageOf("{\"id\": \"a\", \"object_pose\": {\"quat_wxyz\": [2, 0, 0, 0]}}"),
            "g.jsonl:1: object_pose.quat_wxyz: not a unit quaternion (|q| = 2.000000)");
  EXPECT_EQ(MessageOf("{\"mass_kg\": 1}"), "g.jsonl:1: id: required field is missing");
  EXPECT_NE(MessageOf("{\"id\": "), "");
  EXPECT_EQ(MessageOf("{\"id\": \"a\", \"mas_kg\": 1}"),
            "g.jsonl:1: mas_kg: unknown field (allowed: id, hands, object_pose, mass_kg)");
}

TEST(GraspSet, NumbersBeyondDoubleNameTheLineAndTheField) {
  // json::parse rejects 1e309 (out of the double range) without saying where: the message
  // names the file, the line, the field and the column (the byte after the number).
  const std::string second = "{\"id\": \"b\", \"mass_kg\": 1e309}";
  EXPECT_EQ(MessageOf("{\"id\": \"a\"}\n" + second + "\n"),
            "g.jsonl:2: mass_kg: invalid JSON at column " +
                std::to_string(second.find("1e309") + 5) + " (number overflow parsing '1e309')");
  const std::string pose = "{\"id\": \"a\", \"object_pose\": {\"xyz\": [0, -1e400, 0]}}";
  EXPECT_EQ(MessageOf(pose), "g.jsonl:1: object_pose.xyz[1]: invalid JSON at column " +
                                 std::to_string(pose.find("-1e400") + 6) +
                                 " (number overflow parsing '-1e400')");
  // A syntax error names the field being read, too.
  const std::string bad = MessageOf("{\"id\": \"a\", \"mass_kg\": 1.0.0}");
  EXPECT_EQ(bad.rfind("g.jsonl:1: mass_kg: invalid JSON at column ", 0), 0u) << bad;
  EXPECT_NE(bad.find("syntax error"), std::string::npos) << bad;
}

TEST(GraspSet, VariantReplacesOnlyWhatItNames) {
  const Scenario rugby = Rugby();
  const std::vector<GraspVariant> grasps = ParseGraspSet(
      "{\"id\": \"v\", \"mass_kg\": 0.3, \"object_pose\": {\"xyz\": [0, 0, 0.01]}, "
      "\"hands\": {\"left\": {\"targets\": {\"thumb\": {\"angles_deg\": [90, 0]}}}}}",
      "g.jsonl", rugby, 7);
  ASSERT_EQ(grasps.size(), 1u);
  EXPECT_EQ(grasps[0].line, 7);
  const Scenario v = ApplyGraspVariant(rugby, grasps[0]);
  EXPECT_EQ(v.scene.name, "rugby_symmetric/v");
  EXPECT_EQ(v.scene.object.mass_kg, 0.3);
  EXPECT_EQ(v.scene.object.X_WO.translation().z(), 0.01);
  const physics::GraspSetup& left = v.scene.hands[1].setup;
  EXPECT_DOUBLE_EQ(left.targets.at("thumb").azimuth_rad, M_PI / 2);
  EXPECT_EQ(left.targets.at("index").azimuth_rad,
            rugby.scene.hands[1].setup.targets.at("index").azimuth_rad);
  EXPECT_EQ(v.scene.hands[0].setup.targets.at("thumb").azimuth_rad,
            rugby.scene.hands[0].setup.targets.at("thumb").azimuth_rad);
}

TEST(GraspSetGenerator, SeededAndReadable) {
  const Scenario rugby = Rugby();
  GraspSetGeneratorOptions options;
  options.count = 5;
  options.seed = 3;
  const std::string a = GenerateGraspSet(rugby, options);
  EXPECT_EQ(a, GenerateGraspSet(rugby, options));
  options.seed = 4;
  EXPECT_NE(a, GenerateGraspSet(rugby, options));
  const std::vector<GraspVariant> grasps = ParseGraspSet(a, "gen", rugby);
  ASSERT_EQ(grasps.size(), 5u);
  EXPECT_EQ(grasps[4].id, "g000004");
  // Every target moved, by at most the spread (11 deg, 1e-12 for the deg/rad round trip).
  for (const GraspVariant& g : grasps) {
    for (const physics::HandSpec& hand : rugby.scene.hands) {
      for (const auto& [finger, target] : hand.setup.targets) {
        const double d = g.hands.at(hand.name).targets.at(finger).azimuth_rad - target.azimuth_rad;
        EXPECT_NE(d, 0.0);
        EXPECT_LE(std::abs(d), 11.0 * M_PI / 180.0 + 1e-12);
      }
    }
  }
  options.angle_spread_deg = -1;
  EXPECT_THROW(GenerateGraspSet(rugby, options), std::invalid_argument);
}

TEST(GraspBatchCsv, ErrorRowsKeepEveryColumn) {
  GraspBatchRow error;
  error.id = "x,y";
  error.error = "finger 'index' unreachable, 1 mm";
  error.wall_s = 0.5;
  EXPECT_EQ(WriteGraspBatchCsvRow(error),
            "\"x,y\",,,,,,,,,,,,0.5,\"finger 'index' unreachable, 1 mm\",,,,,,,,,\n");
  GraspBatchRow ok;
  ok.id = "a";
  ok.status = gfo::SolveStatus::kOptimal;
  ok.verdict = physics::Verdict::kPass;
  ok.phi0 = 0.25;
  const std::string line = WriteGraspBatchCsvRow(ok);
  EXPECT_EQ(std::count(line.begin(), line.end(), ','),
            static_cast<long>(GraspBatchCsvColumns().size()) - 1);
  EXPECT_EQ(line.substr(0, 24), "a,optimal,,pass,0.25,nan");
  // Without the metrics the nine quality columns are empty.
  EXPECT_EQ(line.substr(line.size() - 10), std::string(9, ',') + "\n");
  ok.quality = true;
  ok.quality_status = "ok";
  ok.quality_force_closure = true;
  ok.epsilon_l1 = 0.0625;
  ok.epsilon_linf = 0.25;
  ok.epsilon_linf_lower = 0.125;
  ok.volume_l1 = 0.5;
  ok.epsilon_torque_limited = 2;
  ok.epsilon_torque_limited_lower = 1;
  ok.characteristic_length_m = 0.14;
  const std::string with_quality = WriteGraspBatchCsvRow(ok);
  EXPECT_EQ(std::count(with_quality.begin(), with_quality.end(), ','),
            static_cast<long>(GraspBatchCsvColumns().size()) - 1);
  const std::string tail = ",,ok,1,0.0625,0.25,0.125,0.5,2,1,0.14\n";
  EXPECT_EQ(with_quality.substr(with_quality.size() - tail.size()), tail);
}

TEST(GraspBatchCsv, QualityColumnsAreAppended) {
  // The columns of the first version keep their places; the quality columns come after them.
  const std::vector<std::string>& c = GraspBatchCsvColumns();
  ASSERT_EQ(c.size(), 23u);
  EXPECT_EQ(c[13], "error");
  const std::vector<std::string> quality(c.begin() + 14, c.end());
  EXPECT_EQ(quality, (std::vector<std::string>{
                         "quality_status", "quality_force_closure", "epsilon_l1", "epsilon_linf",
                         "epsilon_linf_lower", "volume_l1", "epsilon_torque_limited",
                         "epsilon_torque_limited_lower", "characteristic_length"}));
}

}  // namespace
}  // namespace bigrasp::plugin
