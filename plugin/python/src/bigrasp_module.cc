// The compiled part of the Python package `bigrasp` (bigrasp._bigrasp). Every function takes
// and returns text (problem, answer, report JSON; scenario YAML or JSON; grasp sets, CSV rows),
// so that the Python side sees exactly what the command line reads and writes; bigrasp/__init__.py
// turns it into dicts. Bad input raises ValueError with the command line's one-line message;
// the GIL is released while a grasp is solved, built or held.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>
#include <vector>

#include "bigrasp/gfo/grasp_quality.h"
#include "bigrasp/gfo/grasp_solver.h"
#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/physics/validator.h"
#include "bigrasp/plugin/grasp_batch.h"
#include "bigrasp/plugin/grasp_set.h"
#include "bigrasp/plugin/grasp_set_generator.h"
#include "bigrasp/plugin/problem_json.h"
#include "bigrasp/plugin/quality_json.h"
#include "bigrasp/plugin/report_json.h"
#include "bigrasp/plugin/scenario.h"

namespace py = pybind11;

namespace bigrasp::python {
namespace {

// Where a scenario comes from: a file (text empty), or text (YAML or JSON) named `file` in
// messages whose relative paths resolve against `base_dir`.
struct ScenarioSource {
  std::string file;
  std::string text;
  std::string base_dir;
};

ScenarioSource SourceFrom(const py::tuple& t) {
  return {t[0].cast<std::string>(), t[1].cast<std::string>(), t[2].cast<std::string>()};
}

plugin::Scenario Load(const ScenarioSource& source) {
  if (source.text.empty()) return plugin::LoadScenario(source.file);
  return plugin::ParseScenario(source.text, source.file, source.base_dir);
}

// A scalar as the scenario reader would take it: quoted -> string; plain -> null, bool,
// integer or number when it reads as one, else string.
nlohmann::json ScalarToJson(const YAML::Node& node) {
  const std::string& s = node.Scalar();
  if (node.Tag() == "!") return s;
  if (s == "~" || s == "null" || s == "Null" || s == "NULL") return nullptr;
  bool b = false;
  if (YAML::convert<bool>::decode(node, b)) return b;
  long long i = 0;
  if (YAML::convert<long long>::decode(node, i)) return i;
  double d = 0.0;
  if (YAML::convert<double>::decode(node, d)) return d;
  return s;
}

nlohmann::json NodeToJson(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map: {
      nlohmann::json j = nlohmann::json::object();
      for (const auto& kv : node) j[kv.first.Scalar()] = NodeToJson(kv.second);
      return j;
    }
    case YAML::NodeType::Sequence: {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& v : node) j.push_back(NodeToJson(v));
      return j;
    }
    case YAML::NodeType::Scalar:
      return ScalarToJson(node);
    default:
      return nullptr;
  }
}

// load_scenario: checks the file as every command does, then returns its YAML as JSON text
// (keys in file order are not kept: JSON objects are unordered).
std::string LoadScenarioJson(const std::string& path) {
  try {
    plugin::LoadScenario(path);
    return NodeToJson(YAML::LoadFile(path)).dump();
  } catch (const std::exception& e) {
    throw py::value_error(e.what());
  }
}

gfo::SolveOptions SolveOptionsFrom(const std::string& cost, const std::string& method) {
  gfo::SolveOptions options;
  if (!gfo::ParseCost(cost, &options.cost))
    throw py::value_error("--cost: expected linf or l2, got '" + cost + "'");
  if (!gfo::ParseMethod(method, &options.method))
    throw py::value_error("--method: expected exact or paper, got '" + method + "'");
  return options;
}

