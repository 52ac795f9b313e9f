// FindUrdfGaps: what a URDF lacks for a grasp, read from the file alone.
#include <algorithm>
#include <string>
#include <vector>

#include "bigrasp/physics/internal/urdf_parse.h"
#include "bigrasp/physics/urdf_loader.h"

namespace bigrasp::physics {

std::vector<UrdfGap> FindUrdfGaps(const std::string& urdf_path, const UrdfLoadOptions& options) {
  const urdf::ModelInterfaceSharedPtr model = internal::ParseUrdfOrThrow(urdf_path);
  std::vector<UrdfGap> gaps;
  const bool mass_supplied =
      options.derive_inertia_density_kg_m3.has_value() || options.derive_total_mass_kg.has_value();
  std::vector<urdf::LinkSharedPtr> links;
  model->getLinks(links);
  std::sort(links.begin(), links.end(),
            [](const auto& a, const auto& b) { return a->name < b->name; });
  for (const urdf::LinkSharedPtr& link : links) {
    if (link->inertial) continue;
    gaps.push_back({"inertial", link->name, mass_supplied,
                    urdf_path + ": link '" + link->name + "'" +
                        ": no <inertial> (supply inertia_density_kg_m3 or mass_kg)"});
  }
  const std::map<std::string, int> file_order = internal::JointFileOrder(urdf_path);
  std::vector<urdf::JointSharedPtr> joints;
  for (const auto& [name, joint] : model->joints_) joints.push_back(joint);
  auto rank = [&file_order](const urdf::JointSharedPtr& j) {
    const auto it = file_order.find(j->name);
    return it == file_order.end() ? 1 << 30 : it->second;
  };
  std::stable_sort(joints.begin(), joints.end(),
                   [&](const auto& a, const auto& b) { return rank(a) < rank(b); });
  for (const urdf::JointSharedPtr& joint : joints) {
    if (joint->type == urdf::Joint::FIXED) continue;
    if (joint->limits && joint->limits->effort > 0.0) continue;
    const bool supplied =
        options.effort_limits.count(joint->name) > 0 || options.default_effort_limit.has_value();
    gaps.push_back({"effort", joint->name, supplied,
                    urdf_path + ": joint '" + joint->name + "': <limit effort> is " +
                        (joint->limits ? "0" : "missing") + " (supply effort_limits_nm)"});
  }
  for (const FingertipOverride& f : options.fingertips) {
    if (model->getLink(f.link)) continue;
    gaps.push_back(
        {"fingertip_link", f.link, false,
         urdf_path + ": fingertips." + f.finger + ".link: no link named '" + f.link + "'"});
  }
  return gaps;
}

}  // namespace bigrasp::physics
