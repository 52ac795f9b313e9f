#include "bigrasp/plugin/grasp_batch.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/grasp_set.h"
#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin {
namespace {

const std::string kSource = BIGRASP_SOURCE_DIR;

Scenario ShortRugby() {
  Scenario s = LoadScenario(kSource + "/configs/rugby_symmetric.yaml");
  s.validate.hold_s = 0.3;  // enough for a verdict, short for a test
  return s;
}

TEST(GraspBatchTimeout, AGraspPastItsLimitIsAnErrorRowAndTheBatchGoesOn) {
  // A 1 ms limit: building a grasp's scene (inverse kinematics for eight fingers, FCL) alone
  // takes longer, so the first check, at the first step of the first hold, stops every grasp.
  // Every row is a timeout, and every row is there.
  const Scenario rugby = ShortRugby();
  const std::vector<GraspVariant> grasps =
      ParseGraspSet("{\"id\": \"a\"}\n{\"id\": \"b\"}\n{\"id\": \"c\"}\n", "g.jsonl", rugby);
  GraspBatchOptions options;
  options.quality = false;
  options.grasp_timeout_s = 1e-3;
  const std::vector<GraspBatchRow> rows = RunGraspBatch(rugby, grasps, options);
  ASSERT_EQ(rows.size(), 3u);
  for (const GraspBatchRow& row : rows) {
    EXPECT_EQ(row.error.rfind("timed out after 0.001 s (grasp_timeout_s): ", 0), 0u) << row.error;
    EXPECT_NE(row.error.find("wall-time limit"), std::string::npos) << row.error;
  }
  // The negative control: a limit the grasps do not reach changes nothing.
  options.grasp_timeout_s = 600.0;
  const std::vector<GraspBatchRow> held = RunGraspBatch(rugby, grasps, options);
  GraspBatchOptions unlimited;
  unlimited.quality = false;
  const std::vector<GraspBatchRow> reference = RunGraspBatch(rugby, grasps, unlimited);
  for (size_t i = 0; i < held.size(); ++i) {
    EXPECT_TRUE(held[i].error.empty()) << held[i].error;
    EXPECT_EQ(held[i].verdict, physics::Verdict::kPass);
    EXPECT_EQ(held[i].translation_mm, reference[i].translation_mm);  // bit for bit
  }
}

TEST(GraspBatchTimeout, BadLimitsAreRefused) {
  GraspBatchOptions options;
  std::string why;
  options.grasp_timeout_s = -1.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("grasp_timeout_s"), std::string::npos);
  options.grasp_timeout_s = std::nan("");
  EXPECT_FALSE(options.IsValid(&why));
  options.grasp_timeout_s = 0.0;
  EXPECT_TRUE(options.IsValid(&why)) << why;
}

TEST(ValidatorDeadline, AHoldPastItsDeadlineThrowsTimeLimitExceeded) {
  const Scenario rugby = ShortRugby();
  const std::unique_ptr<physics::GraspScene> scene = physics::BuildGraspScene(rugby.scene);
  const physics::HoldScene hold = physics::MakeHoldScene(*scene);
  physics::ValidatorOptions options;
  ApplyTo(rugby, &options);
  options.deadline = std::chrono::steady_clock::now();
  EXPECT_THROW(physics::Validate(hold, options), physics::TimeLimitExceeded);
}

}  // namespace
}  // namespace bigrasp::plugin
