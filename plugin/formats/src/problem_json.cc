#include "bigrasp/plugin/problem_json.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "bigrasp/plugin/internal/json_error.h"
#include "bigrasp/plugin/quality_json.h"
#include "json_number.h"
#include "one_line.h"

namespace bigrasp::plugin {
namespace {

// ordered_json throughout, so that the opaque "scene" keeps its key order.
using json = nlohmann::ordered_json;
using nlohmann::ordered_json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using internal::OneLine;

std::string Join(const std::string& file, const std::string& field, const std::string& problem) {
  return OneLine(field.empty() ? file + ": " + problem : file + ": " + field + ": " + problem);
}

const char* TypeName(const json& j) {
  switch (j.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return "boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      return "number";
    case json::value_t::string:
      return "string";
    case json::value_t::array:
      return "array";
    case json::value_t::object:
      return "object";
    default:
      return "unsupported value";
  }
}

std::string Index(const std::string& path, size_t k) {
  return path + "[" + std::to_string(k) + "]";
}
std::string Member(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

// Reads typed values out of a parsed document, naming the file and field on error.
class FieldReader {
 public:
  explicit FieldReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& problem) const {
    throw JsonInputError(file_, field, problem);
  }

  json Parse(const std::string& text) const {
    try {
      return json::parse(text);
    } catch (const json::exception& e) {
      // parse_error, or out_of_range for a number beyond double (1e999).
      const internal::JsonErrorSite site = internal::LocateJsonError(text, e.what());
      Fail(site.field, "not valid JSON at line " + std::to_string(site.line) + ", column " +
                           std::to_string(site.column) + " (" + site.reason + ")");
    }
  }

  void ExpectObject(const json& j, const std::string& path,
                    std::initializer_list<const char*> allowed) const {
    if (!j.is_object())
      Fail(path.empty() ? "(document)" : path,
           std::string("expected an object, got ") + TypeName(j));
    for (const auto& item : j.items()) {
      bool known = false;
      for (const char* a : allowed) known = known || item.key() == a;
      if (!known) Fail(Member(path, item.key()), "unknown field");
    }
  }

  const json& Required(const json& object, const std::string& path, const char* key) const {
    const auto it = object.find(key);
    if (it == object.end()) Fail(Member(path, key), "missing field");
    return *it;
  }

  double Number(const json& j, const std::string& path) const {
    if (!j.is_number()) Fail(path, std::string("expected a number, got ") + TypeName(j));
    const double v = j.get<double>();
    if (!std::isfinite(v)) Fail(path, "not finite");
    return v;
  }

  // For answers: null stands for NaN / infinity.
  double NumberOrNull(const json& j, const std::string& path) const {
    if (j.is_null()) return kNaN;
    if (!j.is_number()) Fail(path, std::string("expected a number or null, got ") + TypeName(j));
    return j.get<double>();
  }

  std::string String(const json& j, const std::string& path) const {
    if (!j.is_string()) Fail(path, std::string("expected a string, got ") + TypeName(j));
    return j.get<std::string>();
  }

  const json& Array(const json& j, const std::string& path) const {
    if (!j.is_array()) Fail(path, std::string("expected an array, got ") + TypeName(j));
    return j;
  }

  Eigen::VectorXd Vector(const json& j, const std::string& path, int expected_size) const {
    Array(j, path);
    if (expected_size >= 0 && static_cast<int>(j.size()) != expected_size)
      Fail(path, "expected " + std::to_string(expected_size) + " entries, got " +
                     std::to_string(j.size()));
    Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
    for (size_t k = 0; k < j.size(); ++k)
      v(static_cast<Eigen::Index>(k)) = Number(j[k], Index(path, k));
    return v;
  }

  Eigen::Vector3d Vector3(const json& j, const std::string& path) const {
    return Vector(j, path, 3);
  }

  // A 3 x m matrix given as three rows; expected_cols < 0 accepts any m >= 1.
  Eigen::Matrix3Xd Rows3(const json& j, const std::string& path, int expected_cols,
                         const char* cols_reason) const {
    Array(j, path);
    if (j.size() != 3) Fail(path, "expected 3 rows (x, y, z), got " + std::to_string(j.size()));
    int cols = -1;
    for (size_t r = 0; r < 3; ++r) {
      Array(j[r], Index(path, r));
      const int n = static_cast<int>(j[r].size());
      if (cols < 0) cols = n;
      if (n != cols)
        Fail(Index(path, r),
             "row has " + std::to_string(n) + " entries, row 0 has " + std::to_string(cols));
    }
    if (cols == 0) Fail(path, "expected at least one column (one per joint)");
    if (expected_cols >= 0 && cols != expected_cols)
      Fail(path, "expected " + std::to_string(expected_cols) + " columns (" + cols_reason +
                     "), got " + std::to_string(cols));
    Eigen::Matrix3Xd m(3, cols);
    for (size_t r = 0; r < 3; ++r)
      for (int c = 0; c < cols; ++c)
        m(static_cast<Eigen::Index>(r), c) = Number(j[r][c], Index(Index(path, r), c));
    return m;
  }

 private:
  std::string file_;
};

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw JsonInputError(path, "", "cannot open file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw JsonInputError(path, "", "read error");
  return buffer.str();
}

ordered_json Num(double v) { return internal::JsonNumber(v); }

template <typename Derived>
ordered_json NumArray(const Eigen::MatrixBase<Derived>& v) {
  ordered_json a = ordered_json::array();
  for (Eigen::Index k = 0; k < v.size(); ++k) a.push_back(Num(v(k)));
  return a;
}

ordered_json Rows(const Eigen::Matrix3Xd& m) {
  ordered_json rows = ordered_json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(NumArray(m.row(r).transpose()));
  return rows;
}

bool IsFlat(const ordered_json& j) {
  if (j.is_array()) {
    for (const ordered_json& e : j)
      if (!e.is_primitive()) return false;
    return true;
  }
  return j.is_primitive();
}

// Like dump(2), but arrays of numbers (vectors, Jacobian rows) stay on one line, so a problem file
// reads as the design's example does.
void Pretty(const ordered_json& j, int indent, std::string* out) {
  if (IsFlat(j) && j.is_array()) {
    *out += "[";
    for (size_t k = 0; k < j.size(); ++k) {
      if (k > 0) *out += ", ";
      *out += j[k].dump();
    }
    *out += "]";
    return;
  }
  if (j.is_primitive()) {
    *out += j.dump();
    return;
  }
  const std::string pad(static_cast<size_t>(indent + 2), ' ');
  const bool object = j.is_object();
  if (j.empty()) {
    *out += object ? "{}" : "[]";
    return;
  }
  *out += object ? "{\n" : "[\n";
  size_t k = 0;
  for (auto it = j.begin(); it != j.end(); ++it, ++k) {
    *out += pad;
    if (object) *out += ordered_json(it.key()).dump() + ": ";
    Pretty(*it, indent + 2, out);
    *out += k + 1 < j.size() ? ",\n" : "\n";
  }
  *out += std::string(static_cast<size_t>(indent), ' ') + (object ? "}" : "]");
}

std::string PrettyText(const ordered_json& j) {
  std::string out;
  Pretty(j, 0, &out);
  return out + "\n";
}

}  // namespace

JsonInputError::JsonInputError(const std::string& file, const std::string& field,
                               const std::string& problem)
    : std::runtime_error(Join(file, field, problem)), file_(file), field_(field) {}

gfo::GraspProblem ParseProblemJson(const std::string& text, const std::string& file_name) {
  const FieldReader in(file_name);
  const json doc = in.Parse(text);
  in.ExpectObject(doc, "",
                  {"mu", "tau_max", "reference_point", "wrench", "contacts", "scene",
                   "friction_margin", "min_normal_force"});

  gfo::GraspProblem problem;
  problem.mu = in.Number(in.Required(doc, "", "mu"), "mu");
  problem.p_WRef = in.Vector3(in.Required(doc, "", "reference_point"), "reference_point");
  problem.w_e = in.Vector(in.Required(doc, "", "wrench"), "wrench", 6);
  if (doc.contains("friction_margin"))
    problem.friction_margin = in.Number(doc["friction_margin"], "friction_margin");
  if (doc.contains("min_normal_force"))
    problem.min_normal_force_N = in.Number(doc["min_normal_force"], "min_normal_force");

  const json& contacts = in.Array(in.Required(doc, "", "contacts"), "contacts");
  for (size_t i = 0; i < contacts.size(); ++i) {
    const std::string at = Index("contacts", i);
    const json& jc = contacts[i];
    in.ExpectObject(jc, at,
                    {"hand", "finger", "point", "normal", "jacobian", "soft", "link", "joints",
                     "tip_center", "tip_radius"});
    gfo::Contact c;
    c.hand = in.String(in.Required(jc, at, "hand"), Member(at, "hand"));
    c.finger = in.String(in.Required(jc, at, "finger"), Member(at, "finger"));
    c.p_WC = in.Vector3(in.Required(jc, at, "point"), Member(at, "point"));
    c.nhat_W = in.Vector3(in.Required(jc, at, "normal"), Member(at, "normal"));
    c.J_WC = in.Rows3(in.Required(jc, at, "jacobian"), Member(at, "jacobian"), -1, "");
    const int m = c.num_joints();
    if (jc.contains("soft")) {
      const std::string sp = Member(at, "soft");
      const json& js = jc["soft"];
      in.ExpectObject(js, sp, {"gamma", "rotational_jacobian"});
      gfo::SoftFinger soft;
      soft.gamma_m = in.Number(in.Required(js, sp, "gamma"), Member(sp, "gamma"));
      soft.Jr_W = in.Rows3(in.Required(js, sp, "rotational_jacobian"),
                           Member(sp, "rotational_jacobian"), m, "as many as jacobian");
      c.soft = soft;
    }
    if (jc.contains("link")) c.link = in.String(jc["link"], Member(at, "link"));
    if (jc.contains("joints")) {
      const std::string jp = Member(at, "joints");
      const json& names = in.Array(jc["joints"], jp);
      if (static_cast<int>(names.size()) != m)
        in.Fail(jp, "expected " + std::to_string(m) + " names (one per jacobian column), got " +
                        std::to_string(names.size()));
      for (size_t k = 0; k < names.size(); ++k)
        c.joints.push_back(in.String(names[k], Index(jp, k)));
    }
    if (jc.contains("tip_center"))
      c.tip_center_W = in.Vector3(jc["tip_center"], Member(at, "tip_center"));
    if (jc.contains("tip_radius"))
      c.tip_radius_m = in.Number(jc["tip_radius"], Member(at, "tip_radius"));
    problem.contacts.push_back(std::move(c));
  }

  // tau_max: one number for every joint, or one entry per joint in contact order.
  const json& jt = in.Required(doc, "", "tau_max");
  const int total = problem.num_joints();
  Eigen::VectorXd limits;
  if (jt.is_number()) {
    limits = Eigen::VectorXd::Constant(total, in.Number(jt, "tau_max"));
  } else if (jt.is_array()) {
    if (static_cast<int>(jt.size()) != total)
      in.Fail("tau_max", "expected " + std::to_string(total) +
                             " entries (one per joint, in contact order), got " +
                             std::to_string(jt.size()));
    limits = in.Vector(jt, "tau_max", total);
  } else {
    in.Fail("tau_max",
            std::string("expected a number or an array of numbers, got ") + TypeName(jt));
  }
  for (int k = 0; k < total; ++k) {
    if (!(limits(k) > 0))
      in.Fail(jt.is_array() ? Index("tau_max", static_cast<size_t>(k)) : "tau_max", "must be > 0");
  }
  int offset = 0;
  for (gfo::Contact& c : problem.contacts) {
    c.tau_max = limits.segment(offset, c.num_joints());
    offset += c.num_joints();
  }

  if (doc.contains("scene")) {
    in.ExpectObject(doc["scene"], "scene",
                    {"hands", "object"});  // docs/formats.md; contents are opaque here
    problem.scene_json = doc["scene"].dump();
  }

  std::string why;
  if (!problem.IsValid(&why)) {
    const size_t colon = why.find(": ");
    if (colon == std::string::npos) in.Fail("", why);
    in.Fail(why.substr(0, colon), why.substr(colon + 2));
  }
  return problem;
}

gfo::GraspProblem ReadProblemJsonFile(const std::string& path) {
  return ParseProblemJson(ReadWholeFile(path), path);
}

std::string WriteProblemJson(const gfo::GraspProblem& problem) {
  ordered_json doc;
  doc["mu"] = Num(problem.mu);
  Eigen::VectorXd limits(problem.num_joints());
  int offset = 0;
  for (const gfo::Contact& c : problem.contacts) {
    limits.segment(offset, c.num_joints()) = c.tau_max;
    offset += c.num_joints();
  }
  const bool uniform = limits.size() > 0 && (limits.array() == limits(0)).all();
  doc["tau_max"] = uniform ? Num(limits(0)) : NumArray(limits);
  doc["reference_point"] = NumArray(problem.p_WRef);
  doc["wrench"] = NumArray(problem.w_e);
  // Written only when set, so that a problem without them reads and writes as the paper's.
  if (problem.friction_margin != 0.0) doc["friction_margin"] = Num(problem.friction_margin);
  if (problem.min_normal_force_N != 0.0) doc["min_normal_force"] = Num(problem.min_normal_force_N);
  ordered_json contacts = ordered_json::array();
  for (const gfo::Contact& c : problem.contacts) {
    ordered_json jc;
    jc["hand"] = c.hand;
    jc["finger"] = c.finger;
    jc["point"] = NumArray(c.p_WC);
    jc["normal"] = NumArray(c.nhat_W);
    jc["jacobian"] = Rows(c.J_WC);
    if (c.soft) {
      jc["soft"] = {{"gamma", Num(c.soft->gamma_m)}, {"rotational_jacobian", Rows(c.soft->Jr_W)}};
    }
    if (!c.link.empty()) jc["link"] = c.link;
    if (!c.joints.empty()) jc["joints"] = c.joints;
    if (c.tip_center_W) jc["tip_center"] = NumArray(*c.tip_center_W);
    if (c.tip_radius_m) jc["tip_radius"] = Num(*c.tip_radius_m);
    contacts.push_back(std::move(jc));
  }
  doc["contacts"] = std::move(contacts);
  if (!problem.scene_json.empty()) doc["scene"] = ordered_json::parse(problem.scene_json);
  return PrettyText(doc);
}

double CapacityMassKg(const gfo::GraspProblem& problem, double capacity) {
  if (!std::isfinite(capacity)) return kNaN;
  const gfo::Vector6d& w = problem.w_e;
  const double size = w.norm();
  // Pure weight: force along -z, nothing else, to 1e-9 of |w_e| (round-off of a
  // weight built from a mass and g, far below any deliberate disturbance).
  const double tol = 1e-9 * size;
  const bool pure_weight = size > 0 && w(2) < 0 && std::abs(w(0)) <= tol && std::abs(w(1)) <= tol &&
                           w.tail<3>().norm() <= tol;
  return pure_weight ? capacity * (-w(2)) / kGravityForCapacity : kNaN;
}

std::string WriteAnswerJson(const gfo::GraspProblem& problem, const gfo::GraspSolution& solution,
                            const AnswerTiming* timing, const gfo::GraspQuality* quality) {
  ordered_json doc;
  doc["status"] = gfo::ToString(solution.status);
  doc["reason"] = solution.status == gfo::SolveStatus::kInfeasible
                      ? ordered_json(gfo::ToString(solution.reason))
                      : ordered_json(nullptr);
  doc["method"] = gfo::ToString(solution.method);
  doc["cost"] = gfo::ToString(solution.cost);
  doc["objective"] = Num(solution.objective);
  ordered_json contacts = ordered_json::array();
  for (size_t i = 0; i < solution.contacts.size(); ++i) {
    const gfo::ContactSolution& s = solution.contacts[i];
    ordered_json jc;
    if (i < problem.contacts.size()) {
      jc["hand"] = problem.contacts[i].hand;
      jc["finger"] = problem.contacts[i].finger;
    }
    jc["force"] = NumArray(s.f_W);
    jc["torques"] = NumArray(s.tau);
    if (i < problem.contacts.size() && !problem.contacts[i].joints.empty())
      jc["joints"] = problem.contacts[i].joints;
    if (i < problem.contacts.size() && problem.contacts[i].soft) jc["moment_n"] = Num(s.m_n);
    jc["friction_utilization"] = Num(s.friction_utilization);
    contacts.push_back(std::move(jc));
  }
  doc["contacts"] = std::move(contacts);
  doc["wrench_residual"] = Num(solution.wrench_residual);
  ordered_json hands = ordered_json::object();
  for (const std::string& h : problem.HandNames()) {
    const auto it = solution.hand_force.find(h);
    hands[h] = Num(it == solution.hand_force.end() ? kNaN : it->second);
  }
  doc["hand_force"] = std::move(hands);
  doc["fdi"] = Num(solution.fdi);
  doc["capacity"] = Num(solution.capacity);
  doc["capacity_unbounded"] = std::isinf(solution.capacity) && solution.capacity > 0;
  doc["capacity_kg"] = Num(CapacityMassKg(problem, solution.capacity));
  doc["iterations"] = solution.iterations;
  doc["duality_gap"] = Num(solution.duality_gap);
  if (timing != nullptr) {
    doc["timing"] = {{"repeats", timing->repeats},
                     {"median_us", Num(timing->median_us)},
                     {"min_us", Num(timing->min_us)}};
  } else {
    doc["timing"] = nullptr;
  }
  doc["phi0"] = Num(solution.phi0);
  doc["phi1"] = Num(solution.phi1);
  doc["primal_residual"] = Num(solution.primal_residual);
  doc["dual_residual"] = Num(solution.dual_residual);
  doc["message"] = solution.message;
  doc["friction_margin"] = Num(problem.friction_margin);
  doc["min_normal_force"] = Num(problem.min_normal_force_N);
  doc["achieved_friction_margin"] = Num(solution.achieved_friction_margin);
  doc["limiting_constraint"] = solution.limiting_constraint == gfo::LimitingConstraint::kNone
                                   ? ordered_json(nullptr)
                                   : ordered_json(gfo::ToString(solution.limiting_constraint));
  doc["diagnostics"] = {{"cone_violations", solution.cone_violations},
                        {"pulling_contacts", solution.pulling_contacts},
                        {"max_cone_violation", Num(solution.max_cone_violation)},
                        {"null_space_torque", Num(solution.null_space_torque)}};
  if (solution.paper) {
    const gfo::PaperDiagnostics& p = *solution.paper;
    doc["paper_diagnostics"] = {{"nlopt_result", p.nlopt_result},
                                {"nlopt_result_name", p.nlopt_result_name},
                                {"evaluations", p.evaluations},
                                {"cone_form", Num(p.cone_form)},
                                {"equality_residual_squared", Num(p.equality_residual_squared)},
                                {"equality_eps", Num(p.equality_eps)}};
  }
  if (quality != nullptr) doc["quality"] = ordered_json::parse(WriteQualityJson(*quality));
  return PrettyText(doc);
}

gfo::GraspSolution ParseAnswerJson(const std::string& text, const std::string& file_name) {
  const FieldReader in(file_name);
  const json doc = in.Parse(text);
  if (!doc.is_object())
    in.Fail("(document)", std::string("expected an object, got ") + TypeName(doc));
  gfo::GraspSolution s;
  if (doc.contains("status")) {
    const std::string v = in.String(doc["status"], "status");
    if (v == "optimal") {
      s.status = gfo::SolveStatus::kOptimal;
    } else if (v == "infeasible") {
      s.status = gfo::SolveStatus::kInfeasible;
    } else if (v == "numerical_error") {
      s.status = gfo::SolveStatus::kNumericalError;
    } else {
      in.Fail("status", "expected optimal, infeasible or numerical_error, got '" + v + "'");
    }
  }
  if (doc.contains("reason") && !doc["reason"].is_null()) {
    const std::string v = in.String(doc["reason"], "reason");
    if (v == "torque_limits") {
      s.reason = gfo::InfeasibleReason::kTorqueLimits;
    } else if (v == "no_equilibrium") {
      s.reason = gfo::InfeasibleReason::kNoEquilibrium;
    } else if (!v.empty()) {
      in.Fail("reason", "expected torque_limits, no_equilibrium or null, got '" + v + "'");
    }
  }
  if (doc.contains("method") && !gfo::ParseMethod(in.String(doc["method"], "method"), &s.method))
    in.Fail("method", "expected exact or paper");
  if (doc.contains("cost") && !gfo::ParseCost(in.String(doc["cost"], "cost"), &s.cost))
    in.Fail("cost", "expected linf or l2");
  if (doc.contains("objective")) s.objective = in.NumberOrNull(doc["objective"], "objective");
  if (doc.contains("capacity")) s.capacity = in.NumberOrNull(doc["capacity"], "capacity");
  if (doc.contains("iterations")) {
    const json& it = doc["iterations"];
    if (!it.is_number_integer() && !it.is_number_unsigned())
      in.Fail("iterations", std::string("expected an integer, got ") + TypeName(it));
    // Range-checked as int64 first: get<int>() would wrap 2^32 to 0.
    const bool fits = it.is_number_unsigned()
                          ? it.get<std::uint64_t>() <= std::numeric_limits<int>::max()
                          : it.get<std::int64_t>() >= 0 &&
                                it.get<std::int64_t>() <= std::numeric_limits<int>::max();
    if (!fits)
      in.Fail("iterations",
              "must be in [0, " + std::to_string(std::numeric_limits<int>::max()) + "]");
    s.iterations = static_cast<int>(it.get<std::int64_t>());
  }
  const json& contacts = in.Array(in.Required(doc, "", "contacts"), "contacts");
  for (size_t i = 0; i < contacts.size(); ++i) {
    const std::string at = Index("contacts", i);
    const json& jc = contacts[i];
    if (!jc.is_object()) in.Fail(at, std::string("expected an object, got ") + TypeName(jc));
    gfo::ContactSolution c;
    c.f_W = in.Vector3(in.Required(jc, at, "force"), Member(at, "force"));
    c.tau = in.Vector(in.Required(jc, at, "torques"), Member(at, "torques"), -1);
    if (jc.contains("moment_n")) c.m_n = in.Number(jc["moment_n"], Member(at, "moment_n"));
    s.contacts.push_back(std::move(c));
  }
  return s;
}

gfo::GraspSolution ReadAnswerJsonFile(const std::string& path) {
  return ParseAnswerJson(ReadWholeFile(path), path);
}

}  // namespace bigrasp::plugin