// `bigrasp solve PROBLEM` (one repeat): the answer JSON. `problem` is a path (is_path) or
// problem JSON text named `file_name` in messages.
std::string Solve(const std::string& problem_source, bool is_path, const std::string& file_name,
                  const std::string& cost, const std::string& method, bool quality,
                  int quality_edges) {
  const gfo::SolveOptions options = SolveOptionsFrom(cost, method);
  if (quality_edges < 3)
    throw py::value_error("--quality-edges: must be >= 3, got " + std::to_string(quality_edges));
  py::gil_scoped_release release;
  gfo::GraspProblem problem;
  try {
    problem = is_path ? plugin::ReadProblemJsonFile(problem_source)
                      : plugin::ParseProblemJson(problem_source, file_name);
  } catch (const std::exception& e) {
    throw py::value_error(e.what());
  }
  const std::string& name = is_path ? problem_source : file_name;
  try {
    const gfo::GraspSolution solution = gfo::Solve(problem, options);
    // The timing of `bigrasp solve --repeat 1`: one force solve without the capacity program.
    gfo::SolveOptions timed = options;
    timed.compute_capacity = false;
    const auto start = std::chrono::steady_clock::now();
    gfo::Solve(problem, timed);
    plugin::AnswerTiming timing;
    timing.repeats = 1;
    timing.median_us = timing.min_us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
    gfo::GraspQuality metrics;
    if (quality) {
      metrics =
          gfo::ComputeGraspQuality(problem, plugin::QualityOptionsFor(problem, quality_edges));
    }
    return plugin::WriteAnswerJson(problem, solution, &timing, quality ? &metrics : nullptr);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(name + ": " + e.what());
  }
}

// `bigrasp export-problem SCENARIO`: the problem JSON.
std::string ExportProblem(const py::tuple& source_tuple) {
  const ScenarioSource source = SourceFrom(source_tuple);
  py::gil_scoped_release release;
  plugin::Scenario scenario;
  try {
    scenario = Load(source);
  } catch (const std::exception& e) {
    throw py::value_error(e.what());
  }
  try {
    // As `bigrasp export-problem`: no Bullet body, so no convex decomposition.
    physics::GraspSceneOptions scene_options;
    scene_options.build_object_body = false;
    const std::unique_ptr<physics::GraspScene> scene =
        physics::BuildGraspScene(scenario.scene, scene_options);
    physics::GraspProblemOptions options;
    options.soft_gamma_m = scenario.solve.soft_gamma_m;
    physics::PlanningOptions planning;
    scenario.solve.planning.ApplyTo(&planning);
    gfo::GraspProblem problem = physics::ToGraspProblem(*scene, options);
    planning.ApplyTo(&problem);
    return plugin::WriteProblemJson(problem);
  } catch (const std::exception& e) {
    throw py::value_error(source.file + ": " + e.what());
  }
}

// `bigrasp validate SCENARIO`: (report JSON, scenario name).
std::tuple<std::string, std::string> Validate(const py::tuple& source_tuple) {
  const ScenarioSource source = SourceFrom(source_tuple);
  py::gil_scoped_release release;
  // As `bigrasp validate`: what rejects the input before the run (the scenario, its options,
  // its scene) is reported as is, a failure of the run after the scenario's file.
  plugin::Scenario scenario;
  physics::ValidatorOptions options;
  std::unique_ptr<physics::GraspScene> scene;
  try {
    scenario = Load(source);
    plugin::ApplyTo(scenario, &options);
    std::string why;
    if (!options.IsValid(&why)) throw std::invalid_argument(source.file + ": validate." + why);
    scene = physics::BuildGraspScene(scenario.scene);
  } catch (const std::exception& e) {
    throw py::value_error(e.what());
  }
  try {
    physics::GraspProblemOptions problem_options;
    problem_options.soft_gamma_m = scenario.solve.soft_gamma_m;
    const physics::HoldScene hold = physics::MakeHoldScene(*scene, problem_options);
    const physics::ValidationReport report = physics::Validate(hold, options);
    return {plugin::WriteReportJson(hold, report), scenario.name};
  } catch (const std::exception& e) {
    throw py::value_error(source.file + ": " + e.what());
  }
}

