#include "bigrasp/plugin/problem_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>

#include "bigrasp/gfo/random_problem.h"

namespace bigrasp::plugin {
namespace {

using nlohmann::json;

// A two-contact, two-hand problem: 3 + 2 joints, so that shape errors are visible.
json BaseProblem() {
  return json::parse(R"({
    "mu": 0.4, "tau_max": 0.7, "reference_point": [0, 0, 0],
    "wrench": [0, 0, -2.13858, 0, 0, 0],
    "contacts": [
      {"hand": "left", "finger": "index", "point": [-0.05, 0, 0], "normal": [1, 0, 0],
       "jacobian": [[0.01, 0.02, 0.03], [0.04, 0.05, 0.06], [0.07, 0.08, 0.1]]},
      {"hand": "right", "finger": "thumb", "point": [0.05, 0, 0], "normal": [-1, 0, 0],
       "jacobian": [[0.02, 0.0], [0.0, 0.03], [0.01, 0.01]]}
    ]})");
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseProblemJson(text, "problem.json");
  } catch (const JsonInputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string ErrorOfMutation(const std::function<void(json&)>& mutate) {
  json j = BaseProblem();
  mutate(j);
  return ErrorOf(j.dump());
}

TEST(ProblemJson, ParsesTheDesignExample) {
  const gfo::GraspProblem p = ParseProblemJson(BaseProblem().dump(), "problem.json");
  ASSERT_EQ(p.num_contacts(), 2);
  EXPECT_EQ(p.mu, 0.4);
  EXPECT_EQ(p.w_e(2), -2.13858);
  EXPECT_EQ(p.contacts[0].num_joints(), 3);
  EXPECT_EQ(p.contacts[1].num_joints(), 2);
  EXPECT_EQ(p.contacts[0].J_WC(1, 2), 0.06);  // rows are x, y, z; columns joints
  EXPECT_EQ(p.contacts[1].J_WC(2, 0), 0.01);
  EXPECT_EQ(p.contacts[1].finger, "thumb");
  EXPECT_EQ(p.contacts[1].tau_max, Eigen::Vector2d(0.7, 0.7));
  EXPECT_TRUE(p.scene_json.empty());
}

TEST(ProblemJson, TauMaxArrayIsPerJointInContactOrder) {
  json j = BaseProblem();
  j["tau_max"] = {0.1, 0.2, 0.3, 0.4, 0.5};
  const gfo::GraspProblem p = ParseProblemJson(j.dump(), "problem.json");
  EXPECT_EQ(p.contacts[0].tau_max, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(p.contacts[1].tau_max, Eigen::Vector2d(0.4, 0.5));
  // A non-uniform limit is written back as the array, a uniform one as a number.
  EXPECT_EQ(json::parse(WriteProblemJson(p))["tau_max"], j["tau_max"]);
  const gfo::GraspProblem scalar = ParseProblemJson(BaseProblem().dump(), "problem.json");
  EXPECT_EQ(json::parse(WriteProblemJson(scalar))["tau_max"], json(0.7));
}

void ExpectSameProblem(const gfo::GraspProblem& a, const gfo::GraspProblem& b) {
  EXPECT_EQ(a.mu, b.mu);
  EXPECT_EQ(a.p_WRef, b.p_WRef);
  EXPECT_EQ(a.w_e, b.w_e);
  EXPECT_EQ(a.scene_json, b.scene_json);
  ASSERT_EQ(a.num_contacts(), b.num_contacts());
  for (int i = 0; i < a.num_contacts(); ++i) {
    const gfo::Contact& x = a.contacts[i];
    const gfo::Contact& y = b.contacts[i];
    EXPECT_EQ(x.hand, y.hand);
    EXPECT_EQ(x.finger, y.finger);
    EXPECT_EQ(x.p_WC, y.p_WC);  // bit-exact: shortest round-trip decimal
    EXPECT_EQ(x.nhat_W, y.nhat_W);
    EXPECT_EQ(x.J_WC, y.J_WC);
    EXPECT_EQ(x.tau_max, y.tau_max);
    EXPECT_EQ(x.joints, y.joints);
    EXPECT_EQ(x.link, y.link);
    EXPECT_EQ(x.tip_center_W.has_value(), y.tip_center_W.has_value());
    if (x.tip_center_W) {
      EXPECT_EQ(*x.tip_center_W, *y.tip_center_W);
    }
    EXPECT_EQ(x.tip_radius_m, y.tip_radius_m);
    ASSERT_EQ(x.soft.has_value(), y.soft.has_value());
    if (x.soft) {
      EXPECT_EQ(x.soft->gamma_m, y.soft->gamma_m);
      EXPECT_EQ(x.soft->Jr_W, y.soft->Jr_W);
    }
  }
}

TEST(ProblemJson, RoundTripIsBitExact) {
  gfo::RandomProblemOptions options;
  options.seed = 11;
  gfo::GraspProblem p = gfo::MakeRandomBimanualProblem(options);
  p.p_WRef = Eigen::Vector3d(0.001, -0.002, 1.0 / 3.0);
  p.contacts[2].tau_max(1) = 0.35;  // forces the array form
  p.contacts[3].soft = gfo::SoftFinger{0.012, Eigen::Matrix3Xd::Random(3, 4)};
  p.contacts[0].joints = {"j0", "j1", "j2", "j3"};
  p.contacts[0].link = "index_tip";
  p.contacts[0].tip_center_W = Eigen::Vector3d(0.1, 0.2, 0.3);
  p.contacts[0].tip_radius_m = 0.012;
  p.scene_json =
      R"({"hands":[{"name":"left","urdf":"assets/left.urdf"}],"object":{"shape":"ellipsoid","semi_axes":[0.085,0.14,0.085]}})";
  const std::string text = WriteProblemJson(p);
  const gfo::GraspProblem q = ParseProblemJson(text, "round_trip.json");
  ExpectSameProblem(p, q);
  EXPECT_EQ(WriteProblemJson(q), text);
}

TEST(ProblemJson, ReadsFileAndNamesItInErrors) {
  const std::string path = std::string(BIGRASP_BINARY_DIR) + "/problem_json_test_bad.json";
  {
    std::ofstream out(path);
    out << R"({"mu": "0.4"})";
  }
  try {
    ReadProblemJsonFile(path);
    FAIL() << "no error";
  } catch (const JsonInputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": mu: expected a number, got string");
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.field(), "mu");
  }
  try {
    ReadProblemJsonFile(path + ".missing");
    FAIL() << "no error";
  } catch (const JsonInputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ".missing: cannot open file");
  }
}

