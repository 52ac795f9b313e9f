#pragma once
// Internal to bigrasp::plugin's formats: the YAML reader of scenario files, shared by the files
// that read its sections (scenario.cc, scenario_object.cc).

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "bigrasp/physics/grasp_scene.h"
#include "bigrasp/plugin/scenario.h"

namespace bigrasp::plugin::internal {

// Reads YAML nodes with messages that name the file, the line and the field.
class Reader {
 public:
  Reader(std::string file, std::string base_dir)
      : file_(std::move(file)), base_dir_(std::move(base_dir)) {}

  const std::string& file() const { return file_; }

  [[noreturn]] void Fail(const YAML::Node& at, const std::string& field,
                         const std::string& message) const {
    throw ScenarioError(file_, Line(at), field, message);
  }

  static int Line(const YAML::Node& node) {
    // Mark() throws on an invalid (missing) node; lines are 0-based in yaml-cpp.
    if (!node.IsDefined()) return 0;
    const YAML::Mark mark = node.Mark();
    return mark.line >= 0 ? mark.line + 1 : 0;
  }

  // A mapping whose keys are all in `allowed`, each at most once.
  void CheckMap(const YAML::Node& node, const std::string& field,
                std::initializer_list<const char*> allowed) const {
    if (!node.IsMap()) Fail(node, field, "expected a mapping");
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const std::string key = KeyOf(kv.first, field);
      bool known = false;
      for (const char* a : allowed) known = known || key == a;
      if (!known) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        Fail(kv.first, Join(field, key), "unknown key (allowed: " + list + ")");
      }
      if (!seen.insert(key).second) Fail(kv.first, Join(field, key), "duplicate key");
    }
  }

  // A mapping with arbitrary (unique) keys; returns them in file order.
  std::vector<std::pair<std::string, YAML::Node>> Entries(const YAML::Node& node,
                                                          const std::string& field) const {
    if (!node.IsMap()) Fail(node, field, "expected a mapping");
    std::vector<std::pair<std::string, YAML::Node>> out;
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const std::string key = KeyOf(kv.first, field);
      if (!seen.insert(key).second) Fail(kv.first, Join(field, key), "duplicate key");
      out.emplace_back(key, kv.second);
    }
    return out;
  }

  std::string KeyOf(const YAML::Node& key, const std::string& field) const {
    if (!key.IsScalar()) Fail(key, field, "keys must be plain strings");
    return key.Scalar();
  }

  static std::string Join(const std::string& field, const std::string& key) {
    return field.empty() ? key : field + "." + key;
  }
  static std::string Index(const std::string& field, size_t i) {
    return field + "[" + std::to_string(i) + "]";
  }

  YAML::Node Required(const YAML::Node& map, const std::string& field, const char* key) const {
    const YAML::Node value = map[key];
    if (!value.IsDefined()) Fail(map, Join(field, key), "required key is missing");
    return value;
  }

  double Number(const YAML::Node& node, const std::string& field) const {
    double value = 0.0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, value)) {
      Fail(node, field, "expected a number");
    }
    if (!std::isfinite(value)) Fail(node, field, "not finite (" + node.Scalar() + ")");
    return value;
  }
  double Positive(const YAML::Node& node, const std::string& field) const {
    const double value = Number(node, field);
    if (!(value > 0)) Fail(node, field, "must be > 0 (got " + node.Scalar() + ")");
    return value;
  }
  double NonNegative(const YAML::Node& node, const std::string& field) const {
    const double value = Number(node, field);
    if (!(value >= 0)) Fail(node, field, "must be >= 0 (got " + node.Scalar() + ")");
    return value;
  }
  // A number in (0, max_value] (or [0, max_value] when zero_ok): durations and steps whose
  // upper bound keeps a typo from starting a run that never ends.
  double Bounded(const YAML::Node& node, const std::string& field, bool zero_ok, double max_value,
                 const char* unit) const {
    const double value = zero_ok ? NonNegative(node, field) : Positive(node, field);
    if (value > max_value) {
      std::ostringstream out;
      out << "must be <= " << max_value << " " << unit << " (got " << node.Scalar() << ")";
      Fail(node, field, out.str());
    }
    return value;
  }
  int Integer(const YAML::Node& node, const std::string& field, int min_value,
              int max_value = std::numeric_limits<int>::max()) const {
    int value = 0;
    if (!node.IsScalar() || !YAML::convert<int>::decode(node, value)) {
      Fail(node, field, "expected an integer");
    }
    if (value < min_value) {
      Fail(node, field, "must be >= " + std::to_string(min_value) + " (got " + node.Scalar() + ")");
    }
    if (value > max_value) {
      Fail(node, field, "must be <= " + std::to_string(max_value) + " (got " + node.Scalar() + ")");
    }
    return value;
  }
  bool Bool(const YAML::Node& node, const std::string& field) const {
    bool value = false;
    if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
      Fail(node, field, "expected true or false");
    }
    return value;
  }
  std::string String(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) Fail(node, field, "expected a string");
    return node.Scalar();
  }
  std::string OneOf(const YAML::Node& node, const std::string& field,
                    std::initializer_list<const char*> choices) const {
    const std::string value = String(node, field);
    std::string list;
    for (const char* c : choices) {
      if (value == c) return value;
      list += (list.empty() ? "" : " | ") + std::string(c);
    }
    Fail(node, field, "expected one of " + list + " (got '" + value + "')");
  }
  Eigen::VectorXd Numbers(const YAML::Node& node, const std::string& field, int count) const {
    const std::string expected = "expected " + std::to_string(count) + " numbers";
    if (!node.IsSequence() || static_cast<int>(node.size()) != count) Fail(node, field, expected);
    Eigen::VectorXd out(count);
    for (int i = 0; i < count; ++i) out[i] = Number(node[i], Index(field, i));
    return out;
  }
  // A path relative to the scenario file's directory; it must exist.
  std::string ExistingPath(const YAML::Node& node, const std::string& field) const {
    const std::string raw = String(node, field);
    if (raw.empty()) Fail(node, field, "empty path");
    std::filesystem::path p(raw);
    if (p.is_relative()) p = std::filesystem::path(base_dir_) / p;
    p = p.lexically_normal();
    std::error_code ec;
    if (!std::filesystem::exists(p, ec)) Fail(node, field, "file not found: " + p.string());
    return p.string();
  }
  std::string Directory(const YAML::Node& node, const std::string& field) const {
    const std::string path = ExistingPath(node, field);
    std::error_code ec;
    if (!std::filesystem::is_directory(path, ec)) Fail(node, field, "not a directory: " + path);
    return path;
  }

 private:
  std::string file_;
  std::string base_dir_;
};

// A pose mapping (xyz, and one of quat_wxyz, rpy, rpy_deg) at `field`.
Eigen::Isometry3d ReadPose(const Reader& r, const YAML::Node& node, const std::string& field);

// The `object` mapping at `field`. A URDF it names is parsed here, so that its errors name the
// key and its <inertial> mass can stand in for mass_kg.
physics::ObjectSpec ReadObject(const Reader& r, const YAML::Node& node, const std::string& field);

}  // namespace bigrasp::plugin::internal