// The grasp set's ids, after checking every line against the template (bad input raises).
std::vector<std::string> CheckGraspSet(const py::tuple& source_tuple, const std::string& text,
                                       const std::string& file) {
  const ScenarioSource source = SourceFrom(source_tuple);
  py::gil_scoped_release release;
  try {
    const plugin::Scenario scenario_template = Load(source);
    plugin::GraspBatchValidatorOptions(scenario_template, {});
    std::vector<std::string> ids;
    for (const plugin::GraspVariant& g : plugin::ParseGraspSet(text, file, scenario_template))
      ids.push_back(g.id);
    return ids;
  } catch (const std::exception& e) {
    throw py::value_error(e.what());
  }
}

// `bigrasp batch` on a chunk of a grasp set (its lines from first_line on): the CSV rows,
// without the header.
std::string RunBatch(const py::tuple& source_tuple, const std::string& text,
                     const std::string& file, int first_line, bool robustness, int jobs,
                     bool quality) {
  const ScenarioSource source = SourceFrom(source_tuple);
  py::gil_scoped_release release;
  try {
    const plugin::Scenario scenario_template = Load(source);
    const std::vector<plugin::GraspVariant> grasps =
        plugin::ParseGraspSet(text, file, scenario_template, first_line);
    plugin::GraspBatchOptions options;
    options.robustness = robustness;
    options.jobs = jobs;
    options.quality = quality;
    std::string rows;
    for (const plugin::GraspBatchRow& row :
         plugin::RunGraspBatch(scenario_template, grasps, options))
      rows += plugin::WriteGraspBatchCsvRow(row);
    return rows;
  } catch (const std::exception& e) {
    throw py::value_error(e.what());
  }
}

std::string GenerateGraspSet(const py::tuple& source_tuple, int count, std::uint64_t seed,
                             double angle_spread_deg, double point_spread_m,
                             double joint_spread_rad, double mass_spread) {
  const ScenarioSource source = SourceFrom(source_tuple);
  plugin::GraspSetGeneratorOptions options;
  options.count = count;
  options.seed = seed;
  options.angle_spread_deg = angle_spread_deg;
  options.point_spread_m = point_spread_m;
  options.joint_spread_rad = joint_spread_rad;
  options.mass_spread = mass_spread;
  try {
    return plugin::GenerateGraspSet(Load(source), options);
  } catch (const std::exception& e) {
    throw py::value_error(e.what());
  }
}

}  // namespace
}  // namespace bigrasp::python

PYBIND11_MODULE(_bigrasp, m) {
  using namespace bigrasp::python;
  m.doc() = "bigrasp's compiled core; use the package bigrasp.";
  m.def("load_scenario_json", &LoadScenarioJson, py::arg("path"));
  m.def("solve", &Solve, py::arg("problem"), py::arg("is_path"), py::arg("file_name"),
        py::arg("cost"), py::arg("method"), py::arg("quality"), py::arg("quality_edges"));
  m.def("export_problem", &ExportProblem, py::arg("source"));
  m.def("validate", &Validate, py::arg("source"));
  m.def("check_grasp_set", &CheckGraspSet, py::arg("source"), py::arg("text"), py::arg("file"));
  m.def("run_batch", &RunBatch, py::arg("source"), py::arg("text"), py::arg("file"),
        py::arg("first_line"), py::arg("robustness"), py::arg("jobs"), py::arg("quality") = true);
  m.def("generate_grasp_set", &GenerateGraspSet, py::arg("source"), py::arg("count"),
        py::arg("seed"), py::arg("angle_spread_deg"), py::arg("point_spread_m"),
        py::arg("joint_spread_rad"), py::arg("mass_spread"));
  m.def("batch_csv_columns", [] { return bigrasp::plugin::GraspBatchCsvColumns(); });
}
