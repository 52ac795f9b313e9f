#include "bigrasp/plugin/hand_info.h"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bigrasp/physics/kinematics.h"

namespace bigrasp::plugin {
namespace {

using nlohmann::json;

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

}  // namespace

HandInfo DescribeLoadedHand(const physics::ArticulatedBody& body, const std::string& name) {
  HandInfo info;
  info.name = name;
  info.urdf = body.source_path();
  info.mass_source = "urdf";
  if (const auto& derived = body.derived_inertia()) {
    info.mass_source = derived->from_total_mass ? "mass_kg" : "inertia_density_kg_m3";
    info.density_kg_m3 = derived->density_kg_m3;
  }
  info.total_mass_kg = body.TotalMass();
  for (int i = -1; i < body.num_links(); ++i) {
    const physics::LinkInfo& l = body.link(i);
    info.links.push_back({l.name, l.mass_kg, l.inertia_derived ? "collision_geometry" : "urdf",
                          l.collision_volume_m3, l.open_meshes});
  }
  for (const physics::JointInfo& j : body.joints()) {
    if (j.type == physics::JointType::kFixed) continue;
    HandInfo::Joint out;
    out.name = j.name;
    out.type = physics::ToString(j.type);
    out.has_position_limits = j.has_position_limits;
    out.lower = j.lower;
    out.upper = j.upper;
    out.effort = j.effort;
    out.urdf_effort = j.urdf_effort;
    out.effort_source = j.effort_supplied ? "effort_limits_nm" : (j.effort > 0.0 ? "urdf" : "none");
    info.joints.push_back(out);
  }
  const std::vector<physics::Fingertip> tips = physics::FindFingertips(body);
  const bool declared = !body.declared_fingertips().empty();
  for (const physics::Fingertip& tip : tips) {
    info.fingers.push_back({tip.finger, tip.link, tip.radius_m, tip.p_LS,
                            declared ? "fingertips" : "naming_convention", tip.joints});
    for (const std::string& joint : tip.joints) {
      const physics::JointInfo& j = body.joints()[body.JointLinkIndex(joint)];
      if (!(j.effort > 0.0)) {
        info.missing.push_back(body.source_path() + ": joint '" + joint + "' (finger '" +
                               tip.finger +
                               "'): <limit effort> is 0 or missing (supply effort_limits_nm)");
      }
    }
  }
  if (tips.empty()) {
    info.missing.push_back(body.source_path() +
                           ": no fingertip (no leaf link with a sphere collider; name them with "
                           "fingertips: finger -> {link, tip_radius_m, center_m}, or fit mesh "
                           "tips with fingertips: auto / --fit-fingertips)");
  }
  return info;
}

std::string HandInfoJson(const HandInfo& info) {
  json fingers = json::array();
  for (const HandInfo::Finger& f : info.fingers) {
    fingers.push_back({{"name", f.name},
                       {"link", f.link},
                       {"tip_radius_m", f.tip_radius_m},
                       {"center_m", {f.center_m.x(), f.center_m.y(), f.center_m.z()}},
                       {"source", f.source},
                       {"joints", f.joints}});
  }
  json joints = json::array();
  for (const HandInfo::Joint& j : info.joints) {
    joints.push_back({{"name", j.name},
                      {"type", j.type},
                      {"lower", j.has_position_limits ? json(j.lower) : json(nullptr)},
                      {"upper", j.has_position_limits ? json(j.upper) : json(nullptr)},
                      {"effort", j.effort},
                      {"urdf_effort", j.urdf_effort},
                      {"effort_source", j.effort_source}});
  }
  json links = json::array();
  for (const HandInfo::Link& l : info.links) {
    links.push_back({{"name", l.name},
                     {"mass_kg", l.mass_kg},
                     {"mass_source", l.mass_source},
                     {"collision_volume_m3", l.collision_volume_m3},
                     {"open_meshes", l.open_meshes}});
  }
  json out = {{"name", info.name},
              {"urdf", info.urdf},
              {"mass_source", info.mass_source},
              {"density_kg_m3", info.density_kg_m3 ? json(*info.density_kg_m3) : json(nullptr)},
              {"total_mass_kg", info.total_mass_kg},
              {"fingers", fingers},
              {"joints", joints},
              {"links", links},
              {"missing", info.missing}};
  return out.dump(2);
}

std::string HandInfoText(const HandInfo& info) {
  std::ostringstream out;
  out << info.urdf << "\n";
  out << info.fingers.size() << " fingers:\n";
  for (const HandInfo::Finger& f : info.fingers) {
    out << "  " << f.name << ": link " << f.link << ", tip radius " << Number(f.tip_radius_m)
        << " m at [" << Number(f.center_m.x()) << ", " << Number(f.center_m.y()) << ", "
        << Number(f.center_m.z()) << "] m (" << f.source << "), " << f.joints.size() << " joints:";
    for (const std::string& j : f.joints) out << " " << j;
    out << "\n";
  }
  out << info.joints.size() << " movable joints (limits rad or m, effort N m or N):\n";
  for (const HandInfo::Joint& j : info.joints) {
    out << "  " << j.name << " " << j.type;
    if (j.has_position_limits) out << " [" << Number(j.lower) << ", " << Number(j.upper) << "]";
    out << " effort " << Number(j.effort) << " (" << j.effort_source << ")\n";
  }
  out << info.links.size() << " links (kg):\n";
  for (const HandInfo::Link& l : info.links) {
    out << "  " << l.name << " " << Number(l.mass_kg) << " (" << l.mass_source << ")";
    for (const std::string& m : l.open_meshes) out << " open mesh " << m << ": hull volume";
    out << "\n";
  }
  out << "total mass " << Number(info.total_mass_kg) << " kg (" << info.mass_source;
  if (info.density_kg_m3) out << ", density " << Number(*info.density_kg_m3) << " kg/m^3";
  out << ")\n";
  if (info.missing.empty()) {
    out << "missing: nothing\n";
  } else {
    out << "missing:\n";
    for (const std::string& m : info.missing) out << "  " << m << "\n";
  }
  return out.str();
}

}  // namespace bigrasp::plugin
