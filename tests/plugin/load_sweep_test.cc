#include "bigrasp/plugin/load_sweep.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin {
namespace {

const std::string kSource = BIGRASP_SOURCE_DIR;

std::string ConfigPath(const std::string& name) { return kSource + "/configs/" + name + ".yaml"; }

// Relative tolerance of the cost-ordering invariants between the two exact answers.
// The exact solver stops at a relative duality gap and relative residuals of
// SolveOptions::tolerance (1e-9) in its normalised units, so each reported optimum is
// within ~1e-9 (relative) of the true one and each point satisfies the constraints
// to ~1e-9. Comparing one optimum with the other answer's value of the same cost
// can therefore be off by the two gaps plus the cost change caused by a 1e-9
// constraint residual, which is 1e-9 times a condition-dependent constant. 1e-6
// (kConeCheckRelTol of solution_metrics.h, the project's "round-off in a correct
// answer" level) leaves a factor 1000 for that constant, and is still far below
// any real ordering error (phi values differ by tens of percent across costs).
constexpr double kInvariantRelTol = 1e-6;

// The CSV as a table of named columns.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  std::vector<size_t> row_widths;
};

std::vector<std::string> SplitCsvLine(const std::string& line) {
  // The sweep's fields contain no quotes (scenario names are identifiers here).
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

Csv ParseCsv(const std::string& text) {
  Csv csv;
  std::stringstream in(text);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> fields = SplitCsvLine(line);
    if (first) {
      csv.header = fields;
      first = false;
      continue;
    }
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < fields.size() && i < csv.header.size(); ++i)
      row[csv.header[i]] = fields[i];
    csv.row_widths.push_back(fields.size());
    csv.rows.push_back(std::move(row));
  }
  return csv;
}

double Num(const std::map<std::string, std::string>& row, const std::string& column) {
  const auto it = row.find(column);
  EXPECT_NE(it, row.end()) << column;
  if (it == row.end()) return std::nan("");
  return std::strtod(it->second.c_str(), nullptr);
}

// The reduced sweep: rugby_symmetric, three steps of +0.1 kg, both costs,
// the exact method, validated with a 0.5 s hold (the CLI test runs the same arguments).
LoadSweepOptions ReducedOptions() {
  LoadSweepOptions o;
  o.steps = 3;
  o.increment_kg = 0.1;
  o.costs = {gfo::Cost::kLinf, gfo::Cost::kL2};
  o.methods = {gfo::Method::kExact};
  o.validate = true;
  o.hold_s = 0.5;
  // Planned with the default friction margin but no minimum normal force: a margin keeps the
  // program homogeneous in the load (the cones are still cones), a fixed minimum force does not,
  // and CheckReducedSweepCsv checks that homogeneity.
  o.planning.min_normal_force_N = 0.0;
  return o;
}