TEST(ProblemJson, ExamplesParse) {
  for (const char* name : {"antipodal_pinch.json", "bimanual_8.json"}) {
    const gfo::GraspProblem p =
        ReadProblemJsonFile(std::string(BIGRASP_SOURCE_DIR) + "/examples/" + name);
    EXPECT_GE(p.num_contacts(), 2) << name;
    EXPECT_EQ(p.HandNames().size(), 2u) << name;
  }
}

TEST(ProblemJson, BadInputMessagesNameFileAndField) {
  const std::string good = BaseProblem().dump();
  // Truncated document.
  // Syntax errors name the field being read and the line and column (1-based, of the last
  // character read); dump() is one line with the keys sorted, so "mu" follows "contacts".
  const std::string truncated = good.substr(0, good.find("\"mu\"") + 7);  // ..."mu":0.
  EXPECT_EQ(ErrorOf(truncated),
            "problem.json: mu: not valid JSON at line 1, column " +
                std::to_string(truncated.size()) +
                " (syntax error while parsing value - invalid number; expected digit after '.'; "
                "last read: '0.')")
      << ErrorOf(truncated);
  // A bare NaN literal is not JSON; "NaN" as a string is a string, not a number.
  std::string nan_literal = good;
  nan_literal.replace(nan_literal.find("0.4"), 3, "NaN");
  EXPECT_EQ(ErrorOf(nan_literal).rfind("problem.json: mu: not valid JSON at line 1, column ", 0),
            0u)
      << ErrorOf(nan_literal);
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["mu"] = "NaN"; }),
            "problem.json: mu: expected a number, got string");
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["contacts"][1]["point"][2] = nullptr; }),
            "problem.json: contacts[1].point[2]: expected a number, got null");
  // A number beyond the double range is rejected by the JSON reader itself; json::parse says
  // neither where nor which field, the error locator says both.
  std::string huge = good;
  huge.replace(huge.find("0.4"), 3, "1e999");
  EXPECT_EQ(ErrorOf(huge), "problem.json: mu: not valid JSON at line 1, column " +
                               std::to_string(huge.find("1e999") + 5) +
                               " (number overflow parsing '1e999')");
  const std::string multi_line =
      "{\"mu\": 0.4,\n \"contacts\": [{\"point\": [0, 0, 0]},\n  {\"point\": [0, -1e400, 0]}]}";
  EXPECT_EQ(ErrorOf(multi_line),
            "problem.json: contacts[1].point[1]: not valid JSON at line 3, column 22 (number "
            "overflow parsing '-1e400')");
  // A key or value with control characters: the message stays one line (\n, \xNN).
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["a\nb\x01"] = 1; }),
            "problem.json: a\\nb\\x01: unknown field");
  EXPECT_EQ(ErrorOf("[1, 2]"), "problem.json: (document): expected an object, got array");

  EXPECT_EQ(ErrorOfMutation([](json& j) { j.erase("wrench"); }),
            "problem.json: wrench: missing field");
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["contacts"][0].erase("normal"); }),
            "problem.json: contacts[0].normal: missing field");
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["contacts"][1].erase("hand"); }),
            "problem.json: contacts[1].hand: missing field");
  EXPECT_EQ(ErrorOfMutation([](json& j) {
              j["contacts"][0]["nromal"] = {1, 0, 0};
            }),
            "problem.json: contacts[0].nromal: unknown field");
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["wrench"].erase(5); }),
            "problem.json: wrench: expected 6 entries, got 5");
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["contacts"] = json::object(); }),
            "problem.json: contacts: expected an array, got object");
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["contacts"] = json::array(); }),
            "problem.json: contacts: no contacts");
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["contacts"][1]["hand"] = 3; }),
            "problem.json: contacts[1].hand: expected a string, got number");

  // Jacobian shape.
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["contacts"][1]["jacobian"].erase(2); }),
            "problem.json: contacts[1].jacobian: expected 3 rows (x, y, z), got 2");
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["contacts"][0]["jacobian"][2].erase(0); }),
            "problem.json: contacts[0].jacobian[2]: row has 2 entries, row 0 has 3");
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["contacts"][0]["jacobian"][1][2] = "0.06"; }),
            "problem.json: contacts[0].jacobian[1][2]: expected a number, got string");
  EXPECT_EQ(ErrorOfMutation([](json& j) {
              j["contacts"][0]["jacobian"] = {json::array(), json::array(), json::array()};
            }),
            "problem.json: contacts[0].jacobian: expected at least one column (one per joint)");

  // tau_max.
  EXPECT_EQ(ErrorOfMutation([](json& j) {
              j["tau_max"] = {0.1, 0.2, 0.3, 0.4};
            }),
            "problem.json: tau_max: expected 5 entries (one per joint, in contact order), got 4");
  EXPECT_EQ(ErrorOfMutation([](json& j) {
              j["tau_max"] = {0.1, 0.2, 0.3, -0.4, 0.5};
            }),
            "problem.json: tau_max[3]: must be > 0");
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["tau_max"] = 0; }),
            "problem.json: tau_max: must be > 0");
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["tau_max"] = "0.7"; }),
            "problem.json: tau_max: expected a number or an array of numbers, got string");

  // Semantic checks of GraspProblem::IsValid, with the file name in front.
  EXPECT_EQ(ErrorOfMutation([](json& j) {
              j["contacts"][0]["normal"] = {0, 0, 0};
            }),
            "problem.json: contacts[0].normal: zero length");
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["mu"] = -0.1; }),
            "problem.json: mu: must be >= 0 (0 is a frictionless grasp)");

  // Optional fields.
  EXPECT_EQ(ErrorOfMutation([](json& j) {
              j["contacts"][0]["soft"] = {{"gamma", 0.01},
                                          {"rotational_jacobian", {{1, 0}, {0, 1}, {0, 0}}}};
            }),
            "problem.json: contacts[0].soft.rotational_jacobian: expected 3 columns (as many "
            "as jacobian), got 2");
  EXPECT_EQ(ErrorOfMutation([](json& j) {
              j["contacts"][0]["soft"] = {{"gama", 0.01}};
            }),
            "problem.json: contacts[0].soft.gama: unknown field");
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["contacts"][1]["joints"] = {"a"}; }),
            "problem.json: contacts[1].joints: expected 2 names (one per jacobian column), got 1");
  EXPECT_EQ(ErrorOfMutation([](json& j) { j["scene"] = "left"; }),
            "problem.json: scene: expected an object, got string");
}

