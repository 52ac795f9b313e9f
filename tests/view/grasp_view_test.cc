// Tests of the grasp view's data and page on the rugby ball: the JSON is what the recorded
// hold and the plan say, and the page is self-contained.
#include "bigrasp/plugin/grasp_view.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "bigrasp/physics/articulated_body.h"
#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin {
namespace {

struct Rugby {
  Scenario scenario;
  std::unique_ptr<physics::GraspScene> scene;
  std::unique_ptr<physics::HoldScene> hold;
  physics::ValidatorOptions options;
  physics::ValidationReport report;
};

std::unique_ptr<Rugby> ValidatedRugby() {
  auto r = std::make_unique<Rugby>();
  r->scenario = LoadScenario(std::string(BIGRASP_SOURCE_DIR) + "/configs/rugby_symmetric.yaml");
  ApplyTo(r->scenario, &r->options);
  r->options.settle_s = 0.05;
  r->options.hold_s = 0.1;  // short: the view needs samples, not a verdict
  r->options.record_rate_hz = 50.0;
  r->scene = physics::BuildGraspScene(r->scenario.scene);
  r->hold = std::make_unique<physics::HoldScene>(physics::MakeHoldScene(*r->scene));
  r->report = physics::Validate(*r->hold, r->options);
  return r;
}

Eigen::Isometry3d PoseFrom(const nlohmann::json& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  X.linear() = Eigen::Quaterniond(p[6], p[3], p[4], p[5]).toRotationMatrix();
  return X;
}

TEST(GraspViewTest, DataMatchesThePlanAndTheRecordedHold) {
  const auto rugby = ValidatedRugby();
  const physics::HoldScene& hold = *rugby->hold;
  const physics::ValidationReport& report = rugby->report;
  const nlohmann::json doc =
      nlohmann::json::parse(GraspViewJson(hold, report.solver, &report, {"rugby", "f.yaml", 50}));
  EXPECT_EQ(doc["object"]["shape"], "ellipsoid");
  ASSERT_EQ(doc["contacts"].size(), hold.problem.contacts.size());
  ASSERT_EQ(doc["runs"].size(), 1u);  // the gravity hold only
  const nlohmann::json& run = doc["runs"][0];
  ASSERT_EQ(run["t_ms"].size(), report.hold.trajectory.size());
  // 50 Hz over 0.15 s of 1 ms steps: after step 1, every 20th step and the last (150):
  // 1 + 7 + 1 samples.
  EXPECT_EQ(report.hold.trajectory.size(), 9u);

  // The planned utilisation per run is the answer JSON's friction_utilization, computed again
  // from the planned force and the normal: equal to rounding (1e-9).
  for (size_t i = 0; i < hold.problem.contacts.size(); ++i) {
    EXPECT_NEAR(run["planned_friction_utilization"][i].get<double>(),
                report.solver.contacts[i].friction_utilization, 1e-9);
    EXPECT_NEAR(doc["plan"]["friction_utilization"][i].get<double>(),
                report.solver.contacts[i].friction_utilization, 0.0);
  }

  // Decoding a recorded offset as the page does gives the recorded pose to the quantum
  // (1e-7 m; 1e-7 rad is 3e-8 m at the 0.3 m of the hand's reach).
  const double qp = doc["quantum"]["position_m"];
  const double qr = doc["quantum"]["rotation_rad"];
  const size_t last = report.hold.trajectory.size() - 1;
  const physics::HoldSample& sample = report.hold.trajectory[last];
  const nlohmann::json& d = run["X_WO"][last];
  const Eigen::Vector3d p =
      PoseFrom(doc["X_WO"]).translation() + qp * Eigen::Vector3d(d[0], d[1], d[2]);
  EXPECT_LT((p - sample.X_WO.translation()).norm(), qp);
  const Eigen::Vector3d rv = qr * Eigen::Vector3d(d[3], d[4], d[5]);
  const Eigen::Matrix3d R =
      (rv.norm() > 0 ? Eigen::AngleAxisd(rv.norm(), rv.normalized()).toRotationMatrix()
                     : Eigen::Matrix3d::Identity()) *
      PoseFrom(doc["X_WO"]).linear();
  EXPECT_LT((R - sample.X_WO.linear()).norm(), 2 * qr);

  // Each drawn link of each hand: the first link's offset decodes to its recorded pose.
  for (size_t h = 0; h < hold.hands.size(); ++h) {
    const nlohmann::json& link = doc["hands"][h]["links"][0];
    const int index = hold.hands[h].body->LinkIndex(link["name"]);
    const nlohmann::json& l = run["links"][h][last];
    ASSERT_EQ(l.size(), 6 * doc["hands"][h]["links"].size());
    const Eigen::Vector3d p_l =
        PoseFrom(link["X_WL"]).translation() + qp * Eigen::Vector3d(l[0], l[1], l[2]);
    EXPECT_LT((p_l - sample.X_WL[h][index + 1].translation()).norm(), qp);
  }
  // Forces to 1e-4 N.
  const nlohmann::json& f = run["force"][last];
  const double qf = doc["quantum"]["force_N"];
  for (size_t i = 0; i < sample.measured_force_W.size(); ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(qf * f[3 * i + k].get<double>(), sample.measured_force_W[i](k), qf / 2 + 1e-12);
}

TEST(GraspViewTest, PageIsSelfContained) {
  const auto rugby = ValidatedRugby();
  GraspViewOptions options;
  options.title = "rugby </script><b>";
  const std::string html =
      GraspViewHtml(*rugby->hold, rugby->report.solver, &rugby->report, options);
  // One data element and one script, the script inline (no src), nothing left to substitute.
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("BIGRASP_DATA"), std::string::npos);
  EXPECT_EQ(html.find("BIGRASP_SCRIPT"), std::string::npos);
  EXPECT_EQ(html.find("BIGRASP_TITLE"), std::string::npos);
  // The title is escaped: it neither closes an element nor opens one.
  EXPECT_NE(html.find("<title>rugby &lt;/script&gt;&lt;b&gt;</title>"), std::string::npos);
  // Exactly the page's own </script> tags: the data's and the script's.
  size_t count = 0;
  for (size_t at = html.find("</script"); at != std::string::npos;
       at = html.find("</script", at + 1))
    ++count;
  EXPECT_EQ(count, 2u);
  // three.js is inlined (its renderer's own messages are in the page), in the locked version.
  EXPECT_NE(html.find("THREE.WebGLRenderer"), std::string::npos);
  EXPECT_EQ(std::string(GraspViewThreeVersion()), "0.187.0");
}

}  // namespace
}  // namespace bigrasp::plugin