// Checks a reduced-sweep CSV: shape (the CSV's columns, one row per step, cost and
// method, every row as wide as the header) and, at every step, the exact invariants
// phi1(l2) <= phi1(linf) and phi0(linf) <= phi0(l2).
void CheckReducedSweepCsv(const std::string& text, int steps, int methods) {
  const Csv csv = ParseCsv(text);
  for (const char* required : {"scenario",
                               "step",
                               "mass_kg",
                               "cost",
                               "method",
                               "status",
                               "objective",
                               "h_left",
                               "h_right",
                               "fdi",
                               "solve_us",
                               "verdict",
                               "translation_mm",
                               "friction_violations",
                               "phi0",
                               "phi1",
                               "capacity",
                               "wrench_residual",
                               "cone_violations",
                               "pulling_contacts",
                               "null_space_torque"}) {
    EXPECT_NE(std::find(csv.header.begin(), csv.header.end(), required), csv.header.end())
        << "missing column " << required;
  }
  EXPECT_EQ(csv.header, LoadSweepCsvColumns());
  ASSERT_EQ(csv.rows.size(), static_cast<size_t>(steps * 2 * methods));
  for (size_t w : csv.row_widths) EXPECT_EQ(w, csv.header.size());

  const double base_mass_kg = 2.13858 / physics::kStandardGravity;  // the config's weight_n
  std::map<int, std::map<std::string, std::map<std::string, std::string>>> exact;  // step, cost
  for (const auto& row : csv.rows) {
    EXPECT_EQ(row.at("scenario"), "rugby_symmetric");
    const int step = std::stoi(row.at("step"));
    ASSERT_GE(step, 0);
    ASSERT_LT(step, steps);
    // The same arithmetic as the sweep, printed in round-trip form: equal exactly.
    EXPECT_EQ(Num(row, "mass_kg"), base_mass_kg + step * 0.1);
    EXPECT_NE(row.at("verdict"), "skipped");
    EXPECT_TRUE(std::isfinite(Num(row, "translation_mm")));
    EXPECT_GT(Num(row, "solve_us"), 0.0);
    if (row.at("method") == "exact") {
      EXPECT_TRUE(exact[step].emplace(row.at("cost"), row).second) << "duplicate row";
      // The exact method is never outside a cone, pulling, or leaving null-space torque.
      EXPECT_EQ(row.at("cone_violations"), "0");
      EXPECT_EQ(row.at("pulling_contacts"), "0");
    }
  }
  ASSERT_EQ(exact.size(), static_cast<size_t>(steps));
  for (const auto& [step, by_cost] : exact) {
    ASSERT_EQ(by_cost.count("linf"), 1u) << "step " << step;
    ASSERT_EQ(by_cost.count("l2"), 1u) << "step " << step;
    const auto& linf = by_cost.at("linf");
    const auto& l2 = by_cost.at("l2");
    // The rugby ball at up to +0.2 kg is well within the grasp's torque limits.
    ASSERT_EQ(linf.at("status"), "optimal") << "step " << step;
    ASSERT_EQ(l2.at("status"), "optimal") << "step " << step;
    const double linf_phi0 = Num(linf, "phi0"), linf_phi1 = Num(linf, "phi1");
    const double l2_phi0 = Num(l2, "phi0"), l2_phi1 = Num(l2, "phi1");
    EXPECT_LE(l2_phi1, linf_phi1 * (1 + kInvariantRelTol)) << "step " << step;
    EXPECT_LE(linf_phi0, l2_phi0 * (1 + kInvariantRelTol)) << "step " << step;
    // Each objective column is its own cost's value.
    EXPECT_EQ(Num(linf, "objective"), linf_phi0);
    EXPECT_EQ(Num(l2, "objective"), l2_phi1);
    // Homogeneity: w_e = m g and the cones are homogeneous (the friction margin narrows them,
    // ReducedOptions sets no minimum normal force), so f*(s w_e) = s f*(w_e) and the optimal
    // costs grow in proportion to the mass. For l2 this holds while no torque
    // bound is active (phi0 of the l2 answer < 1), which the rugby grasp meets here.
    if (step > 0) {
      const auto& first = exact.at(0);
      const double ratio = Num(linf, "mass_kg") / Num(first.at("linf"), "mass_kg");
      EXPECT_NEAR(linf_phi0, ratio * Num(first.at("linf"), "phi0"), kInvariantRelTol * linf_phi0)
          << "step " << step;
      ASSERT_LT(l2_phi0, 1.0) << "step " << step;
      EXPECT_NEAR(l2_phi1, ratio * Num(first.at("l2"), "phi1"), kInvariantRelTol * l2_phi1)
          << "step " << step;
    }
  }
}

// The reduced sweep. With BIGRASP_SWEEP_CSV set (the CTest `sweep.reduced`, which runs
// `bigrasp sweep` first), the CLI's CSV is checked; otherwise the library's.
TEST(ReducedSweepCsv, ShapeAndCostInvariants) {
  const char* cli_csv = std::getenv("BIGRASP_SWEEP_CSV");
  std::string text;
  if (cli_csv != nullptr) {
    std::ifstream in(cli_csv);
    ASSERT_TRUE(in) << cli_csv;
    std::stringstream buffer;
    buffer << in.rdbuf();
    text = buffer.str();
  } else {
    const LoadSweepResult result =
        RunLoadSweep({LoadScenario(ConfigPath("rugby_symmetric"))}, ReducedOptions());
    text = WriteLoadSweepCsv(result.rows);
  }
  CheckReducedSweepCsv(text, 3, 1);
}

TEST(LoadSweepOptions, DefaultsAreThePaperProtocolAndValid) {
  const LoadSweepOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  EXPECT_EQ(o.steps, 10);
  EXPECT_EQ(o.increment_kg, 0.1);
  EXPECT_EQ(o.costs.size(), 2u);
  EXPECT_EQ(o.methods.size(), 2u);
  EXPECT_TRUE(o.validate);
  EXPECT_TRUE(o.warm_start_exact);
}

