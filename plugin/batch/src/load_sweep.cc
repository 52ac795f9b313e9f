#include "bigrasp/plugin/load_sweep.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "bigrasp/gfo/exact_solver.h"
#include "bigrasp/gfo/grasp_quality.h"
#include "bigrasp/gfo/internal/fail.h"
#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/plugin/internal/csv_text.h"
#include "bigrasp/plugin/internal/hold_scene_pool.h"
#include "bigrasp/plugin/internal/parallel_for.h"
#include "bigrasp/plugin/quality_json.h"

namespace bigrasp::plugin {

using bigrasp::internal::Fail;
using internal::CsvField;
using internal::CsvNumber;

bool LoadSweepOptions::IsValid(std::string* why) const {
  if (steps < 1 || steps > kMaxSteps)
    return Fail(why, "steps: must be in [1, " + std::to_string(kMaxSteps) + "]");
  if (!std::isfinite(increment_kg) || increment_kg < 0)
    return Fail(why, "increment_kg: must be finite and >= 0");
  if (costs.empty()) return Fail(why, "costs: empty");
  if (methods.empty()) return Fail(why, "methods: empty");
  for (size_t i = 0; i < costs.size(); ++i) {
    if (std::count(costs.begin(), costs.end(), costs[i]) > 1)
      return Fail(why, std::string("costs: ") + gfo::ToString(costs[i]) + " given twice");
  }
  for (size_t i = 0; i < methods.size(); ++i) {
    if (std::count(methods.begin(), methods.end(), methods[i]) > 1)
      return Fail(why, std::string("methods: ") + gfo::ToString(methods[i]) + " given twice");
  }
  // The validator's own bound on a phase, checked here so that the message names hold_s.
  constexpr double kMaxHold = physics::ValidatorOptions::kMaxPhaseSeconds;
  if (hold_s && !(std::isfinite(*hold_s) && *hold_s > 0 && *hold_s <= kMaxHold)) {
    std::ostringstream out;
    out << "hold_s: must be in (0, " << kMaxHold << "] s";
    return Fail(why, out.str());
  }
  if (timing_repeats < 1 || timing_repeats > kMaxTimingRepeats)
    return Fail(why, "timing_repeats: must be in [1, " + std::to_string(kMaxTimingRepeats) + "]");
  if (jobs < 1 || jobs > kMaxJobs)
    return Fail(why, "jobs: must be in [1, " + std::to_string(kMaxJobs) + "]");
  if (!(std::isfinite(max_wall_s) && max_wall_s > 0))
    return Fail(why, "max_wall_s: must be finite and > 0");
  std::string solve_why;
  if (!solve.IsValid(&solve_why)) return Fail(why, "solve." + solve_why);
  if (quality_edges < 3) return Fail(why, "quality_edges: must be >= 3");
  return true;
}

namespace {

double HandForce(const gfo::GraspSolution& s, const std::string& hand) {
  const auto it = s.hand_force.find(hand);
  return it == s.hand_force.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// One unit of work: one scenario and one method, every cost and step, with its own scene
/// (a Bullet body can be in one world at a time, so threads cannot share a scene).
struct SweepUnit {
  int scenario_index = 0;
  int method_index = 0;
};

/// A unit's rows after their solves, and what their holds need.
struct SolvedUnit {
  // The scene the unit was solved in: the first copy of its scenario's holds.
  std::unique_ptr<physics::GraspScene> scene;
  std::unique_ptr<physics::HoldScene> hold_scene;
  std::vector<LoadSweepRow> rows;
  std::vector<physics::HoldLoad> loads;       // of rows[i]
  std::vector<gfo::GraspSolution> solutions;  // of rows[i]
  physics::ValidatorOptions validator;
};

physics::GraspProblemOptions ProblemOptionsOf(const Scenario& scenario) {
  physics::GraspProblemOptions problem_options;
  problem_options.soft_gamma_m = scenario.solve.soft_gamma_m;
  return problem_options;
}

// The solves of one unit (the exact rows warm-start from the previous step, so a unit's solves
// run in order); the holds run afterwards, each on its own (HoldRow).
SolvedUnit SolveUnit(const Scenario& scenario, gfo::Method method, const LoadSweepOptions& options,
                     std::chrono::steady_clock::time_point deadline,
                     const std::function<void(const LoadSweepRow&)>& on_row) {
  SolvedUnit unit;
  unit.scene = physics::BuildGraspScene(scenario.scene);
  unit.hold_scene = std::make_unique<physics::HoldScene>(
      physics::MakeHoldScene(*unit.scene, ProblemOptionsOf(scenario)));
  const physics::HoldScene& hold = *unit.hold_scene;

  physics::ValidatorOptions& validator = unit.validator;
  ApplyTo(scenario, &validator);
  if (options.hold_s) validator.hold_s = *options.hold_s;
  options.planning.ApplyTo(&validator.planning);
  validator.progress_period_s = 0.0;

  const double base_mass_kg = scenario.scene.object.mass_kg;
  // The capacity does not depend on the cost or method: one cone program per step.
  std::vector<double> capacity(options.steps, std::numeric_limits<double>::quiet_NaN());
  // The quality metrics depend on the contacts, not on the load: computed once.
  std::optional<gfo::GraspQuality> quality;
  for (gfo::Cost cost : options.costs) {
    gfo::GraspSolution previous;
    bool have_previous = false;
    for (int k = 0; k < options.steps; ++k) {
      if (std::chrono::steady_clock::now() > deadline) {
        std::ostringstream out;
        out << "load sweep: max_wall_s = " << options.max_wall_s << " s ran out before "
            << scenario.name << " step " << k;
        throw LoadSweepTimeout(out.str());
      }
      physics::HoldLoad load;
      load.mass_kg = base_mass_kg + k * options.increment_kg;
      load.name = "step " + std::to_string(k);
      load.object_gravity_W = hold.gravity_W;
      // The paper method is held as published (its finding is that it drops); the exact rows
      // are planned as the validator plans them.
      const physics::PlanningOptions planning =
          method == gfo::Method::kPaper ? physics::PlanningOptions::None() : validator.planning;
      const gfo::GraspProblem problem = physics::ProblemForLoad(hold, load, planning);

      gfo::SolveOptions solve = options.solve;
      solve.method = method;
      solve.cost = cost;
      solve.compute_capacity = false;
      const bool warm = method == gfo::Method::kExact && options.warm_start_exact &&
                        have_previous && previous.status == gfo::SolveStatus::kOptimal &&
                        previous.contacts.size() == problem.contacts.size();
      solve.warm_start = warm ? &previous : nullptr;

      gfo::GraspSolution solution;
      std::vector<double> times_us;
      for (int r = 0; r < options.timing_repeats; ++r) {
        const auto start = std::chrono::steady_clock::now();
        gfo::GraspSolution s = gfo::Solve(problem, solve);
        const auto stop = std::chrono::steady_clock::now();
        times_us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
        if (r == 0) solution = std::move(s);
      }
      if (std::isnan(capacity[k])) {
        gfo::SolveOptions capacity_options = options.solve;
        capacity_options.warm_start = nullptr;
        const gfo::CapacityResult c = gfo::ComputeCapacity(problem, capacity_options);
        if (c.status == gfo::SolveStatus::kOptimal) capacity[k] = c.capacity;
      }

      if (options.quality && !quality) {
        quality =
            gfo::ComputeGraspQuality(problem, QualityOptionsFor(problem, options.quality_edges));
      }
      LoadSweepRow row;
      if (quality) {
        row.quality_force_closure = quality->force_closure;
        row.epsilon_l1 = quality->epsilon_l1;
        row.epsilon_linf = quality->epsilon_linf;
        row.volume_l1 = quality->volume_l1;
        row.epsilon_torque_limited = quality->epsilon_torque_limited;
      }
      row.scenario = scenario.name;
      row.file = scenario.file;
      row.step = k;
      row.mass_kg = load.mass_kg;
      row.cost = cost;
      row.method = method;
      row.status = solution.status;
      row.reason = solution.reason;
      row.objective = solution.objective;
      row.phi0 = solution.phi0;
      row.phi1 = solution.phi1;
      row.h_left = HandForce(solution, "left");
      row.h_right = HandForce(solution, "right");
      row.fdi = solution.fdi;
      row.capacity = capacity[k];
      row.wrench_residual = solution.wrench_residual;
      row.cone_violations = solution.cone_violations;
      row.pulling_contacts = solution.pulling_contacts;
      row.max_cone_violation = solution.max_cone_violation;
      row.null_space_torque = solution.null_space_torque;
      row.iterations = solution.paper ? solution.paper->evaluations : solution.iterations;
      row.warm_started = warm;
      row.friction_margin = planning.friction_margin;
      row.min_normal_force_n = planning.min_normal_force_N;
      row.achieved_friction_margin = solution.achieved_friction_margin;
      row.solve_us = Median(times_us);

      if (!options.validate) on_row(row);
      unit.rows.push_back(std::move(row));
      unit.loads.push_back(load);
      unit.solutions.push_back(solution);
      previous = std::move(solution);
      have_previous = true;
    }
  }
  return unit;
}

// The hold of one solved row, in `hold` (the unit's scene or a copy of it).
void HoldRow(const physics::HoldScene& hold, const gfo::GraspSolution& solution,
             const physics::HoldLoad& load, const physics::ValidatorOptions& validator,
             LoadSweepRow* row) {
  physics::HoldReport h = physics::RunHold(hold, solution, load, validator);
  // As physics::Validate judges a case: an answer that is not optimal fails the hold.
  physics::FailUnlessOptimal(solution, &h);
  row->validated = true;
  row->verdict = h.verdict;
  row->reasons = h.reasons;
  row->translation_mm = h.translation_mm.max;
  row->rotation_deg = h.rotation_deg.max;
  row->friction_violations = h.friction.violation_steps;
  row->friction_boundary_steps = h.friction.boundary_steps;
  row->contacts_lost = h.contacts_lost;
  row->saturation_steps = h.saturation_steps;
  row->max_slip_mm = h.max_slip_mm;
  row->force_error_max_rel = h.force_error.max_rel;
  row->hold_wall_s = h.wall_time_s;
  row->kp = h.gains.kp;
}

}  // namespace

LoadSweepResult RunLoadSweep(const std::vector<Scenario>& scenarios,
                             const LoadSweepOptions& options, const LoadSweepProgress& progress) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("load sweep options: " + why);
  const auto wall_start = std::chrono::steady_clock::now();
  const auto deadline =
      wall_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                       std::chrono::duration<double>(options.max_wall_s));

