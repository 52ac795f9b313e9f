// The grasp view's data and page (grasp_view.h).
#include "bigrasp/plugin/grasp_view.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "bigrasp/physics/articulated_body.h"
#include "bigrasp/physics/object_model.h"
#include "grasp_view_assets.h"

namespace bigrasp::plugin {
namespace {

using nlohmann::ordered_json;

// Recorded offsets are integers in these units: 0.1 um, 0.1 urad, 0.1 mN. A passing hold
// moves micrometres, so integers keep the files small where decimals of metres would not.
constexpr double kPositionQuantumM = 1e-7;
constexpr double kRotationQuantumRad = 1e-7;
constexpr double kForceQuantumN = 1e-4;
// Mesh object vertices: integers of 1 um.
constexpr double kVertexUnitM = 1e-6;

ordered_json Num(double x) { return std::isfinite(x) ? ordered_json(x) : ordered_json(nullptr); }

ordered_json Vec(const Eigen::Vector3d& v) { return ordered_json::array({v.x(), v.y(), v.z()}); }

// [x, y, z, qx, qy, qz, qw].
ordered_json Pose(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  const Eigen::Vector3d& p = X.translation();
  return ordered_json::array({p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()});
}

std::int64_t Quantize(double x, double quantum) {
  return static_cast<std::int64_t>(std::llround(x / quantum));
}

// The offset of X from X0 as the page reads it: p = p0 + dp, R = exp(r) R0, appended to `out`
// as six integers (dp in kPositionQuantumM, r in kRotationQuantumRad).
void AppendOffset(const Eigen::Isometry3d& X0, const Eigen::Isometry3d& X, ordered_json* out) {
  const Eigen::Vector3d dp = X.translation() - X0.translation();
  const Eigen::AngleAxisd r(Eigen::Matrix3d(X.linear() * X0.linear().transpose()));
  const Eigen::Vector3d rv = r.angle() * r.axis();
  for (int k = 0; k < 3; ++k) out->push_back(Quantize(dp(k), kPositionQuantumM));
  for (int k = 0; k < 3; ++k) out->push_back(Quantize(rv(k), kRotationQuantumRad));
}

// The links the page draws: those with collision geometry.
std::vector<int> DrawnLinks(const physics::ArticulatedBody& body) {
  std::set<int> links;
  for (const physics::LinkGeometry& g : body.Geometries()) links.insert(g.link_index);
  return {links.begin(), links.end()};
}

ordered_json Geometry(const physics::LinkGeometry& g) {
  using Shape = physics::LinkGeometry::Shape;
  ordered_json j;
  switch (g.shape) {
    case Shape::kSphere:
      j["shape"] = "sphere";
      j["radius"] = g.radius_m;
      break;
    case Shape::kBox:
      j["shape"] = "box";
      j["size"] = Vec(g.box_size_m);
      break;
    case Shape::kCylinder:
    case Shape::kCapsule:  // drawn as its cylinder
      j["shape"] = "cylinder";
      j["radius"] = g.radius_m;
      j["length"] = g.length_m;
      break;
    case Shape::kConvexMesh: {
      j["shape"] = "convex";
      ordered_json v = ordered_json::array();
      for (const Eigen::Vector3d& p : g.vertices_G)
        for (int k = 0; k < 3; ++k) v.push_back(p(k));
      j["vertices"] = std::move(v);
      break;
    }
  }
  j["X_LG"] = Pose(g.X_LG);
  return j;
}

ordered_json Object(const physics::ObjectModel& object) {
  ordered_json j;
  if (object.shape() == physics::ObjectModel::Shape::kEllipsoid) {
    j["shape"] = "ellipsoid";
    j["semi_axes"] = Vec(object.semi_axes_m());
    return j;
  }
  const physics::TriangleMesh& mesh = object.mesh();
  j["shape"] = "mesh";
  j["source"] = object.source();
  j["vertex_unit_m"] = kVertexUnitM;
  ordered_json v = ordered_json::array();
  for (const Eigen::Vector3d& p : mesh.vertices)
    for (int k = 0; k < 3; ++k) v.push_back(Quantize(p(k), kVertexUnitM));
  ordered_json t = ordered_json::array();
  for (const Eigen::Vector3i& tri : mesh.triangles)
    for (int k = 0; k < 3; ++k) t.push_back(tri(k));
  j["vertices"] = std::move(v);
  j["triangles"] = std::move(t);
  return j;
}

// |f_t| / (mu f_n) of a force f on a contact with inward normal n: the answer JSON's
// friction_utilization (gfo/solution_metrics.h), NaN for a force that does not press.
double Utilization(const Eigen::Vector3d& f, const Eigen::Vector3d& n, double mu) {
  const double fn = f.dot(n);
  if (!(fn > 0.0) || !(mu > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return (f - fn * n).norm() / (mu * fn);
}

struct RunEntry {
  std::string name;
  std::string kind;
  bool judged = true;
  std::string note;
  const physics::HoldReport* hold = nullptr;
};

ordered_json Run(const physics::HoldScene& scene, const RunEntry& e,
                 const std::vector<std::vector<int>>& drawn) {
  const physics::HoldReport& h = *e.hold;
  ordered_json j;
  j["name"] = e.name;
  j["kind"] = e.kind;
  j["load"] = h.load;
  j["verdict"] = physics::ToString(h.verdict);
  j["judged"] = e.judged;
  j["note"] = e.note;
  j["reasons"] = h.reasons;
  j["simulated"] = h.simulated;
  j["metrics"] = {{"translation_mm_max", Num(h.translation_mm.max)},
                  {"translation_mm_final", Num(h.translation_mm.final)},
                  {"rotation_deg_max", Num(h.rotation_deg.max)},
                  {"rotation_deg_final", Num(h.rotation_deg.final)},
                  {"friction_max_utilization", Num(h.friction.max_utilization)},
                  {"friction_violation_steps", h.friction.violation_steps},
                  {"contacts_lost", h.contacts_lost},
                  {"saturation_steps", h.saturation_steps},
                  {"max_slip_mm", Num(h.max_slip_mm)},
                  {"force_error_max_rel", Num(h.force_error.max_rel)},
                  {"mass_kg", Num(h.mass_kg)}};
  ordered_json planned = ordered_json::array();
  ordered_json utilization = ordered_json::array();
  ordered_json contacts = ordered_json::array();
  for (size_t i = 0; i < h.contacts.size(); ++i) {
    const physics::ContactHoldMetrics& c = h.contacts[i];
    planned.push_back(Vec(c.planned_force_W));
    utilization.push_back(
        Num(Utilization(c.planned_force_W, scene.problem.contacts[i].nhat_W, scene.mu)));
    contacts.push_back({{"max_utilization", Num(c.max_utilization)},
                        {"force_error_max_rel", Num(c.force_error_max_rel)},
                        {"lost", c.lost},
                        {"mean_measured_force", Vec(c.mean_measured_force_W)}});
  }
  j["planned_force"] = std::move(planned);
  j["planned_friction_utilization"] = std::move(utilization);
  j["contacts"] = std::move(contacts);

  ordered_json t_ms = ordered_json::array();
  ordered_json X_WO = ordered_json::array();
  ordered_json links = ordered_json::array();
  for (size_t hand = 0; hand < scene.hands.size(); ++hand) links.push_back(ordered_json::array());
  ordered_json force = ordered_json::array();
  for (const physics::HoldSample& s : h.trajectory) {
    t_ms.push_back(Quantize(s.t_s, 1e-3));
    ordered_json o = ordered_json::array();
    AppendOffset(scene.X_WO, s.X_WO, &o);
    X_WO.push_back(std::move(o));
    for (size_t hand = 0; hand < scene.hands.size(); ++hand) {
      const physics::ArticulatedBody& body = *scene.hands[hand].body;
      ordered_json l = ordered_json::array();
      for (int link : drawn[hand]) AppendOffset(body.X_WL(link), s.X_WL[hand][link + 1], &l);
      links[hand].push_back(std::move(l));
    }
    ordered_json f = ordered_json::array();
    for (const Eigen::Vector3d& fi : s.measured_force_W)
      for (int k = 0; k < 3; ++k) f.push_back(Quantize(fi(k), kForceQuantumN));
    force.push_back(std::move(f));
  }
  j["t_ms"] = std::move(t_ms);
  j["X_WO"] = std::move(X_WO);
  j["links"] = std::move(links);
  j["force"] = std::move(force);
  return j;
}

std::vector<RunEntry> Runs(const physics::ValidationReport& r) {
  std::vector<RunEntry> runs;
  runs.push_back({"gravity", "hold", true, "", &r.hold});
  for (const physics::LoadCaseReport& c : r.directions)
    runs.push_back({"direction " + c.hold.load, "direction", true, "", &c.hold});
  for (const physics::LoadCaseReport& c : r.ramp)
    runs.push_back({c.hold.load, "ramp", true, "", &c.hold});
  for (const physics::RobustnessCase& c : r.robustness)
    runs.push_back({"robustness " + c.name, "robustness", c.judged, c.note, &c.hold});
  return runs;
}

std::string EscapeHtml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

void ReplaceOnce(std::string* text, const std::string& placeholder, const std::string& value) {
  const size_t at = text->find(placeholder);
  if (at == std::string::npos)
    throw std::logic_error("grasp view: page template lacks " + placeholder);
  text->replace(at, placeholder.size(), value);
}

}  // namespace

std::string GraspViewJson(const physics::HoldScene& scene, const gfo::GraspSolution& plan,
                          const physics::ValidationReport* report,
                          const GraspViewOptions& options) {
  std::string why;
  if (!scene.IsValid(&why)) throw std::invalid_argument("grasp view: scene: " + why);
  ordered_json doc;
  doc["format"] = "bigrasp-view/1";
  doc["title"] = options.title;
  doc["source"] = options.source;
  doc["three_version"] = internal::kThreeVersion;
  doc["mu"] = scene.mu;
  doc["record_rate_hz"] = options.record_rate_hz;
  doc["quantum"] = {{"position_m", kPositionQuantumM},
                    {"rotation_rad", kRotationQuantumRad},
                    {"force_N", kForceQuantumN}};
  doc["verdict"] =
      report != nullptr ? ordered_json(physics::ToString(report->verdict)) : ordered_json(nullptr);
  doc["reasons"] = report != nullptr ? ordered_json(report->reasons) : ordered_json::array();
  doc["object"] = Object(*scene.object);
  doc["X_WO"] = Pose(scene.X_WO);

  std::vector<std::vector<int>> drawn;
  ordered_json hands = ordered_json::array();
  for (const physics::HoldHand& hand : scene.hands) {
    const physics::ArticulatedBody& body = *hand.body;
    drawn.push_back(DrawnLinks(body));
    ordered_json links = ordered_json::array();
    for (int link : drawn.back()) {
      ordered_json geoms = ordered_json::array();
      for (const physics::LinkGeometry& g : body.Geometries())
        if (g.link_index == link) geoms.push_back(Geometry(g));
      links.push_back(
          {{"name", body.LinkName(link)}, {"X_WL", Pose(body.X_WL(link))}, {"geoms", geoms}});
    }
    hands.push_back({{"name", hand.name}, {"links", std::move(links)}});
  }
  doc["hands"] = std::move(hands);

  ordered_json contacts = ordered_json::array();
  for (const gfo::Contact& c : scene.problem.contacts) {
    contacts.push_back({{"hand", c.hand},
                        {"finger", c.finger},
                        {"link", c.link},
                        {"p_W", Vec(c.p_WC)},
                        {"n_W", Vec(c.nhat_W)}});
  }
  doc["contacts"] = std::move(contacts);

  ordered_json forces = ordered_json::array();
  ordered_json utilization = ordered_json::array();
  for (size_t i = 0; i < scene.problem.contacts.size(); ++i) {
    const bool have = i < plan.contacts.size();
    forces.push_back(Vec(have ? plan.contacts[i].f_W : Eigen::Vector3d::Zero()));
    utilization.push_back(Num(have ? plan.contacts[i].friction_utilization
                                   : std::numeric_limits<double>::quiet_NaN()));
  }
  doc["plan"] = {
      {"status", gfo::ToString(plan.status)},
      {"method", std::string(gfo::ToString(plan.method)) + " / " + gfo::ToString(plan.cost)},
      {"objective", Num(plan.objective)},
      {"capacity", Num(plan.capacity)},
      {"forces", std::move(forces)},
      {"friction_utilization", std::move(utilization)}};

  ordered_json runs = ordered_json::array();
  if (report != nullptr)
    for (const RunEntry& e : Runs(*report)) runs.push_back(Run(scene, e, drawn));
  doc["runs"] = std::move(runs);
  return doc.dump();
}

std::string GraspViewHtml(const physics::HoldScene& scene, const gfo::GraspSolution& plan,
                          const physics::ValidationReport* report,
                          const GraspViewOptions& options) {
  std::string data = GraspViewJson(scene, plan, report, options);
  // Inside <script>, "</script" would end the element: JSON strings are the only place a '<'
  // can occur, and \u003c means the same there.
  std::string escaped;
  escaped.reserve(data.size());
  for (char c : data) {
    if (c == '<') {
      escaped += "\\u003c";
    } else {
      escaped += c;
    }
  }
  std::string page;
  for (int i = 0; i < internal::kViewPageCount; ++i) page += internal::kViewPage[i];
  std::string script;
  for (int i = 0; i < internal::kViewScriptCount; ++i) script += internal::kViewScript[i];
  ReplaceOnce(&page, "BIGRASP_TITLE", EscapeHtml(options.title));
  // The data and the script last: neither is searched for placeholders again.
  const size_t data_at = page.find("BIGRASP_DATA");
  const size_t script_at = page.find("BIGRASP_SCRIPT");
  if (data_at == std::string::npos || script_at == std::string::npos || script_at < data_at)
    throw std::logic_error("grasp view: page template lacks BIGRASP_DATA / BIGRASP_SCRIPT");
  const std::string kData = "BIGRASP_DATA", kScript = "BIGRASP_SCRIPT";
  return page.substr(0, data_at) + escaped +
         page.substr(data_at + kData.size(), script_at - data_at - kData.size()) + script +
         page.substr(script_at + kScript.size());
}

const char* GraspViewThreeVersion() { return internal::kThreeVersion; }

}  // namespace bigrasp::plugin