TEST(LoadSweepOptions, RejectsEachBadFieldByName) {
  auto why_of = [](const LoadSweepOptions& o) {
    std::string why;
    EXPECT_FALSE(o.IsValid(&why));
    return why;
  };
  LoadSweepOptions o;
  o.steps = 0;
  EXPECT_EQ(why_of(o).rfind("steps", 0), 0u);
  o = {};
  o.increment_kg = -0.1;
  EXPECT_EQ(why_of(o).rfind("increment_kg", 0), 0u);
  o.increment_kg = std::nan("");
  EXPECT_EQ(why_of(o).rfind("increment_kg", 0), 0u);
  o = {};
  o.costs.clear();
  EXPECT_EQ(why_of(o).rfind("costs", 0), 0u);
  o = {};
  o.methods = {gfo::Method::kExact, gfo::Method::kExact};
  EXPECT_EQ(why_of(o).rfind("methods", 0), 0u);
  o = {};
  o.hold_s = 0.0;
  EXPECT_EQ(why_of(o).rfind("hold_s", 0), 0u);
  o = {};
  o.jobs = 0;
  EXPECT_EQ(why_of(o).rfind("jobs", 0), 0u);
  o = {};
  o.timing_repeats = 0;
  EXPECT_EQ(why_of(o).rfind("timing_repeats", 0), 0u);
  // Upper bounds: one past each limit is rejected, the limit itself is not.
  o = {};
  o.steps = LoadSweepOptions::kMaxSteps + 1;
  EXPECT_EQ(why_of(o).rfind("steps", 0), 0u);
  o.steps = LoadSweepOptions::kMaxSteps;
  EXPECT_TRUE(o.IsValid(nullptr));
  o = {};
  o.hold_s = physics::ValidatorOptions::kMaxPhaseSeconds * 1.001;
  EXPECT_EQ(why_of(o).rfind("hold_s", 0), 0u);
  o.hold_s = std::numeric_limits<double>::infinity();
  EXPECT_EQ(why_of(o).rfind("hold_s", 0), 0u);
  o.hold_s = physics::ValidatorOptions::kMaxPhaseSeconds;
  EXPECT_TRUE(o.IsValid(nullptr));
  o = {};
  o.timing_repeats = LoadSweepOptions::kMaxTimingRepeats + 1;
  EXPECT_EQ(why_of(o).rfind("timing_repeats", 0), 0u);
  o = {};
  o.jobs = LoadSweepOptions::kMaxJobs + 1;
  EXPECT_EQ(why_of(o).rfind("jobs", 0), 0u);
  o = {};
  o.max_wall_s = 0.0;
  EXPECT_EQ(why_of(o).rfind("max_wall_s", 0), 0u);
  o.max_wall_s = std::nan("");
  EXPECT_EQ(why_of(o).rfind("max_wall_s", 0), 0u);
  o = {};
  o.solve.tolerance = 0.0;
  EXPECT_EQ(why_of(o).rfind("solve.tolerance", 0), 0u);
  EXPECT_THROW(RunLoadSweep({}, o), std::invalid_argument);
}

TEST(LoadSweepCsv, WritesRoundTripNumbersAndMarksSkippedValidation) {
  LoadSweepRow r;
  r.scenario = "a,b";  // quoted
  r.step = 2;
  r.mass_kg = 0.1 + 0.2;  // not 0.3: the shortest round-trip text must keep it
  r.cost = gfo::Cost::kL2;
  r.method = gfo::Method::kPaper;
  r.status = gfo::SolveStatus::kInfeasible;
  r.reason = gfo::InfeasibleReason::kTorqueLimits;
  r.phi0 = 1.25;
  LoadSweepRow v = r;
  v.scenario = "plain";
  v.validated = true;
  v.verdict = physics::Verdict::kPass;
  v.translation_mm = 0.125;
  v.friction_violations = 3;
  const std::string text = WriteLoadSweepCsv({r, v});
  std::stringstream in(text);
  std::string header, first, second, extra;
  std::getline(in, header);
  std::getline(in, first);
  std::getline(in, second);
  EXPECT_FALSE(std::getline(in, extra));

  const size_t n = LoadSweepCsvColumns().size();
  EXPECT_EQ(SplitCsvLine(header).size(), n);
  EXPECT_EQ(first.rfind("\"a,b\",2,", 0), 0u) << first;
  const std::vector<std::string> f = SplitCsvLine(first.substr(first.find("\",") + 1));
  // f[0] is the empty remainder before the first comma; columns follow from f[1].
  ASSERT_EQ(f.size(), n);
  EXPECT_EQ(std::strtod(f[2].c_str(), nullptr), 0.1 + 0.2);
  EXPECT_EQ(f[3], "l2");
  EXPECT_EQ(f[4], "paper");
  EXPECT_EQ(f[5], "infeasible");
  EXPECT_EQ(f[6], "torque_limits");
  EXPECT_EQ(f[7], "nan");  // objective unset
  EXPECT_EQ(f[8], "1.25");
  EXPECT_EQ(f[22], "skipped");
  EXPECT_EQ(f[23], "");

  const Csv csv = ParseCsv(header + "\n" + second + "\n");
  ASSERT_EQ(csv.rows.size(), 1u);
  EXPECT_EQ(csv.rows[0].at("verdict"), "pass");
  EXPECT_EQ(csv.rows[0].at("translation_mm"), "0.125");
  EXPECT_EQ(csv.rows[0].at("friction_violations"), "3");
}