gfo::GraspSolution SolutionFor(const gfo::GraspProblem& p) {
  gfo::GraspSolution s;
  s.status = gfo::SolveStatus::kOptimal;
  s.method = gfo::Method::kExact;
  s.cost = gfo::Cost::kL2;
  for (const gfo::Contact& c : p.contacts) {
    gfo::ContactSolution cs;
    cs.f_W = Eigen::Vector3d(0.25, -1.0 / 3.0, 1.5);
    cs.tau = c.J_WC.transpose() * cs.f_W;
    s.contacts.push_back(cs);
  }
  s.objective = 0.125;
  s.capacity = 3.5;
  s.iterations = 14;
  s.hand_force = {{"left", 1.0}, {"right", 2.0}};
  s.fdi = 0.5;
  return s;
}

TEST(AnswerJson, WritesTheDesignFieldsAndNullForNonFinite) {
  json jp = BaseProblem();
  jp["contacts"][1]["joints"] = {"thumb_0", "thumb_1"};
  const gfo::GraspProblem p = ParseProblemJson(jp.dump(), "problem.json");
  gfo::GraspSolution s = SolutionFor(p);
  s.duality_gap = std::numeric_limits<double>::quiet_NaN();
  s.wrench_residual = std::numeric_limits<double>::infinity();
  const AnswerTiming timing{5, 80.0, 78.0};
  const json a = json::parse(WriteAnswerJson(p, s, &timing));
  for (const char* key :
       {"status", "reason", "method", "cost", "objective", "contacts", "wrench_residual",
        "hand_force", "fdi", "capacity", "iterations", "duality_gap", "timing"})
    EXPECT_TRUE(a.contains(key)) << key;
  EXPECT_EQ(a["status"], "optimal");
  EXPECT_TRUE(a["reason"].is_null());
  EXPECT_EQ(a["method"], "exact");
  EXPECT_EQ(a["cost"], "l2");
  EXPECT_EQ(a["objective"], 0.125);
  EXPECT_TRUE(a["duality_gap"].is_null());
  EXPECT_TRUE(a["wrench_residual"].is_null());
  EXPECT_EQ(a["hand_force"]["right"], 2.0);
  EXPECT_EQ(a["timing"]["repeats"], 5);
  EXPECT_EQ(a["timing"]["median_us"], 80.0);
  EXPECT_EQ(a["contacts"][1]["finger"], "thumb");
  EXPECT_EQ(a["contacts"][1]["joints"], json({"thumb_0", "thumb_1"}));
  EXPECT_FALSE(a["contacts"][0].contains("joints"));
  EXPECT_EQ(a["contacts"][0]["force"][1], -1.0 / 3.0);
  // Pure weight of 2.13858 N: capacity 3.5 holds 3.5 * 2.13858 / 9.81 kg.
  EXPECT_DOUBLE_EQ(a["capacity_kg"].get<double>(), 3.5 * 2.13858 / 9.81);

  s.status = gfo::SolveStatus::kInfeasible;
  s.reason = gfo::InfeasibleReason::kTorqueLimits;
  s.capacity = std::numeric_limits<double>::infinity();
  const json b = json::parse(WriteAnswerJson(p, s));
  EXPECT_EQ(b["reason"], "torque_limits");
  EXPECT_TRUE(b["timing"].is_null());
  EXPECT_TRUE(b["capacity"].is_null());
  EXPECT_EQ(b["capacity_unbounded"], true);
}