  std::vector<SweepUnit> units;
  for (int s = 0; s < static_cast<int>(scenarios.size()); ++s) {
    for (int m = 0; m < static_cast<int>(options.methods.size()); ++m) units.push_back({s, m});
  }
  // At most 2 methods x 2 costs x kMaxSteps rows per scenario: an int holds the total for
  // any scenario count a command line can carry.
  const int total =
      static_cast<int>(units.size() * options.costs.size() * static_cast<size_t>(options.steps));
  std::vector<SolvedUnit> solved(units.size());

  std::mutex progress_mutex;
  int done = 0;
  auto on_row = [&](const LoadSweepRow& row) {
    if (!progress) return;
    std::lock_guard<std::mutex> lock(progress_mutex);
    progress(row, ++done, total);
  };
  internal::ParallelFor(static_cast<int>(units.size()), options.jobs, [&](int u) {
    solved[u] = SolveUnit(scenarios[units[u].scenario_index],
                          options.methods[units[u].method_index], options, deadline, on_row);
  });
  // A scenario's first unit lends its scene to the holds as their first copy; the other units'
  // scenes (and all of them without holds) are done with.
  std::vector<int> first_unit(scenarios.size(), -1);
  for (int u = static_cast<int>(units.size()) - 1; u >= 0; --u)
    first_unit[units[u].scenario_index] = u;
  for (int u = 0; u < static_cast<int>(units.size()); ++u) {
    if (options.validate && first_unit[units[u].scenario_index] == u) continue;
    solved[u].hold_scene.reset();
    solved[u].scene.reset();
  }
  if (options.validate) {
    // Every hold is one job, in a copy of its scenario's scene that no other thread uses
    // meanwhile (at most one copy per thread and scenario; a scenario's copies are freed after
    // its last hold), so the threads stay busy to the end.
    std::vector<std::pair<int, int>> holds;  // (unit, row), scenario-major
    std::vector<int> holds_left(scenarios.size(), 0);
    for (int u = 0; u < static_cast<int>(units.size()); ++u) {
      for (int r = 0; r < static_cast<int>(solved[u].rows.size()); ++r) holds.emplace_back(u, r);
      holds_left[units[u].scenario_index] += static_cast<int>(solved[u].rows.size());
    }
    std::vector<std::unique_ptr<internal::HoldScenePool>> pools(scenarios.size());
    for (size_t sc = 0; sc < scenarios.size(); ++sc) {
      const physics::HoldScene* first =
          first_unit[sc] >= 0 ? solved[first_unit[sc]].hold_scene.get() : nullptr;
      pools[sc] = std::make_unique<internal::HoldScenePool>(scenarios[sc].scene,
                                                            ProblemOptionsOf(scenarios[sc]), first);
    }
    std::mutex pools_mutex;
    internal::ParallelFor(static_cast<int>(holds.size()), options.jobs, [&](int j) {
      const auto [u, r] = holds[j];
      const int sc = units[u].scenario_index;
      if (std::chrono::steady_clock::now() > deadline) {
        std::ostringstream out;
        out << "load sweep: max_wall_s = " << options.max_wall_s << " s ran out before "
            << scenarios[sc].name << " step " << solved[u].rows[r].step << " was held";
        throw LoadSweepTimeout(out.str());
      }
      internal::HoldScenePool* pool = nullptr;
      {
        std::lock_guard<std::mutex> lock(pools_mutex);
        pool = pools[sc].get();
      }
      {
        const std::unique_ptr<internal::HoldScenePool::Lease> lease = pool->Acquire();
        SolvedUnit& unit = solved[u];
        HoldRow(lease->scene(), unit.solutions[r], unit.loads[r], unit.validator, &unit.rows[r]);
      }
      on_row(solved[u].rows[r]);
      std::lock_guard<std::mutex> lock(pools_mutex);
      if (--holds_left[sc] > 0) return;
      pools[sc].reset();
      solved[first_unit[sc]].hold_scene.reset();
      solved[first_unit[sc]].scene.reset();
    });
  }