// The rows do not depend on the thread count, and the exact warm start changes nothing
// beyond the solver tolerance.
TEST(LoadSweep, DeterministicAcrossJobsAndWarmStartAgreesWithColdStart) {
  const std::vector<Scenario> scenarios = {LoadScenario(ConfigPath("rugby_symmetric"))};
  LoadSweepOptions o;
  o.steps = 2;
  o.validate = false;
  o.methods = {gfo::Method::kPaper, gfo::Method::kExact};
  const LoadSweepResult serial = RunLoadSweep(scenarios, o);
  o.jobs = 2;
  const LoadSweepResult parallel = RunLoadSweep(scenarios, o);
  ASSERT_EQ(serial.rows.size(), 2u * 2u * 2u);
  ASSERT_EQ(parallel.rows.size(), serial.rows.size());
  for (size_t i = 0; i < serial.rows.size(); ++i) {
    const LoadSweepRow& a = serial.rows[i];
    const LoadSweepRow& b = parallel.rows[i];
    EXPECT_EQ(a.step, b.step);
    EXPECT_EQ(a.cost, b.cost);
    EXPECT_EQ(a.method, b.method);
    EXPECT_EQ(a.status, b.status);
    // Bit for bit: the same computation in another thread.
    EXPECT_EQ(a.objective, b.objective) << i;
    EXPECT_EQ(a.h_left, b.h_left) << i;
    EXPECT_EQ(a.h_right, b.h_right) << i;
    EXPECT_EQ(a.fdi, b.fdi) << i;
  }
  // Order: step, then cost (linf, l2), then method (paper, exact).
  EXPECT_EQ(serial.rows[0].step, 0);
  EXPECT_EQ(serial.rows[0].cost, gfo::Cost::kLinf);
  EXPECT_EQ(serial.rows[0].method, gfo::Method::kPaper);
  EXPECT_EQ(serial.rows[1].method, gfo::Method::kExact);
  EXPECT_EQ(serial.rows[2].cost, gfo::Cost::kL2);
  EXPECT_EQ(serial.rows[4].step, 1);
  // The step-1 exact rows were warm-started; the paper rows never are.
  EXPECT_TRUE(serial.rows[5].warm_started);
  EXPECT_FALSE(serial.rows[4].warm_started);
  EXPECT_FALSE(serial.rows[1].warm_started);

  o.jobs = 1;
  o.methods = {gfo::Method::kExact};
  o.warm_start_exact = false;
  const LoadSweepResult cold = RunLoadSweep(scenarios, o);
  ASSERT_EQ(cold.rows.size(), 4u);
  for (const LoadSweepRow& c : cold.rows) {
    EXPECT_FALSE(c.warm_started);
    for (const LoadSweepRow& w : serial.rows) {
      if (w.method != gfo::Method::kExact || w.step != c.step || w.cost != c.cost) continue;
      ASSERT_EQ(w.status, gfo::SolveStatus::kOptimal);
      ASSERT_EQ(c.status, gfo::SolveStatus::kOptimal);
      // Both are optima of the same convex program to a relative gap of 1e-9; see
      // kInvariantRelTol for the margin.
      EXPECT_NEAR(w.objective, c.objective, kInvariantRelTol * c.objective);
    }
  }
}

// A wall-time limit shorter than building one scene (URDF, mesh, IK: milliseconds) stops the
// sweep before its first row, with the documented exception.
TEST(LoadSweep, WallTimeLimitStopsBeforeTheNextRow) {
  const std::vector<Scenario> scenarios = {LoadScenario(ConfigPath("rugby_symmetric"))};
  LoadSweepOptions o;
  o.steps = 2;
  o.validate = false;
  o.max_wall_s = 1e-9;
  try {
    RunLoadSweep(scenarios, o);
    ADD_FAILURE() << "no LoadSweepTimeout";
  } catch (const LoadSweepTimeout& e) {
    EXPECT_NE(std::string(e.what()).find("max_wall_s"), std::string::npos) << e.what();
  }
}

TEST(LoadSweep, SceneErrorsNameTheScenario) {
  Scenario s = LoadScenario(ConfigPath("rugby_symmetric"));
  s.scene.hands[0].urdf_path = kSource + "/no/such/hand.urdf";
  LoadSweepOptions o;
  o.steps = 1;
  o.validate = false;
  try {
    RunLoadSweep({s}, o);
    ADD_FAILURE() << "no exception";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("hand.urdf"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bigrasp::plugin