TEST(AnswerJson, CapacityMassOnlyForAPureWeight) {
  gfo::GraspProblem p = ParseProblemJson(BaseProblem().dump(), "problem.json");
  EXPECT_DOUBLE_EQ(CapacityMassKg(p, 2.0), 2.0 * 2.13858 / 9.81);
  p.w_e(0) = 0.1;  // a lateral push is not a weight
  EXPECT_TRUE(std::isnan(CapacityMassKg(p, 2.0)));
  p.w_e(0) = 0;
  p.w_e(4) = 0.01;  // nor is a moment
  EXPECT_TRUE(std::isnan(CapacityMassKg(p, 2.0)));
}

TEST(AnswerJson, ParsesBackForWarmStart) {
  const gfo::GraspProblem p = ParseProblemJson(BaseProblem().dump(), "problem.json");
  const gfo::GraspSolution s = SolutionFor(p);
  const gfo::GraspSolution r = ParseAnswerJson(WriteAnswerJson(p, s), "answer.json");
  EXPECT_EQ(r.status, s.status);
  EXPECT_EQ(r.method, s.method);
  EXPECT_EQ(r.cost, s.cost);
  EXPECT_EQ(r.objective, s.objective);
  EXPECT_EQ(r.capacity, s.capacity);
  EXPECT_EQ(r.iterations, s.iterations);
  ASSERT_EQ(r.contacts.size(), s.contacts.size());
  for (size_t i = 0; i < s.contacts.size(); ++i) {
    EXPECT_EQ(r.contacts[i].f_W, s.contacts[i].f_W);
    EXPECT_EQ(r.contacts[i].tau, s.contacts[i].tau);
  }
}

TEST(AnswerJson, BadAnswerMessagesNameFileAndField) {
  auto error = [](const std::string& text) -> std::string {
    try {
      ParseAnswerJson(text, "answer.json");
    } catch (const JsonInputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  EXPECT_EQ(error(R"({"status": "optimal"})"), "answer.json: contacts: missing field");
  EXPECT_EQ(error(R"({"contacts": [{"force": [1, 2], "torques": []}]})"),
            "answer.json: contacts[0].force: expected 3 entries, got 2");
  EXPECT_EQ(error(R"({"status": "ok", "contacts": []})"),
            "answer.json: status: expected optimal, infeasible or numerical_error, got 'ok'");
  EXPECT_EQ(error(R"({"contacts": [{"force": [1, 2, 3]}]})"),
            "answer.json: contacts[0].torques: missing field");
  // Truncated inside the array: the error is at its first (missing) element.
  EXPECT_EQ(
      error("{\"contacts\": [").rfind("answer.json: contacts[0]: not valid JSON at line 1, ", 0),
      0u)
      << error("{\"contacts\": [");
}

}  // namespace
}  // namespace bigrasp::plugin