  // Order: scenario, step, cost, method (units are scenario-major, method-minor).
  LoadSweepResult result;
  result.options = options;
  result.options.solve.warm_start = nullptr;
  auto cost_index = [&](gfo::Cost c) {
    return std::find(options.costs.begin(), options.costs.end(), c) - options.costs.begin();
  };
  for (int s = 0; s < static_cast<int>(scenarios.size()); ++s) {
    std::vector<LoadSweepRow> rows;
    for (size_t u = 0; u < units.size(); ++u) {
      if (units[u].scenario_index != s) continue;
      for (LoadSweepRow& r : solved[u].rows) rows.push_back(std::move(r));
    }
    const auto method_index = [&](gfo::Method m) {
      return std::find(options.methods.begin(), options.methods.end(), m) - options.methods.begin();
    };
    std::stable_sort(rows.begin(), rows.end(), [&](const LoadSweepRow& a, const LoadSweepRow& b) {
      if (a.step != b.step) return a.step < b.step;
      if (a.cost != b.cost) return cost_index(a.cost) < cost_index(b.cost);
      return method_index(a.method) < method_index(b.method);
    });
    for (LoadSweepRow& r : rows) result.rows.push_back(std::move(r));
  }
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

const std::vector<std::string>& LoadSweepCsvColumns() {
  static const std::vector<std::string> columns = {"scenario",
                                                   "step",
                                                   "mass_kg",
                                                   "cost",
                                                   "method",
                                                   "status",
                                                   "reason",
                                                   "objective",
                                                   "phi0",
                                                   "phi1",
                                                   "h_left",
                                                   "h_right",
                                                   "fdi",
                                                   "capacity",
                                                   "wrench_residual",
                                                   "cone_violations",
                                                   "pulling_contacts",
                                                   "max_cone_violation",
                                                   "null_space_torque",
                                                   "iterations",
                                                   "warm_started",
                                                   "solve_us",
                                                   "verdict",
                                                   "translation_mm",
                                                   "rotation_deg",
                                                   "friction_violations",
                                                   "friction_boundary_steps",
                                                   "contacts_lost",
                                                   "saturation_steps",
                                                   "max_slip_mm",
                                                   "force_error_max_rel",
                                                   "friction_margin",
                                                   "min_normal_force_n",
                                                   "achieved_friction_margin",
                                                   "kp",
                                                   "quality_force_closure",
                                                   "epsilon_l1",
                                                   "epsilon_linf",
                                                   "volume_l1",
                                                   "epsilon_torque_limited"};
  return columns;
}

namespace {

nlohmann::json JsonNumber(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace

std::string WriteLoadSweepCsv(const std::vector<LoadSweepRow>& rows) {
  std::ostringstream out;
  const std::vector<std::string>& columns = LoadSweepCsvColumns();
  for (size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
  out << "\n";
  for (const LoadSweepRow& r : rows) {
    const std::vector<std::string> fields = {
        CsvField(r.scenario),
        std::to_string(r.step),
        CsvNumber(r.mass_kg),
        gfo::ToString(r.cost),
        gfo::ToString(r.method),
        gfo::ToString(r.status),
        gfo::ToString(r.reason),
        CsvNumber(r.objective),
        CsvNumber(r.phi0),
        CsvNumber(r.phi1),
        CsvNumber(r.h_left),
        CsvNumber(r.h_right),
        CsvNumber(r.fdi),
        CsvNumber(r.capacity),
        CsvNumber(r.wrench_residual),
        std::to_string(r.cone_violations),
        std::to_string(r.pulling_contacts),
        CsvNumber(r.max_cone_violation),
        CsvNumber(r.null_space_torque),
        std::to_string(r.iterations),
        r.warm_started ? "1" : "0",
        CsvNumber(r.solve_us),
        r.validated ? physics::ToString(r.verdict) : "skipped",
        r.validated ? CsvNumber(r.translation_mm) : "",
        r.validated ? CsvNumber(r.rotation_deg) : "",
        r.validated ? std::to_string(r.friction_violations) : "",
        r.validated ? std::to_string(r.friction_boundary_steps) : "",
        r.validated ? std::to_string(r.contacts_lost) : "",
        r.validated ? std::to_string(r.saturation_steps) : "",
        r.validated ? CsvNumber(r.max_slip_mm) : "",
        r.validated ? CsvNumber(r.force_error_max_rel) : "",
        CsvNumber(r.friction_margin),
        CsvNumber(r.min_normal_force_n),
        CsvNumber(r.achieved_friction_margin),
        r.validated ? CsvNumber(r.kp) : "",
        std::isnan(r.epsilon_l1) ? "" : (r.quality_force_closure ? "1" : "0"),
        CsvNumber(r.epsilon_l1),
        CsvNumber(r.epsilon_linf),
        CsvNumber(r.volume_l1),
        CsvNumber(r.epsilon_torque_limited)};
    for (size_t i = 0; i < fields.size(); ++i) out << (i ? "," : "") << fields[i];
    out << "\n";
  }
  return out.str();
}

namespace {

struct Stats {
  std::vector<double> values;
  void Add(double v) {
    if (std::isfinite(v)) values.push_back(v);
  }
  nlohmann::json Json() const {
    if (values.empty()) return nullptr;
    double sum = 0.0;
    for (double v : values) sum += v;
    return {{"min", *std::min_element(values.begin(), values.end())},
            {"mean", sum / values.size()},
            {"max", *std::max_element(values.begin(), values.end())}};
  }
};

}  // namespace

std::string WriteLoadSweepSummaryJson(const LoadSweepResult& result) {
  const LoadSweepOptions& o = result.options;
  nlohmann::json j;
  nlohmann::json costs = nlohmann::json::array();
  for (gfo::Cost c : o.costs) costs.push_back(gfo::ToString(c));
  nlohmann::json methods = nlohmann::json::array();
  for (gfo::Method m : o.methods) methods.push_back(gfo::ToString(m));
  j["options"] = {{"steps", o.steps},
                  {"increment_kg", o.increment_kg},
                  {"costs", costs},
                  {"methods", methods},
                  {"warm_start_exact", o.warm_start_exact},
                  {"validate", o.validate},
                  {"hold_s", o.hold_s ? nlohmann::json(*o.hold_s) : nlohmann::json(nullptr)},
                  {"timing_repeats", o.timing_repeats},
                  {"jobs", o.jobs}};
  j["rows"] = result.rows.size();
  j["wall_time_s"] = result.wall_time_s;

  // Groups in first-appearance order: scenario, then cost and method.
  std::vector<std::string> keys;
  std::map<std::string, std::vector<const LoadSweepRow*>> groups;
  for (const LoadSweepRow& r : result.rows) {
    const std::string key =
        r.scenario + "\n" + gfo::ToString(r.cost) + "\n" + gfo::ToString(r.method);
    if (groups.find(key) == groups.end()) keys.push_back(key);
    groups[key].push_back(&r);
  }
  nlohmann::json out_groups = nlohmann::json::array();
  for (const std::string& key : keys) {
    const std::vector<const LoadSweepRow*>& rows = groups[key];
    const LoadSweepRow& first = *rows.front();
    std::map<std::string, int> statuses;
    Stats fdi, h_left, h_right, objective, translation;
    std::vector<double> solve_us;
    int validated = 0, passed = 0, friction_violations = 0, cone_violations = 0, pulling = 0;
    double max_null_space = 0.0, max_cone_violation = 0.0;
    for (const LoadSweepRow* r : rows) {
      ++statuses[gfo::ToString(r->status)];
      fdi.Add(r->fdi);
      h_left.Add(r->h_left);
      h_right.Add(r->h_right);
      objective.Add(r->objective);
      if (std::isfinite(r->solve_us)) solve_us.push_back(r->solve_us);
      cone_violations += r->cone_violations;
      pulling += r->pulling_contacts;
      max_null_space = std::max(max_null_space, r->null_space_torque);
      max_cone_violation = std::max(max_cone_violation, r->max_cone_violation);
      if (r->validated) {
        ++validated;
        if (r->verdict == physics::Verdict::kPass) ++passed;
        translation.Add(r->translation_mm);
        friction_violations += r->friction_violations;
      }
    }
    nlohmann::json g;
    g["scenario"] = first.scenario;
    g["file"] = first.file;
    g["cost"] = gfo::ToString(first.cost);
    g["method"] = gfo::ToString(first.method);
    g["rows"] = rows.size();
    g["status"] = statuses;
    g["fdi"] = fdi.Json();
    g["h_left"] = h_left.Json();
    g["h_right"] = h_right.Json();
    g["objective"] = objective.Json();
    g["solve_us"] = {{"median", JsonNumber(Median(solve_us))},
                     {"max", solve_us.empty() ? nlohmann::json(nullptr)
                                              : nlohmann::json(*std::max_element(solve_us.begin(),
                                                                                 solve_us.end()))}};
    g["cone_violations"] = cone_violations;
    g["pulling_contacts"] = pulling;
    g["max_cone_violation"] = max_cone_violation;
    g["max_null_space_torque"] = max_null_space;
    if (validated > 0) {
      g["validation"] = {{"validated", validated},
                         {"passed", passed},
                         {"translation_mm", translation.Json()},
                         {"friction_violations", friction_violations}};
    } else {
      g["validation"] = nullptr;
    }
    out_groups.push_back(std::move(g));
  }
  j["groups"] = std::move(out_groups);
  return j.dump(2) + "\n";
}

}  // namespace bigrasp::plugin
